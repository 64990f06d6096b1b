"""The two equivalent pulses: the kinematic one reads the waveform, the rocking one stands for
the record's map, with its exact error, checked against an exhaustive grid search."""

import math
from pathlib import Path

import numpy as np
import pytest

import rockassess as ra
from rockassess.assess import pipeline as assess
from rockassess.dynamics import maps
from rockassess.equivalent.equivalence import (
    MISSED_WEIGHT,
    Target,
    aligned_axes,
    errors,
    grid_search_floor,
    rocking_equivalent,
)
from rockassess.equivalent.fitting import fit_pulse

REPO = Path(ra.__file__).resolve().parents[1]
TYPES = ["sine", "cosine", "ricker", "tricker", "rect"]
SHARED_FILES = [
    "RSN1158_KOCAELI_DZC180.AT2",
    "RSN1158_KOCAELI_DZC270.AT2",
    "RSN179_IMPVALL_H-E04140.AT2",
    "RSN179_IMPVALL_H-E04230.AT2",
    "RSN1063_NORTHR_RRS228_short.AT2",
    "RSN1063_NORTHR_RRS318_short.AT2",
    "RSN6_IMPVALL_I-ELC180.AT2",
]


def _both(rec, hb, ip):
    exact = maps.exact_map(rec, hb, ip)
    target = Target.of_map(maps.grid_blocks(hb, ip), exact["overturned"])
    kin = fit_pulse(rec, None, rocking=False, cache=False)
    return target, kin, rocking_equivalent(rec, target, kin.fits).fields


def test_errors_split_missed_overturns_from_false_alarms():
    truth = np.array([1, 1, 0, 0, 1, 0], bool)
    said = np.array([1, 0, 1, 0, 0, 0], bool)
    e = errors(said, truth)
    assert e["missed"] == pytest.approx(2 / 6) and e["false_alarm"] == pytest.approx(1 / 6)
    assert e["fraction"] == pytest.approx(3 / 6)
    assert e["weighted"] == pytest.approx((MISSED_WEIGHT * 2 + 1) / 6) and MISSED_WEIGHT >= 1


def _records(shared_dir=None):
    out = []
    for name in ("synthetic_ricker.mseed", "synthetic_sine.mseed"):
        out += ra.read_record(REPO / "records" / name)
    if shared_dir is not None:
        for name in SHARED_FILES:
            out += ra.read_record(shared_dir / "records" / name)
    return out


@pytest.mark.slow
@pytest.mark.filterwarnings("ignore::rockassess.io.records.DroppedComponentWarning")
def test_the_rocking_pulse_is_as_good_as_an_exhaustive_grid_search(shared_dir):
    """Every bundled and shared component: the rocking pulse's weighted error is within 0.5
    points of the best of 5 types x 40 amplitudes x 40 frequencies (each by its exact map),
    and never worse than the kinematic pulse's."""
    hb, ip = aligned_axes()
    gaps = {}
    for rec in _records(shared_dir):
        target, kin, rock = _both(rec, hb, ip)
        floor = grid_search_floor(target, rec.pga_g, TYPES)
        gaps[rec.name] = rock["errors"]["weighted"] - floor["best"]["errors"]["weighted"]
        k = kin.fits[0]
        kp = ra.pulse(k["pulse"], k["amplitude_g"], k["frequency_hz"], **k["shape"])
        kinematic = errors(ra.simulate(target.blocks, kp).overturned, target.overturned)
        assert rock["errors"]["weighted"] <= kinematic["weighted"] + 1e-12, rec.name
        # the reported error is that of the pulse's exact map, recomputed here
        rp = ra.pulse(rock["pulse"], rock["amplitude_g"], rock["frequency_hz"], **rock["shape"])
        again = errors(ra.simulate(target.blocks, rp).overturned, target.overturned)
        assert again["fraction"] == pytest.approx(rock["errors"]["fraction"])
    assert max(gaps.values()) <= 0.005, gaps


@pytest.mark.filterwarnings("ignore::rockassess.io.records.DroppedComponentWarning")
def test_flipping_polarity_changes_nothing_but_the_polarity():
    hb, ip = np.linspace(2, 12, 12), np.linspace(0.1, 1.0, 12)
    rec = ra.read_record(REPO / "records" / "synthetic_ricker.mseed", component="E")[0]
    _, kin, rock = _both(rec, hb, ip)
    _, kin_f, rock_f = _both(rec.with_(acc_g=-rec.acc_g), hb, ip)
    for a, b in ((rock, rock_f), (kin.fits[0], kin_f.fits[0])):
        assert a["polarity"] == -b["polarity"]
        assert a["pulse"] == b["pulse"]  # a name: compared as a name, the numbers with approx
        for key in ("amplitude_g", "frequency_hz", "t0_s"):
            assert a[key] == pytest.approx(b[key], rel=1e-9), key
    assert rock["errors"] == rock_f["errors"]


@pytest.mark.filterwarnings("ignore::rockassess.io.records.DroppedComponentWarning")
def test_scaling_the_record_scales_the_kinematic_amplitude_alone():
    rec = ra.read_record(REPO / "records" / "synthetic_ricker.mseed", component="E")[0]
    base = fit_pulse(rec, None, rocking=False, cache=False).fits
    for k in (0.5, 2.0, 3.7):
        scaled = fit_pulse(rec.with_(acc_g=k * rec.acc_g), None, rocking=False, cache=False).fits
        assert [f["pulse"] for f in scaled] == [f["pulse"] for f in base]
        for a, b in zip(base, scaled, strict=True):
            assert b["amplitude_g"] == pytest.approx(k * a["amplitude_g"], rel=5e-3)
            assert b["frequency_hz"] == pytest.approx(a["frequency_hz"], rel=5e-3)


def test_a_result_at_a_bound_of_the_search_is_flagged():
    """A weak record (0.05 g) asked to overturn every block of a map: the best the domain
    allows is its largest amplitude, 5 x PGA, and the result says it sits at that bound."""
    dt = 0.01
    rec = ra.Record(acc_g=ra.pulse("sine", 0.05, 1.0, t0=1.0).acceleration(dt * np.arange(501)), dt=dt)
    hb, ip = np.linspace(2, 6, 8), np.linspace(0.2, 1.0, 8)
    target = Target.of_map(maps.grid_blocks(hb, ip), np.ones((8, 8), bool))
    kin = fit_pulse(rec, None, rocking=False, cache=False)
    rock = rocking_equivalent(rec, target, kin.fits).fields
    assert rock["amplitude_g"] == pytest.approx(5.0 * rec.pga_g, rel=1e-6)
    assert "amplitude at the upper bound of the search" in rock["at_bound"]
    assert rock["errors"]["missed"] >= 0.25  # and it is honest about how far off it still is


@pytest.mark.filterwarnings("ignore::rockassess.io.records.DroppedComponentWarning")
def test_evaluate_reports_the_two_pulses_and_the_three_errors():
    rec = ra.read_record(REPO / "records" / "synthetic_ricker.mseed", component="E")[0]
    hb, ip = np.linspace(2, 12, 10), np.linspace(0.1, 1.0, 10)
    report = assess.evaluate([rec], h_over_b=hb, inv_p_s=ip)
    c = report["components"][0]
    fit, m = c["fit"], c["map"]
    assert fit["stands_for_record"] == "rocking" and fit["pulse"]["pulse"] == fit["rocking"]["pulse"]
    assert fit["kinematic"]["method"] == "acceleration"
    e = m["errors"]
    exact = np.asarray(m["exact_overturned"], bool)
    said = np.asarray(m["surrogate_probability"]) > 0.5
    p = fit["rocking"]
    pulse_map = ra.simulate(
        maps.grid_blocks(hb, ip), ra.pulse(p["pulse"], p["amplitude_g"], p["frequency_hz"], **p["shape"])
    ).overturned.reshape(10, 10)
    assert e["equivalence"]["fraction"] == pytest.approx(np.mean(pulse_map != exact))
    assert e["equivalence"]["missed"] == pytest.approx(np.mean(exact & ~pulse_map))
    assert e["surrogate"]["fraction"] == pytest.approx(np.mean(said != pulse_map))
    assert e["total"]["fraction"] == pytest.approx(np.mean(said != exact))
    assert e["total"]["fraction"] == pytest.approx(1 - m["agreement"])
    # without the record's exact map, the kinematic pulse stands for it and says so (this was
    # --fast, which the fast-path issue gave to the record surrogate: no pulse is fitted there)
    fast = assess.evaluate([rec], outputs=["surrogate-map"], h_over_b=hb, inv_p_s=ip)["components"][0]
    assert fast["fit"]["rocking"] is None and fast["fit"]["stands_for_record"] == "kinematic"
    assert fast["map"]["errors"]["equivalence"] is None and fast["map"]["errors"]["surrogate"] is not None
    assert math.isclose(fast["fit"]["pulse"]["amplitude_g"], fit["kinematic"]["amplitude_g"])


@pytest.mark.filterwarnings("ignore::rockassess.io.records.DroppedComponentWarning")
def test_a_scene_sets_the_target_when_it_has_enough_blocks():
    from rockassess.assess.scenes import Scene, SceneBlock

    rec = ra.read_record(REPO / "records" / "synthetic_ricker.mseed", component="E")[0]
    four = [SceneBlock(f"b{i}", ra.Block(b=0.1 + 0.02 * i, h=1.0)) for i in range(4)]
    few = Scene("few", four, ("blocks",))
    fit = assess.evaluate([rec], few, outputs=["blocks", "surrogate"])["components"][0]["fit"]
    assert (
        fit["rocking"] is None
        and fit["stands_for_record"] == "kinematic"
        and "25 scene blocks" in fit["rocking_note"]
    )
    blocks = [
        SceneBlock(f"b{i}", ra.Block(b=0.05 + 0.01 * (i % 6), h=0.4 + 0.3 * (i // 6))) for i in range(30)
    ]
    many = Scene("many", blocks, ("blocks",))
    report = assess.evaluate([rec], many, outputs=["blocks", "surrogate"])
    rock = report["components"][0]["fit"]["rocking"]
    assert rock["target"] == "scene (30 blocks)" and rock["cells"] == 30
    truth = np.array([b["overturned"] for b in report["components"][0]["blocks"]])
    rp = ra.pulse(rock["pulse"], rock["amplitude_g"], rock["frequency_hz"], **rock["shape"])
    pred = ra.simulate(ra.Blocks.of([s.block for s in blocks]), rp).overturned
    assert rock["errors"]["fraction"] == pytest.approx(np.mean(pred != truth))
