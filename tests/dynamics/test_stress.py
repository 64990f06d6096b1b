"""Numerical stress: extreme blocks, restitution, amplitudes, steps and record lengths.

Nothing may return NaN, hang (each case is bounded) or silently fail.
"""

import math

import numpy as np
import pytest

import rockassess as ra


def _ok(res):
    assert np.all(res.success), res.message
    assert np.all(np.isfinite(res.theta_max_ratio))
    assert np.all((res.theta_max_ratio >= 0) & (res.theta_max_ratio <= math.pi / 2 / 0.0099))


@pytest.mark.parametrize("solver", ["exact", "linear"])
def test_extreme_geometry_restitution_and_amplitude(solver):
    tc = np.array([0.01, 0.05, 0.3, 0.7])
    p = np.array([0.3, 2.0, 20.0])
    r = np.array([0.0, 0.5, 1.0])
    amp = np.array([0.02, 1.0, 50.0])
    T, P, R, A = (x.ravel() for x in np.meshgrid(tc, p, r, amp, indexing="ij"))
    for name in ("sine", "cosine", "ricker", "tricker", "rect"):
        res = ra.simulate(
            ra.Blocks(T, P, R), ra.pulse(name, 1.0, 1.0), solver, amplitude_scale=A, max_steps=2_000_000
        )
        _ok(res)
        assert not np.any(res.overturned[A * 1.0 <= np.tan(T) * 0.999])  # below uplift: no motion


def test_chattering_to_rest_then_fresh_uplift():
    # a low restitution block shaken just above uplift chatters, rests, and lifts again later
    t = np.arange(0, 20, 0.01)
    acc = 0.26 * np.sin(2 * np.pi * 2.0 * t) * (t < 5) + 0.4 * np.sin(2 * np.pi * 0.5 * t) * (t > 12)
    res = ra.simulate(
        ra.Blocks([math.atan(0.25)], [2.5], [0.3]),
        ra.Forcing.linear(0, 0.01, acc),
        t_eval=np.linspace(0, 20, 2001),
    )
    _ok(res)
    theta = res.theta[0]
    resting = np.abs(theta[(np.linspace(0, 20, 2001) > 8) & (np.linspace(0, 20, 2001) < 12)])
    assert np.all(resting == 0.0)  # at rest in the quiet interval
    assert res.impacts[0] > 10


def test_block_that_just_reaches_theta_c_and_balances_does_not_hang():
    # free verdict exactly at the top: E = p^2 at |theta| = theta_c with no velocity
    from rockassess_plugins.solvers._exact_kernel import free_verdict

    tc, p2 = 0.2, 4.0
    ov, extra, umax = free_verdict(tc, 0.0, tc, p2, 0.8)
    assert isinstance(ov, bool) and umax == pytest.approx(tc)


@pytest.mark.parametrize("dt", [1e-4, 0.005, 0.05])
def test_time_steps_of_records(dt):
    t = np.arange(0, 10, dt)
    acc = 0.3 * np.sin(2 * np.pi * 0.8 * t)
    f = ra.Forcing.linear(0, dt, acc)
    blocks = ra.Blocks.from_alpha_p(np.linspace(0.1, 0.4, 8), np.linspace(1, 5, 8))
    _ok(ra.simulate(blocks, f))
    _ok(ra.simulate(blocks, f, "linear"))


def test_one_hour_record_at_200_hz_is_bounded():
    rng = np.random.default_rng(1)
    n = 3600 * 200
    acc = 0.05 * rng.standard_normal(n)
    acc[200_000:200_400] += 0.4 * np.sin(np.linspace(0, 2 * np.pi, 400))
    f = ra.Forcing.linear(0, 1 / 200, acc)
    res = ra.simulate(ra.Blocks.from_alpha_p([0.1, 0.2, 0.3], [2.0, 2.0, 2.0]), f)
    _ok(res)
    assert res.t_uplift[2] >= 0.0


def test_max_steps_bound_is_reported_as_failure_not_a_hang():
    res = ra.simulate(ra.Blocks([0.2], [2.0], [1.0]), ra.pulse("sine", 1.0, 0.5), max_steps=10)
    assert not res.success[0] and "maximum number of steps" in res.message


def test_results_are_deterministic_run_to_run():
    """The parallel batch gives bit-identical answers on repeated runs (no races, no order effects)."""
    rng = np.random.default_rng(7)
    tc = rng.uniform(0.02, 0.6, 400)
    blocks = ra.Blocks(tc, rng.uniform(0.5, 15, 400), rng.uniform(0, 1, 400))
    scale = rng.uniform(0.5, 6, 400) * np.tan(tc)
    for name in ("ricker", "cosine"):
        pulse = ra.pulse(name, 1.0, 1.3)
        a = ra.simulate(blocks, pulse, amplitude_scale=scale)
        b = ra.simulate(blocks, pulse, amplitude_scale=scale)
        assert np.array_equal(a.overturned, b.overturned) and np.array_equal(a.impacts, b.impacts)
        assert np.array_equal(a.theta_max_ratio, b.theta_max_ratio)
        _ok(a)
