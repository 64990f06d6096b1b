"""Laws the solvers must obey: mirror symmetry, similarity, energy, agreement, convergence."""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import rockassess as ra

PULSES = ["sine", "cosine", "ricker", "tricker", "rect"]
fast = settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])

theta_c_st = st.floats(0.03, 0.6)
ratio_st = st.floats(0.5, 8.0)
amp_st = st.floats(1.01, 8.0)
r_st = st.floats(0.0, 1.0)


def _pulse(name, theta_c, p, ratio, amp, polarity=1):
    return ra.pulse(name, amplitude=amp * math.tan(theta_c), frequency=ratio * p / (2 * math.pi),
                    polarity=polarity)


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
@given(st.sampled_from(PULSES), theta_c_st, ratio_st, amp_st, st.floats(0.5, 0.95),
       st.floats(0.3, 20.0), st.floats(0.3, 20.0))
def test_similarity(name, theta_c, ratio, amp, r, p1, p2):
    """Same theta_c, r, w/p and a/(g tan theta_c): same response, whatever the block's size."""
    res = [ra.simulate(ra.Blocks([theta_c], [p], [r]), _pulse(name, theta_c, p, ratio, amp))
           for p in (p1, p2)]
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
@given(st.sampled_from(PULSES), st.floats(0.05, 0.5), st.floats(0.5, 4.0), st.floats(1.01, 3.0),
       r_st)
def test_no_energy_gain_in_free_rocking(name, theta_c, ratio, amp, r):
    p = 2.0
    pul = _pulse(name, theta_c, p, ratio, amp)
    t = np.linspace(pul.t_end_s, pul.t_end_s + 20.0, 2001)
    res = ra.simulate(ra.Blocks([theta_c], [p], [r]), pul, t_eval=t)
    if res.overturned[0]:
        return
    th, om = res.theta[0], res.omega[0]
    energy = 0.5 * om**2 + p**2 * np.cos(theta_c - np.abs(th))  # per unit I_o, potential at theta=0 is p^2 cos(theta_c)
    assert np.all(np.isfinite(energy))
    assert np.all(np.diff(energy) <= 1e-7 * p**2)
    # (a survivor may hold more than p^2 while it moves inward: it loses it at the next impact)


@fast
@given(st.sampled_from(["sine", "cosine", "ricker"]), st.floats(0.02, 0.1), st.floats(1.0, 6.0),
       st.floats(1.05, 6.0))
def test_exact_and_linear_agree_for_slender_blocks(name, theta_c, ratio, amp):
    p = 2.0
    f = ratio * p / (2 * math.pi)
    blk = ra.Blocks([theta_c], [p], [0.8])
    ex = ra.simulate(blk, ra.pulse(name, amp * math.tan(theta_c), f))
    li = ra.simulate(blk, ra.pulse(name, amp * theta_c, f), "linear")
    if ex.overturned[0] or li.overturned[0]:
        return  # near band edges the verdicts may differ by the linearisation error in amplitude
    # The linearised terms err by |cos(phi) - 1| <= phi^2/2 <= 2 theta_c^2 (|phi| <= 2 theta_c);
    # measured: at most 1.84 theta_c^2 in theta_max over 600 random cases and hypothesis's search,
    # the largest for excursions near theta_c (theta_max ~ 0.9 theta_c).
    assert ex.theta_max_ratio[0] == pytest.approx(li.theta_max_ratio[0], rel=3 * theta_c**2)


def test_slender_minimum_amplitudes_agree_between_models():
    spec_e = ra.overturning_spectrum("sine", 0.05, [1.0, 2.0, 4.0], r=0.8, a_max=8)
    spec_l = ra.overturning_spectrum("sine", 0.05, [1.0, 2.0, 4.0], r=0.8, solver="linear", a_max=8)
    np.testing.assert_allclose(spec_e.min_amplification, spec_l.min_amplification, rtol=5e-3)


def test_pulse_accuracy_converges_at_fourth_order_in_node_density():
    blk = ra.Blocks([0.2], [2.0], [0.8])
    pul = ra.pulse("ricker", 0.3, 0.8)
    ref = ra.simulate(blk, pul, rtol=1e-13, atol=1e-15, nodes_per_period=4096).theta_max_ratio[0]
    errs = [abs(ra.simulate(blk, pul, rtol=1e-13, atol=1e-15, nodes_per_period=n)
                .theta_max_ratio[0] - ref) for n in (16, 32, 64, 128)]
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(orders > 3.7), orders
    default = ra.simulate(blk, pul).theta_max_ratio[0]
    assert abs(default - ref) < 1e-6  # the default is accurate to better than 1e-6


def test_exact_converges_as_rtol_tightens():
    t = np.arange(0, 6, 0.1)
    forcing = ra.Forcing.linear(0.0, 0.1, 0.36 * np.sin(2 * np.pi * 0.4 * t))
    blk = ra.Blocks([0.3], [3.0], [0.95])
    ref = ra.simulate(blk, forcing, rtol=1e-13, atol=1e-15, t_eval=[2.0]).theta[0, 0]
    rtols = np.array([1e-6, 1e-7, 1e-8])
    errs = np.array([abs(ra.simulate(blk, forcing, rtol=rt, atol=rt, t_eval=[2.0]).theta[0, 0] - ref)
                     for rt in rtols])
    assert np.all(np.diff(errs) < 0)
    slope = np.polyfit(np.log10(rtols), np.log10(errs), 1)[0]
    assert slope > 0.6, slope  # error falls at least ~0.6 decades per decade of rtol


def test_dp5_tableau_matches_scipy():
    from scipy.integrate._ivp.rk import RK45

    from rockassess_plugins.solvers import _exact_kernel as k
    assert np.allclose(RK45.C[1:5], [k.C2, k.C3, k.C4, k.C5])
    assert np.allclose(RK45.A[5, :5], [k.A61, k.A62, k.A63, k.A64, k.A65])
    assert np.allclose(RK45.B, [k.B1, 0, k.B3, k.B4, k.B5, k.B6])
    # scipy stores b* - b; the kernel uses b - b* (the sign is irrelevant in the error norm)
    assert np.allclose(-RK45.E, [k.E1, 0, k.E3, k.E4, k.E5, k.E6, k.E7])


def test_deterministic_run_to_run():
    blk = ra.Blocks.from_alpha_p(np.linspace(0.1, 0.4, 20), np.linspace(1, 5, 20), 0.8)
    pul = ra.pulse("ricker", 0.4, 1.0)
    a, b = ra.simulate(blk, pul), ra.simulate(blk, pul)
    assert np.array_equal(a.theta_max_ratio, b.theta_max_ratio)
    assert np.array_equal(a.overturned, b.overturned)
