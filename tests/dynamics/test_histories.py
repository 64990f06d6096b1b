"""Response histories: ``rockassess simulate RECORD`` samples one block's
theta(t) under a recorded motion; the history holds the solver's own answers (its peak
theta/theta_c is theta_max_ratio within the sampling, its overturning time the solver's) and
runs on in free rocking after the record ends, until the block rests or overturns."""

import csv
import json
from pathlib import Path

import jsonschema
import numpy as np
import pytest

import rockassess as ra
from rockassess.cli import main
from rockassess.dynamics.histories import response_history
from rockassess.report.writers import schema

REPO = Path(__file__).resolve().parents[2]
EXAMPLE = REPO / "records" / "synthetic_ricker.mseed"


@pytest.fixture(scope="module")
def rec():
    return ra.read_record(EXAMPLE, component="E")[0]


@pytest.mark.parametrize("b, h", [(0.09, 0.56), (0.15, 1.5), (0.3, 1.2), (0.5, 0.8)])
def test_the_history_holds_the_solver_s_answers(rec, b, h):
    block = ra.Block(b=b, h=h)
    got = response_history(block, rec)
    res = ra.simulate(block, rec)
    assert bool(got.result.overturned[0]) == bool(res.overturned)
    peak = float(res.theta_max_ratio)
    assert got.peak_ratio == pytest.approx(peak, rel=5e-3, abs=1e-9)  # within the sampling
    assert got.peak_ratio <= peak * (1 + 1e-9)  # samples of the solver's own trajectory
    assert np.all(np.isfinite(got.theta_rad)) and np.all(np.diff(got.t_s) > 0)
    if res.overturned:
        over = [e.t_s for e in got.events if e.kind == "overturn"]
        assert over == [pytest.approx(float(res.t_overturn), abs=1e-12)]
        assert got.ends == "overturned" and got.t_s[-1] == pytest.approx(float(res.t_overturn))
        assert abs(got.theta_rad[-1]) == pytest.approx(np.pi / 2, rel=1e-6)
    else:
        assert got.ends in ("rest", "never lifts") and got.t_s[-1] >= rec.duration_s - 1e-9
    ups = [e.t_s for e in got.events if e.kind == "uplift"]
    assert ups == ([float(res.t_uplift)] if np.isfinite(res.t_uplift) else [])


def test_free_rocking_after_the_record_is_included(rec):
    cut = rec.with_(rec.acc_g[:1050])  # the record ends while the block rocks
    block = ra.Block(b=0.1, h=0.6)
    got = response_history(block, cut)
    after = got.t_s > cut.duration_s
    assert got.ends == "rest" and after.any()
    assert np.max(np.abs(got.theta_rad[after])) > 1e-4  # still rocking when the shaking stopped
    assert np.all(got.ground_g[after] == 0.0)
    rest = [e.t_s for e in got.events if e.kind == "rest"]
    assert rest and rest[0] > cut.duration_s
    assert bool(ra.simulate(block, cut).overturned) is False  # the verdict counts the free rocking


def test_simulate_record_writes_the_history_plot_and_json(tmp_path, capsys):
    out, png = tmp_path / "h.csv", tmp_path / "h.png"
    argv = ["simulate", str(EXAMPLE), "--component", "E", "--width", "0.18", "--height", "1.12"]
    with pytest.raises(SystemExit) as done:
        main([*argv, "--history", str(out), "--plot", str(png), "--json"])
    assert done.value.code == 0
    data = json.loads(capsys.readouterr().out)
    jsonschema.validate(data, schema("simulate"))
    (sim,) = data["components"]
    assert sim["overturned"] and sim["history"]["ends"] == "overturned"
    rows = list(csv.DictReader(out.open()))
    assert len(rows) == sim["history"]["samples"] and png.stat().st_size > 10_000
    ratio = max(abs(float(r["theta_over_theta_c"])) for r in rows)
    assert ratio == pytest.approx(sim["theta_max_ratio"], rel=5e-3)
    assert [r["event"] for r in rows if r["event"] in ("uplift", "overturn")] == ["uplift", "overturn"]
    assert float(rows[-1]["t_s"]) == pytest.approx(sim["t_overturn_s"])


def test_simulate_refuses_what_it_cannot_do(tmp_path, capsys):
    for argv, words in (
        (["simulate", "--b", "0.1", "--h", "0.5"], "give a RECORD file"),
        (
            [
                "simulate",
                "--pulse",
                "sine",
                "--amplitude",
                "0.3",
                "--frequency",
                "1",
                "--b",
                "0.1",
                "--h",
                "0.5",
                "--history",
                str(tmp_path / "x.csv"),
            ],
            "--history and --plot draw a record",
        ),
        (
            ["simulate", str(EXAMPLE), "--b", "0.1", "--h", "0.5", "--history", str(tmp_path / "x.txt")],
            ".csv",
        ),
    ):
        with pytest.raises(SystemExit) as done:
            main(argv)
        assert done.value.code == 2
        assert words in capsys.readouterr().err


def test_evaluate_writes_each_scene_block_s_history_and_draws_the_governing(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    Path("s.toml").write_text(
        'outputs = ["blocks"]\n[[block]]\nname = "tomb"\nwidth = 0.18\nheight = 1.12\n'
        '[[block]]\nname = "plinth"\nwidth = 1.0\nheight = 1.6\n'
    )
    argv = ["evaluate", str(EXAMPLE), "--component", "E", "--scene", "s.toml", "--out", "o"]
    with pytest.raises(SystemExit) as done:
        main([*argv, "--histories"])
    assert done.value.code == 0
    rows = list(csv.DictReader((tmp_path / "o" / "histories.csv").open()))
    assert {r["block"] for r in rows} == {"tomb", "plinth"}
    report = json.loads((tmp_path / "o" / "report.json").read_text())
    tomb = next(b for b in report["components"][0]["blocks"] if b["name"] == "tomb")
    peak = max(abs(float(r["theta_over_theta_c"])) for r in rows if r["block"] == "tomb")
    assert peak == pytest.approx(tomb["theta_max_ratio"], rel=5e-3)
    assert "![history_" in (tmp_path / "o" / "report.md").read_text()
    with pytest.raises(SystemExit) as done:
        main(["evaluate", str(EXAMPLE), "--histories", "--out", "p"])
    assert done.value.code == 2 and "--histories" in capsys.readouterr().err
