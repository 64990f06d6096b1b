"""Building models and floor motions: the shear building against an independent modal solution
(eigenvectors by scipy, each mode integrated by DOP853 on the same piecewise-linear input), slow
and resonant harmonic inputs against their closed forms, the Miranda & Taghavi continuum's
published limits, and ASCE 7-22's Hf."""

import math
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import eigh

import rockassess as ra
from rockassess.building import Building, asce7_hf, floor_motion
from rockassess.building.modes import flexural_shear_gammas, flexural_shear_modes, shear_modes
from rockassess.io.records import Record
from rockassess.io.response import pseudo_acceleration_g

EXAMPLE = Path(__file__).resolve().parents[2] / "records" / "synthetic_ricker.mseed"


def _record(acc_g, dt=0.01) -> Record:
    return Record(np.asarray(acc_g, float), dt, component="H", source="test")


def _independent_floor(acc_g, dt, storeys, period_s, zeta, floor, pad):
    """Floor absolute acceleration from scipy's eigenvectors of M^-1 K and each mode's absolute
    acceleration by DOP853 (rtol 1e-11) under the ground acceleration linear between samples."""
    n = storeys
    k = np.diag(np.r_[np.full(n - 1, 2.0), 1.0]) - np.diag(np.ones(n - 1), 1) - np.diag(np.ones(n - 1), -1)
    lam, vec = eigh(k)  # unit masses, unit stiffness: scaled to T1 below
    w = np.sqrt(lam) * (2 * np.pi / period_s) / np.sqrt(lam[0])
    gamma = vec.sum(axis=0) / (vec**2).sum(axis=0)
    ground = np.r_[acc_g, np.zeros(pad)]
    t = dt * np.arange(ground.size)
    out = np.zeros_like(ground)
    for j in range(n):

        def rhs(tt, y, wj=w[j]):
            ag = np.interp(tt, t, ground)
            return [y[1], -2 * zeta * wj * y[1] - wj**2 * y[0] - ag]

        sol = solve_ivp(
            rhs, (0, t[-1]), [0.0, 0.0], method="DOP853", t_eval=t, rtol=1e-11, atol=1e-14, max_step=dt
        )
        absolute = -2 * zeta * w[j] * sol.y[1] - w[j] ** 2 * sol.y[0]
        out += gamma[j] * vec[floor - 1, j] * absolute
    return out


def test_the_shear_building_matches_an_independent_modal_solution():
    rec = ra.read_record(EXAMPLE, component="E")[0]
    short = _record(rec.acc_g[900:1400], rec.dt)  # 5 s around the pulse
    b = Building("shear", storeys=3, period_s=0.4, damping=0.05)
    fm = floor_motion(short, b, floor=3)
    pad = fm.record.npts - short.npts
    ref = _independent_floor(short.acc_g, short.dt, 3, 0.4, 0.05, 3, pad)
    peak = np.max(np.abs(ref))
    assert np.max(np.abs(fm.record.acc_g - ref)) <= 1e-6 * peak
    assert fm.pfa_g == pytest.approx(peak, rel=1e-6) and fm.pga_g == short.pga_g
    lam = eigh(np.diag([2.0, 2.0, 1.0]) - np.diag([1.0, 1.0], 1) - np.diag([1.0, 1.0], -1), eigvals_only=True)
    periods = 0.4 * np.sqrt(lam[0] / lam)
    assert fm.periods_s == pytest.approx(periods, rel=1e-12)
    assert sum(fm.factors) == pytest.approx(1.0, abs=1e-12)  # every mode kept: no mass left over


def test_a_slow_harmonic_moves_every_floor_with_the_ground():
    t = np.arange(0, 60, 0.01)
    acc = 0.05 * (1 - np.cos(2 * np.pi * t / 30.0))  # 50 times the first period, from rest
    b = Building("shear", storeys=5, period_s=0.6, damping=0.05)
    for floor in range(6):
        fm = floor_motion(_record(acc), b, floor=floor)
        assert np.max(np.abs(fm.record.acc_g[: t.size] - acc)) <= 2e-3 * 0.1
    ground = floor_motion(_record(acc), b, floor=0)
    assert np.array_equal(ground.record.acc_g, acc) and ground.pfa_g == pytest.approx(0.1, rel=1e-6)


def test_resonance_gives_the_steady_state_modal_amplification():
    b = Building("shear", storeys=5, period_s=0.6, damping=0.05)
    modes = shear_modes(5, 0.6)
    w = 2 * np.pi / modes.periods_s
    w1 = w[0]
    dt = 0.002
    t = np.arange(0, 60 * 0.6, dt)  # 60 cycles: the transient has decayed by exp(-2 pi 0.05 40)
    acc = 0.05 * np.sin(w1 * t)
    fm = floor_motion(_record(acc, dt), b, floor=5)
    steady = np.max(np.abs(fm.record.acc_g[t.size - int(3 * 0.6 / dt) : t.size]))
    zeta = 0.05
    h = (w**2 + 2j * zeta * w * w1) / (w**2 - w1**2 + 2j * zeta * w * w1)  # each mode's absolute
    closed = 0.05 * abs(np.sum(modes.participation * modes.shapes[:, 5] * h))
    assert steady == pytest.approx(closed, rel=2e-3)
    assert closed / 0.05 > 10  # the roof amplifies a resonant input more than ten times


def test_the_flexural_shear_continuum_has_its_published_limits():
    g = flexural_shear_gammas(0.0, 3)
    assert g == pytest.approx([1.8751, 4.6941, 7.8548], abs=1e-4)  # flexural cantilever
    m0 = flexural_shear_modes(0.0, 1.0, 2, [1.0])
    assert m0.periods_s[0] / m0.periods_s[1] == pytest.approx(6.267, abs=1e-3)
    assert m0.participation[0] * m0.shapes[0, 0] == pytest.approx(1.566, abs=1e-3)  # Gamma1 phi1(H)
    assert m0.mass_share[:2] == pytest.approx([0.613, 0.188], abs=1e-3)
    big = flexural_shear_modes(5000.0, 1.0, 3, [1.0])  # tends to the shear beam
    assert big.periods_s[0] / big.periods_s[1:] == pytest.approx([3.0, 5.0], rel=1e-4)
    assert big.participation[0] * big.shapes[0, 0] == pytest.approx(4 / np.pi, rel=1e-3)
    assert big.mass_share[0] == pytest.approx(8 / np.pi**2, rel=1e-3)
    # the first mode's shape and participation factor from the published closed form
    # (Miranda & Taghavi 2005, Eqs. 8-10: phi = sin(gx) - (g/b) sinh(bx) + eta (cos(gx) - cosh(bx)))
    a0 = 5.0
    m = flexural_shear_modes(a0, 1.0, 1, np.linspace(0, 1, 11))
    gm = flexural_shear_gammas(a0, 1)[0]
    bt = math.hypot(gm, a0)
    eta = (gm**2 * math.sin(gm) + gm * bt * math.sinh(bt)) / (gm**2 * math.cos(gm) + bt**2 * math.cosh(bt))
    x = np.linspace(0, 1, 11)
    phi = np.sin(gm * x) - gm / bt * np.sinh(bt * x) - eta * (np.cos(gm * x) - np.cosh(bt * x))
    assert m.shapes[0] == pytest.approx(phi, abs=1e-9)
    xx = np.linspace(0, 1, 20001)
    p = np.sin(gm * xx) - gm / bt * np.sinh(bt * xx) - eta * (np.cos(gm * xx) - np.cosh(bt * xx))
    assert m.participation[0] == pytest.approx(np.trapezoid(p, xx) / np.trapezoid(p**2, xx), rel=1e-6)
    # each root solves the characteristic equation
    # 2 b^2 g^2 + g b a0^2 sin g sinh b + (g^4 + b^4) cos g cosh b = 0
    for gi in flexural_shear_gammas(a0, 4):
        bi = math.hypot(gi, a0)
        scale = (gi**4 + bi**4) * math.cosh(bi)
        assert (
            abs(2 * bi**2 * gi**2 + gi * bi * a0**2 * math.sin(gi) * math.sinh(bi) + scale * math.cos(gi))
            < 1e-10 * scale
        )


def test_a_flexural_shear_floor_keeps_the_mass_it_drops_with_the_ground():
    t = np.arange(0, 40, 0.01)
    acc = 0.05 * (1 - np.cos(2 * np.pi * t / 25.0))
    b = Building("flexural-shear", storeys=10, period_s=1.0, damping=0.05, alpha0=2.0)
    fm = floor_motion(_record(acc), b, height_ratio=0.7)
    assert len(fm.periods_s) >= 3 and np.max(np.abs(fm.record.acc_g[: t.size] - acc)) <= 5e-3 * 0.1
    fm_floor = floor_motion(_record(acc), b, floor=7)
    assert fm_floor.record.acc_g == pytest.approx(fm.record.acc_g)


def test_asce7_hf_and_the_bad_buildings_it_refuses():
    assert asce7_hf(1.0, 0.6) == pytest.approx(1 + 1 / 0.6 + (1 - (0.4 / 0.6) ** 2))
    assert asce7_hf(0.5, 0.2) == pytest.approx(1 + 2.5 * 0.5)  # a1 capped at 2.5, a2 = 0
    assert asce7_hf(0.0, 1.0) == 1.0 and asce7_hf(1.0, None) == 3.5
    with pytest.raises(ra.RockassessError, match="storeys"):
        Building("shear", storeys=0)
    with pytest.raises(ra.RockassessError, match="alpha0"):
        Building("flexural-shear", storeys=5, period_s=0.5)
    with pytest.raises(ra.RockassessError, match="floors are 0 \\(ground\\) to 5"):
        floor_motion(_record(np.ones(10) * 0.1), Building("shear", storeys=5), floor=6)
    with pytest.raises(ra.RockassessError, match="unknown key"):
        Building.of({"model": "shear", "storys": 3})


def test_the_floor_spectrum_peaks_at_the_buildings_period():
    rec = ra.read_record(EXAMPLE, component="E")[0]
    fm = floor_motion(rec, Building("shear", storeys=5, period_s=0.6, damping=0.05), floor=5)
    periods = np.geomspace(0.1, 3.0, 60)
    floor_sa, ground_sa = pseudo_acceleration_g(fm.record, periods), pseudo_acceleration_g(rec, periods)
    near = np.abs(np.log(periods / 0.6)) < 0.1
    assert np.max(floor_sa[near] / ground_sa[near]) > 2  # the floor amplifies at its first period
