"""The two equivalent pulses: the kinematic one reads the waveform, the rocking one stands for
the record's map, with its exact error, checked against an exhaustive grid search."""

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
    # without the exact map among the outputs, the rocking equivalent still stands for the record
    # (one pulse everywhere: the grid's exact map is computed for it and not reported)
    alone = assess.evaluate([rec], outputs=["surrogate-map"], h_over_b=hb, inv_p_s=ip)["components"][0]
    assert alone["fit"]["stands_for_record"] == "rocking" and alone["fit"]["rocking"] == fit["rocking"]
    assert alone["map"]["exact_overturned"] is None and alone["map"]["errors"]["equivalence"] is None
    assert alone["map"]["surrogate_probability"] == m["surrogate_probability"]


@pytest.mark.filterwarnings("ignore::rockassess.io.records.DroppedComponentWarning")
def test_one_equivalent_pulse_whatever_the_outputs_and_in_fit_too():
    """The rocking equivalent is fitted over the map's grid whenever a pulse is needed: a scene's
    surrogate probabilities do not depend on whether exact-map is among the outputs (they once
    went from 0.0025 to 0.998), and ``fit`` names the same pulse as evaluate."""
    from rockassess.assess.fits import fit_components
    from rockassess.assess.scenes import Scene, SceneBlock

    rec = ra.read_record(REPO / "records" / "synthetic_ricker.mseed", component="E")[0]
    hb, ip = np.linspace(2, 12, 12), np.linspace(0.1, 1.0, 12)
    four = [SceneBlock(f"b{i}", ra.Block(b=0.1 + 0.02 * i, h=1.0)) for i in range(4)]
    few = Scene("few", four, ("blocks",))
    alone = assess.evaluate([rec], scene=few, outputs=["blocks", "surrogate"], h_over_b=hb, inv_p_s=ip)
    with_map = assess.evaluate(
        [rec], scene=few, outputs=["blocks", "surrogate", "exact-map"], h_over_b=hb, inv_p_s=ip
    )
    fit_a, fit_b = alone["components"][0]["fit"], with_map["components"][0]["fit"]
    assert fit_a["stands_for_record"] == "rocking" and fit_a["rocking"]["target"] == "map 12 x 12"
    assert alone["components"][0]["map"] is None  # the grid's exact map served the fit, unreported
    for key in ("pulse", "amplitude_g", "frequency_hz"):
        assert fit_a["rocking"][key] == fit_b["rocking"][key]
    probs = [[b["surrogate_probability"] for b in r["components"][0]["blocks"]] for r in (alone, with_map)]
    assert probs[0] == probs[1]
    (fitted,) = fit_components([rec], rocking_grid=60)
    default = assess.evaluate([rec], outputs=["exact-map", "surrogate-map"])["components"][0]["fit"][
        "rocking"
    ]
    assert fitted["best"] == default["pulse"] == fitted["equivalents"]["rocking"]["pulse"]
    assert fitted["equivalents"]["rocking"]["amplitude_g"] == pytest.approx(default["amplitude_g"], rel=1e-12)
    assert fitted["equivalents"]["rocking"]["frequency_hz"] == pytest.approx(
        default["frequency_hz"], rel=1e-12
    )


@pytest.mark.filterwarnings("ignore::rockassess.io.records.DroppedComponentWarning")
def test_a_fast_answer_computes_no_exact_map_for_the_pulse_and_says_so():
    from rockassess.assess.scenes import Scene, SceneBlock

    rec = ra.read_record(REPO / "records" / "synthetic_ricker.mseed", component="E")[0]
    scene = Scene("s", [SceneBlock("tomb", ra.Block(b=0.09, h=0.56))], ("blocks", "surrogate"))
    report = assess.evaluate(
        [rec], scene=scene, fast=True, h_over_b=np.linspace(2, 12, 6), inv_p_s=[0.2, 0.5]
    )
    fit = report["components"][0]["fit"]
    assert fit["stands_for_record"] == "kinematic" and "--fast computes no exact map" in fit["rocking_note"]
    assert report["components"][0]["map"] is None  # a scene alone: no map, and none computed for the fit
    assert report["skipped"]["integrated_blocks"] <= 1  # the tomb alone, never the grid's 12 cells
