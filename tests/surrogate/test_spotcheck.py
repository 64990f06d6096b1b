"""Every fast answer comes with a spot check: exact simulation of a
seeded sample of the map's cells, its error estimate with a 95 % interval, in report.json, the
terminal and report.md, and a --fail-on on it. The interval covers the true error at the rate
it claims."""

import json
import warnings
from pathlib import Path

import numpy as np
import pytest

import rockassess as ra
from rockassess.assess import pipeline as assess
from rockassess.assess.spotcheck import SPOT_CHECK_CELLS, sample_cells, spot_check, wilson
from rockassess.cli import main
from rockassess.dynamics import maps
from rockassess.io.synthetic import synthetic_motion
from rockassess.report.writers import schema

REPO = Path(ra.__file__).resolve().parents[1]
EXAMPLE = REPO / "records" / "synthetic_ricker.mseed"


def test_wilson_interval_values():
    """Against the closed form (Wilson 1927; Agresti & Coull 1998, Table 1 style figures)."""
    lo, hi = wilson(18, 100)
    assert lo == pytest.approx(0.11700, abs=1e-5) and hi == pytest.approx(0.26667, abs=1e-5)
    assert wilson(0, 100) == (0.0, pytest.approx(0.036993, abs=1e-6))
    assert wilson(100, 100)[1] == 1.0


def test_the_sample_is_seeded_and_without_replacement():
    rec = ra.Record(acc_g=0.3 * np.sin(np.linspace(0, 30, 3000)), dt=0.01)
    a, b = sample_cells(rec, 3600), sample_cells(rec, 3600)
    assert np.array_equal(a, b) and np.unique(a).size == SPOT_CHECK_CELLS
    assert sample_cells(rec, 40).size == 40  # a small map: every cell


def _records(n):
    """n synthetic motions from the project's generator: a random pulse plus broadband noise."""
    rng = np.random.default_rng(7)
    names = ["sine", "cosine", "ricker", "tricker", "rect"]
    for i in range(n):
        pulse = ra.pulse(
            names[i % 5],
            float(rng.uniform(0.15, 0.6)),
            float(rng.uniform(0.3, 2.5)),
            t0=float(rng.uniform(2, 6)),
        )
        acc = synthetic_motion(
            pulse, duration_s=12.0, dt=0.01, noise_pga_g=float(rng.uniform(0.03, 0.25)), seed=100 + i
        )
        yield ra.Record(acc_g=acc, dt=0.01, station=f"S{i:02d}", component="H", source=f"synthetic-{i}")


@pytest.mark.slow
def test_the_interval_covers_the_true_error_at_its_rate():
    """24 synthetic records, a 20 x 20 fast map each (400 cells, 100 checked): the 95 %
    interval holds the fast map's true error (against its own exact map) on at least 21 of
    24 (a coverage below 0.95 that often has a chance under 3 %)."""
    hb, ip = np.linspace(2, 12, 20), np.linspace(0.1, 1.0, 20)
    covered, total, wrong = 0, 0, []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for rec in _records(24):
            report = assess.evaluate(
                [rec], fast=True, h_over_b=hb, inv_p_s=ip, outputs=["surrogate-map"], stamp=False
            )
            m = report["components"][0]["map"]
            if m is None:  # nothing lifts: no map, nothing to check
                continue
            check = m["errors"]["spot_check"]
            said = np.asarray(m["surrogate_probability"]) > 0.5
            truth = np.asarray(maps.exact_map(rec, hb, ip, cache=False)["overturned"], bool)
            true_error = float(np.mean(said != truth))
            wrong.append(true_error)
            total += 1
            covered += check["error"]["low"] <= true_error <= check["error"]["high"]
    assert total >= 20
    assert covered >= total - 3, (covered, total)
    assert max(wrong) > 0.05  # the fast maps are wrong enough for the check to matter


def test_a_spot_check_finds_a_wrong_map():
    """A map that says every cell survives, on a record that overturns some: the check's
    estimate is all missed overturns, within the interval of the truth."""
    rec = ra.read_record(EXAMPLE, component="E")[0]
    hb, ip = np.linspace(2, 12, 30), np.linspace(0.1, 1.0, 30)
    blocks = maps.grid_blocks(hb, ip)
    truth = np.asarray(maps.exact_map(rec, hb, ip, cache=False)["overturned"], bool).ravel()
    check = spot_check(rec, blocks, np.zeros(truth.size, bool))
    assert check["false_alarm"]["count"] == 0
    assert check["missed"]["low"] <= truth.mean() <= check["missed"]["high"]


@pytest.mark.filterwarnings("ignore::rockassess.io.records.DroppedComponentWarning")
def test_evaluate_fast_reports_its_spot_check_everywhere(tmp_path, capsys):
    out = tmp_path / "r"
    with pytest.raises(SystemExit) as exit_info:
        main(
            [
                "evaluate",
                str(EXAMPLE),
                "--fast",
                "--grid-size",
                "30",
                "--no-plots",
                "--out",
                str(out),
                "--fail-on",
                "fast-error:0.0",
            ]
        )
    said = capsys.readouterr()
    data = json.loads((out / "report.json").read_text())
    checks = [c["map"]["errors"]["spot_check"] for c in data["components"]]
    assert all(c["cells"] == 100 and c["of_cells"] == 900 for c in checks)
    worst = max(c["error"]["estimate"] for c in checks)
    assert data["summary"]["max_fast_error"] == worst
    assert exit_info.value.code == (1 if worst > 0 else 0)
    text = " ".join((said.out + said.err).split())  # the terminal wraps long lines
    assert "spot check of 100 exact cells" in text
    assert "spot check of 100 exact cells" in (out / "report.md").read_text().lower()
    import jsonschema

    jsonschema.validate(data, schema("report"))


@pytest.mark.filterwarnings("ignore::rockassess.io.records.DroppedComponentWarning")
def test_an_exact_map_has_no_spot_check(tmp_path):
    report = assess.evaluate(
        ra.read_motion(EXAMPLE), h_over_b=np.linspace(2, 12, 6), inv_p_s=np.linspace(0.1, 1, 6), stamp=False
    )
    assert all("spot_check" not in (c["map"]["errors"] or {}) for c in report["components"])


# -- the refinement: the least sure cells and the surrogate's mistakes settled exactly --------


def test_refinement_settles_the_least_sure_cells_and_follows_the_mistakes():
    from rockassess.assess.refine import refine
    from rockassess.dynamics import maps

    rec = ra.read_record(EXAMPLE, component="E")[0]
    hb, ip = np.linspace(2, 12, 20), np.linspace(0.1, 1.0, 20)
    blocks = maps.grid_blocks(hb, ip)
    exact = np.asarray(maps.exact_map(rec, hb, ip)["overturned"], bool)
    # a surrogate whose boundary sits two rows too low (it says overturn too early), unsure there
    truth_rows = np.argmax(exact, axis=0)
    rows = np.arange(len(hb))[:, None]
    prob = np.where(rows >= truth_rows[None, :] - 2, 0.9, 0.1)
    prob[np.abs(rows - (truth_rows[None, :] - 2)) <= 0] = 0.55
    said = prob > 0.5
    done = refine(rec, blocks, prob, budget=120)
    settled, delivered = done.settled, done.overturned
    assert done.cells == settled.sum() <= 120 and done.rounds >= 2  # the front was followed
    np.testing.assert_array_equal(delivered[settled], exact[settled])  # settled cells are exact
    np.testing.assert_array_equal(delivered[~settled], said[~settled])  # the others as the surrogate said
    assert done.changed == int(np.sum(said[settled] != exact[settled]))
    assert np.mean(delivered != exact) < np.mean(said != exact)
    nothing = refine(rec, blocks, np.where(exact, 0.99, 0.01), budget=120)  # a surrogate sure and right
    assert nothing.changed == 0 and nothing.cells == 40  # its first third, then it stops


def test_the_spot_check_counts_settled_cells_as_exact_without_simulating_them(monkeypatch):
    from rockassess.assess import spotcheck
    from rockassess.dynamics import maps

    rec = ra.read_record(EXAMPLE, component="E")[0]
    hb, ip = np.linspace(2, 12, 10), np.linspace(0.1, 1.0, 10)
    blocks = maps.grid_blocks(hb, ip)
    exact = np.asarray(maps.exact_map(rec, hb, ip)["overturned"], bool).ravel()
    ran = []
    real = spotcheck.simulate
    monkeypatch.setattr(spotcheck, "simulate", lambda b, *a, **k: ran.append(len(b)) or real(b, *a, **k))
    check = spotcheck.spot_check(rec, blocks, exact, cells=100, settled=np.ones(100, bool))
    assert ran == [] and check["settled_in_sample"] == 100 and check["error"]["count"] == 0
    half = np.arange(100) < 50
    check = spotcheck.spot_check(rec, blocks, exact, cells=100, settled=half)
    assert ran == [50] and check["error"]["count"] == 0
