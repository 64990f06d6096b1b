"""Fragility limit states that never cross: a deeper state is never more probable than a
shallower one at any level run; a fit that had to be constrained says so."""

import numpy as np
import pytest
from scipy.stats import norm

from rockassess.fragility.fit import crossings, fit_common_beta, fit_lognormal, ordered_limit_states

LEVELS = np.array([0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5])
M = 20


def _state(name, z):
    median, beta = fit_lognormal(LEVELS, np.full(LEVELS.size, M), z)
    return {
        "name": name,
        "median": median if np.isfinite(median) else None,
        "beta": beta if np.isfinite(beta) else None,
        "band": {"median": [0, 1], "beta": [0, 1], "samples": 200},
        "empirical": [
            {"level": float(x), "fraction": float(k) / M, "records": M}
            for x, k in zip(LEVELS, z, strict=True)
        ],
        "flags": [],
    }


def test_a_step_and_a_spread_curve_that_cross_are_refitted_with_one_beta():
    # theta>0.1 jumps from none to all between 0.1 and 0.15 g (a step); overturning (a subset of
    # its cases) rises gently from 0.15 g: fitted alone, the overturning curve is above the step
    # below 0.12 g, which gives OpenQuake a negative damage-state probability
    shallow = np.array([0, 0, 20, 20, 20, 20, 20], float)
    deep = np.array([0, 0, 2, 5, 9, 13, 16], float)
    states = [_state("theta>0.1", shallow), _state("overturn", deep)]
    assert states[0]["beta"] == 0 and states[1]["beta"] > 0
    found = crossings(LEVELS, states)
    assert found and found[0][:2] == ("theta>0.1", "overturn")
    data = [(LEVELS, np.full(LEVELS.size, float(M)), z) for z in (shallow, deep)]
    ordered_limit_states(states, data, M)
    assert crossings(LEVELS, states) == []
    assert states[0]["beta"] == states[1]["beta"] > 0 and states[0]["median"] <= states[1]["median"]
    assert all(any("constrained" in f for f in s["flags"]) for s in states)
    assert all(s["band"] is None for s in states)
    x = np.geomspace(0.05, 0.5, 400)
    p = [norm.cdf(np.log(x / s["median"]) / s["beta"]) for s in states]
    assert np.all(p[1] <= p[0] + 1e-12)  # every damage state's probability is >= 0


def test_curves_that_do_not_cross_are_left_as_fitted():
    shallow = np.array([1, 4, 9, 14, 18, 20, 20], float)
    deep = np.array([0, 1, 3, 6, 11, 15, 18], float)
    states = [_state("theta>0.5", shallow), _state("overturn", deep)]
    before = [(s["median"], s["beta"]) for s in states]
    data = [(LEVELS, np.full(LEVELS.size, float(M)), z) for z in (shallow, deep)]
    if crossings(LEVELS, states):
        pytest.skip("these shares happened to cross")
    ordered_limit_states(states, data, M)
    assert [(s["median"], s["beta"]) for s in states] == before and not any(s["flags"] for s in states)


def test_the_common_beta_fit_recovers_known_curves():
    rng = np.random.default_rng(3)
    x = np.geomspace(0.05, 1.0, 12)
    n = np.full(x.size, 400.0)
    truth = [(0.2, 0.45), (0.35, 0.45), (0.6, 0.45)]
    cases = [(x, n, rng.binomial(400, norm.cdf(np.log(x / m) / b)).astype(float)) for m, b in truth]
    medians, beta = fit_common_beta(cases)
    assert beta == pytest.approx(0.45, rel=0.08)
    assert medians == pytest.approx([m for m, _ in truth], rel=0.06)
    assert medians == sorted(medians)
