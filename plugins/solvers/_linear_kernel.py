"""Numba kernel of the linearised solver: paper Eq. (5), solved exactly piecewise.

About pivot side s, with phi = theta - s theta_c, the linearised Eq. (2) reads
phi'' = p^2 phi - p^2 a(t), a in g. For a cubic a on a forcing segment the
particular solution is phi_p = a + a''/p^2, so within a segment
theta = s theta_c + phi_p + C cosh(p dt) + D sinh(p dt) exactly (Eq. 6 for any
cubic forcing; a record's linear segments are exact). Impacts (theta = 0) and
overturning (|theta| = pi/2) are roots of that expression, found by bracketing on
sub-intervals of 1/(4p) (minima included, so grazing returns are caught) and
Newton-bisection. Uplift in this model is at |a_g| = theta_c g.

A vertical acceleration a_v (g) is held constant over each forcing segment (cv has one
column: the caller gives its mid-segment value): phi'' = p^2 (1 + a_v) phi - p^2 a_h is the
same equation with p -> p sqrt(1 + a_v) and a_h -> a_h / (1 + a_v), still solved exactly.
"""

import math

import numpy as np
from numba import njit

from ._common_kernel import (
    EVENT_IMPACT,
    EVENT_NONE,
    EVENT_OVERTURN,
    STATUS_MAX_STEPS,
    STATUS_OK,
    ZERO_TOL,
    find_uplift,
    find_uplift_vertical,
    finish,
    impact,
)


@njit(cache=True)
def _state(x, p, side, tc, c0, c1, c2, c3, cc, dd, xa):
    """theta, omega, omega' at local time x given the homogeneous constants (cc, dd) set at xa."""
    p2 = p * p
    a = c0 + x * (c1 + x * (c2 + x * c3))
    da = c1 + x * (2 * c2 + 3 * c3 * x)
    dda = 2 * c2 + 6 * c3 * x
    ch, sh = math.cosh(p * (x - xa)), math.sinh(p * (x - xa))
    phi = a + dda / p2 + cc * ch + dd * sh
    dphi = da + 6 * c3 / p2 + p * (cc * sh + dd * ch)
    return side * tc + phi, dphi, p2 * phi - p2 * a


@njit(cache=True)
def _constants(x, th, om, p, side, tc, c0, c1, c2, c3):
    """Homogeneous constants (C, D) so that the solution passes through (th, om) at local time x."""
    p2 = p * p
    a = c0 + x * (c1 + x * (c2 + x * c3))
    da = c1 + x * (2 * c2 + 3 * c3 * x)
    dda = 2 * c2 + 6 * c3 * x
    phi_p, dphi_p = a + dda / p2, da + 6 * c3 / p2
    return (th - side * tc) - phi_p, (om - dphi_p) / p


@njit(cache=True)
def _root(which, target, sgn, x0, x1, p, side, tc, c0, c1, c2, c3, cc, dd, xa):  # noqa: PLR0913
    """First x in (x0, x1] where g = sgn*(side*theta - target) (which=0) or sgn*side*omega
    (which=1) falls to zero, g > 0 just after x0 and g <= 0 at x1. Newton-bisection."""
    lo, hi = x0, x1
    x = 0.5 * (x0 + x1)
    tol = 4e-16 * (abs(x1) + 1.0)
    for _ in range(200):
        th, om, al = _state(x, p, side, tc, c0, c1, c2, c3, cc, dd, xa)
        if which == 0:
            g, dg = sgn * (side * th - target), sgn * side * om
        else:
            g, dg = sgn * side * om, sgn * side * al
        if g > 0.0:
            lo = x
        else:
            hi = x
        if hi - lo <= tol:
            break
        nx = x - g / dg if dg != 0.0 else 0.5 * (lo + hi)
        if not (lo < nx < hi):
            nx = 0.5 * (lo + hi)
        if abs(nx - x) <= tol:  # Newton has converged: the root is here, whichever side
            return nx
        x = nx
    return hi


@njit(cache=True)
def free_verdict_linear(u, v, tc, p, r):
    """Linearised counterpart of the exact kernel's free_verdict: E = v^2/2 - p^2 (u - theta_c)^2 / 2."""
    p2 = p * p
    e = 0.5 * v * v - 0.5 * p2 * (u - tc) ** 2
    if u > tc and (v >= 0.0 or e <= 0.0):
        return True, 0, math.pi / 2
    if u <= tc and v > 0.0:
        if e > 0.0:
            return True, 0, math.pi / 2
        umax = tc - math.sqrt(-2.0 * e) / p
    else:
        umax = u
    w0sq = 2.0 * e + p2 * tc * tc
    e2 = 0.5 * r * w0sq - 0.5 * p2 * tc * tc
    if e2 > 0.0:
        return True, 1, math.pi / 2
    return False, 0, max(umax, tc - math.sqrt(-2.0 * e2) / p)


@njit(cache=True)
def run_block_linear(
    tc,
    p,
    r,
    scale,
    tn,
    c,
    peak,
    bound,
    cv,
    vpeak,
    vbound,
    v_after,
    rest_tol,
    max_steps,
    t_out,
    th_out,
    om_out,
    row,
):
    """One block from rest; the outcome goes into ``row`` (BLOCK_DTYPE, steps counting the
    sub-intervals) and theta/omega at t_out into th_out/om_out. cv (n x 1, or None): the
    vertical acceleration (g) on each segment; v_after: after the last node."""
    n = c.shape[0]
    p_base = p
    sqrt_r = math.sqrt(r)
    w_rest = rest_tol * p * tc
    impacts, steps, status = 0, 0, STATUS_OK
    umax, t_up, t_ov, t_quiet = 0.0, math.nan, math.nan, math.nan
    overturned = False
    j = 0
    t, k = tn[0], np.int64(0)  # not a literal: the callees' one specialization, the exact kernel's
    resting = True
    th, om, side = 0.0, 0.0, 1.0
    t_stop = t_out[t_out.size - 1] if t_out.size > 0 else -math.inf
    free = False  # after the shaking, for the time history or the time of the fall
    verdict_impacts = -1
    while True:
        if resting:
            if free:
                break
            if cv.shape[0] > 0:
                k_up, t_u = find_uplift_vertical(tn, c, cv, peak, bound, vpeak, vbound, k, t, scale, tc)
            else:
                k_up, t_u = find_uplift(tn, c, peak, bound, k, t, scale, tc)
            while j < t_out.size and t_out[j] <= (t_u if k_up >= 0 else math.inf):
                th_out[j], om_out[j] = 0.0, 0.0
                j += 1
            if k_up < 0:
                if t < tn[c.shape[0]]:
                    t_quiet = t  # nothing left in the record can lift it: stop here
                break
            k, t = k_up, t_u
            x = t - tn[k]
            a_now = scale * (c[k, 0] + x * (c[k, 1] + x * (c[k, 2] + x * c[k, 3])))
            side = -1.0 if a_now > 0.0 else 1.0
            th, om = 0.0, 0.0
            resting = False
            if math.isnan(t_up):
                t_up = t
        if free:
            tk, t_seg_end = t, t_stop
            c0 = c1 = c2 = c3 = 0.0
            p = p_base * math.sqrt(1.0 + v_after)
        else:
            tk, t_seg_end = tn[k], tn[k + 1]
            c0, c1, c2, c3 = (scale * c[k, 0], scale * c[k, 1], scale * c[k, 2], scale * c[k, 3])
            if cv.shape[0] > 0:  # the same equation with gravity times 1 + a_v on this segment
                v = 1.0 + cv[k, 0]
                c0, c1, c2, c3 = c0 / v, c1 / v, c2 / v, c3 / v
                p = p_base * math.sqrt(v)
        dx_max = 0.25 / p
        w_rest = rest_tol * p * tc  # the rest threshold follows gravity times 1 + a_v too
        xa = t - tk
        x_end = t_seg_end - tk
        cc, dd = _constants(xa, th, om, p, side, tc, c0, c1, c2, c3)
        event = EVENT_NONE
        while xa < x_end and event == EVENT_NONE:
            steps += 1
            if steps > max_steps:
                status = STATUS_MAX_STEPS
                break
            xb = min(x_end, xa + dx_max)
            nsub = 8
            x0 = xa
            th0, om0, _al0 = _state(x0, p, side, tc, c0, c1, c2, c3, cc, dd, xa)
            for i in range(1, nsub + 1):
                x1 = xa + (xb - xa) * i / nsub if i < nsub else xb
                th1, om1, _al1 = _state(x1, p, side, tc, c0, c1, c2, c3, cc, dd, xa)
                xe = -1.0
                x_lo = x0  # lower bracket of an impact: past the excursion's top, never the start
                outward = side * om0 > 0.0 or (th0 == 0.0 and om0 == 0.0)
                if outward and side * om1 <= 0.0:  # a maximum of |theta|
                    xm = _root(1, 0.0, 1.0, x0, x1, p, side, tc, c0, c1, c2, c3, cc, dd, xa)
                    thm, _o, _a = _state(xm, p, side, tc, c0, c1, c2, c3, cc, dd, xa)
                    umax = max(umax, side * thm)
                    x_lo = xm
                if side * th1 < -ZERO_TOL * tc:  # rounding-level values wait for the next sample
                    xe = _root(0, 0.0, 1.0, x_lo, x1, p, side, tc, c0, c1, c2, c3, cc, dd, xa)
                    event = EVENT_IMPACT
                elif side * th1 >= 0.5 * math.pi:
                    xe = _root(0, 0.5 * math.pi, -1.0, x0, x1, p, side, tc, c0, c1, c2, c3, cc, dd, xa)
                    event = EVENT_OVERTURN
                elif side * om0 < 0.0 and side * om1 >= 0.0:  # a minimum: did it touch zero?
                    xm = _root(1, 0.0, -1.0, x0, x1, p, side, tc, c0, c1, c2, c3, cc, dd, xa)
                    thm, _o, _a = _state(xm, p, side, tc, c0, c1, c2, c3, cc, dd, xa)
                    if side * thm < -ZERO_TOL * tc:
                        xe = _root(0, 0.0, 1.0, x0, xm, p, side, tc, c0, c1, c2, c3, cc, dd, xa)
                        event = EVENT_IMPACT
                x_stop = xe if event != EVENT_NONE else x1
                while j < t_out.size and t_out[j] <= tk + x_stop:
                    tho, omo, _al = _state(t_out[j] - tk, p, side, tc, c0, c1, c2, c3, cc, dd, xa)
                    th_out[j], om_out[j] = tho, omo
                    j += 1
                if event != EVENT_NONE:
                    th1, om1, _al1 = _state(xe, p, side, tc, c0, c1, c2, c3, cc, dd, xa)
                    umax = max(umax, side * th1)
                    t = tk + xe
                    break
                umax = max(umax, side * th1)
                x0, th0, om0 = x1, th1, om1
            if event == EVENT_NONE:
                xa = xb
                th, om = th1, om1
                t = t_seg_end if xb == x_end else tk + xb
                cc, dd = _constants(xa, th, om, p, side, tc, c0, c1, c2, c3)
        if status != STATUS_OK:
            break
        if event == EVENT_IMPACT:
            impacts += 1
            th = 0.0
            om, side, resting = impact(om1, side, sqrt_r, w_rest)
            continue
        if event == EVENT_OVERTURN:
            overturned = True
            t_ov = t
            th = side * 0.5 * math.pi
            break
        if status != STATUS_OK:
            break
        if free:
            break
        k += 1
        if k < n:
            continue
        # The ground has stopped: the free-rocking energy decides; the mode comes from it.
        ov, extra, um = free_verdict_linear(side * th, side * om, tc, p_base * math.sqrt(1.0 + v_after), r)
        if ov:
            verdict_impacts = impacts + extra
            t_stop = math.inf  # follow the fall for its time, bounded by max_steps
        else:
            umax = max(umax, um)
            if t_stop <= t:
                break
        free = True
    if verdict_impacts >= 0:  # decided by the energy once the ground stopped
        overturned = True
        impacts = verdict_impacts
    if overturned:
        while j < t_out.size:
            th_out[j], om_out[j] = (th if abs(th) == 0.5 * math.pi else math.copysign(0.5 * math.pi, th)), 0.0
            j += 1
    else:
        while j < t_out.size:
            th_out[j], om_out[j] = 0.0, 0.0
            j += 1
    finish(row, overturned, impacts, umax, t_up, t_ov, status, steps, t_quiet)


@njit(nogil=True, cache=True)
def run_batch_linear(
    tc,
    p,
    r,
    scale,
    tn,
    c,
    peak,
    bound,
    cv,
    vpeak,
    vbound,
    v_after,
    rest_tol,
    max_steps,
    t_out,
    rows,
    th_out,
    om_out,
):
    """Many blocks against one forcing (and vertical, see run_block_linear); results into rows
    (BLOCK_DTYPE) and th_out/om_out (blocks x output times); without the GIL, run on threads by
    ``common.run_kernel``."""
    for i in range(tc.size):
        run_block_linear(
            tc[i],
            p[i],
            r[i],
            scale[i],
            tn,
            c,
            peak,
            bound,
            cv,
            vpeak,
            vbound,
            v_after,
            rest_tol,
            max_steps,
            t_out,
            th_out[i],
            om_out[i],
            rows[i],
        )


def compile_groups():
    """run_block_linear's largest callees with the argument types it calls them with, in two
    groups (``compiling.compile_kernel``; the uplift searches are the exact kernel's, cached
    once for both)."""
    from numba import types as nt

    f8, i8 = nt.float64, nt.int64
    a1, a2 = nt.float64[::1], nt.float64[:, ::1]
    return (
        (
            (find_uplift, (a1, a2, a1, a1, i8, f8, f8, f8)),
            (free_verdict_linear, (f8,) * 5),
            (_state, (f8,) * 11),
            (_root, (nt.literal(0),) + (f8,) * 14),
            (_root, (nt.literal(1),) + (f8,) * 14),
        ),
        ((find_uplift_vertical, (a1, a2, a2, a1, a1, a1, a1, i8, f8, f8, f8)),),
    )


def compile_entry():
    """run_batch_linear with the argument types ``common.run_kernel`` calls it with."""
    from numba import typeof
    from numba import types as nt

    from ._common_kernel import BLOCK_DTYPE

    f8, i8, a1, a2 = nt.float64, nt.int64, nt.float64[::1], nt.float64[:, ::1]
    rows = typeof(np.empty(1, BLOCK_DTYPE))
    return run_batch_linear, (a1,) * 5 + (a2, a1, a1, a2, a1, a1, f8, f8, i8, a1, rows, a2, a2)
