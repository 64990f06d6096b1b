"""Every row of shared/reference/verification.md, for the model it names.

Conventions there: alpha = theta_c; e = sqrt(r); Housner e = 1 - 1.5 sin^2 alpha; g = 9.81.
Amplifications of the exact (nonlinear) solver are in g tan(theta_c), of the linear and
closed-form solvers in g theta_c (their uplift accelerations).
"""

import math

import numpy as np
import pytest
from rockassess_plugins.solvers.closed_form import (
    cosine_no_impact_amplification,
    half_sine_no_impact_amplification,
    kirkpatrick_amplification,
    sine_no_impact_amplification,
)

import rockassess as ra


def block_theta_R(theta_c, R, r):
    return ra.Block(b=R * math.sin(theta_c), h=R * math.cos(theta_c), r=r)


def min_amp(pulse, block, omega, **kw):
    spec = ra.overturning_spectrum(pulse, block, [omega / block.p], **kw)
    return spec


@pytest.mark.parametrize("solver", ["exact", "linear"])
def test_V1_one_sine_short_period_needs_about_four_times_alpha(solver):
    blk = block_theta_R(0.05, 0.5, 0.8)
    spec = min_amp("sine", blk, 2 * math.pi / 0.3, solver=solver, a_max=8)
    assert spec.omega_ratio[0] == pytest.approx(5.45, abs=0.01)
    assert spec.min_amplification[0] == pytest.approx(3.99, abs=0.01)


def test_V2_one_sine_long_period_is_nearly_static():
    blk = block_theta_R(0.05, 0.5, 0.8)
    spec = min_amp("sine", blk, 2 * math.pi / 1.0, a_max=4)
    assert spec.min_amplification[0] == pytest.approx(1.186, abs=5e-4)


def test_V3_one_sine_T08_block_05_by_2_m():
    blk = ra.Block(b=0.25, h=1.0)  # full width 0.5 m, full height 2 m, Housner r
    spec = min_amp("sine", blk, 2 * math.pi / 0.8, a_max=8)
    assert spec.min_amplitude_g[0] == pytest.approx(0.35, abs=0.005)


def test_V4_taller_blocks_reach_a_minimum_then_rise():
    heights = np.arange(0.5, 7.51, 0.5)  # 2h from 1 m to 15 m
    pga = []
    for h in heights:
        blk = ra.Block(b=0.25, h=h)
        pga.append(min_amp("sine", blk, 2 * math.pi / 0.8, a_max=8, n_scan=200).min_amplitude_g[0])
    pga = np.array(pga)
    i = int(np.argmin(pga))
    assert pga[i] == pytest.approx(0.18, abs=0.015)
    assert 4.5 <= 2 * heights[i] <= 7.5
    assert pga[0] > 0.6 and pga[-1] > pga[i] + 0.02  # falls from 0.64 g, then rises again


def test_V5_makris_roussos_one_sine_linear():
    blk = ra.Block(b=0.5, h=1.5, r=0.85**2)
    assert blk.theta_c == pytest.approx(0.3218, abs=1e-4) and blk.p == pytest.approx(2.157, abs=1e-3)
    spec = min_amp("sine", blk, 2 * math.pi, solver="linear", a_max=5)
    # published: survives 0.4513 g, overturns 0.4514 g; we land at 0.45154 g (3e-4 relative)
    assert 0.4513 < spec.min_amplitude_g[0] < 0.4516


def test_V6_makris_roussos_one_cosine_nonlinear():
    blk = ra.Block(b=0.5, h=1.5, r=0.85**2)
    spec = min_amp("cosine", blk, 2 * math.pi, a_max=4)
    assert spec.min_amplitude_g[0] == pytest.approx(0.6258, abs=2e-4)
    assert spec.min_amplitude_g[0] > 0.6245


def test_V7_zhang_makris_safe_region_between_modes_linear():
    spec = ra.overturning_spectrum("sine", 0.25, [5.0], r=0.81, solver="linear", a_max=10)
    first, second = spec.bands[0]
    assert first["mode"] == 1 and second["mode"] == "no-impact"
    assert first["lower"] == pytest.approx(3.01, abs=0.01)
    assert first["upper"] == pytest.approx(6.32, abs=0.005)  # published: still overturns at 6.32
    assert second["lower"] == pytest.approx(7.18, abs=0.015)  # published: from 7.18 (eq. 47: 7.1681)
    # one point in each region: mode 1, the safe region, no impact (amplitude in theta_c g)
    sim = ra.simulate(
        ra.Blocks([0.25] * 3, [2.14] * 3, [0.81] * 3),
        ra.pulse("sine", 0.25, 5 * 2.14 / (2 * math.pi)),
        "linear",
        amplitude_scale=[4.0, 6.8, 8.0],
    )
    assert list(sim.overturned) == [True, False, True]
    assert list(sim.mode) == [1, "none", "no-impact"]


def test_V8_zhang_makris_w157():
    blk = ra.Block.from_alpha_p(math.tan(0.25), 2.14, r=0.81)
    lin = min_amp("sine", blk, 15.7, solver="linear", a_max=16, n_scan=800)
    assert lin.bands[0][0]["mode"] == "no-impact"
    assert lin.min_amplitude_g[0] == pytest.approx(3.24, abs=0.015)
    ex = min_amp("sine", blk, 15.7, solver="exact", a_max=16, n_scan=800)
    assert ex.bands[0][0]["mode"] == 1
    assert ex.min_amplitude_g[0] == pytest.approx(2.22, abs=0.005)


def test_V9_one_cosine_nonmonotonic_bands():
    blk = ra.Block.from_alpha_p(math.tan(math.radians(15)), 2.0)  # Housner e
    spec = min_amp("cosine", blk, math.pi, a_max=4, edge_rtol=1e-12)
    assert spec.min_amplitude_g[0] == pytest.approx(0.315034034, rel=1e-7)
    amps = np.concatenate([[0.33, 0.35], np.arange(0.355, 0.8001, 0.005)])
    res = ra.simulate([blk] * amps.size, ra.pulse("cosine", 1.0, 0.5), amplitude_scale=amps)
    assert not res.overturned[0] and not res.overturned[1]
    assert res.theta_max_ratio[1] == pytest.approx(1.076, abs=1e-3)  # |theta| > theta_c, survives
    assert res.overturned[2:].all()


@pytest.mark.parametrize("eta, need", [(1.1, 2.398), (1.5, 1.099), (2.0, 0.693), (3.0, 0.405)])
@pytest.mark.parametrize("solver", ["linear", "closed-form"])
def test_V10_housner_rectangular_pulse(eta, need, solver):
    assert math.log(eta / (eta - 1)) == pytest.approx(need, abs=5e-4)
    theta_c, p = 0.1, 2.0
    blocks = ra.Blocks([theta_c] * 2, [p] * 2, [0.8] * 2)
    exact_need = math.log(eta / (eta - 1))
    t1 = np.array([exact_need * 0.995, exact_need * 1.005]) / p
    verdicts = []
    for duration in t1:
        pul = ra.pulse("rect", amplitude=eta * theta_c, frequency=1.0, duration_periods=duration)
        verdicts.append(ra.simulate(blocks, pul, solver).overturned[0])
    assert verdicts == [False, True]


V11 = {1: 1.4183, 2: 2.3499, 3: 3.6311, 4: 5.2390, 5: 7.1681, 6: 9.4170, 8: 14.871, 10: 21.600}


@pytest.mark.parametrize("ratio, published", V11.items())
def test_V11_no_impact_minimum_closed_form(ratio, published):
    assert sine_no_impact_amplification(ratio) == pytest.approx(published, abs=1.5e-4 * published)


def test_V11_no_impact_minimum_linear_solver():
    ratios = np.array(list(V11))
    spec = ra.overturning_spectrum("sine", 0.05, ratios, r=0.8, solver="linear", a_max=25, n_scan=600)
    for ratio, bands in zip(ratios, spec.bands, strict=True):
        no_impact = [b for b in bands if b["mode"] == "no-impact"]
        assert len(no_impact) == 1 and no_impact[0]["open_upper"]
        assert no_impact[0]["lower"] == pytest.approx(V11[ratio], abs=1.5e-4 * V11[ratio])


def test_closed_form_cosine_matches_linear_solver():
    ratios = [1.0, 2.0, 3.0]
    spec = ra.overturning_spectrum("cosine", 0.05, ratios, r=0.8, solver="linear", a_max=15, n_scan=600)
    for ratio, bands in zip(ratios, spec.bands, strict=True):
        lower = [b["lower"] for b in bands if b["mode"] == "no-impact"][0]
        assert cosine_no_impact_amplification(ratio) == pytest.approx(lower, rel=1e-6)


def test_closed_form_half_sine_is_the_minimum_of_the_linear_solver():
    """Makris & Roussos half-sine: a one-way pulse overturns in a single no-impact band."""
    ratios = [0.5, 1.0, 2.0, 5.0]
    spec = ra.overturning_spectrum(
        "sine", 0.05, ratios, r=0.8, solver="linear", a_max=8, n_scan=500, pulse_shape={"cycles": 0.5}
    )
    for ratio, bands in zip(ratios, spec.bands, strict=True):
        assert len(bands) == 1 and bands[0]["mode"] == "no-impact"
        assert half_sine_no_impact_amplification(ratio) == pytest.approx(bands[0]["lower"], rel=1e-8)
    blocks = ra.Blocks.from_alpha_p([0.05, 0.05], [2.0, 2.0], r=0.8)
    limit = half_sine_no_impact_amplification(2.0)
    half = ra.pulse("sine", 0.05 * limit, 4.0 / (2 * math.pi), cycles=0.5)
    res = ra.simulate(blocks, half, "closed-form", amplitude_scale=[0.999, 1.001])
    assert list(res.overturned) == [False, True]


def test_V12_kirkpatrick_is_unconservative():
    ratios = np.array(list(V11), dtype=float)
    assert np.all(kirkpatrick_amplification(ratios) < np.array(list(V11.values())))


def test_closed_form_says_when_it_cannot_answer():
    blocks = ra.Blocks([0.25], [2.14], [0.81])
    with pytest.raises(ra.UnsupportedCaseError, match="impacts decide"):
        ra.simulate(blocks, ra.pulse("sine", 4 * 0.25, 5 * 2.14 / (2 * math.pi)), "closed-form")
    with pytest.raises(ra.UnsupportedCaseError, match="ricker"):
        ra.simulate(blocks, ra.pulse("ricker", 1.0, 1.0), "closed-form")
    res = ra.simulate(blocks, ra.pulse("sine", 8 * 0.25, 5 * 2.14 / (2 * math.pi)), "closed-form")
    assert res.overturned[0] and res.mode[0] == "no-impact"
