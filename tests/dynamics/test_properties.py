"""Laws the solvers must obey: mirror symmetry, similarity, energy, agreement, convergence."""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, example, given, settings
from hypothesis import strategies as st

import rockassess as ra

PULSES = ["sine", "cosine", "ricker", "tricker", "rect"]
fast = settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])

theta_c_st = st.floats(0.03, 0.6)
ratio_st = st.floats(0.5, 8.0)
amp_st = st.floats(1.01, 8.0)
r_st = st.floats(0.0, 1.0)


def _pulse(name, theta_c, p, ratio, amp, polarity=1):
    return ra.pulse(
        name, amplitude=amp * math.tan(theta_c), frequency=ratio * p / (2 * math.pi), polarity=polarity
    )


@fast
@given(st.sampled_from(PULSES), theta_c_st, ratio_st, amp_st, r_st)
def test_mirror_symmetry(name, theta_c, ratio, amp, r):
    blk = ra.Blocks([theta_c], [2.0], [r])
    t = np.linspace(0.0, 6.0, 25)
    up = ra.simulate(blk, _pulse(name, theta_c, 2.0, ratio, amp, +1), t_eval=t)
    down = ra.simulate(blk, _pulse(name, theta_c, 2.0, ratio, amp, -1), t_eval=t)
    assert up.overturned[0] == down.overturned[0]
    assert up.impacts[0] == down.impacts[0]
    assert up.theta_max_ratio[0] == pytest.approx(down.theta_max_ratio[0], rel=1e-12, abs=1e-15)
    np.testing.assert_allclose(up.theta, -down.theta, rtol=0, atol=1e-12)


@fast
@given(
    st.sampled_from(PULSES),
    theta_c_st,
    ratio_st,
    amp_st,
    st.floats(0.5, 0.95),
    st.floats(0.3, 20.0),
    st.floats(0.3, 20.0),
)
def test_similarity(name, theta_c, ratio, amp, r, p1, p2):
    """Same theta_c, r, w/p and a/(g tan theta_c): same response, whatever the block's size."""
    res = [
        ra.simulate(ra.Blocks([theta_c], [p], [r]), _pulse(name, theta_c, p, ratio, amp)) for p in (p1, p2)
    ]
    assert res[0].overturned[0] == res[1].overturned[0]
    # Relative 1e-6; excursions of ~1e-3 theta_c just above uplift chatter through many
    # re-uplifts, where rounding moves theta_max by up to ~3e-5 theta_c: bounded at 1e-4.
    assert res[0].theta_max_ratio[0] == pytest.approx(res[1].theta_max_ratio[0], rel=1e-6, abs=1e-4)


@pytest.mark.parametrize("p", [1.0, 17.960321391088215])
def test_default_settings_resolve_the_chatter_case_found_by_similarity(p):
    """Hypothesis found a chatter phase that drifted at atol 1e-12 (theta_max 1.09601 at p = 18);
    the default atol 1e-14 matches solve_ivp DOP853 at rtol 1e-12 (1.0961174) at both sizes."""
    tc, r = 0.359375, 0.75
    res = ra.simulate(ra.Blocks([tc], [p], [r]), _pulse("ricker", tc, p, 2.0, 2.3125))
    assert res.theta_max_ratio[0] == pytest.approx(1.0961173777, rel=1e-8)


@fast
@given(st.sampled_from(PULSES), st.floats(0.05, 0.5), st.floats(0.5, 4.0), st.floats(1.01, 3.0), r_st)
def test_no_energy_gain_in_free_rocking(name, theta_c, ratio, amp, r):
    p = 2.0
    pul = _pulse(name, theta_c, p, ratio, amp)
    t = np.linspace(pul.t_end_s, pul.t_end_s + 20.0, 2001)
    res = ra.simulate(ra.Blocks([theta_c], [p], [r]), pul, t_eval=t)
    assume(not res.overturned[0])
    th, om = res.theta[0], res.omega[0]
    # per unit I_o; the potential at theta = 0 is p^2 cos(theta_c)
    energy = 0.5 * om**2 + p**2 * np.cos(theta_c - np.abs(th))
    assert np.all(np.isfinite(energy))
    assert np.all(np.diff(energy) <= 1e-7 * p**2)
    # (a survivor may hold more than p^2 while it moves inward: it loses it at the next impact)


@fast
@given(
    st.sampled_from(["sine", "cosine", "ricker"]),
    st.floats(0.02, 0.1),
    st.floats(1.0, 6.0),
    st.floats(1.05, 6.0),
)
def test_exact_and_linear_agree_for_slender_blocks(name, theta_c, ratio, amp):
    p = 2.0
    f = ratio * p / (2 * math.pi)
    blk = ra.Blocks([theta_c], [p], [0.8])
    ex = ra.simulate(blk, ra.pulse(name, amp * math.tan(theta_c), f))
    li = ra.simulate(blk, ra.pulse(name, amp * theta_c, f), "linear")
    # near band edges the verdicts may differ by the linearisation error in amplitude
    assume(not (ex.overturned[0] or li.overturned[0]))
    assert ex.theta_max_ratio[0] == pytest.approx(
        li.theta_max_ratio[0], rel=_linearisation_bound(name, theta_c, f, amp, li)
    )


def _linearisation_bound(name, theta_c, f, amp, li):
    """Relative theta_max error that linearising Eq. (2) can cause, derived, not tuned.

    With |phi| = |theta_c sgn(theta) - theta| <= phi_m = theta_c max(1, theta_max/theta_c - 1),
    each linearised term errs by a relative eps <= 2/3 phi_m^2 + theta_c^2/3 (cos phi = 1:
    phi^2/2; sin phi = phi: phi^2/6; the amplitude a/tan(theta_c) against a/theta_c: theta_c^2/3).
    A relative change of the forcing acts on theta_max through the amplitude and, for the
    restoring term, through the frequency ratio w/p: the bound is eps times the response's
    sensitivities S_A + S_W to both, measured on the linear model by central differences.
    """
    blk = ra.Blocks([theta_c], [2.0], [0.8])
    phi_m = theta_c * max(1.0, li.theta_max_ratio[0] - 1.0)
    eps = 2 / 3 * phi_m**2 + theta_c**2 / 3
    h = theta_c**2

    def ln_theta(a_scale, f_scale):
        res = ra.simulate(blk, ra.pulse(name, amp * theta_c * a_scale, f * f_scale), "linear")
        assume(not res.overturned[0])  # at a band edge the sensitivity is unbounded
        return math.log(res.theta_max_ratio[0])

    s_a = abs(ln_theta(1 + h, 1) - ln_theta(1 - h, 1)) / (2 * h)
    s_w = abs(ln_theta(1, 1 + h) - ln_theta(1, 1 - h)) / (2 * h)
    return eps * (s_a + s_w) + 1e-9


def test_slender_minimum_amplitudes_agree_between_models():
    spec_e = ra.overturning_spectrum("sine", 0.05, [1.0, 2.0, 4.0], r=0.8, a_max=8)
    spec_l = ra.overturning_spectrum("sine", 0.05, [1.0, 2.0, 4.0], r=0.8, solver="linear", a_max=8)
    np.testing.assert_allclose(spec_e.min_amplification, spec_l.min_amplification, rtol=5e-3)


def test_pulse_forcing_converges_at_the_order_of_its_polynomials():
    blk = ra.Blocks([0.2], [2.0], [0.8])
    pul = ra.pulse("ricker", 0.3, 0.8)
    ref = ra.simulate(blk, pul, rtol=1e-13, atol=1e-15, nodes_per_period=64).theta_max_ratio[0]

    def errors(degree, nodes):
        return np.array(
            [
                abs(
                    ra.simulate(
                        blk, pul, rtol=1e-13, atol=1e-15, nodes_per_period=n, degree=degree
                    ).theta_max_ratio[0]
                    - ref
                )
                for n in nodes
            ]
        )

    hermite = errors(3, (16, 32, 64, 128))  # cubic Hermite: error ~ h^4
    assert np.all(np.log2(hermite[:-1] / hermite[1:]) > 3.7), hermite
    quintic = errors(5, (8, 16, 32))  # degree-5 Chebyshev: error ~ h^6
    assert np.all(np.log2(quintic[:-1] / quintic[1:]) > 4.8), quintic
    default = ra.simulate(blk, pul).theta_max_ratio[0]  # 16 nodes/period at degree 9
    assert abs(default - ref) < 1e-10


def test_exact_converges_as_rtol_tightens():
    t = np.arange(0, 6.01, 1.0)  # coarse samples: the tolerance, not the nodes, sets the steps
    forcing = ra.Forcing.linear(0.0, 1.0, 0.36 * np.sin(2 * np.pi * 0.15 * t))
    blk = ra.Blocks([0.3], [3.0], [0.95])
    ref = ra.simulate(blk, forcing, rtol=1e-13, atol=1e-15, t_eval=[2.0]).theta[0, 0]
    rtols = np.array([1e-5, 1e-6, 1e-7, 1e-8, 1e-9])
    errs = np.array(
        [abs(ra.simulate(blk, forcing, rtol=rt, atol=rt, t_eval=[2.0]).theta[0, 0] - ref) for rt in rtols]
    )
    assert np.all(np.diff(errs) < 0), errs
    slope = np.polyfit(np.log10(rtols), np.log10(errs), 1)[0]
    assert slope > 0.6, slope  # error falls at least ~0.6 decades per decade of rtol


def test_dop853_step_matches_scipy():
    """One kernel step equals scipy's DOP853 step (same tableau, same stages) on Eq. (2)."""
    from rockassess_plugins.solvers import _exact_kernel as k
    from scipy.integrate._ivp.dop853_coefficients import N_STAGES, A, B, C
    from scipy.integrate._ivp.rk import rk_step

    pul = ra.pulse("sine", 0.4, 1.3)
    forcing = pul.forcing(16, 9)
    tc, p, side, scale, seg = 0.25, 2.0, 1.0, 1.0, 3
    tk = forcing.t[seg]

    def rhs(t, y):
        a = float(forcing(t))
        return np.array([y[1], float(k._f(y[0], a, side, tc, p * p))])

    y0, s, h = np.array([0.04, -0.3]), 0.01, 0.03
    f0 = rhs(tk + s, y0)
    y_scipy, f_scipy = rk_step(
        rhs, tk + s, y0, f0, h, A[:N_STAGES, :N_STAGES], B, C[:N_STAGES], np.empty((N_STAGES + 1, 2))
    )
    phi = side * tc - y0[0]
    th, om, fn = k._step(
        s,
        y0[0],
        y0[1],
        f0[1],
        h,
        side,
        tc,
        p * p,
        forcing.c,
        k.NO_VERTICAL,
        seg,
        scale,
        np.sin(phi),
        np.cos(phi),
    )[:3]
    np.testing.assert_allclose([th, om, fn], [*y_scipy, f_scipy[1]], rtol=1e-13, atol=1e-16)


def test_deterministic_run_to_run():
    blk = ra.Blocks.from_alpha_p(np.linspace(0.1, 0.4, 20), np.linspace(1, 5, 20), 0.8)
    pul = ra.pulse("ricker", 0.4, 1.0)
    a, b = ra.simulate(blk, pul), ra.simulate(blk, pul)
    assert np.array_equal(a.theta_max_ratio, b.theta_max_ratio)
    assert np.array_equal(a.overturned, b.overturned)


@fast
@given(
    st.sampled_from(PULSES),
    theta_c_st,
    ratio_st,
    st.floats(1.01, 3.0),
    st.floats(0.5, 0.95),
    st.sampled_from([1e-6, 1e-10]),
)
def test_theta_max_is_the_largest_excursion_of_the_time_history(name, theta_c, ratio, amp, r, rtol):
    """Turning points found inside (even large) steps: theta_max is the top of the dense trace."""
    blk = ra.Blocks([theta_c], [2.0], [r])
    pul = _pulse(name, theta_c, 2.0, ratio, amp)
    t = np.linspace(0.0, pul.t_end_s + 15.0, 40001)  # the free rocking after the pulse too
    res = ra.simulate(blk, pul, rtol=rtol, t_eval=t)
    assume(not res.overturned[0])
    trace = np.max(np.abs(res.theta[0])) / theta_c
    # the dense output is quintic Hermite within steps, the grid 40001 points: bounded misses
    assert res.theta_max_ratio[0] >= trace - 1e-7
    assert res.theta_max_ratio[0] <= trace + 2e-5 * max(1.0, trace)
    strict = ra.simulate(blk, pul, rtol=1e-13, atol=1e-15).theta_max_ratio[0]
    assert res.theta_max_ratio[0] == pytest.approx(strict, rel=50 * rtol, abs=1e-9)


@settings(max_examples=300, deadline=None)
@given(st.integers(1, 11), st.integers(0, 2**32 - 1), st.floats(0.1, 0.99), st.floats(0.0, 0.99))
def test_uplift_search_finds_the_first_exceedance_of_any_polynomial(degree, seed, level, start):
    """find_uplift against a dense scan: segments of degree 1-11, jumps between them."""
    from rockassess_plugins.solvers._common_kernel import find_uplift

    rng = np.random.default_rng(seed)
    t = np.cumsum(np.r_[0.0, rng.uniform(0.05, 0.3, 3)])
    c = rng.normal(size=(3, degree + 1)) * rng.uniform(0.5, 5.0) ** np.arange(degree + 1)
    forcing = ra.Forcing(t, c)
    grid = np.linspace(t[0], t[-1], 200001)
    thr = level * np.abs(forcing(grid)).max()
    t0 = t[0] + start * (t[1] - t[0])
    k, t_up = find_uplift(forcing.t, forcing.c, forcing.peak, forcing.bound, 0, t0, 1.0, thr)
    later = grid[grid >= t0]
    over = np.abs(forcing(later)) > thr
    if not over.any():
        assert k < 0
        return
    assert k >= 0
    assert abs(t_up - later[np.argmax(over)]) <= 2.0 * (grid[1] - grid[0])
    at_node_or_start = np.min(np.abs(t - t_up)) < 1e-12 or t_up == t0
    assert at_node_or_start or abs(abs(float(forcing(t_up))) - thr) <= 1e-9 * thr


def test_a_step_hiding_two_turning_points_is_cut_between_them():
    """side*omega positive at both ends of a step but negative inside: cut at the dip."""
    from rockassess_plugins.solvers._exact_kernel import _hidden_turn

    # cubic Hermite of g: 1 - 10 x + 10 x^2, minimum -1.5 at x = 0.5
    assert _hidden_turn(1.0, -10.0, 1.0, 10.0, 1.0) == pytest.approx(0.5)
    assert _hidden_turn(1.0, -1.0, 1.0, 1.0, 1.0) == -1.0  # a shallow dip stays positive
    assert _hidden_turn(1.0, -3.0, -1.0, -1.0, 1.0) == -1.0  # one crossing: the ends show it


@settings(max_examples=150, deadline=None)
@given(
    st.floats(0.02, 0.7),
    st.floats(0.3, 20.0),
    st.floats(0.0, 1.0),
    st.floats(0.0, 1.55),
    st.floats(-3.0, 3.0),
)
@example(theta_c=0.5, p=1.0, r=0.0, u=1.0, v_scale=0.0)  # starts at a turning point
@example(theta_c=0.03125, p=1.0, r=0.0, u=0.0, v_scale=1.0)  # 2e-8 p^2 above the top's energy
def test_closed_form_fall_time_matches_integration(theta_c, p, r, u, v_scale):
    """After the shaking, the time to fall (Carlson's R_F) equals the integrated free rocking."""
    from rockassess_plugins.solvers import _exact_kernel as k

    v = v_scale * p * theta_c
    overturns, extra, _ = k.free_verdict(u, v, theta_c, p * p, r)
    t_fall = k.fall_time(u, v, theta_c, p, r, extra) if overturns else -1.0
    assume(t_fall >= 0)
    none = np.empty(0)
    fell, impacts, _u, t_ov, _steps, _j = k._free_phase(
        theta_c,
        p,
        r,
        math.sqrt(r),
        0.0,
        u,
        v,
        1.0,
        1e-13,
        1e-15,
        1e-8 * p * theta_c,
        10**7,
        math.inf,
        none,
        none,
        none,
        0,
    )
    assert fell and impacts == extra
    assert t_fall == pytest.approx(t_ov, rel=1e-10)


def test_carlson_rf_gives_the_incomplete_elliptic_integral():
    from rockassess_plugins.solvers._exact_kernel import carlson_rf
    from scipy.special import ellipkinc

    for phi, m in [(0.3, -40.0), (1.2, 0.5), (-0.7, -0.01), (1.5, 0.99)]:
        f = math.sin(phi) * carlson_rf(math.cos(phi) ** 2, 1 - m * math.sin(phi) ** 2, 1.0)
        assert f == pytest.approx(ellipkinc(phi, m), rel=1e-14)
