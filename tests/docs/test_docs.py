"""The README and the user guide cannot go stale: their commands run
here, the README's picture is what its command draws, and the figures the guide quotes are the
output of the command it shows."""

import json
import os
import re
import subprocess
from pathlib import Path

import numpy as np
import pytest
from conftest import script

ROOT = Path(__file__).resolve().parents[2]
README = ROOT / "README.md"
GUIDE = ROOT / "docs" / "guide.md"


def _blocks(path: Path) -> list[str]:
    """The bash code blocks of a Markdown file, continuation lines joined."""
    found = re.findall(r"```bash\n(.*?)```", path.read_text(), re.S)
    return [block.replace("\\\n", " ").strip() for block in found]


def _workdir(tmp_path: Path) -> Path:
    """A folder laid out as the clone and ../shared are (records/ beside, ../shared above), so
    that the documents' relative paths resolve and their outputs land in tmp_path."""
    work = tmp_path / "clone"
    work.mkdir()
    (work / "records").symlink_to(ROOT / "records")
    shared = ROOT.parent / "shared"
    if shared.is_dir():
        (tmp_path / "shared").symlink_to(shared)
    return work


def _run(command: str, cwd: Path) -> subprocess.CompletedProcess:
    exe = Path(script("rockassess")).parent
    env = {**os.environ, "PATH": f"{exe}{os.pathsep}{os.environ.get('PATH', '')}"}
    return subprocess.run(command, shell=True, cwd=cwd, env=env, capture_output=True, text=True, timeout=600)


def test_the_readme_shows_two_commands_and_is_short():
    first, second = _blocks(README)
    assert first == "python3 -m pip install -e . && rockassess evaluate records/synthetic_ricker.mseed"
    assert second == 'python3 -m pip install -e ".[test,train]" && python3 -m pytest -q'
    assert second in (ROOT / ".ci" / "run").read_text()  # CI runs it word for word
    assert len(README.read_text().splitlines()) <= 150


def test_every_code_fence_stands_on_its_own_line():
    # a closing fence with text after it is no fence: the rest of the page renders as code
    for path in (README, *sorted((ROOT / "docs").rglob("*.md"))):
        fences = [line for line in path.read_text().splitlines() if line.lstrip().startswith("```")]
        assert all(re.fullmatch(r"\s*```[\w-]*", line) for line in fences), path.name
        assert len(fences) % 2 == 0, path.name


def test_the_readme_command_runs_and_draws_the_map_it_pictures(tmp_path):
    from matplotlib.image import imread

    command = _blocks(README)[0].split(" && ", 1)[1]  # the install is what the suite runs in
    work = _workdir(tmp_path)
    done = _run(command, work)
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.startswith("verdict: ")
    drawn = imread(work / "rockassess-report" / "map_SYN01.E.png")
    pictured = imread(ROOT / "docs" / "images" / "example_map.png")
    assert drawn.shape == pictured.shape
    assert float(np.mean(np.abs(drawn - pictured))) < 0.01  # the same figure (fonts may move a pixel)


def test_the_guide_commands_run_and_the_figures_it_quotes_are_their_output(tmp_path):
    if not (ROOT.parent / "shared" / "records").is_dir():
        pytest.skip(f"the shared records are absent ({ROOT.parent / 'shared' / 'records'})")
    work = _workdir(tmp_path)
    commands = [c for block in _blocks(GUIDE) for c in [block] if c.startswith("rockassess ")]
    assert commands, "the guide shows no command"
    for command in commands:
        done = _run(command, work)
        assert done.returncode in (0, 1), (command, done.stderr[-2000:])  # 1: its --fail-on met
    result = json.loads((work / "fragility" / "fragility.json").read_text())
    medians = {b["name"]: b["limit_states"][-1]["median"] for b in result["blocks"]}
    text = " ".join(GUIDE.read_text().split())
    quoted = re.search(
        r"overturning medians ([\d.]+) g \(transformer T1\), ([\d.]+) g \(cemetery tomb\) "
        r"and ([\d.]+) g \(slender pier\)",
        text,
    )
    assert quoted, "the guide quotes no medians"
    for name, value in zip(("transformer T1", "cemetery tomb", "slender pier"), quoted.groups(), strict=True):
        assert f"{medians[name]:.2f}" == value, (name, medians[name], value)
    assert medians["museum plinth"] is None and "the museum plinth does not overturn up to 1 g" in text
    risk = json.loads((work / "risk" / "risk.json").read_text())  # its risk command, and the words quoted
    pier = next(b for b in risk["sites"][0]["blocks"] if b["name"] == "slender pier")
    assert pier["summary"] in text


def _results(name: str) -> dict:
    return json.loads((ROOT / "benchmarks" / "results" / f"{name}.json").read_text())


def _agrees(quoted: str, value: float) -> bool:
    """Whether `value` rounds to the figure as quoted (its last digit shown)."""
    mantissa, _, exponent = quoted.partition("e")
    decimals = len(mantissa.partition(".")[2])
    unit = 10.0 ** (int(exponent or 0) - decimals)
    return abs(float(quoted) - value) <= 0.5 * unit * (1 + 1e-9)


def _quoted_figures() -> list[tuple[str, list[float]]]:
    """(a phrase of the guide with its figures as groups, the figures benchmarks/results gives)."""
    fast = _results("fast_records")
    front = {
        name: (100 * row["median_error"], row["median_time_ratio"]) for name, row in fast["summary"].items()
    }
    fragility = fast["fragility"]
    ratios = [m["ratio"] for m in fragility["medians"] if m["ratio"] is not None]
    commands = fast["commands"]["rows"]
    example = next(row for row in commands if row["record"] == "synthetic_ricker.mseed")
    batched = next(
        row
        for row in _results("work_precision")["rows"]
        if row["solver"] == "exact, one call per pulse shape" and row["settings"] == "defaults"
    )
    dop853 = next(
        row
        for row in _results("work_precision")["rows"]
        if row["solver"] == "solve_ivp DOP853" and row["settings"]["rtol"] == 1e-10
    )
    equivalence = _results("equivalence")["default_60x60"]
    kernel = _results("evaluate")
    timed = kernel["command_line"]
    return [
        (
            r"\*\*`--fast` ([\d.]+) % wrong at ([\d.]+)\*\*",
            [*front["recordnet + exact refinement (evaluate --fast)"]],
        ),
        (r"recordnet alone ([\d.]+) % at ([\d.]+);", [*front["recordnet (record surrogate)"]]),
        (
            r"\*\*([\d.]+) % of cells \(median\)\*\*.*?\(1/(\d+) of the exact map's time",
            [
                front["recordnet (record surrogate)"][0],
                1 / fast["summary"]["recordnet (record surrogate)"]["median_time_ratio"],
            ],
        ),
        (
            r"the previous round's `--fast`\) ([\d.]+) % at ([\d.]+);",
            [*front["rocknet on the kinematic pulse"]],
        ),
        (
            r"rocking pulse ([\d.]+) % at ([\d.]+) \(it needs the exact map\)",
            [*front["rocknet on the rocking pulse (with its exact map)"]],
        ),
        (
            r"interpolated ([\d.]+) % at ([\d.]+) \(1/16 of the cells\), ([\d.]+) % at ([\d.]+) \(1/4\)",
            [*front["coarse exact 1/16, bilinear"], *front["coarse exact 1/4, bilinear"]],
        ),
        (r"rtol 1e-6 ([\d.]+) % at ([\d.]+)\.", [*front["exact map, rtol 1e-6"]]),
        (
            r"takes ([\d.]+)-([\d.]+) of `evaluate` \(([\d.]+) s against ([\d.]+) s on the example",
            [
                min(r["ratio"] for r in commands),
                max(r["ratio"] for r in commands),
                example["evaluate --fast"],
                example["evaluate"],
            ],
        ),
        (
            r"set ([\d.]+) s against ([\d.]+) s exact \(\*\*(\d+)x\*\*\), medians ([\d.]+)-([\d.]+) of",
            [fragility["recordnet_s"], fragility["exact_s"], fragility["speed_up"], min(ratios), max(ratios)],
        ),
        (r"\*\*(\d+)x\*\* in the committed run", [batched["speedup_vs_dop853_1e-10"]]),
        (
            r"at error ([\d.e-]+) in theta_max/theta_c against DOP853's ([\d.e-]+)\.",
            [batched["theta_max_ratio_max_error"], dop853["theta_max_ratio_max_error"]],
        ),
        (
            r"median equivalence error ([\d.]+) % against ([\d.]+) % for the kinematic",
            [
                100 * float(np.median([row[kind]["errors"]["fraction"] for row in equivalence]))
                for kind in ("rocking", "kinematic")
            ],
        ),
        (
            r"map \(E\) takes ([\d.]+) s, \*\*([\d.]+)x\*\* the floor",
            [kernel["exact_map_s"], kernel["ratio"]],
        ),
        (  # the same three times in both places the guide gives them
            r"the first run takes ([\d.]+) s in all, later runs ([\d.]+) s with a cold result cache "
            r"and ([\d.]+) s when",
            [
                timed["evaluate, first run (compiles)"],
                timed["evaluate, cold result cache"],
                timed["evaluate, warm cache"],
            ],
        ),
        (
            r"Compiling takes ([\d.]+) s for the exact solver on 2 cores against ([\d.]+) s on one",
            [
                timed["rockassess compile exact (fresh numba cache)"],
                timed["exact compiled on one core (the library's first simulate, fresh numba cache)"],
            ],
        ),
        (r"and ([\d.]+) s for the linear one \(", [timed["  of which compiling linear"]]),
        (
            r"([\d.]+) s cold against ([\d.]+) s with every figure drawn in the same process",
            [
                timed["evaluate, cold result cache"],
                timed["evaluate, cold result cache, figures drawn in the same process"],
            ],
        ),
        (
            r"`evaluate` on the example ([\d.]+) s on the first run .*? ([\d.]+) s with a cold result "
            r"cache \(the best of 3\), ([\d.]+) s warm",
            [
                timed["evaluate, first run (compiles)"],
                timed["evaluate, cold result cache"],
                timed["evaluate, warm cache"],
            ],
        ),
    ]


def test_the_figures_the_guide_quotes_are_the_committed_benchmark_results():
    # each figure is rounded as the guide writes it; rerunning the benchmarks and forgetting the
    # guide fails here
    text = " ".join(GUIDE.read_text().split())
    for phrase, expected in _quoted_figures():
        found = re.search(phrase, text)
        assert found, f"the guide no longer says {phrase!r}"
        assert len(found.groups()) == len(expected), phrase
        for quoted, value in zip(found.groups(), expected, strict=True):
            assert _agrees(quoted, value), (phrase, quoted, value)


def test_the_api_reference_builds_from_the_docstrings_without_a_warning(tmp_path):
    """docs/api (Sphinx autodoc, numpy-style sections) is built from the
    public API's docstrings with warnings as errors, so a docstring that breaks it fails here."""
    pytest.importorskip("sphinx")
    import sys

    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "sphinx",
            "-E",
            "-W",
            "--keep-going",
            "-q",
            "-b",
            "html",
            str(ROOT / "docs" / "api"),
            str(tmp_path / "html"),
        ],
        capture_output=True,
        text=True,
        timeout=600,
        cwd=ROOT,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    page = (tmp_path / "html" / "plugin.html").read_text()
    for name in ("Solver", "Surrogate", "Reader", "blocks_done", "assert_plugin_ok"):
        assert name in page, name


def test_every_public_function_has_numpydoc_parameters_and_returns():
    """The functions of ``rockassess`` and ``rockassess.plugin`` say
    what they take and give (numpydoc Parameters and Returns, with units), as the API reference
    renders them; a new public function without them fails here."""
    import inspect

    import rockassess
    import rockassess.plugin

    missing = []
    for module in (rockassess, rockassess.plugin):
        for name in module.__all__:
            obj = getattr(module, name)
            if not inspect.isfunction(obj):
                continue
            doc = inspect.getdoc(obj) or ""
            takes_something = bool(inspect.signature(obj).parameters)
            if (takes_something and "Parameters\n----------" not in doc) or "Returns\n-------" not in doc:
                missing.append(f"{module.__name__}.{name}")
    assert not missing, missing
