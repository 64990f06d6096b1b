"""Fragility over record sets: the MLE, the step of one pulse, similarity in pga-star, executors
that agree, a run that resumes, and the command's files and gate."""

import json
import math
from pathlib import Path

import jsonschema
import numpy as np
import pytest
from scipy.stats import norm

import rockassess as ra
from rockassess.cli import main
from rockassess.fragility import analysis as frag
from rockassess.report import writers as reports

ROOT = Path(__file__).resolve().parents[2]
SCENE = ROOT / "records" / "scene_example.toml"


def test_the_mle_recovers_median_and_beta_and_its_band_covers_them():
    """Binomial outcomes drawn from a known lognormal fragility, 20 seeds: the estimates lie near
    the truth, and the 90 % bootstrap bands hold it about as often as they should."""
    median, beta, m = 0.4, 0.35, 60
    levels = np.geomspace(0.1, 1.6, 14)
    covered_median = covered_beta = 0
    seeds = range(20)
    for seed in seeds:
        rng = np.random.default_rng(seed)
        outcomes = rng.random((m, levels.size)) < norm.cdf(np.log(levels / median) / beta)  # records x levels
        got_median, got_beta = frag.fit_lognormal(levels, np.full(levels.size, m), outcomes.sum(axis=0))
        assert got_median == pytest.approx(median, rel=0.15) and got_beta == pytest.approx(beta, rel=0.4)
        band = frag.bootstrap_band(levels, outcomes, seed=seed)
        covered_median += band["median"][0] <= median <= band["median"][1]
        covered_beta += band["beta"][0] <= beta <= band["beta"][1]
    assert covered_median >= 14 and covered_beta >= 14, (covered_median, covered_beta)


def test_the_mle_agrees_with_a_direct_optimisation():
    from scipy.optimize import minimize

    levels = np.linspace(0.1, 1.0, 10)
    n, z = np.full(10, 7), np.array([0, 0, 1, 2, 4, 5, 6, 7, 7, 7])

    def nll(q):
        p = np.clip(norm.cdf((np.log(levels) - q[0]) / math.exp(q[1])), 1e-12, 1 - 1e-12)
        return -np.sum(z * np.log(p) + (n - z) * np.log(1 - p))

    best = minimize(
        nll, [math.log(0.5), math.log(0.3)], method="Nelder-Mead", options={"xatol": 1e-11, "fatol": 1e-13}
    ).x
    median, beta = frag.fit_lognormal(levels, n, z)
    assert median == pytest.approx(math.exp(best[0]), rel=1e-6)
    assert beta == pytest.approx(math.exp(best[1]), rel=1e-6)


def test_flags_say_where_the_fit_is_poor():
    levels = [0.1, 0.2, 0.3, 0.4]
    assert any("non-monotonic" in f for f in frag.fit_flags(levels, [0.0, 0.8, 0.2, 1.0], 10))
    assert any("only 3 record" in f for f in frag.fit_flags(levels, [0.0, 0.3, 0.6, 1.0], 3))
    assert any("no fit" in f for f in frag.fit_flags(levels, [0.0, 0.0, 0.0, 0.0], 10))


def _pulse_record(name="rect", amplitude=1.0, frequency=0.8, dt=0.002, t0=0.5, source="pulse"):
    """A record of one pulse, starting at t0 and followed by as long a quiet again."""
    pulse = ra.pulse(name, amplitude, frequency, t0=t0)
    t = np.arange(0, 2 * t0 + pulse.duration_s + dt / 2, dt)
    return ra.Record(acc_g=pulse.acceleration(t), dt=dt, component="P", station="PULSE", source=source)


def test_one_idealised_pulse_gives_a_step_at_its_overturning_amplitude():
    rec = _pulse_record()
    block = ra.Block.from_alpha_p(alpha_c=0.15, p=2.0, r=0.8)
    spec = ra.overturning_spectrum("rect", block, [2 * math.pi * 0.8 / 2.0], a_max=20)
    a_min = float(spec.min_amplitude_g[0])
    assert len(spec.bands[0]) == 1 and spec.bands[0][0]["open_upper"]  # one band: overturns above a_min
    levels = a_min * np.geomspace(0.8, 1.25, 12)
    res = frag.analyse(
        [rec],
        ra.Blocks.of([block]),
        ["block"],
        frag.IntensityMeasure.parse("pga"),
        levels,
        thresholds=(),
        executor="serial",
    )
    state = res["blocks"][0]["limit_states"][-1]
    assert state["beta"] == 0.0  # a step
    fractions = [e["fraction"] for e in state["empirical"]]
    assert fractions == [float(lv >= a_min) for lv in levels]
    below, above = max(lv for lv in levels if lv < a_min), min(lv for lv in levels if lv >= a_min)
    assert below < state["median"] < above


def test_pga_star_curves_of_similar_blocks_coincide_under_pulses():
    """Blocks of one slenderness, p and 2p, under the same pulses played at f and 2f: by
    similarity their responses depend on a/(g tan alpha) and w/p alone, so the curves in
    pga-star are one curve."""
    tc = 0.2
    slow = [_pulse_record("ricker", 1.0, f, source=f"r{f}") for f in (0.5, 0.7, 0.9, 1.1)]
    fast = [
        _pulse_record("ricker", 1.0, 2 * f, dt=0.001, t0=0.25, source=f"r{f}") for f in (0.5, 0.7, 0.9, 1.1)
    ]
    levels = np.geomspace(1.2, 6.0, 10)
    im = frag.IntensityMeasure.parse("pga-star")
    a = frag.analyse(
        slow, ra.Blocks([tc], [2.0], [0.8]), ["A"], im, levels, thresholds=(0.5,), executor="serial"
    )
    b = frag.analyse(
        fast, ra.Blocks([tc], [4.0], [0.8]), ["B"], im, levels, thresholds=(0.5,), executor="serial"
    )
    for sa, sb in zip(a["blocks"][0]["limit_states"], b["blocks"][0]["limit_states"], strict=True):
        assert [e["fraction"] for e in sa["empirical"]] == [e["fraction"] for e in sb["empirical"]]
        if sa["median"] is not None:
            assert sa["median"] == pytest.approx(sb["median"], rel=1e-6)


@pytest.fixture(scope="module")
def record_set(shared_dir):
    files = sorted((shared_dir / "records").glob("*.AT2"))[:4]
    return [r for f in files for r in ra.read_record(f)]


@pytest.mark.slow
def test_local_and_dask_give_identical_results(record_set, tmp_path, monkeypatch):
    pytest.importorskip("dask.distributed")
    monkeypatch.setenv("ROCKASSESS_NO_CACHE", "1")
    from rockassess.assess.scenes import load_scene

    scene = load_scene(SCENE)
    blocks, names = ra.Blocks.of([s.block for s in scene.blocks]), [s.name for s in scene.blocks]
    args = (record_set, blocks, names, frag.IntensityMeasure.parse("pgv"), [0.2, 0.4, 0.6, 0.8])
    serial = frag.analyse(*args, executor="serial")
    local = frag.analyse(*args, executor="local", workers=2)
    dask = frag.analyse(*args, executor="dask", workers=2)
    for other in (local, dask):
        assert other["blocks"] == serial["blocks"] and other["points"] == serial["points"]


def test_an_interrupted_run_resumes_without_recomputing(record_set, tmp_path, monkeypatch):
    monkeypatch.setenv("ROCKASSESS_CACHE", str(tmp_path / "cache"))
    blocks = ra.Blocks.of([ra.Block(b=0.1, h=0.5), ra.Block(b=0.2, h=1.0)])
    args = (
        record_set,
        blocks,
        ["tomb", "statue"],
        frag.IntensityMeasure.parse("pga"),
        np.linspace(0.1, 1.2, 12),
    )
    from rockassess.fragility import tasks

    real, calls = tasks.run_task, []

    def dies_after_three(task):
        if len(calls) == 3:
            raise KeyboardInterrupt
        calls.append(1)
        return real(task)

    monkeypatch.setattr(tasks, "run_task", dies_after_three)
    with pytest.raises(KeyboardInterrupt):
        frag.analyse(*args, executor="serial")
    monkeypatch.setattr(tasks, "run_task", real)
    resumed = frag.analyse(*args, executor="serial")
    assert resumed["tasks"]["cached"] == 3 and resumed["tasks"]["computed"] == resumed["tasks"]["tasks"] - 3
    again = frag.analyse(*args, executor="serial")
    assert again["tasks"]["computed"] == 0 and again["blocks"] == resumed["blocks"]


def test_a_failing_record_is_reported_and_the_rest_go_on(record_set):
    silent = ra.Record(acc_g=np.zeros(100), dt=0.01, component="Z0", station="S", source="silent.csv")
    res = frag.analyse(
        [*record_set[:2], silent],
        ra.Blocks.of([ra.Block(b=0.1, h=0.5)]),
        ["tomb"],
        frag.IntensityMeasure.parse("pga"),
        [0.2, 0.4],
        executor="serial",
    )
    assert len(res["records"]) == 2 and res["failed"][0]["record"] == "silent.csv"


def test_the_command_writes_its_files_follows_its_schema_and_gates(shared_dir, tmp_path, capsys):
    files = [str(f) for f in sorted((shared_dir / "records").glob("*.AT2"))[:3]]
    out = tmp_path / "frag"
    with pytest.raises(SystemExit) as exit_info:
        main(
            [
                "fragility",
                *files,
                "--scene",
                str(SCENE),
                "--im",
                "sa:1.0",
                "--levels",
                "0.1:0.9:0.2",
                "--out",
                str(out),
                "--executor",
                "serial",
                "--fail-on",
                "overturn@0.5:0.5",
            ]
        )
    data = json.loads((out / "fragility.json").read_text())
    jsonschema.validate(data, reports.schema("fragility"))
    assert data["im"] == "sa:1" and data["im_unit"] == "g"
    assert {b["name"] for b in data["blocks"]} == {
        "transformer T1",
        "cemetery tomb",
        "museum plinth",
        "slender pier",
    }
    assert [s["name"] for s in data["blocks"][0]["limit_states"]] == [
        "theta>0.1",
        "theta>0.5",
        "theta>1",
        "overturn",
    ]
    assert exit_info.value.code == (1 if data["fail_on"]["met"] else 0)
    junit = (out / "junit.xml").read_text()
    assert junit.count("<failure") == len(data["fail_on"]["tripped_by"])
    assert {"fragility.md", "fragility.html", "fragility_overview.png", "fragility_01.png"} <= {
        p.name for p in out.iterdir()
    }
    with pytest.raises(SystemExit) as exit_info:
        main(
            [
                "fragility",
                *files,
                "--scene",
                str(SCENE),
                "--levels",
                "0.1:0.9:0.2",
                "--out",
                str(out),
                "--fail-on",
                "maybe",
            ]
        )
    assert exit_info.value.code == 2 and "--fail-on must be p(LIMIT)@LEVEL>X" in capsys.readouterr().err


def test_surrogate_fragility_is_checked_against_exact_on_a_subsample(record_set):
    from rockassess.assess.scenes import load_scene

    scene = load_scene(SCENE)
    blocks, names = ra.Blocks.of([s.block for s in scene.blocks]), [s.name for s in scene.blocks]
    res = frag.analyse_surrogate(
        record_set,
        blocks,
        names,
        frag.IntensityMeasure.parse("pga"),
        np.linspace(0.1, 1.0, 10),
        surrogate="rocknet",
        executor="serial",
    )
    assert [s["name"] for s in res["blocks"][0]["limit_states"]] == ["overturn"]
    sub = res["surrogate"]["exact_subsample"]
    assert len(sub["records"]) == math.ceil(0.2 * len(record_set)) and len(sub["comparison"]) == len(names)


@pytest.mark.parametrize(
    "text, needle",
    [("psv", "--im must be one of"), ("sa:50", "period T in [0.01, 20]"), ("pga:1", "takes no parameter")],
)
def test_bad_intensity_measures_are_clear(text, needle):
    with pytest.raises(ra.RockassessError, match=needle.replace("[", r"\[").replace("]", r"\]")):
        frag.IntensityMeasure.parse(text)


def test_outcomes_no_curve_fits_give_no_fit_never_a_made_up_one():
    from rockassess.fragility.fit import fit_lognormal

    # one record overturning at the lowest and highest levels only: the slope ran away to a
    # median of 0 and a beta of 4e15; falling outcomes got the starting guess as a curve
    for hits in ([1, 0, 1], [1, 1, 0], [1, 0, 0], [0, 1, 0]):  # none rises with the IM
        median, beta = fit_lognormal([0.2, 0.4, 0.8], [1, 1, 1], hits)
        assert np.isnan(median) and np.isnan(beta), hits
    median, beta = fit_lognormal([0.2, 0.4, 0.8], [4, 4, 4], [1, 2, 3])  # one that does
    assert median == pytest.approx(0.4, rel=1e-9) and beta == pytest.approx(1.02766, rel=1e-4)
    # shares that a step separates but for one level are no curve either (the slope runs off)
    assert np.isnan(fit_lognormal([0.2, 0.4, 0.8], [4, 4, 4], [0, 2, 4])[0])


def test_flags_name_a_one_record_fall_an_extrapolated_median_and_an_unresolved_beta():
    """1.0 then 0.86 of 7 records is a fall; a median of 1.06 beyond a
    top level of 1.0 and a beta under 0.05, or from fewer than 10 records, are flagged."""
    levels = [0.2, 0.4, 0.6, 0.8, 1.0]
    flags = frag.fit_flags(levels, [0.0, 0.43, 1.0, 0.86, 1.0], 7, median=1.06, beta=0.03)
    text = " | ".join(flags)
    assert "non-monotonic: the share falls from level 0.6 to 0.8" in text
    assert "median 1.06 beyond the levels run (0.2-1)" in text
    assert "beta 0.03 under 0.05" in text and "beta from only 7 records (fewer than 10)" in text
    assert frag.fit_flags(levels, [0.0, 0.2, 0.5, 0.8, 1.0], 20, median=0.5, beta=0.4) == []


def test_figures_and_tables_write_the_im_and_the_limit_states_out():
    from rockassess.report import fragility as fr

    assert fr.im_label({"im": "sa:1", "im_unit": "g"}) == "Sa(1 s, 5 % damped) (g)"
    assert fr.im_label({"im": "pga", "im_unit": "g"}) == "PGA (g)"
    assert fr.state_label("theta>0.1") == "theta_max/theta_c > 0.1"
    assert fr.state_label("overturn") == "overturning"


def test_every_fragility_figure_has_a_caption():
    from rockassess.report import fragility as fr

    names = ["fragility_01.png", "fragility_overview.png", "fragility_map.png"]
    captions = {fr.figure_caption(n) for n in names}
    assert len(captions) == 3 and all(captions)
    data = {  # a whole fragility result (its model holds every required key), without blocks
        "schema_version": 1,
        "tool": {"name": "rockassess", "version": "0"},
        "created": None,
        "inputs": {"records": ["a"], "scene": None, "solver": "exact", "surrogate": None},
        "im": "pga",
        "im_unit": "g",
        "method": "msa",
        "levels": [0.1, 0.2],
        "records": ["a"],
        "failed": [],
        "blocks": [],
        "points": None,
        "tasks": {"tasks": 0, "computed": 0, "cached": 0},
        "map": None,
        "fail_on": None,
    }
    text = fr.markdown(data, names)
    assert text.count("_Figure: ") == 3
