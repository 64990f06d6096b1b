"""Baseline: an event-driven scipy.integrate.solve_ivp implementation of paper Eqs. (2)-(3).

Impacts are terminal, directed events; after each the integration restarts with the
velocity ratio sqrt(r) applied. Uplift from rest is found by root-finding on the
analytic pulse; the verdict after the shaking uses the same free-rocking energy rule.
This is what a careful user writes with scipy; it is the reference point of the ratios.
"""

from __future__ import annotations

import math

import numpy as np
from rockassess_plugins.solvers._exact_kernel import free_verdict
from scipy.integrate import solve_ivp
from scipy.optimize import brentq


class RecordAsPulse:
    """A record seen through the attributes simulate_ivp reads from a pulse: acceleration by
    linear interpolation between samples (g), start and end (s), a sampling frequency scale."""

    def __init__(self, record):
        self.t = record.dt * np.arange(record.acc_g.size)
        self.a = record.acc_g
        self.t0_s, self.t_end_s = 0.0, float(self.t[-1])
        self.frequency_hz = 1.0 / (200 * record.dt)  # the uplift scan then visits every sample

    def acceleration(self, t):
        return np.interp(t, self.t, self.a)


def simulate_ivp(theta_c, p, r, pulse, method="DOP853", rtol=1e-10, atol=1e-12, rest_tol=1e-8):
    """One block from rest under a pulse: (overturned, impacts, theta_max_ratio)."""
    p2 = p * p
    thr = math.tan(theta_c)
    t_end = pulse.t_end_s
    acc = pulse.acceleration

    def uplift_after(t0):
        grid = np.linspace(t0, t_end, max(8, int((t_end - t0) * pulse.frequency_hz * 200)))
        exceed = np.abs(acc(grid)) > thr
        if not exceed.any():
            return None
        i = int(np.argmax(exceed))
        if i == 0:
            return grid[0]
        return brentq(lambda t: abs(float(acc(t))) - thr, grid[i - 1], grid[i], xtol=1e-15)

    t, th, om, side = pulse.t0_s, 0.0, 0.0, 1.0
    impacts, umax, resting = 0, 0.0, True
    while t < t_end:
        if resting:
            tu = uplift_after(t)
            if tu is None:
                return False, impacts, umax / theta_c
            t, th, om = tu, 0.0, 0.0
            side = -1.0 if float(acc(tu)) > 0 else 1.0
            resting = False

        def rhs(tt, y, s=side):
            phi = s * theta_c - y[0]
            return [y[1], -p2 * (math.sin(phi) + float(acc(tt)) * math.cos(phi))]

        def hit_zero(tt, y, s=side, t_start=t):
            return s * y[0] + (1e-300 if tt == t_start else 0.0)

        hit_zero.terminal, hit_zero.direction = True, -1

        def fall(tt, y, s=side):
            return s * y[0] - 0.5 * math.pi

        fall.terminal, fall.direction = True, 1

        def turn(tt, y, s=side):
            return s * y[1]

        turn.direction = -1

        sol = solve_ivp(
            rhs, (t, t_end), [th, om], method=method, rtol=rtol, atol=atol, events=[hit_zero, fall, turn]
        )
        # the largest excursion: at the turning points (omega = 0) and at the end
        for y in sol.y_events[2]:
            umax = max(umax, side * float(y[0]))
        umax = max(umax, side * float(sol.y[0, -1]))
        if sol.t_events[1].size:
            return True, impacts, 0.5 * math.pi / theta_c
        if sol.t_events[0].size:
            t = float(sol.t_events[0][0])
            om = math.sqrt(r) * float(sol.y_events[0][0][1])
            th, side = 0.0, -side
            impacts += 1
            if abs(om) <= rest_tol * p * theta_c:
                resting, om = True, 0.0
            continue
        t, th, om = t_end, float(sol.y[0, -1]), float(sol.y[1, -1])
    if resting:
        return False, impacts, umax / theta_c
    ov, extra, um = free_verdict(side * th, side * om, theta_c, p2, r)
    if ov:
        return True, impacts + extra, 0.5 * math.pi / theta_c
    return False, impacts, max(umax, um) / theta_c
