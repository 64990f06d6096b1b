"""Files that cannot be turned against the user, or lost: CSV cells a spreadsheet would run as
formulas are neutralised, a full disk keeps the previous report, and a closed stdout is quiet."""

import errno
import json
import shutil
import subprocess
from pathlib import Path

import pytest
from conftest import script

import rockassess as ra
from rockassess.cli import main
from rockassess.report.tables import csv_text

REPO = Path(ra.__file__).resolve().parents[1]


def test_csv_cells_that_start_a_formula_are_neutralised_and_numbers_stay():
    rows = [
        {"name": '=HYPERLINK("http://x")', "n": -3, "x": -0.5, "s": "-0.25", "t": "+1+2", "u": "@SUM(A1)"}
    ]
    rows.append({"name": "\tcmd", "n": 2, "x": 1.5, "s": "plain", "t": "\rx", "u": "a-b"})
    text = csv_text(rows, ["name", "n", "x", "s", "t", "u"])
    lines = text.split("\n")  # a quoted cell may hold a carriage return
    assert lines[1] == '"\'=HYPERLINK(""http://x"")",-3,-0.5,-0.25,\'+1+2,\'@SUM(A1)'
    assert lines[2] == "'\tcmd,2,1.5,plain,\"'\rx\",a-b"


@pytest.mark.filterwarnings("ignore::rockassess.io.records.DroppedComponentWarning")
def test_a_scene_block_named_as_a_formula_reaches_blocks_csv_as_text(tmp_path, monkeypatch):
    for suffix in ("mseed", "xml"):
        shutil.copy(REPO / "records" / f"synthetic_ricker.{suffix}", tmp_path / f"rec.{suffix}")
    (tmp_path / "s.toml").write_text('outputs = ["blocks"]\n[[block]]\nname = "=1+2"\nb = 0.2\nh = 1.0\n')
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as exit_info:
        main(["evaluate", "rec.mseed", "--scene", "s.toml", "--no-plots", "--out", "out"])
    assert exit_info.value.code == 0
    rows = (tmp_path / "out" / "blocks.csv").read_text().splitlines()
    assert any(r.split(",")[1] == "'=1+2" or ",'=1+2," in r for r in rows[1:]), rows


@pytest.mark.filterwarnings("ignore::rockassess.io.records.DroppedComponentWarning")
def test_a_full_disk_during_an_update_keeps_the_previous_report(tmp_path, monkeypatch, capsys):
    for suffix in ("mseed", "xml"):
        shutil.copy(REPO / "records" / f"synthetic_ricker.{suffix}", tmp_path / f"rec.{suffix}")
    monkeypatch.chdir(tmp_path)
    argv = ["evaluate", "rec.mseed", "--grid-size", "6", "--no-plots", "--out", "out"]
    with pytest.raises(SystemExit):
        main(argv)
    before = {p.name: p.read_bytes() for p in (tmp_path / "out").iterdir()}
    assert "report.json" in before and json.loads(before["report.json"])["schema_version"] == 1
    real = Path.write_text

    def full(self, *args, **kwargs):
        if ".rockassess-" in str(self):  # the staging folder of the new report
            raise OSError(errno.ENOSPC, "No space left on device")
        return real(self, *args, **kwargs)

    monkeypatch.setattr(Path, "write_text", full)
    capsys.readouterr()
    with pytest.raises(SystemExit) as exit_info:
        main(argv)
    err = capsys.readouterr().err
    assert exit_info.value.code == 2 and "No space left on device" in err and "kept" in err, err
    after = {p.name: p.read_bytes() for p in (tmp_path / "out").iterdir()}
    assert after == before  # every file of the previous report, byte for byte, and nothing else


@pytest.mark.parametrize("argv", [["plugins"], ["schema", "report"]])
def test_a_closed_or_broken_stdout_is_a_quiet_exit(argv):
    exe = script("rockassess")
    if exe is None:
        pytest.skip("the rockassess console script is not installed in this environment")
    closed = subprocess.run(
        [exe, *argv],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=lambda: __import__("os").close(1),
        timeout=60,
    )
    assert closed.returncode == 0 and "Traceback" not in closed.stderr, closed.stderr
    proc = subprocess.Popen([exe, *argv], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    proc.stdout.close()  # a reader that went away: `rockassess ... | head -0`
    assert proc.wait(timeout=60) in (0, 1, 2) and "Traceback" not in proc.stderr.read()


@pytest.mark.filterwarnings("ignore::rockassess.io.records.DroppedComponentWarning")
def test_warnings_from_workers_and_from_obspy_arrive_as_one_line_notes(tmp_path, monkeypatch):
    exe = script("rockassess")
    if exe is None:
        pytest.skip("the rockassess console script is not installed in this environment")
    for name in ("a", "b"):
        for suffix in ("mseed", "xml"):
            shutil.copy(REPO / "records" / f"synthetic_ricker.{suffix}", tmp_path / f"{name}.{suffix}")
    (tmp_path / "s.toml").write_text('outputs = ["blocks"]\n[[block]]\nname = "x"\nb = 0.2\nh = 1.0\n')
    run = subprocess.run(
        [exe, "campaign", "a.mseed", "b.mseed", "--scene", "s.toml", "--out", "c", "--workers", "2"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert run.returncode == 0, run.stderr
    lines = [line for line in run.stderr.splitlines() if line.strip()]
    notes = [line for line in lines if "vertical component Z is not assessed" in line]
    assert len(notes) == 2 and all(n.startswith("rockassess: note: ") for n in notes), run.stderr
    assert not any(".py:" in line or line.startswith("  ") for line in lines), run.stderr


def test_obspy_s_own_warnings_become_the_tool_s_notes(tmp_path, monkeypatch, capsys):
    import warnings

    import obspy

    for suffix in ("mseed", "xml"):
        shutil.copy(REPO / "records" / f"synthetic_ricker.{suffix}", tmp_path / f"rec.{suffix}")
    real = obspy.read_inventory

    def chatty(*args, **kwargs):
        warnings.warn("Some\n   inventory  detail obspy  frets about", UserWarning, stacklevel=2)
        return real(*args, **kwargs)

    monkeypatch.setattr(obspy, "read_inventory", chatty)
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as exit_info:
        main(["inspect", "rec.mseed"])
    err = capsys.readouterr().err
    assert exit_info.value.code == 0
    said = [line for line in err.splitlines() if "frets" in line]
    assert said == ["rockassess: note: rec.mseed: obspy: Some inventory detail obspy frets about"], err
