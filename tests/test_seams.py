"""The seams issue: hostile text from files and users reaches the terminal, report.md, the step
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
from rockassess.terminal import clean, md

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
    blocks = "".join(f"[[block]]\nname = {_toml(name)}\nb = {0.1 + 0.02 * i:.2f}\nh = 0.6\n\n"
                     for i, name in enumerate(HOSTILE))
    scene = tmp_path / "scene [x].toml"
    scene.write_text('outputs = ["blocks", "margin"]\n\n' + blocks)
    return scene


def _peer(path: Path, title: str):
    acc = ra.pulse("ricker", 0.4, 1.0, t0=2.0).acceleration(0.01 * np.arange(1500))
    values = "\n".join(" ".join(f"{v: .7E}" for v in acc[i:i + 5]) for i in range(0, acc.size, 5))
    path.write_text(f"PEER NGA STRONG MOTION DATABASE RECORD\n{title}\n"
                    "ACCELERATION TIME SERIES IN UNITS OF G\n"
                    f"NPTS= {acc.size:6d}, DT= 0.0100 SEC,\n{values}\n", encoding="latin-1")


@pytest.mark.filterwarnings("ignore::rockassess.records.DroppedComponentWarning")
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
        rows = lines[start:start + len(HOSTILE)]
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
        main(["evaluate", str(rec), "--grid-size", "4", "--no-plots", "--out", str(out),
              "--fail-on", "map-share:0.0"])
    said = capsys.readouterr()
    assert exit_info.value.code in (0, 1), said.err
    suite = ET.parse(out / "junit.xml").getroot()  # parses: the XML-invalid characters are gone
    assert int(suite.get("failures")) == (1 if exit_info.value.code == 1 else 0)
    assert "\x1b" not in said.out + said.err


def test_clean_and_md():
    assert clean("a\x1b[1mb\x1b[0m\nc\x7f") == "ab^Jc^?"
    assert md("a|b <i>#_x") == "a\\|b \\<i\\>\\#_x"


@pytest.mark.filterwarnings("ignore::rockassess.records.DroppedComponentWarning")
def test_human_output_goes_to_stdout_and_json_alone(tmp_path, capsys):
    """The decision of the seams issue: tables and results on stdout (``inspect X > f`` writes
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
@pytest.mark.filterwarnings("ignore::rockassess.records.DroppedComponentWarning")
@pytest.mark.parametrize("scene", ["none", "scene", "scene+map"])
@pytest.mark.parametrize("options, code", MATRIX, ids=[" ".join(m[0]) or "plain" for m in MATRIX])
def test_evaluate_option_matrix(tmp_path, capsys, scene, options, code):
    """Each combination runs with the documented exit code and writes its artefacts, or
    refuses in one line (exit 2): none crashes (exit 3)."""
    args = ["evaluate", str(EXAMPLE), "--grid-size", "5", "--out", str(tmp_path / "r")]
    if scene != "none":
        path = _scene_without_map(tmp_path)
        if scene == "scene+map":
            path.write_text(path.read_text().replace('outputs = ["blocks", "margin", "surrogate"]',
                                                     'outputs = ["blocks", "margin", "exact-map"]'))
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


def test_an_internal_error_leaves_one_error_case_and_no_stale_report(tmp_path, capsys, monkeypatch):
    from rockassess import assess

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
        res = subprocess.run([script("rockassess"), "inspect", str(EXAMPLE), "--json"], stdout=full,
                             stderr=subprocess.PIPE, text=True, timeout=120)
    errors = [line for line in res.stderr.splitlines() if line.startswith("rockassess: error")]
    assert res.returncode == 2 and "Traceback" not in res.stderr, res.stderr
    assert len(errors) == 1 and "No space left on device" in errors[0]


@pytest.mark.filterwarnings("ignore::rockassess.records.DroppedComponentWarning")
def test_an_unwritable_step_summary_warns_and_keeps_the_exit_code(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("GITHUB_STEP_SUMMARY", str(tmp_path / "no" / "such" / "summary.md"))
    out = tmp_path / "r"
    with pytest.raises(SystemExit) as exit_info:
        main(["evaluate", str(EXAMPLE), "--grid-size", "4", "--no-plots", "--out", str(out),
              "--fail-on", "map-share:0.0"])
    assert exit_info.value.code == 1  # the met --fail-on, not an internal error
    assert "cannot append to GITHUB_STEP_SUMMARY" in capsys.readouterr().err
    assert (out / "report.json").exists()


@pytest.mark.filterwarnings("ignore::rockassess.records.DroppedComponentWarning")
def test_the_campaign_table_names_files_not_long_paths(tmp_path, capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["campaign", str(EXAMPLE), "--scene", str(SCENE), "--workers", "1",
              "--out", str(tmp_path / "c")])
    shown = capsys.readouterr().out
    assert exit_info.value.code == 0
    assert "synthetic_ricker.mseed" in shown and str(EXAMPLE.parent) not in shown
