"""Blocks, pulses, forcing, registry, results: the pieces under the solvers."""

import math

import numpy as np
import pytest

import rockassess as ra
from rockassess import registry


def test_block_geometry_and_housner_r():
    blk = ra.Block(b=0.32, h=1.29)
    assert blk.theta_c == pytest.approx(math.atan(0.32 / 1.29))
    assert blk.alpha_c == pytest.approx(0.32 / 1.29)
    assert blk.R == pytest.approx(math.hypot(0.32, 1.29))
    assert blk.p == pytest.approx(2.35, abs=0.01)  # the design brief's transformer by formula
    assert blk.r == pytest.approx((1 - 1.5 * math.sin(blk.theta_c) ** 2) ** 2)


def test_block_from_alpha_p_round_trip():
    blk = ra.Block.from_alpha_p(alpha_c=0.25, p=2.14, r=0.8)
    assert blk.alpha_c == pytest.approx(0.25) and blk.p == pytest.approx(2.14) and blk.r == 0.8


@pytest.mark.parametrize(
    "kw",
    [
        dict(b=0, h=1),
        dict(b=1, h=-1),
        dict(b=float("nan"), h=1),
        dict(b=1, h=2, r=1.5),
        dict(b=1, h=2, r=-0.1),
        dict(b=1, h=2, r=float("nan")),
        dict(b=float("inf"), h=1),
    ],
)
def test_block_rejects_bad_geometry(kw):
    with pytest.raises(ra.RockassessError):
        ra.Block(**kw)


def test_blocks_batch_validation():
    with pytest.raises(ra.RockassessError):
        ra.Blocks([0.1, 2.0], [1, 1], [0.8, 0.8])
    with pytest.raises(ra.RockassessError):
        ra.Blocks.of("not a block")
    assert len(ra.Blocks.of([ra.Block(1, 2), ra.Block(1, 3)])) == 2


@pytest.mark.parametrize(
    "name, duration",
    [("sine", 1.0), ("cosine", 1.0), ("ricker", 4.0), ("tricker", math.sqrt(2) / math.pi), ("rect", 0.5)],
)
def test_pulse_durations_and_peaks(name, duration):
    pul = ra.pulse(name, amplitude=0.3, frequency=1.0)
    assert pul.duration_s == pytest.approx(duration)
    t = np.linspace(-1, duration + 1, 200001)
    a = pul.acceleration(t)
    assert np.max(np.abs(a)) == pytest.approx(0.3, rel=1e-6)
    assert np.all(a[(t < 0) | (t > duration)] == 0.0)


def test_pulse_shapes_match_formulas():
    t = np.linspace(0, 1, 101)
    assert np.allclose(ra.pulse("sine", 2, 1).acceleration(t), 2 * np.sin(2 * np.pi * t))
    assert np.allclose(ra.pulse("cosine", 2, 1, polarity=-1).acceleration(t), -2 * np.cos(2 * np.pi * t))
    ts = t + 1.0
    ricker = ra.pulse("ricker", 1.0, 0.5, t0=1.0)  # centred 2/f = 4 s after its start
    u = np.pi * 0.5 * (ts - 5.0)
    assert np.allclose(ricker.acceleration(ts), (1 - 2 * u**2) * np.exp(-(u**2)))


def test_tricker_is_one_signed_and_ricker_lobe():
    pul = ra.pulse("tricker", 0.5, 2.0)
    t = np.linspace(pul.t0_s, pul.t_end_s, 1001)
    a = pul.acceleration(t)
    assert np.all(a >= -1e-15) and a.max() == pytest.approx(0.5)
    assert abs(a[0]) < 1e-12 and abs(a[-1]) < 1e-12  # the lobe ends at the Ricker's zero crossings
    wide = ra.pulse("tricker", 0.5, 2.0, truncation=1.5)
    assert wide.acceleration(np.linspace(wide.t0_s, wide.t_end_s, 1001)).min() < 0


def test_pulse_rate_is_the_derivative():
    for name in ("sine", "cosine", "ricker", "tricker"):
        pul = ra.pulse(name, 0.7, 1.3, t0=0.2)
        t = np.linspace(pul.t0_s + 0.01, pul.t_end_s - 0.01, 50)
        h = 1e-6
        num = (pul.acceleration(t + h) - pul.acceleration(t - h)) / (2 * h)
        np.testing.assert_allclose(pul.rate(t), num, rtol=1e-5, atol=1e-6)


@pytest.mark.parametrize("degree, nodes, tol", [(3, 256, 5e-9), (9, 16, 1e-13), (7, 16, 5e-11)])
def test_forcing_interpolates_pulses(degree, nodes, tol):
    """Cubic Hermite (the linear solver's) and Chebyshev segments (the exact solver's default)."""
    for name in ("sine", "cosine", "ricker", "tricker", "rect"):
        pul = ra.pulse(name, 1.0, 1.0)
        f = pul.forcing(nodes, degree)
        assert f.degree == degree
        t = np.linspace(pul.t0_s + 1e-9, pul.t_end_s - 1e-9, 100003)
        assert np.max(np.abs(f(t) - pul.acceleration(t))) < tol, name


def test_forcing_peak_is_suffix_maximum():
    f = ra.Forcing.linear(0.0, 0.1, np.array([0.0, 0.5, -0.2, 0.1, 0.0]))
    assert f.degree == 1
    assert np.allclose(f.peak, [0.5, 0.5, 0.2, 0.1])


def test_forcing_peak_bounds_curved_segments_tightly():
    for name in ("sine", "ricker", "tricker"):
        for degree, nodes in ((3, 256), (9, 16)):
            f = ra.pulse(name, 1.0, 1.0).forcing(nodes, degree)
            t = np.linspace(f.t[:-1], f.t[1:], 201, axis=1)  # 201 times in each segment
            dense = np.abs(f(t)).max(axis=1)
            seg = np.maximum.accumulate(dense[::-1])[::-1]
            assert np.all(f.peak >= seg - 1e-15)
            assert np.all(f.peak <= seg + 0.02), name  # a bound, and a tight one


def test_forcing_padding_and_degree_checks():
    f = ra.Forcing.linear(0.0, 0.1, np.array([0.0, 0.5, -0.2]))
    cubic = f.padded(3)
    grid = np.linspace(0, 0.2, 9)
    assert cubic.c.shape == (2, 4) and np.array_equal(cubic(grid), f(grid))
    with pytest.raises(ra.RockassessError, match="cannot be written at degree"):
        ra.pulse("sine", 1.0, 1.0).forcing(16, 9).padded(3)
    with pytest.raises(ra.RockassessError, match="degree 3-15"):
        ra.pulse("sine", 1.0, 1.0).forcing(16, 2)
    with pytest.raises(ra.RockassessError, match="degree 3 at most"):
        ra.simulate(ra.Block(0.2, 2.0), ra.pulse("sine", 1.0, 1.0).forcing(16, 9), solver="linear")


@pytest.mark.parametrize(
    "kw",
    [
        dict(amplitude=-1, frequency=1),
        dict(amplitude=1, frequency=0),
        dict(amplitude=float("nan"), frequency=1),
        dict(amplitude=1, frequency=1, polarity=0),
        dict(amplitude=1, frequency=1, bogus=2),
    ],
)
def test_pulse_rejects_bad_parameters(kw):
    with pytest.raises(ra.RockassessError):
        ra.pulse("sine", **kw)


def test_registry_lists_builtins_and_names_unknown():
    assert set(ra.pulse_names()) >= {"sine", "cosine", "ricker", "tricker", "rect"}
    assert set(registry.names("solver")) >= {"exact", "linear", "closed-form"}
    with pytest.raises(ra.PluginNotFoundError, match="installed: .*sine"):
        ra.pulse("nope", 1, 1)
    with pytest.raises(ra.PluginNotFoundError, match="kinds are"):
        registry.names("widget")


def test_a_broken_plugin_is_reported_and_does_not_break_others(monkeypatch):
    real = registry._scan("pulse")
    fake = dict(real)
    fake["broken"] = registry.PluginInfo("pulse", "broken", "no_such_module_xyz:Thing", "thirdparty", "9")
    registry._scan.cache_clear()
    registry.load.cache_clear()
    monkeypatch.setattr(registry, "_scan", lambda kind: fake if kind == "pulse" else {})
    rows = registry.report("pulse")
    broken = [r for r in rows if r["name"] == "broken"][0]
    assert broken["status"] == "error" and "thirdparty" in broken["error"]
    assert "no_such_module_xyz" in broken["error"]
    assert all(r["status"] == "ok" for r in rows if r["name"] != "broken")
    with pytest.raises(ra.PluginLoadError, match="failed to load"):
        registry.load("pulse", "broken")
    monkeypatch.undo()
    registry.refresh()


def test_solver_class_accepted_directly_and_unknown_options_warn():
    from rockassess_plugins.solvers.exact import ExactSolver

    blk = ra.Block(0.25, 1.0)
    res = ra.simulate(blk, ra.pulse("sine", 0.5, 1.25), ExactSolver)
    assert res.overturned and res.mode == 1 and res.success
    with pytest.warns(UserWarning, match="ignores option"):
        ra.simulate(blk, ra.pulse("sine", 0.5, 1.25), "exact", bogus=1)
    with pytest.raises(ra.RockassessError, match="rtol"):
        ra.simulate(blk, ra.pulse("sine", 0.5, 1.25), "exact", rtol=10.0)


def test_single_block_result_is_scalar_and_history_has_shape():
    blk = ra.Block(0.25, 1.0)
    t = np.linspace(0, 3, 31)
    res = ra.simulate(blk, ra.pulse("sine", 0.3, 1.25), t_eval=t)
    assert isinstance(res.overturned, bool) and res.mode == "none"
    assert res.theta.shape == (31,) and np.all(np.isfinite(res.theta))
    assert 0 < res.theta_max_ratio < 1e3 and math.isfinite(res.t_uplift)
    below = ra.simulate(blk, ra.pulse("sine", 0.2, 1.25))  # 0.2 g < tan(theta_c) = 0.25: no uplift
    assert below.theta_max_ratio == 0.0 and math.isnan(below.t_uplift) and not below.overturned


def test_rotation_spectrum_shape():
    res = ra.rotation_spectrum(ra.pulse("ricker", 0.28, 0.77), 0.2, np.linspace(0.5, 5, 10), r=0.8)
    assert res.theta_max_ratio.shape == (10,) and np.all(np.isfinite(res.theta_max_ratio))
