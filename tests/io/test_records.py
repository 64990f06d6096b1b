"""Records: every shared file reads to its README's values; every format reads to the same g."""

import re
from pathlib import Path

import numpy as np
import obspy
import pytest
from obspy.core.inventory.response import Response
from scipy.optimize import brentq

import rockassess as ra
from rockassess.constants import G
from rockassess.io.processing import intensity_measures, parse_steps, process
from rockassess.io.synthetic import synthetic_motion, write_mseed_with_response

REPO = Path(__file__).resolve().parents[2]


def _readme_rows(shared_dir):
    """(file pattern, npts, dt, PGA text) from the table of ../shared/records/README.md."""
    rows = []
    for line in (shared_dir / "records" / "README.md").read_text().splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) == 6 and re.fullmatch(r"\d+", cells[3]):
            rows.append((cells[0], int(cells[3]), float(cells[4]), cells[5]))
    return rows


def _files(shared_dir, pattern):
    """A README file cell, e.g. 'knet/AOM0011801241951.{EW,NS,UD}', as the paths it names."""
    m = re.fullmatch(r"(.*)\.\{(.*)\}", pattern)
    names = [f"{m.group(1)}.{ext}" for ext in m.group(2).split(",")] if m else [pattern]
    return [shared_dir / "records" / n for n in names]


def test_every_shared_record_matches_its_readme(shared_dir):
    rows = _readme_rows(shared_dir)
    assert len(rows) == 9
    for pattern, npts, dt, pga_text in rows:
        paths = _files(shared_dir, pattern)
        recs = ra.read_record(paths)
        assert all(r.npts == npts for r in recs), pattern
        assert all(r.dt == pytest.approx(dt, rel=5e-3) for r in recs), pattern
        pga = max(r.pga_g for r in recs)
        if pga_text.startswith("~"):  # stated to one digit: agree to half of it
            stated = float(pga_text[1:])
            assert abs(pga - stated) <= 0.5 * 10 ** np.floor(np.log10(stated)), pattern
        else:
            assert pga == pytest.approx(float(pga_text), rel=5e-3), pattern
        assert all(r.units for r in recs)


def test_knet_uses_the_header_scale_and_removes_the_mean(shared_dir):
    recs = ra.read_record(shared_dir / "records/knet/AOM0011801241951.EW")
    tr = obspy.read(str(shared_dir / "records/knet/AOM0011801241951.EW"))[0]
    expect = tr.data * tr.stats.calib
    expect = (expect - expect.mean()) / G
    np.testing.assert_allclose(recs[0].acc_g, expect, atol=1e-15)
    assert abs(recs[0].acc_g.mean()) < 1e-15
    assert "scale factor" in recs[0].units and "mean removed" in recs[0].units


def test_three_knet_files_give_two_horizontals(shared_dir):
    paths = _files(shared_dir, "knet/AICH040010061330.{EW2,NS2,UD2}")
    assert [r.component for r in ra.read_record(paths)] == ["EW2", "NS2"]
    assert [r.component for r in ra.read_record(paths, vertical=True)][-1] == "UD2"
    assert [r.component for r in ra.read_record(paths, component="NS2")] == ["NS2"]


def test_older_and_newer_peer_headers(shared_dir):
    old = ra.read_record(shared_dir / "records/RSN179_IMPVALL_H-E04140.AT2")[0]
    new = ra.read_record(shared_dir / "records/RSN1158_KOCAELI_DZC180.AT2")[0]
    assert "older PEER" in old.units and "NGA-West2" in new.units
    assert old.component == "140" and new.component == "180" and new.station == "Duzce"


def _write_at2(path, acc_g, dt):
    lines = [
        "PEER NGA STRONG MOTION DATABASE RECORD",
        "Synthetic, 1/1/2026, SYN01, E",
        "ACCELERATION TIME SERIES IN UNITS OF G",
        f"NPTS= {acc_g.size:6d}, DT= {dt:.4f} SEC,",
    ]
    vals = [f"{v:15.7E}" for v in acc_g]
    lines += ["".join(vals[i : i + 5]) for i in range(0, len(vals), 5)]
    path.write_text("\n".join(lines) + "\n")


@pytest.fixture(scope="module")
def one_record(tmp_path_factory):
    """A synthetic Ricker record written in four formats; the samples in g it stands for."""
    folder = tmp_path_factory.mktemp("formats")
    pulse = ra.pulse("ricker", amplitude=0.3, frequency=0.8, t0=5.0)
    acc = synthetic_motion(pulse, duration_s=20.0, dt=0.01, noise_pga_g=0.1, seed=3)
    write_mseed_with_response(folder / "rec", {"E": acc, "N": 0.5 * acc, "Z": 0.3 * acc}, 0.01)
    counts = obspy.read(str(folder / "rec.mseed")).select(channel="HNE")[0].data
    truth = counts / 1e6 / G  # what the counts stand for, after quantisation
    tr = obspy.Trace(truth * G, header=dict(station="SYN01", channel="HNE", delta=0.01))
    tr.write(str(folder / "rec.sac"), format="SAC")
    _write_at2(folder / "rec.AT2", truth, 0.01)
    t = 0.01 * np.arange(truth.size)
    (folder / "rec.csv").write_text(
        "\ufeff# synthetic record\ntime_s,acc_g\n"
        + "".join(f"{a:.4f},{b:.10e}\n" for a, b in zip(t, truth, strict=True)),
        encoding="utf-8",
    )
    return folder, truth


def test_the_same_record_in_four_formats_reads_the_same(one_record):
    folder, truth = one_record
    reads = {
        "mseed+xml": ra.read_record(folder / "rec.mseed", component="E")[0],
        "sac m/s2": ra.read_record(folder / "rec.sac", units="m/s2")[0],
        "at2": ra.read_record(folder / "rec.AT2")[0],
        "csv": ra.read_record(folder / "rec.csv", units="g")[0],
    }
    assert {k: r.format for k, r in reads.items()} == {
        "mseed+xml": "MSEED",
        "sac m/s2": "SAC",
        "at2": "PEER AT2",
        "csv": "text",
    }
    for name, rec in reads.items():
        assert rec.dt == pytest.approx(0.01, rel=1e-9), name
        np.testing.assert_allclose(rec.acc_g, truth, rtol=0, atol=1e-6, err_msg=name)


def test_units_come_from_the_sibling_inventory_or_the_flags(one_record, tmp_path):
    folder, truth = one_record
    lone = tmp_path / "lone.mseed"
    lone.write_bytes((folder / "rec.mseed").read_bytes())
    with pytest.raises(ra.RecordError, match="--inventory"):
        ra.read_record(lone)
    by_inv = ra.read_record(lone, inventory=folder / "rec.xml", component="E")[0]
    by_sens = ra.read_record(lone, sensitivity=1e6, component="E")[0]
    np.testing.assert_allclose(by_inv.acc_g, truth, atol=1e-12)
    np.testing.assert_allclose(by_sens.acc_g, truth, atol=1e-12)
    assert "StationXML" in by_inv.units and "given sensitivity" in by_sens.units
    recs = ra.read_record(folder / "rec.mseed")
    assert [r.component for r in recs] == ["E", "N"]  # the vertical is kept out of rocking
    assert len(ra.read_record(folder / "rec.mseed", vertical=True)) == 3


def test_a_non_flat_response_goes_through_remove_response(one_record, tmp_path):
    """An accelerometer with a 1 kHz corner: obspy's remove_response, flat in the record's band."""
    folder, truth = one_record
    inv = obspy.read_inventory(str(folder / "rec.xml"))
    pole = -2 * np.pi * 1000.0
    for cha in inv[0][0]:
        cha.response = Response.from_paz(
            zeros=[],
            poles=[complex(pole, 0)],
            stage_gain=1e6,
            input_units="M/S**2",
            output_units="COUNTS",
            normalization_frequency=1.0,
            normalization_factor=abs(2j * np.pi - pole),
        )
    inv.write(str(tmp_path / "pz.xml"), format="STATIONXML")
    rec = ra.read_record(folder / "rec.mseed", inventory=tmp_path / "pz.xml", component="E")[0]
    assert "remove_response" in rec.units
    core = slice(200, -200)  # away from obspy's taper
    assert np.max(np.abs(rec.acc_g[core] - truth[core])) < 0.005 * np.max(np.abs(truth))


def test_processing_defaults_change_nothing_and_each_step_is_recorded(shared_dir):
    rec = ra.read_record(shared_dir / "records/RSN1158_KOCAELI_DZC180.AT2")[0]
    assert process(rec) is rec
    done = process(rec, **parse_steps("demean,baseline,bandpass=0.1:25,trim=0.001:0.999"))
    assert len(done.provenance) == 5
    assert "band-pass 0.1-25 Hz" in done.provenance[3] and "Arias" in done.provenance[4]
    assert done.npts < rec.npts
    assert abs(done.pga_g - rec.pga_g) < 0.05 * rec.pga_g
    with pytest.raises(ra.RockassessError, match="--process"):
        parse_steps("smooth")


def test_intensity_measures_of_a_sine_are_analytic():
    f, amp, dt = 1.0, 0.5, 1e-3
    t = dt * np.arange(int(2 / dt) + 1)
    rec = ra.Record(acc_g=amp * np.sin(2 * np.pi * f * t), dt=dt)
    im = intensity_measures(rec)
    assert im["pga_g"] == pytest.approx(amp, rel=1e-6)
    w = 2 * np.pi * f
    assert im["pgv_cm_s"] == pytest.approx(100 * 2 * amp * G / w, rel=1e-5)
    assert im["arias_m_s"] == pytest.approx(np.pi / (2 * G) * (amp * G) ** 2 * 1.0, rel=1e-6)
    # Husid curve of sin^2 over 2 s: F(t) = (t - sin(4 pi t) / (4 pi)) / 2; D5-95 = 2 - 2 t_5
    t5 = brentq(lambda x: (x - np.sin(4 * np.pi * x) / (4 * np.pi)) / 2 - 0.05, 0.0, 1.0)
    assert im["d5_95_s"] == pytest.approx(2 - 2 * t5, abs=2e-3)


def test_a_record_drives_the_solvers():
    dt = 0.005
    t = dt * np.arange(int(1.6 / dt) + 1)
    pulse = ra.pulse("sine", amplitude=0.5, frequency=1.25)
    rec = ra.Record(acc_g=pulse.acceleration(t), dt=dt)
    block = ra.Block(b=0.25, h=1.0)
    a = ra.simulate(block, rec)
    b = ra.simulate(block, pulse)
    assert a.overturned == b.overturned and a.mode == b.mode


def test_bundled_examples_read_with_their_stationxml():
    for name in ("synthetic_ricker", "synthetic_sine"):
        recs = ra.read_record(REPO / "records" / f"{name}.mseed")
        assert [r.component for r in recs] == ["E", "N"]
        assert all(r.npts == 3001 and r.dt == 0.01 for r in recs)
        assert all("StationXML" in r.units for r in recs)
