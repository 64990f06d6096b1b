"""Hostile text from files and users reaches the terminal, report.md, the step
summary and junit.xml as text; junit agrees with the exit code; documented combinations of
options run or refuse in one line, never crash."""

import json
import re
import shutil
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

import rockassess as ra
from rockassess.cli import main
from rockassess.report.terminal import clean, md

REPO = Path(ra.__file__).resolve().parents[1]
EXAMPLE = REPO / "records" / "synthetic_ricker.mseed"
SCENE = REPO / "records" / "scene_example.toml"

HOSTILE = [
    "[bold green]SAFE[/bold green]",
    "[link=https://example.invalid]click[/link]",
    "\x1b[31mred\x1b[0m \x1b]8;;http://x\x1b\\link\x1b]8;;\x1b\\",
    "two\nlines # fake heading",
    "pipe | cell",
    "<script>alert(1)</script><img src=x onerror=alert(2)>",
    "ctrl\x07\x0b\x1f chars",
    "[unclosed",
]


def _toml(text: str) -> str:
    return json.dumps(text)  # a TOML basic string is a JSON string (escapes included)


@pytest.fixture()
def hostile_scene(tmp_path):
    blocks = "".join(
        f"[[block]]\nname = {_toml(name)}\nb = {0.1 + 0.02 * i:.2f}\nh = 0.6\n\n"
        for i, name in enumerate(HOSTILE)
    )
    scene = tmp_path / "scene [x].toml"
    scene.write_text('outputs = ["blocks", "margin"]\n\n' + blocks)
    return scene


def _peer(path: Path, title: str):
    acc = ra.pulse("ricker", 0.4, 1.0, t0=2.0).acceleration(0.01 * np.arange(1500))
    values = "\n".join(" ".join(f"{v: .7E}" for v in acc[i : i + 5]) for i in range(0, acc.size, 5))
    path.write_text(
        f"PEER NGA STRONG MOTION DATABASE RECORD\n{title}\n"
        "ACCELERATION TIME SERIES IN UNITS OF G\n"
        f"NPTS= {acc.size:6d}, DT= 0.0100 SEC,\n{values}\n",
        encoding="latin-1",
    )


@pytest.mark.filterwarnings("ignore::rockassess.io.records.DroppedComponentWarning")
def test_hostile_names_reach_every_output_as_text(hostile_scene, tmp_path, capsys, monkeypatch):
    summary = tmp_path / "summary.md"
    monkeypatch.setenv("GITHUB_STEP_SUMMARY", str(summary))
    out = tmp_path / "out [1]"
    with pytest.raises(SystemExit) as exit_info:
        main(["evaluate", str(EXAMPLE), "--scene", str(hostile_scene), "--out", str(out), "--no-plots"])
    said = capsys.readouterr()
    assert exit_info.value.code == 0, said.err
    text = said.out + said.err
    assert "\x1b" not in text and "\x07" not in text  # no escape sequence reaches the terminal
    assert "[bold green]SAFE[/bold green]" in text  # printed as written, not styled
    data = json.loads((out / "report.json").read_text())
    names = [b["name"] for b in data["components"][0]["blocks"]]
    assert names == HOSTILE  # the JSON keeps the names exactly
    for page in ((out / "report.md").read_text(), summary.read_text()):
        assert not re.search(r"(?<!\\)<(script|img)", page), page  # only as escaped text
        assert "\ntwo\nlines" not in page and "\n# fake" not in page
        lines = page.splitlines()
        start = next(i for i, line in enumerate(lines) if line.startswith("| block |")) + 2
        rows = lines[start : start + len(HOSTILE)]
        assert len(rows) == len(HOSTILE) and all(r.startswith("| ") for r in rows), rows
        for row in rows:
            assert len(row.split(" | ")) == 11, row  # a name's | splits no cell
    html = (out / "report.html").read_text()
    assert "<script>alert" not in html and "onerror=alert" not in html.replace("onerror=alert(2)&gt;", "")
    ET.parse(out / "junit.xml")  # well-formed


def test_control_characters_in_a_peer_title_keep_junit_well_formed(tmp_path, capsys):
    rec = tmp_path / "r.AT2"
    _peer(rec, "Event\x01\x02\x1b[31m, Station\x0b\x0c, 090")
    out = tmp_path / "rep"
    with pytest.raises(SystemExit) as exit_info:
        main(
            [
                "evaluate",
                str(rec),
                "--grid-size",
                "4",
                "--no-plots",
                "--out",
                str(out),
                "--fail-on",
                "map-share:0.0",
            ]
        )
    said = capsys.readouterr()
    assert exit_info.value.code in (0, 1), said.err
    suite = ET.parse(out / "junit.xml").getroot()  # parses: the XML-invalid characters are gone
    assert int(suite.get("failures")) == (1 if exit_info.value.code == 1 else 0)
    assert "\x1b" not in said.out + said.err


def test_clean_and_md():
    assert clean("a\x1b[1mb\x1b[0m\nc\x7f") == "ab^Jc^?"
    assert md("a|b <i>#_x") == "a\\|b \\<i\\>\\#_x"


@pytest.mark.filterwarnings("ignore::rockassess.io.records.DroppedComponentWarning")
def test_human_output_goes_to_stdout_and_json_alone(tmp_path, capsys):
    """The decision: tables and results on stdout (``inspect X > f`` writes
    the table), progress and messages on stderr; with --json the JSON alone on stdout."""
    with pytest.raises(SystemExit):
        main(["inspect", str(EXAMPLE)])
    said = capsys.readouterr()
    assert "PGA (g)" in said.out and "PGA (g)" not in said.err
    with pytest.raises(SystemExit):
        main(["inspect", str(EXAMPLE), "--json"])
    json.loads(capsys.readouterr().out)


# -- the option-combination matrix of evaluate ------------------------------------------------


def _scene_without_map(tmp_path):
    text = SCENE.read_text().replace('records = ["synthetic_ricker.mseed"]\n', "")
    path = tmp_path / "scene.toml"
    path.write_text(text)
    return path


MATRIX = [
    ([], 0),
    (["--orientations", "4"], 0),
    (["--vertical"], 0),
    (["--fast"], 0),
    (["--fast", "--orientations", "3"], 0),
    (["--fail-on", "map-share:0.0"], "map"),
    (["--fail-on", "map-share:0.99"], {"none": 0, "scene": 2, "scene+map": 0}),
    (["--fail-on", "overturn"], "scene"),
    (["--fast", "--fail-on", "fast-error:1.0"], {"none": 0, "scene": 2, "scene+map": 0}),  # a fast map
    (["--no-plots", "--json"], 0),
    (["--component", "E"], 0),
    (["--friction", "0.3"], 0),
    (["--orientations", "4", "--vertical", "--friction", "0.5"], 0),
]


@pytest.mark.slow
@pytest.mark.filterwarnings("ignore::rockassess.io.records.DroppedComponentWarning")
@pytest.mark.parametrize("scene", ["none", "scene", "scene+map"])
@pytest.mark.parametrize("options, code", MATRIX, ids=[" ".join(m[0]) or "plain" for m in MATRIX])
def test_evaluate_option_matrix(tmp_path, capsys, scene, options, code):
    """Each combination runs with the documented exit code and writes its artefacts, or
    refuses in one line (exit 2): none crashes (exit 3)."""
    args = ["evaluate", str(EXAMPLE), "--grid-size", "5", "--out", str(tmp_path / "r")]
    if scene != "none":
        path = _scene_without_map(tmp_path)
        if scene == "scene+map":
            path.write_text(
                path.read_text().replace(
                    'outputs = ["blocks", "margin", "surrogate"]',
                    'outputs = ["blocks", "margin", "exact-map"]',
                )
            )
        args += ["--scene", str(path)]
    with pytest.raises(SystemExit) as exit_info:
        main(args + options)
    said = capsys.readouterr()
    got = exit_info.value.code
    assert got != 3 and "Traceback" not in said.err, said.err
    if code == "scene":
        code = 2 if scene == "none" else got  # overturn needs a scene; met or not with one
        assert got in (0, 1, 2)
    if isinstance(code, dict):
        code = code[scene]
    if code == "map":  # a share of a map: met on a map, refused where the scene asks for none
        code = 2 if scene == "scene" else 1
    if got == 2:
        errors = [line for line in said.err.splitlines() if line.startswith("rockassess: error")]
        assert len(errors) == 1 and code == 2, said.err
        return
    assert got == code, said.err
    assert (tmp_path / "r" / "report.json").exists() and (tmp_path / "r" / "junit.xml").exists()
    suite = ET.parse(tmp_path / "r" / "junit.xml").getroot()
    assert (int(suite.get("failures")) > 0) == (got == 1)  # junit agrees with the exit code
    if "--json" in options:
        json.loads(said.out)


def _judged(capsys, got: int, code, result: Path):
    """One cell of a command's option matrix: never exit 3; a refusal (code 2) in one line;
    else the documented exit code ("gate": 1 exactly when --fail-on is met), junit.xml beside
    ``result`` agreeing with it. Returns (the result's data or None, the captured output)."""
    said = capsys.readouterr()
    assert got != 3 and "Traceback" not in said.err, said.err
    if code == 2:
        errors = [line for line in said.err.splitlines() if line.startswith("rockassess: error")]
        assert got == 2 and len(errors) == 1, said.err
        return None, said
    data = json.loads(result.read_text())
    met = bool((data.get("fail_on") or {}).get("met"))
    assert got == (int(met) if code == "gate" else code), said.err
    suite = ET.parse(result.parent / "junit.xml").getroot()
    assert (int(suite.get("failures")) > 0) == (got == 1)  # junit agrees with the exit code
    return data, said


CAMPAIGN_MATRIX = [  # each cell that runs starts a process pool (about 8 s): the combinations that differ
    ([], 0),
    (["--fail-on", "map-share:0.5"], 2),  # evaluate's condition, not campaign's: refused in one line
    (["--fast", "--fail-on", "overturn", "--json", "--allow-offset", "--allow-coarse-dt"], "gate"),
    (["--solver", "linear", "--workers", "1", "--fail-on", "overturn"], "gate"),
    (["--executor", "serial"], 2),  # campaign's executors are local and dask
]


@pytest.mark.slow
@pytest.mark.filterwarnings("ignore::rockassess.io.records.DroppedComponentWarning")
@pytest.mark.parametrize(
    "options, code", CAMPAIGN_MATRIX, ids=[" ".join(m[0]) or "plain" for m in CAMPAIGN_MATRIX]
)
def test_campaign_option_matrix(tmp_path, capsys, options, code):
    """campaign: each combination runs with the documented exit code, its three files agreeing
    with it, or refuses in one line (exit 2); none crashes (exit 3)."""
    with pytest.raises(SystemExit) as exit_info:
        main(["campaign", str(EXAMPLE), "--scene", str(SCENE), "--out", str(tmp_path / "c"), *options])
    data, said = _judged(capsys, exit_info.value.code, code, tmp_path / "c" / "campaign.json")
    if data is not None and "--json" in options:
        assert json.loads(said.out)["records"] == data["records"]
    elif data is not None:  # the table names the file, not its long path
        assert "synthetic_ricker.mseed" in said.out and str(EXAMPLE.parent) not in said.out


FRAGILITY_MATRIX = [
    (["--scene", str(SCENE)], 0),
    (["--map", "--grid-size", "3", "--no-plots"], 0),
    (["--scene", str(SCENE), "--map"], 2),  # one of the two
    (["--scene", str(SCENE), "--method", "ida", "--levels", "0.5,1,2"], 0),
    (["--scene", str(SCENE), "--fail-on", "p(overturn)@0.6>0.01"], "gate"),
    (["--scene", str(SCENE), "--fail-on", "map-share:0.5"], 2),
    (["--scene", str(SCENE), "--surrogate", "rocknet", "--json"], 0),
    (
        [
            "--scene",
            str(SCENE),
            "--executor",
            "serial",
            "--solver",
            "linear",
            "--im",
            "pgv",
            "--levels",
            "0.05,0.2,0.8",
        ],
        0,
    ),
    (["--map", "--grid-size", "3", "--surrogate", "recordnet", "--no-plots"], 0),
]


@pytest.mark.slow
@pytest.mark.filterwarnings("ignore::rockassess.io.records.DroppedComponentWarning")
@pytest.mark.parametrize(
    "options, code",
    FRAGILITY_MATRIX,
    ids=[" ".join(o for o in m[0] if o != str(SCENE)) for m in FRAGILITY_MATRIX],
)
def test_fragility_option_matrix(tmp_path, capsys, options, code):
    """fragility: as the campaign's matrix, over the blocks, the methods, the IMs and the paths."""
    levels = [] if "--levels" in options else ["--levels", "0.2,0.4,0.8"]
    with pytest.raises(SystemExit) as exit_info:
        main(["fragility", str(EXAMPLE), *levels, "--out", str(tmp_path / "f"), *options])
    data, said = _judged(capsys, exit_info.value.code, code, tmp_path / "f" / "fragility.json")
    if data is not None and "--json" in options:
        assert json.loads(said.out)["blocks"] == data["blocks"]


def test_an_internal_error_leaves_one_error_case_and_no_stale_report(tmp_path, capsys, monkeypatch):
    from rockassess.assess import pipeline as assess

    out = tmp_path / "r"
    shutil.copytree(REPO / "records", tmp_path / "records")
    with pytest.raises(SystemExit):
        main(["evaluate", str(EXAMPLE), "--grid-size", "4", "--no-plots", "--out", str(out)])
    assert (out / "report.json").exists()

    def broken(*args, **kwargs):
        raise ZeroDivisionError("a bug")

    monkeypatch.setattr(assess, "evaluate", broken)
    with pytest.raises(SystemExit) as exit_info:
        main(["evaluate", str(EXAMPLE), "--grid-size", "4", "--no-plots", "--out", str(out)])
    capsys.readouterr()
    assert exit_info.value.code == 3
    assert sorted(p.name for p in out.iterdir() if not p.name.startswith(".")) == ["junit.xml"]
    suite = ET.parse(out / "junit.xml").getroot()
    assert suite.get("errors") == "1" and "a bug" in (out / "junit.xml").read_text()


def test_an_unwritable_solver_folder_sends_the_kernels_to_a_cache_of_ours(tmp_path, monkeypatch):
    """A read-only install (or an unwritable HOME): numba's "no locator available" becomes a
    cache folder of ours, with one note, not exit 3."""
    from numba.core import config
    from rockassess_plugins.solvers.numba_cache import ensure_cache_dir

    from rockassess.errors import Note

    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    monkeypatch.setenv("ROCKASSESS_CACHE", str(tmp_path / "cache"))
    monkeypatch.setattr(config, "CACHE_DIR", config.CACHE_DIR)  # restored after the test
    readonly = tmp_path / "site" / "solvers"
    readonly.mkdir(parents=True)
    readonly.chmod(0o555)
    monkeypatch.setattr("os.access", lambda path, mode: not str(path).startswith(str(readonly)))
    with pytest.warns(Note, match="compiled kernels are cached in"):
        chosen = ensure_cache_dir(readonly)
    assert chosen == str(tmp_path / "cache" / "numba") and config.CACHE_DIR == chosen
    import os

    assert os.environ["NUMBA_CACHE_DIR"] == chosen
    monkeypatch.delenv("NUMBA_CACHE_DIR")


def test_quiet_and_debug_go_before_or_after_the_command(capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["inspect", str(EXAMPLE), "-q"])
    assert exit_info.value.code == 0 and capsys.readouterr().out == ""
    with pytest.raises(SystemExit):
        main(["--help"])
    assert "--debug" in capsys.readouterr().out


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="no /dev/full on this system")
def test_a_full_disk_on_output_is_one_line_and_exit_2():
    import subprocess

    from conftest import script

    with open("/dev/full", "w") as full:
        res = subprocess.run(
            [script("rockassess"), "inspect", str(EXAMPLE), "--json"],
            stdout=full,
            stderr=subprocess.PIPE,
            text=True,
            timeout=120,
        )
    errors = [line for line in res.stderr.splitlines() if line.startswith("rockassess: error")]
    assert res.returncode == 2 and "Traceback" not in res.stderr, res.stderr
    assert len(errors) == 1 and "No space left on device" in errors[0]


@pytest.mark.filterwarnings("ignore::rockassess.io.records.DroppedComponentWarning")
def test_an_unwritable_step_summary_warns_and_keeps_the_exit_code(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("GITHUB_STEP_SUMMARY", str(tmp_path / "no" / "such" / "summary.md"))
    out = tmp_path / "r"
    with pytest.raises(SystemExit) as exit_info:
        main(
            [
                "evaluate",
                str(EXAMPLE),
                "--grid-size",
                "4",
                "--no-plots",
                "--out",
                str(out),
                "--fail-on",
                "map-share:0.0",
            ]
        )
    assert exit_info.value.code == 1  # the met --fail-on, not an internal error
    assert "cannot append to GITHUB_STEP_SUMMARY" in capsys.readouterr().err
    assert (out / "report.json").exists()


@pytest.mark.filterwarnings("ignore::rockassess.io.records.DroppedComponentWarning")
def test_a_campaign_skips_vertical_only_files_with_a_note_and_keeps_its_gate(tmp_path, capsys):
    import obspy

    st = obspy.read(str(EXAMPLE))
    vertical = st.select(channel="*Z")
    vertical.write(str(tmp_path / "up.mseed"), format="MSEED")
    inventory = obspy.read_inventory(str(EXAMPLE.with_suffix(".xml"))).select(channel="*Z")
    inventory.write(str(tmp_path / "up.xml"), format="STATIONXML")
    with pytest.raises(SystemExit) as exit_info:
        main(
            [
                "campaign",
                str(EXAMPLE),
                str(tmp_path / "up.mseed"),
                "--scene",
                str(SCENE),
                "--workers",
                "1",
                "--fail-on",
                "overturn",
                "--out",
                str(tmp_path / "c"),
            ]
        )
    captured = capsys.readouterr()
    data = json.loads((tmp_path / "c" / "campaign.json").read_text())
    met = data["fail_on"]["met"]
    assert exit_info.value.code == (1 if met else 0), captured.err  # not 2: a skip is no failure
    assert data["failed"] == [] and data["skipped"] == [str(tmp_path / "up.mseed")]
    assert "skipped 1 file(s) that hold only vertical components" in captured.err
    assert "up.mseed" in captured.err
    case = ET.fromstring((tmp_path / "c" / "junit.xml").read_text()).find(".//testcase[@name='up.mseed']")
    assert case is not None and case.find("skipped") is not None
    assert "1 skipped (vertical components only)" in (tmp_path / "c" / "campaign.md").read_text()


# -- clean exits: a signal stops the workers, what is finished is written, marked partial -----


def _children(pid: int) -> list[int]:
    """The processes whose parent is ``pid`` (from /proc)."""
    kids = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            kids.append(int(stat.parent.name))
    return kids


def _alive(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def _stopped(tmp_path, argv, signum, group=False):
    """Run ``rockassess argv`` in tmp_path, send ``signum`` once its workers have run for 3 s
    (to the process group with ``group``: a terminal's Ctrl-C); returns (exit code, stderr,
    seconds it took to stop, the processes it had started that are still alive 3 s later)."""
    import os
    import subprocess
    import time

    from conftest import script

    env = {**os.environ, "ROCKASSESS_NO_CACHE": "1"}
    proc = subprocess.Popen(
        [script("rockassess"), *argv],
        cwd=tmp_path,
        env=env,
        start_new_session=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )
    t0 = time.monotonic()
    while len(_children(proc.pid)) < 3 and proc.poll() is None and time.monotonic() - t0 < 120:
        time.sleep(0.1)  # two workers and the resource tracker
    time.sleep(3.0)
    started = _children(proc.pid)
    started += [g for k in started for g in _children(k)]
    assert proc.poll() is None, "the run ended before the signal: give it more work"
    t1 = time.monotonic()
    (os.killpg if group else os.kill)(proc.pid, signum)  # the group: the run's own session
    err = proc.communicate(timeout=60)[1]
    took = time.monotonic() - t1
    deadline = time.monotonic() + 3.0
    while any(_alive(p) for p in started) and time.monotonic() < deadline:
        time.sleep(0.1)
    return proc.returncode, err, took, [p for p in started if _alive(p)]


def _copies(tmp_path, n: int) -> list[str]:
    names = []
    for i in range(n):
        for suffix in ("mseed", "xml"):
            shutil.copy(EXAMPLE.with_suffix(f".{suffix}"), tmp_path / f"rec{i:02d}.{suffix}")
        names.append(f"rec{i:02d}.mseed")
    return names


@pytest.mark.parametrize("signame, code, group", [("SIGTERM", 143, False), ("SIGINT", 130, True)])
def test_a_signal_stops_a_campaign_writes_what_is_finished_and_leaves_no_process(
    tmp_path, signame, code, group
):
    import signal

    argv = ["campaign", *_copies(tmp_path, 40), "--scene", str(SCENE), "--workers", "2", "--out", "camp"]
    rc, err, took, alive = _stopped(tmp_path, argv, getattr(signal, signame), group)
    assert rc == code, err
    assert took < 10.0 and alive == [], (took, alive)
    data = json.loads((tmp_path / "camp" / "campaign.json").read_text())
    part = data["partial"]
    assert part["stopped_by"] == signame and part["of"] == 40
    assert part["finished"] == len(data["records"]) < 40
    assert part["finished"] + len(part["not_finished"]) == 40
    assert "marked partial" in err and "Traceback" not in err
    import jsonschema

    from rockassess.report import writers as reports

    jsonschema.validate(data, reports.schema("campaign"))


def test_sigterm_stops_a_fragility_run_and_leaves_no_process(tmp_path):
    import signal

    argv = [
        "fragility",
        *_copies(tmp_path, 6),
        "--map",
        "--grid-size",
        "20",
        "--levels",
        "0.05:2.0:0.05",
        "--workers",
        "2",
        "--no-plots",
        "--out",
        "frag",
    ]
    rc, err, took, alive = _stopped(tmp_path, argv, signal.SIGTERM)
    assert rc == 143, err
    assert took < 10.0 and alive == [], (took, alive)
    assert "Traceback" not in err and "rockassess: terminated" in err
    result = tmp_path / "frag" / "fragility.json"
    if result.exists():  # some records had finished
        part = json.loads(result.read_text())["partial"]
        assert part["stopped_by"] == "SIGTERM" and part["finished"] < part["of"] == 12
    else:
        assert "nothing written" in err


@pytest.mark.parametrize("command", ["campaign", "fragility"])
def test_a_missing_optional_dependency_is_exit_2_naming_the_extra(tmp_path, monkeypatch, capsys, command):
    import sys

    monkeypatch.setitem(sys.modules, "dask.distributed", None)  # as if dask were not installed
    monkeypatch.chdir(tmp_path)
    names = _copies(tmp_path, 2)
    extra = ["--scene", str(SCENE)] + (["--levels", "0.1,0.2"] if command == "fragility" else [])
    with pytest.raises(SystemExit) as exit_info:
        main([command, *names, *extra, "--executor", "dask", "--out", "o"])
    err = capsys.readouterr().err
    assert exit_info.value.code == 2, err
    errors = [line for line in err.splitlines() if line.startswith("rockassess: error:")]
    assert len(errors) == 1 and "pip install 'rockassess[dask]'" in errors[0], err
    assert "Traceback" not in err


# -- messages name the real problem ----------------------------------------------------------

KNET = Path(__file__).resolve().parents[3] / "shared" / "records" / "knet" / "AOM0011801241951.EW"


@pytest.fixture()
def misleading(tmp_path, monkeypatch):
    """The files whose refusals once named the wrong problem."""
    import obspy

    t = 0.01 * np.arange(500)
    a = 0.1 * np.sin(2 * np.pi * t)
    (tmp_path / "three.csv").write_text(
        "time,acc_g,extra\n" + "\n".join(f"{x:.2f},{y:.5f},{y:.5f}" for x, y in zip(t, a, strict=True))
    )
    (tmp_path / "comma.csv").write_text(
        "time;acc_g\n" + "\n".join(f"{x:.2f};{y:.5f}".replace(".", ",") for x, y in zip(t, a, strict=True))
    )
    first = obspy.Trace(np.ones(1000, np.float32), {"station": "MIX", "channel": "HNE", "delta": 0.01})
    second = obspy.Trace(
        np.ones(500, np.float32),
        {"station": "MIX", "channel": "HNE", "delta": 0.02, "starttime": first.stats.endtime + 0.01},
    )
    obspy.Stream([first, second]).write(str(tmp_path / "mixed.mseed"), format="MSEED")
    if KNET.exists():
        text = KNET.read_text()
        (tmp_path / "odd.EW").write_text(re.sub(r"(?m)^Scale Factor.*$", "Scale Factor      3920(gal)", text))
        (tmp_path / "noscale.EW").write_text(re.sub(r"(?m)^Scale Factor.*\n", "", text))
        no_max = re.sub(r"(?m)^Max\. Acc\. \(gal\).*$", "Max. Acc. (gal)   -", text)
        (tmp_path / "nomax.EW").write_text(no_max)
    for suffix in ("mseed", "xml"):
        shutil.copy(EXAMPLE.with_suffix(f".{suffix}"), tmp_path / f"ok.{suffix}")
    (tmp_path / "gone").symlink_to(tmp_path / "nowhere")
    monkeypatch.chdir(tmp_path)
    return tmp_path


MESSAGES = [
    (
        "K-NET scale factor without counts",
        ["inspect", "odd.EW"],
        2,
        "K-NET header's 'Scale Factor' reads '3920(gal)', not '<gal>(gal)/<counts>'",
    ),
    ("K-NET without a scale factor", ["inspect", "noscale.EW"], 2, "K-NET header has no 'Scale Factor' line"),
    (
        "K-NET with a Max. Acc. that is no number",
        ["inspect", "nomax.EW"],
        2,
        "K-NET header's 'Max. Acc. (gal)' reads '-', not a number of gal",
    ),
    (
        "a CSV with 3 columns",
        ["inspect", "three.csv", "--units", "g"],
        2,
        "a text record has 2 columns (time, acceleration) or 1 (acceleration, with --dt); "
        "line 2 has 3 columns",
    ),
    (
        "a CSV with decimal commas",
        ["inspect", "comma.csv", "--units", "g"],
        2,
        "writes decimal commas ('0,00')",
    ),
    (
        "mixed rates in one channel",
        ["inspect", "mixed.mseed", "--units", "g"],
        2,
        ".MIX..HNE changes its sampling rate within the file (50, 100 Hz)",
    ),
    ("sensitivity 0", ["inspect", "ok.mseed", "--sensitivity", "0"], 2, "--sensitivity must be a positive"),
    (
        "a dangling --out link",
        ["evaluate", "ok.mseed", "--grid-size", "4", "--no-plots", "--out", "gone"],
        2,
        "gone: a link to",
    ),
    ("--out .", ["evaluate", "ok.mseed", "--grid-size", "4", "--no-plots", "--out", "."], 0, ""),
]


@pytest.mark.parametrize("what, argv, code, needle", MESSAGES, ids=[m[0] for m in MESSAGES])
def test_messages_name_the_real_problem(misleading, capsys, what, argv, code, needle):
    if argv[1].endswith(".EW") and not KNET.exists():
        pytest.skip(f"the shared K-NET record is absent ({KNET})")
    with pytest.raises(SystemExit) as exit_info:
        main(argv)
    err = capsys.readouterr().err
    assert exit_info.value.code == code, err
    if code:
        lines = [line for line in err.splitlines() if line.startswith("rockassess: error:")]
        assert len(lines) == 1 and needle in lines[0], err
    assert "Traceback" not in err


def test_a_file_name_that_is_not_utf8_is_read_and_shown(tmp_path, capsys):
    import os

    for suffix in ("mseed", "xml"):
        shutil.copy(
            EXAMPLE.with_suffix(f".{suffix}"),
            os.path.join(os.fsencode(tmp_path), b"rec\xff." + suffix.encode()),
        )
    name = os.fsdecode(os.path.join(os.fsencode(tmp_path), b"rec\xff.mseed"))
    out = os.fsdecode(os.path.join(os.fsencode(tmp_path), b"out\xff"))
    with pytest.raises(SystemExit) as exit_info:
        main(["evaluate", name, "--grid-size", "4", "--out", out])
    captured = capsys.readouterr()
    assert exit_info.value.code == 0, captured.err
    assert "rec\ufffd.mseed" in captured.err and "\udcff" not in captured.out + captured.err
    assert (Path(out) / "report.md").exists()


def test_a_gigabyte_that_no_reader_recognises_is_refused_in_a_second(tmp_path):
    from conftest import measured, script

    zeros = tmp_path / "zeros.mseed"
    with open(zeros, "wb") as fh:
        fh.truncate(1 << 30)  # 1 GiB of zeros, sparse: nothing on the disk
    rc, err, took, peak_mb = measured([script("rockassess"), "inspect", str(zeros)], timeout=120)
    assert rc == 2 and "is not a record format any installed reader recognises" in err
    assert took < 10.0, f"{took:.1f} s"  # measured: 0.6 s (the target 2 s; a loaded CI machine is slower)
    assert peak_mb < 200, f"{peak_mb:.0f} MB"  # measured: 58 MB


def test_a_long_kernel_reports_the_blocks_it_has_done():
    from plugins.solvers.common import CHUNK_BLOCKS
    from rockassess.dynamics.maps import exact_map
    from rockassess.run.progress import reporting

    heard = []
    rec = ra.Record(ra.pulse("ricker", 0.3, 1.0, t0=2.0).acceleration(0.01 * np.arange(600)), 0.01, "E")
    n = 50  # 2500 blocks, those that uplift integrated in chunks
    with reporting(lambda done, total: heard.append((done, total))):
        exact_map(rec, np.linspace(2, 10, n), np.linspace(0.3, 3, n), cache=False)
    total = heard[-1][1]
    assert total > 2 * CHUNK_BLOCKS
    assert heard == [(CHUNK_BLOCKS, total), (2 * CHUNK_BLOCKS, total), (total, total)]
    exact_map(rec, np.linspace(2, 10, n), np.linspace(0.3, 3, n), cache=False)  # nobody listens: silent
    assert len(heard) == 3
