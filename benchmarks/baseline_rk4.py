"""Baseline: plain fixed-step RK4 with step-level impact detection (what many published codes do).

Paper Eq. (2) with Eq. (3) in numba: n_steps grid-aligned steps over the pulse, the ground
acceleration sampled at steps and half-steps, an impact found by bisecting the step fraction
at which theta changes sign, the free-rocking energy verdict after the pulse (the same as the
exact solver's, so only the integration differs). Used by ``python -m benchmarks``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from rockassess_plugins.solvers._exact_kernel import free_verdict


@njit(cache=True)
def _f(th, side, a, tc, p2):
    d = tc * side - th
    return -p2 * (math.sin(d) + a * math.cos(d))


@njit(cache=True)
def _rk4(th, om, h, a0, am, a1, side, tc, p2):
    k1t, k1w = om, _f(th, side, a0, tc, p2)
    k2t, k2w = om + 0.5 * h * k1w, _f(th + 0.5 * h * k1t, side, am, tc, p2)
    k3t, k3w = om + 0.5 * h * k2w, _f(th + 0.5 * h * k2t, side, am, tc, p2)
    k4t, k4w = om + h * k3w, _f(th + h * k3t, side, a1, tc, p2)
    return (th + h / 6 * (k1t + 2 * k2t + 2 * k3t + k4t), om + h / 6 * (k1w + 2 * k2w + 2 * k3w + k4w))


@njit(cache=True)
def _a_at(samples, h, t):
    """Linear interpolation of the half-step samples (spacing h/2) at time t."""
    x = t / (0.5 * h)
    k = min(int(x), samples.size - 2)
    w = x - k
    return (1 - w) * samples[k] + w * samples[k + 1]


@njit(cache=True)
def run_rk4(tc, p, r, samples, h):
    """One block from rest; samples hold a_g (g) at every half step. Returns (overturned, theta_max_ratio)."""
    p2 = p * p
    n = (samples.size - 1) // 2
    th, om, side, resting = 0.0, 0.0, -1.0, True
    umax = 0.0
    thr = math.tan(tc)
    sqrt_r = math.sqrt(r)
    for k in range(n):
        t = k * h
        a0, am, a1 = samples[2 * k], samples[2 * k + 1], samples[2 * k + 2]
        if resting:
            if abs(a0) > thr:
                resting = False
                side = -1.0 if a0 > 0 else 1.0
            else:
                continue
        th1, om1 = _rk4(th, om, h, a0, am, a1, side, tc, p2)
        if th1 * side < 0.0:  # impact inside the step: bisect the fraction of the step
            lo, hi = 0.0, 1.0
            for _ in range(50):
                mid = 0.5 * (lo + hi)
                hm = mid * h
                tt, _w = _rk4(
                    th, om, hm, a0, _a_at(samples, h, t + 0.5 * hm), _a_at(samples, h, t + hm), side, tc, p2
                )
                if tt * side < 0.0:
                    hi = mid
                else:
                    lo = mid
            hm = hi * h
            _t, w = _rk4(
                th, om, hm, a0, _a_at(samples, h, t + 0.5 * hm), _a_at(samples, h, t + hm), side, tc, p2
            )
            w *= sqrt_r
            side = -side
            if abs(w) < 1e-8 * p * tc:
                th, om, resting = 0.0, 0.0, True
                continue
            rest = h - hm
            th1, om1 = _rk4(
                0.0,
                w,
                rest,
                _a_at(samples, h, t + hm),
                _a_at(samples, h, t + hm + 0.5 * rest),
                a1,
                side,
                tc,
                p2,
            )
        th, om = th1, om1
        umax = max(umax, abs(th))
        if abs(th) >= 0.5 * math.pi:
            return True, 0.5 * math.pi / tc
    if resting:
        return False, umax / tc
    ov, _extra, u_free = free_verdict(th * side, om * side, tc, p2, r)
    if ov:
        return True, 0.5 * math.pi / tc
    return False, max(umax, u_free) / tc


def simulate_rk4(tc: float, p: float, r: float, pulse, n_steps: int = 1000):
    """Fixed-step RK4 over the pulse with n_steps grid-aligned steps: (overturned, theta_max_ratio)."""
    h = pulse.duration_s / n_steps
    t = pulse.t0_s + 0.5 * h * np.arange(2 * n_steps + 1)
    return run_rk4(float(tc), float(p), float(r), pulse.acceleration(t), float(h))


__all__ = ["run_rk4", "simulate_rk4"]
