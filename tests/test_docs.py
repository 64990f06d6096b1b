"""The README and the user guide cannot go stale (the reading issue, item 8): their commands run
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

ROOT = Path(__file__).resolve().parents[1]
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
    quoted = re.search(r"overturning medians ([\d.]+) g \(transformer T1\), ([\d.]+) g \(cemetery tomb\) "
                       r"and ([\d.]+) g \(slender pier\)", text)
    assert quoted, "the guide quotes no medians"
    for name, value in zip(("transformer T1", "cemetery tomb", "slender pier"), quoted.groups(), strict=True):
        assert f"{medians[name]:.2f}" == value, (name, medians[name], value)
    assert medians["museum plinth"] is None and "the museum plinth does not overturn up to 1 g" in text
