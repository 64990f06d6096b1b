"""Inputs checked, not trusted: every case that once gave a confident report
from wrong units, an offset or a drift is now an error (exit 2, one line naming the file and the
problem) or the right answer."""

import shutil
import warnings
from pathlib import Path

import numpy as np
import pytest

import rockassess as ra
from rockassess.cli import main
from rockassess.io.checks import (
    MAX_DT_S,
    MAX_FINAL_VELOCITY_FRACTION,
    ImplausibleRecordWarning,
    check_ground_motion,
    check_recorded,
    offset_drift,
)
from rockassess.io.records import Record

REPO = Path(ra.__file__).resolve().parents[1]
EXAMPLE = REPO / "records" / "synthetic_ricker"


def _at2(acc, dt=0.01, units_line="ACCELERATION TIME SERIES IN UNITS OF G"):
    values = "\n".join(" ".join(f"{v: .7E}" for v in acc[i : i + 5]) for i in range(0, acc.size, 5))
    return (
        "PEER NGA STRONG MOTION DATABASE RECORD\nTest event, Test station, 090\n"
        f"{units_line}\nNPTS= {acc.size:6d}, DT= {dt:.4f} SEC,\n{values}\n"
    )


def _pulse_g(n=2000, dt=0.01):
    return ra.pulse("ricker", 0.3, 1.0, t0=2.0).acceleration(dt * np.arange(n))


@pytest.fixture()
def here(tmp_path, monkeypatch):
    """A folder with the example record, and records in the wrong units, offsets and drifts."""
    for suffix in ("mseed", "xml", "json"):
        shutil.copy(EXAMPLE.with_suffix(f".{suffix}"), tmp_path)
    acc = _pulse_g()
    (tmp_path / "g.AT2").write_text(_at2(acc))
    (tmp_path / "gal.AT2").write_text(_at2(acc * 981.0, units_line="ACCELERATION IN UNITS OF GAL"))
    (tmp_path / "cms2.AT2").write_text(_at2(acc * 981.0, units_line="ACCELERATION IN UNITS OF CM/S/S"))
    (tmp_path / "furlong.AT2").write_text(_at2(acc, units_line="ACCELERATION IN UNITS OF FURLONGS"))
    (tmp_path / "dc.AT2").write_text(_at2(acc + 1.0))
    (tmp_path / "trend.AT2").write_text(_at2(acc + np.linspace(0.0, 0.5, acc.size)))
    (tmp_path / "plus.AT2").write_text(_at2(acc + 0.5))
    slow = ra.pulse("ricker", 0.3, 0.1, t0=20.0).acceleration(0.5 * np.arange(200))
    (tmp_path / "coarse.AT2").write_text(_at2(slow, dt=0.5))
    (tmp_path / "loud.AT2").write_text(_at2(acc * 9.81))  # m/s^2 written as g
    t = 0.01 * np.arange(acc.size)
    np.savetxt(
        tmp_path / "ms.csv",
        np.column_stack([1000 * t, acc * 981.0]),
        delimiter=",",
        header="time_ms,acc_cm_s2",
        comments="",
    )
    np.savetxt(
        tmp_path / "mg.csv",
        np.column_stack([t, acc * 1000]),
        delimiter=",",
        header="time_s,acc_mg",
        comments="",
    )
    for units in ("COUNTS", "V", "", "G"):
        xml = EXAMPLE.with_suffix(".xml").read_text().replace("<Name>M/S**2</Name>", f"<Name>{units}</Name>")
        name = units.lower() or "empty"
        (tmp_path / f"{name}.xml").write_text(xml)
        shutil.copy(EXAMPLE.with_suffix(".mseed"), tmp_path / f"{name}.mseed")
    monkeypatch.chdir(tmp_path)
    return tmp_path


EVALUATE = ["evaluate", "--grid-size", "4", "--no-plots", "--no-cache", "--out", "r"]

FOUND = [
    ("PEER 'UNITS OF GAL' is not g", ["inspect", "gal.AT2", "--json"], 0, None),
    ("PEER with an unknown unit", ["inspect", "furlong.AT2"], 2, "units 'FURLONGS'"),
    ("StationXML input units COUNTS", ["inspect", "counts.mseed"], 2, "input units 'COUNTS'"),
    ("StationXML input units V", ["inspect", "v.mseed"], 2, "input units 'V'"),
    ("StationXML input units empty", ["inspect", "empty.mseed"], 2, "input units 'none'"),
    ("StationXML input units G", ["inspect", "g.mseed"], 2, "input units 'G'"),
    ("CSV time in ms, acceleration in cm/s2", ["inspect", "ms.csv", "--json"], 0, None),
    ("CSV in milli-g", ["inspect", "mg.csv"], 2, "names unit 'mg'"),
    ("--units against the CSV header", ["inspect", "ms.csv", "--units", "g"], 2, "contradicts the header"),
    ("dt = 0.5 s", [*EVALUATE, "coarse.AT2"], 2, "coarser than 0.05 s"),
    ("a +1 g DC offset", [*EVALUATE, "dc.AT2"], 2, "--process demean,baseline"),
    ("a 0 to 0.5 g trend", [*EVALUATE, "trend.AT2"], 2, "a DC offset or a trend"),
    ("+0.5 g added to a PEER file", [*EVALUATE, "plus.AT2"], 2, "--allow-offset"),
    ("the offset corrected", [*EVALUATE, "dc.AT2", "--process", "demean,baseline"], 0, None),
    ("the offset waived", [*EVALUATE, "dc.AT2", "--allow-offset"], 0, None),
    ("dt = 0.5 s insisted on", [*EVALUATE, "coarse.AT2", "--allow-coarse-dt"], 0, None),
]


@pytest.mark.filterwarnings("ignore::rockassess.io.records.DroppedComponentWarning")
@pytest.mark.parametrize("case, argv, code, words", FOUND, ids=[c[0] for c in FOUND])
def test_found(here, capsys, case, argv, code, words):
    with pytest.raises(SystemExit) as exit_info:
        main(argv)
    err = capsys.readouterr().err
    assert exit_info.value.code == code, err
    assert "Traceback" not in err
    if words is not None:
        lines = [line for line in err.splitlines() if line.startswith("rockassess: error")]
        assert len(lines) == 1 and words in lines[0], err
        assert argv[-1].split("/")[-1] in lines[0] or any(a in lines[0] for a in argv), lines[0]
    if code == 2 and argv[0] == "evaluate":
        assert not (here / "r" / "report.json").exists()  # nothing half-written


def test_peer_units_are_read_from_the_header(here):
    """The same motion in g, gal and cm/s/s reads as the same acceleration in g."""
    g = ra.read_record(here / "g.AT2")[0]
    for name in ("gal.AT2", "cms2.AT2"):
        other = ra.read_record(here / name)[0]
        np.testing.assert_allclose(other.acc_g, g.acc_g, rtol=1e-6, atol=1e-9)
        assert "converted to g" in other.units


def test_csv_header_units_are_honoured(here):
    rec = ra.read_record(here / "ms.csv")[0]
    assert rec.dt == pytest.approx(0.01, rel=1e-9)
    np.testing.assert_allclose(rec.acc_g, _pulse_g(), rtol=1e-6, atol=1e-6)


def test_a_velocity_response_is_differentiated_and_said(tmp_path):
    """A StationXML in M/S (a seismometer) goes through obspy's remove_response to acceleration."""
    xml = EXAMPLE.with_suffix(".xml").read_text().replace("<Name>M/S**2</Name>", "<Name>M/S</Name>")
    (tmp_path / "vel.xml").write_text(xml)
    shutil.copy(EXAMPLE.with_suffix(".mseed"), tmp_path / "vel.mseed")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        rec = ra.read_record(tmp_path / "vel.mseed", component="E")[0]
    assert "differentiated to acceleration" in rec.units


def test_an_implausible_pga_warns_and_names_the_likely_mix_up(here):
    rec = ra.read_record(here / "loud.AT2")[0]
    with pytest.warns(ImplausibleRecordWarning, match="m/s\\^2"):
        check_ground_motion(rec)


def test_the_offset_rule_passes_clean_records_and_a_fling_step():
    """A fling step (one-signed velocity pulse: permanent displacement, velocity back to zero)
    and a two-sided pulse pass; the same pulse with a 0.005 g offset does not."""
    dt = 0.01
    t = dt * np.arange(3000)
    vel = np.sin(np.pi * np.clip((t - 3.0) / 2.0, 0, 1)) ** 2  # m/s: up and back to rest
    step = Record(acc_g=np.gradient(vel, dt) / 9.80665, dt=dt)
    assert offset_drift(step) is None
    assert offset_drift(Record(acc_g=_pulse_g(), dt=dt)) is None
    drifted = offset_drift(Record(acc_g=_pulse_g() + 0.005, dt=dt))
    assert drifted is not None and "a DC offset or a trend" in drifted
    assert 0 < MAX_FINAL_VELOCITY_FRACTION < 1 and MAX_DT_S == 0.05


def test_every_bundled_example_and_shared_record_passes_the_checks(shared_dir):
    paths = [*sorted((REPO / "records").glob("*.mseed")), *sorted((shared_dir / "records").glob("*.AT2"))]
    knet = shared_dir / "records" / "knet"
    paths += [
        [knet / "AOM0011801241951.EW", knet / "AOM0011801241951.NS"],
        [knet / "AICH040010061330.EW2", knet / "AICH040010061330.NS2"],
    ]
    with warnings.catch_warnings():
        warnings.simplefilter("error", ImplausibleRecordWarning)
        warnings.filterwarnings("ignore", category=ra.io.records.DroppedComponentWarning)
        for path in paths:
            for rec in ra.read_record(path, vertical=True):
                assert check_recorded(check_ground_motion(rec)) is rec


def _scene(*blocks):
    from types import SimpleNamespace

    return [SimpleNamespace(block=b) for b in blocks]


def test_margins_include_the_record_itself_and_agree_with_a_fine_scan(shared_dir):
    """The slender pier under Duzce 270 (the campaign case, whose margin was 60 % too high): the
    block overturns at its margin, the margin is at most 2 % above the first overturning factor
    of a scan 10 times finer than the margin's own (0.05 % steps: near the threshold the bands
    are 0.05 % wide and nested, so a finer scan always finds a slightly lower one), and a block
    that overturns at 1x has a margin of at most 1."""
    from rockassess.dynamics.margins import margins

    rec = ra.read_record(shared_dir / "records" / "RSN1158_KOCAELI_DZC270.AT2")[0]
    pier, tomb, transformer = ra.Block(b=0.15, h=1.5), ra.Block(b=0.09, h=0.56), ra.Block(b=0.5, h=2.0)
    rows = margins(rec, ra.Blocks.of([pier, tomb, transformer]), "exact")
    for block, row in zip((pier, tomb, transformer), rows, strict=True):
        at_1x = bool(ra.simulate(block, rec).overturned)
        if at_1x:
            assert row.margin is not None and row.margin <= 1.0
        if row.margin is None:
            continue
        assert bool(ra.simulate(block, rec, amplitude_scale=row.margin).overturned)
        fine = np.linspace(0.5 * row.margin, 1.2 * row.margin, 1401)
        copies = ra.Blocks(
            np.full(fine.size, block.theta_c), np.full(fine.size, block.p), np.full(fine.size, block.r)
        )
        over = np.asarray(ra.simulate(copies, rec, amplitude_scale=fine).overturned)
        first = fine[np.argmax(over)]
        assert row.margin <= 1.02 * first, (row.margin, first)
        lo, hi = row.overturning_factors[0]
        assert lo == row.margin and hi > lo


# -- a cache nobody can turn against the user ------------------------------------------------


@pytest.fixture()
def own_cache(tmp_path, monkeypatch):
    root = tmp_path / "cache"
    root.mkdir(mode=0o700)
    monkeypatch.setenv("ROCKASSESS_CACHE", str(root))
    return root


def test_a_planted_symlink_at_a_temporary_name_is_not_followed(own_cache, tmp_path):
    from rockassess import cache

    victim = tmp_path / "victim.txt"
    victim.write_text("the user's file")
    key = "ab" * 16
    (own_cache / "maps").mkdir(mode=0o700)
    import os

    for pid in range(os.getpid() - 2, os.getpid() + 3):  # every name the old writer would have used
        (own_cache / "maps" / f".{key}.npz.tmp{pid}").symlink_to(victim)
    cache.save("maps", key, "npz", b"payload")
    assert victim.read_text() == "the user's file"
    assert cache.load("maps", key, "npz", bytes) == b"payload"
    assert oct((own_cache / "maps" / f"{key}.npz").stat().st_mode & 0o777) == "0o600"


@pytest.mark.parametrize("mode", [0o777, 0o770, 0o722])
def test_a_cache_folder_others_can_write_is_not_used(own_cache, mode):
    """A forged entry in a folder that another user can write is never read: the cache is off,
    with one CacheWarning naming the folder."""
    from rockassess import cache

    key = "cd" * 16
    cache.save("maps", key, "npz", b"genuine")
    own_cache.chmod(mode)
    with pytest.warns(cache.CacheWarning, match="group- or world-writable"):
        assert cache.load("maps", key, "npz", bytes) is None
    cache._refused.clear()
    own_cache.chmod(0o700)
    (own_cache / "maps").chmod(0o777)
    with pytest.warns(cache.CacheWarning, match="holds maps"):
        assert not cache.enabled()
    cache._refused.clear()


def test_cache_clear_deletes_only_its_own_entries(own_cache, capsys):
    from rockassess import cache

    cache.save("maps", "ef" * 16, "npz", b"ours")
    mine = own_cache / "maps" / "notes.txt"
    mine.write_text("the user's")
    (own_cache / "figures" / "sub").mkdir(parents=True)
    (own_cache / "figures" / "sub" / "keep.png").write_bytes(b"png")
    with pytest.raises(SystemExit):
        main(["cache", "clear"])
    said = capsys.readouterr()
    assert "deleted 1 cache entr" in said.out + said.err
    assert mine.read_text() == "the user's" and (own_cache / "figures" / "sub" / "keep.png").exists()
    assert not list((own_cache / "maps").glob("*.npz"))


# -- components that line up, and records kept apart ---------------------------------------


@pytest.mark.parametrize("late_s", [8.0, 0.4])
def test_a_late_component_is_aligned_before_any_rotation(tmp_path, late_s):
    """HNN starts ``late_s`` later (its first samples lost): the pair is trimmed to the samples
    both cover, so a rotation pairs samples of the same instant, as on the whole record."""
    import obspy

    st = obspy.read(str(EXAMPLE.with_suffix(".mseed")))
    dt = st[0].stats.delta
    for tr in st.select(channel="HNN"):
        tr.trim(tr.stats.starttime + late_s)
    st.write(str(tmp_path / "late.mseed"), format="MSEED")
    shutil.copy(EXAMPLE.with_suffix(".xml"), tmp_path / "late.xml")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        whole = ra.read_motion(EXAMPLE.with_suffix(".mseed"))[0]
        late = ra.read_motion(tmp_path / "late.mseed")[0]
    k = int(round(late_s / dt))
    e, n = late.horizontals
    assert e.npts == n.npts and "aligned on the components' start times" in e.provenance[-1]
    np.testing.assert_allclose(late.along(30.0).acc_g, whole.along(30.0).acc_g[k : k + e.npts], atol=1e-12)


def test_two_records_of_one_station_and_component_are_kept_apart(tmp_path, capsys):
    """Two events at one station, component 090: two motions with distinct names, each with its
    own map and figure (none overwrites the other's)."""
    strong, weak = _pulse_g(), 0.3 * _pulse_g()
    (tmp_path / "a.AT2").write_text(_at2(strong))
    (tmp_path / "b.AT2").write_text(_at2(weak))
    out = tmp_path / "r"
    with pytest.raises(SystemExit) as exit_info:
        main(
            [
                "evaluate",
                str(tmp_path / "a.AT2"),
                str(tmp_path / "b.AT2"),
                "--grid-size",
                "6",
                "--out",
                str(out),
                "--no-cache",
            ]
        )
    assert exit_info.value.code == 0, capsys.readouterr().err
    import json

    comps = json.loads((out / "report.json").read_text())["components"]
    names = [c["name"] for c in comps]
    assert len(set(names)) == 2 and "Test station (2).090" in names, names
    pga = {c["name"]: c["record"]["pga_g"] for c in comps}
    assert pga["Test station.090"] == pytest.approx(strong.max(), rel=1e-6)
    assert pga["Test station (2).090"] == pytest.approx(weak.max(), rel=1e-6)
    assert len({p.name for p in out.glob("map_*.png")}) == 2


# -- an output folder updated in place -----------------------------------------------------


def _report(tag: str) -> dict:
    from rockassess.assess import pipeline as assess

    rec = Record(ra.pulse("ricker", 0.3, 1.0, t0=2.0).acceleration(0.01 * np.arange(600)), 0.01, "SYN01.E")
    report = assess.evaluate(
        [rec], outputs=["exact-map"], h_over_b=[4.0, 6.0], inv_p_s=[0.5, 0.7], stamp=False
    )
    report.report.created = tag  # a mark of which run wrote the folder (the typed report is written)
    return report


def _tag(out: Path) -> str:
    import json

    return json.loads((out / "report.json").read_text())["created"]


def test_the_output_folder_keeps_its_mode_owner_group_and_the_users_files(tmp_path):
    import os

    from rockassess.report import writers as reports

    out = tmp_path / "rep"
    out.mkdir()
    os.chmod(out, 0o2700)  # private and setgid
    if os.geteuid() == 0:  # root runs as CI does: another user's folder with another group
        os.chown(out, 65534, 65534)
    before = out.stat()
    (tmp_path / "big.bin").write_bytes(b"x" * 1000)
    os.link(tmp_path / "big.bin", out / "hard.bin")  # a hard link of the user's
    (out / "sub").mkdir()
    (out / "sub" / "data.txt").write_text("mine")
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    (out / "link").symlink_to(elsewhere, target_is_directory=True)
    for tag in ("old", "new"):
        reports.write(_report(tag), out, plots=True)
    after = out.stat()
    assert (after.st_ino, after.st_mode, after.st_uid, after.st_gid) == (
        before.st_ino,
        before.st_mode,
        before.st_uid,
        before.st_gid,
    )
    assert (out / "hard.bin").stat().st_nlink == 2  # still a hard link, not a copy
    assert (out / "hard.bin").stat().st_ino == (tmp_path / "big.bin").stat().st_ino
    assert (out / "sub" / "data.txt").read_text() == "mine"
    assert (out / "link").is_symlink() and os.readlink(out / "link") == str(elsewhere)
    assert _tag(out) == "new" and (out / "map_SYN01.E.png").exists()
    assert (out / "report.json").stat().st_gid == before.st_gid  # setgid: the folder's group
    assert not [p for p in out.iterdir() if p.name.startswith(".rockassess-") and p.is_dir()]


def test_stale_artefacts_of_ours_go_and_look_alikes_of_the_users_stay(tmp_path):
    from rockassess.report import writers as reports

    out = tmp_path / "rep"
    reports.write(_report("old"), out, plots=True)
    assert (out / "map_SYN01.E.png").exists()
    reports.write(_report("new"), out, plots=False)
    assert not (out / "map_SYN01.E.png").exists()  # ours, from the old report: gone
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "map_holiday.png").write_bytes(b"png")  # the user's own, in a folder we never wrote
    reports.write(_report("new"), mine, plots=False)
    assert (mine / "map_holiday.png").read_bytes() == b"png"


def test_a_symlinked_out_is_followed_and_a_dangling_one_refused(tmp_path, capsys, monkeypatch):
    import os

    from rockassess.report import writers as reports

    real = tmp_path / "real"
    real.mkdir()
    link = tmp_path / "out"
    link.symlink_to(real, target_is_directory=True)
    reports.write(_report("new"), link, plots=False)
    assert link.is_symlink() and _tag(real) == "new"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out", "real"]  # nothing hidden beside
    dangling = tmp_path / "gone"
    dangling.symlink_to(tmp_path / "nowhere")
    monkeypatch.chdir(tmp_path)
    for out in ("gone", "."):
        with pytest.raises(SystemExit) as exit_info:
            main(
                [
                    "evaluate",
                    str(EXAMPLE.with_suffix(".mseed")),
                    "--out",
                    out,
                    "--grid-size",
                    "4",
                    "--no-plots",
                ]
            )
        err = capsys.readouterr().err
        if out == "gone":
            assert exit_info.value.code == 2 and "gone: a link to" in err and "does not exist" in err
            assert not (tmp_path / "nowhere").exists()
        else:  # the current folder is updated in place, like any other
            assert exit_info.value.code == 0, err
            assert (tmp_path / "report.json").exists() and os.path.islink(tmp_path / "out")


# -- long records: time and memory follow the event, not the file -----------------------------


def _continuous(hours: float, at_s: float, seed: int = 0, amplitude_g: float = 0.35) -> np.ndarray:
    """Microseismic noise (2 mg) for ``hours`` at 100 Hz with an event of 40 s at ``at_s``."""
    rng = np.random.default_rng(seed)
    acc = rng.normal(0.0, 0.002, int(hours * 360000))
    t = 0.01 * np.arange(4000)
    i0 = int(at_s / 0.01)
    acc[i0 : i0 + 4000] += ra.pulse("ricker", amplitude_g, 1.2, t0=10.0).acceleration(t)
    return acc


def test_a_long_record_is_assessed_on_its_strong_motion_window_with_the_same_verdicts():
    from rockassess.dynamics.maps import exact_map
    from rockassess.io import checks

    acc = _continuous(1.0, 1800.0)
    e = Record(acc, 0.01, "E", station="LONG", start_time="2026-01-01T00:00:00Z", source="long.mseed")
    n = Record(
        np.roll(acc, 500), 0.01, "N", station="LONG", start_time="2026-01-01T00:00:00Z", source="long.mseed"
    )  # the same event on N, 5 s later
    we, wn = checks.assessable([e, n])
    assert we.npts == wn.npts and we.start_time == wn.start_time  # one window for the station
    assert 60.0 < we.duration_s < 120.0 and "strong-motion window" in we.provenance[-1]
    offset = we.meta["window_offset_s"]
    assert 1740.0 < offset < 1800.0
    assert we.start_time == checks.shifted_start(e, offset)
    np.testing.assert_array_equal(we.acc_g, e.acc_g[int(round(offset / 0.01)) :][: we.npts])
    hb, ip = [2.0, 4.0, 8.0], [0.3, 1.0, 2.0]
    full, cut = exact_map(e, hb, ip), exact_map(we, hb, ip)
    np.testing.assert_array_equal(full["overturned"], cut["overturned"])  # the trim changes no verdict
    assert full["overturned"].any() and not full["overturned"].all()
    short = Record(acc[:20000], 0.01, "E", source="short.mseed")
    assert checks.windowed([short])[0] is short  # records of a few minutes are assessed whole


def test_a_strong_motion_window_too_long_is_refused_in_one_line():
    from rockassess.io import checks, records

    noisy = Record(np.random.default_rng(1).normal(0.0, 0.3, 200000), 0.01, "E", source="storm.mseed")
    with pytest.raises(
        records.RecordError,
        match=r"storm.mseed: E: its strong motion .* spans 2000 s .* "
        r"more than the 1800 s assessed at once: cut the record to the event first",
    ):
        checks.windowed([noisy])


def test_a_day_long_record_is_evaluated_in_seconds_and_little_memory(tmp_path):
    import obspy
    from conftest import measured, script

    traces = []
    for c, seed in (("E", 0), ("N", 1)):
        tr = obspy.Trace((_continuous(24.0, 43200.0, seed) * 9.80665).astype(np.float32))
        tr.stats.update({"station": "DAY", "channel": f"HN{c}", "delta": 0.01})
        traces.append(tr)
    obspy.Stream(traces).write(str(tmp_path / "day.mseed"), format="MSEED")
    rc, err, took, peak_mb = measured(
        [
            script("rockassess"),
            "evaluate",
            "day.mseed",
            "--units",
            "m/s2",
            "--no-plots",
            "--no-cache",
            "--grid-size",
            "30",
            "--out",
            "rep",
        ],
        cwd=tmp_path,
        timeout=600,
    )
    assert rc == 0, err
    assert peak_mb < 2048, f"{peak_mb:.0f} MB"  # the target: 2 GB (measured: about 600 MB)
    assert took < 600, f"{took:.0f} s"  # the target: 10 minutes (measured: about 8 s)
    import json

    report = json.loads((tmp_path / "rep" / "report.json").read_text())
    assert all(c["record"]["npts"] < 20000 for c in report["components"])
