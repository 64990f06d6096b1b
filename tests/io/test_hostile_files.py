"""Files that cannot be turned into a confident answer: special and oversized files wherever a
file is read, nesting that would overflow a parser, and responses that disagree with themselves.
Each case is built afresh, ends in exit 2 with one line naming the file and the problem, in
bounded time and memory, and writes nothing."""

import copy
import os
import shutil
import time
from pathlib import Path

import numpy as np
import obspy
import pytest
from conftest import measured, script

import rockassess as ra
from rockassess.cli import main

REPO = Path(ra.__file__).resolve().parents[1]
EXAMPLE = REPO / "records" / "synthetic_ricker"


@pytest.fixture()
def here(tmp_path, monkeypatch):
    """A folder with the example record (and its StationXML), a FIFO and hostile files."""
    for suffix in ("mseed", "xml"):
        shutil.copy(f"{EXAMPLE}.{suffix}", tmp_path / f"rec.{suffix}")
    shutil.copy(REPO / "records" / "scene_example.toml", tmp_path / "scene.toml")
    os.mkfifo(tmp_path / "fifo")
    with open(tmp_path / "sparse.toml", "wb") as fh:  # 100 MiB of nothing, written in no time
        fh.truncate(100 << 20)
    (tmp_path / "deep.toml").write_text("x = " + "[" * 5000 + "]" * 5000 + "\n")
    monkeypatch.chdir(tmp_path)
    return tmp_path


def _one_line(argv, capsys, needle: str, named: str) -> None:
    before = {p.name for p in Path.cwd().iterdir()}
    t0 = time.perf_counter()
    with pytest.raises(SystemExit) as exit_info:
        main(argv)
    assert time.perf_counter() - t0 < 30, argv
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if line.strip() and "note:" not in line]
    assert exit_info.value.code == 2, err
    assert len(lines) == 1 and "Traceback" not in err, err
    assert needle in lines[0] and named in lines[0], lines[0]
    assert {p.name for p in Path.cwd().iterdir()} == before, "something was written"


SPECIAL = [
    ("a FIFO as --scene", ["evaluate", "rec.mseed", "--scene", "fifo"], "is a FIFO", "fifo"),
    ("/dev/zero as --scene", ["evaluate", "rec.mseed", "--scene", "/dev/zero"], "is a device", "/dev/zero"),
    (
        "a 100 MiB scene",
        ["evaluate", "rec.mseed", "--scene", "sparse.toml"],
        "larger than any scene",
        "sparse",
    ),
    (
        "a scene nested 5000 deep",
        ["evaluate", "rec.mseed", "--scene", "deep.toml"],
        "nests too deeply",
        "deep",
    ),
    ("a FIFO as --inventory", ["inspect", "rec.mseed", "--inventory", "fifo"], "is a FIFO", "fifo"),
    ("/dev/zero as --inventory", ["inspect", "rec.mseed", "--inventory", "/dev/zero"], "is a device", "zero"),
    ("a FIFO as the record", ["inspect", "fifo"], "is a FIFO", "fifo"),
    (
        "a FIFO as fragility's scene",
        ["fragility", "rec.mseed", "--scene", "fifo", "--levels", "0.1,0.2"],
        "is a FIFO",
        "fifo",
    ),
]


@pytest.mark.filterwarnings("ignore::rockassess.io.records.DroppedComponentWarning")
@pytest.mark.parametrize("what, argv, needle, named", SPECIAL, ids=[c[0] for c in SPECIAL])
def test_special_oversized_and_deep_files_are_refused_unread(what, argv, needle, named, here, capsys):
    _one_line(argv, capsys, needle, named)


def test_dev_zero_as_a_scene_takes_neither_time_nor_memory(tmp_path):
    exe = script("rockassess")
    if exe is None:
        pytest.skip("the rockassess console script is not installed in this environment")
    shutil.copy(f"{EXAMPLE}.mseed", tmp_path / "rec.mseed")
    shutil.copy(f"{EXAMPLE}.xml", tmp_path / "rec.xml")
    rc, err, took, peak_mb = measured([exe, "evaluate", str(tmp_path / "rec.mseed"), "--scene", "/dev/zero"])
    assert rc == 2 and "/dev/zero: is a device" in err, err
    assert took < 20 and peak_mb < 600, (took, peak_mb)


def _inventory_with(change) -> obspy.Inventory:
    inv = obspy.read_inventory(f"{EXAMPLE}.xml")
    change(inv)
    return inv


def _two_epochs(inv):
    """A second epoch of HNE that covers the record too, with half the sensitivity (the PGA doubles)."""
    sta = inv[0][0]
    old = next(c for c in sta.channels if c.code == "HNE")
    old.start_date, old.end_date = obspy.UTCDateTime(2020, 1, 1), obspy.UTCDateTime(2030, 1, 1)
    new = copy.deepcopy(old)
    new.start_date, new.end_date = obspy.UTCDateTime(2025, 6, 1), None
    new.response.instrument_sensitivity.value /= 2
    new.response.response_stages[0].stage_gain /= 2
    sta.channels.append(new)


def _sensitivity_off(inv):
    """A stated sensitivity twice the product of the stage gains."""
    for c in inv[0][0].channels:
        c.response.instrument_sensitivity.value *= 2


@pytest.mark.parametrize(
    "change, needle",
    [(_two_epochs, "2 epochs of XX.SYN01..HNE that cover the record"), (_sensitivity_off, "stage gains")],
    ids=["two epochs", "sensitivity against stage gains"],
)
def test_a_stationxml_that_disagrees_with_itself_is_refused(change, needle, here, capsys):
    _inventory_with(change).write(str(here / "rec.xml"), format="STATIONXML")
    _one_line(["inspect", "rec.mseed"], capsys, needle, "rec.mseed")
    # the user settles it with the sensitivity they trust
    with pytest.raises(SystemExit) as exit_info:
        main(["inspect", "rec.mseed", "--sensitivity", "1e6"])
    assert exit_info.value.code == 0, capsys.readouterr().err


@pytest.mark.parametrize("idep, holds", [(7, "velocity"), (6, "displacement"), (50, "volts")])
def test_sac_that_is_not_acceleration_is_refused_with_sensitivity_too(idep, holds, here, capsys):
    tr = obspy.Trace(np.round(1e5 * np.sin(np.linspace(0, 30, 3000))).astype(np.int32))
    tr.stats.delta, tr.stats.channel, tr.stats.station = 0.01, "HNE", "SAC01"
    tr.write(str(here / "vel.sac"), format="SAC")
    st = obspy.read(str(here / "vel.sac"))
    st[0].stats.sac.idep = idep
    st.write(str(here / "vel.sac"), format="SAC")
    for option in (["--sensitivity", "1e5"], ["--units", "m/s2"]):
        _one_line(["inspect", "vel.sac", *option], capsys, holds, "vel.sac")


def test_a_sidecar_nested_too_deeply_is_refused_naming_it(here, capsys):
    (here / "rec.json").write_text("[" * 100_000 + "]" * 100_000)
    _one_line(["inspect", "rec.mseed"], capsys, "nests too deeply to be a sidecar", "rec.json")


def test_a_fifo_as_the_sidecar_is_refused_unread(here, capsys):
    os.mkfifo(here / "rec.json")
    _one_line(["inspect", "rec.mseed"], capsys, "is a FIFO", "rec.json")
