"""Published closed-form overturning criteria of the linearised model (paper Eq. 5).

- rect (Housner 1963): a block under a_p = eta theta_c g for t1 overturns iff eta > 1 and
  p t1 >= ln(eta / (eta - 1)); no impact can occur during the pulse.
- one-cycle sine (Zhang & Makris 2001, eq. 47): the minimum amplitude of overturning
  without impact solves (w/p) sin psi - cos psi = -exp[-(p/w)(2 pi - psi)], a_p = theta_c g / sin psi.
- half-sine (Makris & Roussos 2000): a one-way pulse overturns the block in its first
  excursion or not at all, so the no-impact escape amplitude is the minimum (checked against
  the 'linear' solver's full band scan in the tests).
- one-cycle cosine: the same no-impact criterion from the analytic solution of Eq. (6)
  (uplift, no zero crossing during the pulse, escape energy at its end).
- Kirkpatrick (1927) / Housner half-sine estimate a = theta_c g sqrt(1 + (w/p)^2) (Eq. 7),
  known to be unconservative; exposed as a function, not as a verdict.

Amplitudes between uplift and the no-impact minimum need impacts, which these criteria
do not cover: the solver says so (UnsupportedCaseError) instead of guessing.
"""

from __future__ import annotations

import math

import numpy as np

from rockassess.plugin import Capabilities, Solver, UnsupportedCaseError


def kirkpatrick_amplification(omega_ratio):
    """Kirkpatrick's overturning estimate a / (theta_c g) = sqrt(1 + (w/p)^2) (paper Eq. 7)."""
    return np.sqrt(1.0 + np.asarray(omega_ratio, dtype=float) ** 2)


def housner_rect_overturns(eta, p_t1):
    """Housner's criterion for a rectangular pulse of amplitude eta theta_c g and duration t1."""
    eta, p_t1 = np.broadcast_arrays(np.asarray(eta, float), np.asarray(p_t1, float))
    with np.errstate(divide="ignore", invalid="ignore"):
        need = np.log(eta / (eta - 1.0))
    return (eta > 1.0) & (p_t1 >= need)


def sine_no_impact_amplification(omega_ratio: float) -> float:
    """Zhang & Makris (2001) eq. 47: minimum a_p / (theta_c g) of a one-sine overturning without impact."""
    om = float(omega_ratio)

    def eq(psi):
        return om * math.sin(psi) - math.cos(psi) + math.exp(-(2 * math.pi - psi) / om)

    from scipy.optimize import brentq  # imported where used: listing plugins stays fast

    psi = brentq(eq, 1e-12, math.pi / 2, xtol=1e-15, rtol=1e-15, maxiter=500)
    return 1.0 / math.sin(psi)


def _escapes_without_impact(amp: float, om: float, kind: str) -> bool:
    """Linearised Eq. (5) from uplift, assuming no impact: does the block escape after the pulse?

    ``kind`` is "cosine" (one full cycle, uplift at t = 0) or "half-sine" (sin over half a
    cycle, uplift where amp sin(om tau) = 1). Theta = theta / theta_c, tau = p t.
    """
    if amp <= 1.0:
        return False
    side = -1.0  # a positive a_g lifts the block onto its negative side
    k = amp / (1.0 + om * om)  # particular solution k f(om tau)
    if kind == "cosine":
        tau_u, tau_end = 0.0, 2 * math.pi / om
        f, df = math.cos, lambda x: -math.sin(x)
    else:
        tau_u, tau_end = math.asin(1.0 / amp) / om, math.pi / om
        f, df = math.sin, math.cos
    a0 = -side - k * f(om * tau_u)  # Theta(tau_u) = 0
    b0 = -k * om * df(om * tau_u)  # Theta'(tau_u) = 0

    def theta(tau):
        s = tau - tau_u
        return a0 * np.cosh(s) + b0 * np.sinh(s) + side + k * np.vectorize(f)(om * tau)

    tau = np.linspace(tau_u, tau_end, 4001)[1:]
    if np.any(side * theta(tau) <= 0.0):
        return False
    s = tau_end - tau_u
    th = float(theta(tau_end))
    dth = a0 * math.sinh(s) + b0 * math.cosh(s) + k * om * df(om * tau_end)
    u, v = side * th, side * dth
    e = 0.5 * v * v - 0.5 * (u - 1.0) ** 2
    return bool((u > 1.0 and (v >= 0.0 or e <= 0.0)) or (u <= 1.0 and v > 0.0 and e > 0.0))


def _no_impact_minimum(escapes, a_max: float) -> float:
    """Smallest amplification on [1, a_max] for which ``escapes`` holds (scan, then bisection)."""
    grid = np.geomspace(1.0 + 1e-9, a_max, 400)
    ok = np.array([escapes(a) for a in grid])
    if not ok.any():
        return math.inf
    i = int(np.argmax(ok))
    if i == 0:
        return float(grid[0])
    lo, hi = grid[i - 1], grid[i]
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if escapes(mid):
            hi = mid
        else:
            lo = mid
        if hi - lo <= 1e-13 * hi:
            break
    return float(hi)


def cosine_no_impact_amplification(omega_ratio: float, a_max: float = 1e3) -> float:
    """Minimum a_p / (theta_c g) of a one-cosine overturning without impact (analytic Eq. 6)."""
    return _no_impact_minimum(lambda a: _escapes_without_impact(a, float(omega_ratio), "cosine"), a_max)


def half_sine_no_impact_amplification(omega_ratio: float, a_max: float = 1e3) -> float:
    """Makris & Roussos (2000): minimum a_p / (theta_c g) of a half-sine pulse overturning the block.

    A half-sine pushes one way only, so the block overturns in its first excursion or not at
    all; the minimum is where the no-impact trajectory just escapes at the pulse's end.
    """
    return _no_impact_minimum(lambda a: _escapes_without_impact(a, float(omega_ratio), "half-sine"), a_max)


class ClosedFormSolver(Solver):
    """Published criteria of the linear model: Housner (rect), Makris & Roussos (half-sine),
    Zhang & Makris (one-sine, one-cosine)."""

    name = "closed-form"
    capabilities = Capabilities(
        excitations=("pulse",),
        time_history=False,
        vertical=False,
        uplift="theta_c",
        reason="published criteria of the linearised model for one rect, sine or cosine pulse: "
        "no records, time histories or vertical shaking (use 'linear' or 'exact')",
    )
    options = {}

    def solve(self, blocks, excitation, scale, t_eval, **_):
        kind = getattr(excitation, "name", None)
        shape = getattr(excitation, "shape", {})
        if kind not in ("rect", "sine", "cosine"):
            raise UnsupportedCaseError(
                f"closed-form: no published criterion for excitation {kind or type(excitation).__name__!r}; "
                "it answers the rect, sine and cosine pulses (use 'linear' or 'exact' otherwise)"
            )
        tc, p = blocks.theta_c, blocks.p
        amp = np.abs(scale) * excitation.amplitude_g / tc  # amplification over the linear uplift
        m = tc.size
        out = dict(
            overturned=np.zeros(m, bool),
            mode=np.full(m, -1),
            impacts=np.zeros(m, int),
            theta_max_ratio=np.full(m, np.nan),
            t_uplift=np.full(m, np.nan),
            t_overturn=np.full(m, np.nan),
            status=np.zeros(m, int),
        )
        no_uplift = amp <= 1.0
        out["theta_max_ratio"][no_uplift] = 0.0
        if kind == "rect":
            over = housner_rect_overturns(amp, p * excitation.duration_s)
            out["overturned"] = over
            out["mode"] = np.where(over, 0, -1)
            out["t_uplift"] = np.where(no_uplift, np.nan, excitation.t0_s)
            return out
        cycles = shape.get("cycles", 1.0)
        half_sine = kind == "sine" and cycles == 0.5
        if cycles != 1.0 and not half_sine:
            raise UnsupportedCaseError(
                "closed-form: the sine criteria are for half a cycle or one full "
                "cycle, the cosine criterion for one full cycle"
            )
        ratio = excitation.omega / p
        limit_fn = {"sine": sine_no_impact_amplification, "cosine": cosine_no_impact_amplification}[kind]
        if half_sine:
            limit_fn = half_sine_no_impact_amplification
        limits = np.array([limit_fn(x) for x in ratio])
        over = amp >= limits
        undecided = ~no_uplift & ~over & (not half_sine)  # a half-sine never overturns after an impact
        if np.any(undecided):
            i = int(np.flatnonzero(undecided)[0])
            raise UnsupportedCaseError(
                f"closed-form: {kind} at w/p = {ratio[i]:.4g}, a_p = {amp[i]:.4g} theta_c g lies "
                f"between uplift and the no-impact overturning limit {limits[i]:.6g} theta_c g, where "
                "impacts decide; the published criteria do not cover it (use 'linear' or 'exact')"
            )
        out["overturned"] = over
        out["mode"] = np.where(over, 0, -1)
        return out


__all__ = [
    "ClosedFormSolver",
    "cosine_no_impact_amplification",
    "half_sine_no_impact_amplification",
    "housner_rect_overturns",
    "kirkpatrick_amplification",
    "sine_no_impact_amplification",
]
