"""Numba kernel of the exact solver: paper Eq. (2) with impacts by Eq. (3).

Adaptive Dormand-Prince 8(5,3) steps (DOP853, the tableau in _dop853_tableau), clipped to the
forcing's nodes so that no step crosses a kink of the excitation or a change of
its polynomial piece. Impacts (theta = 0), overturning (|theta| = pi/2) and
turning points (omega = 0) are located on the step map itself by safeguarded
Newton iteration from the step's cubic model, to near machine precision; a step
whose cubic model of omega hides two sign changes is cut between them. Near rest
the impacts accumulate geometrically, and below a velocity threshold the block is put at rest
and waits for a fresh uplift (|a_g| > g tan theta_c). Where the motion is a concave arc
(gravity and ground pulling the block back), the arc to the next impact or forcing node is
taken in one go by the Taylor series of Eq. (2) (_arc), which then cannot hide an event: the
chatter between impacts and the small rocking after the strong shaking, most of a record's
motion (on a pulse's long smooth segments, only the cycles after an impact). Once the ground
stops, the free-rocking energy (which only falls at impacts) decides, and the
time of a fall follows in closed form (incomplete elliptic integrals).

State per block: theta (rad), omega (rad/s) and the pivot side (+1 or -1).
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
    STATUS_STEP_UNDERFLOW,
    ZERO_TOL,
    acc,
    find_uplift,
    find_uplift_vertical,
    finish,
    impact,
)
from ._dop853_tableau import E3, E5, STAGES, A, B, C  # noqa: F401 - the kernel's tableau

#: No vertical acceleration: no segments (one compiled kernel serves with and without one, its
#: vertical branches taken at run time where cv has segments).
NO_VERTICAL = np.empty((0, 2))


@njit(cache=True)
def _f(theta, a, side, tc, p2):
    """Angular acceleration (rad/s^2) of Eq. (2) about the pivot on `side`, ground acceleration a in g."""
    phi = side * tc - theta
    return -p2 * (math.sin(phi) + a * math.cos(phi))


@njit(cache=True)
def _rhs_sc(sp, cp, c, cv, k, s, scale, p2):
    """_f at local time s of segment k from sp, cp = sin and cos of phi = side theta_c - theta,
    with the vertical acceleration (cv) where there is one: p^2 (1 + a_v) and a_h / (1 + a_v)."""
    if cv.shape[0] > 0:
        v = 1.0 + acc(cv, k, s)
        return -(p2 * v) * (sp + scale * (acc(c, k, s) / v) * cp)
    return -p2 * (sp + scale * acc(c, k, s) * cp)


# Taylor coefficients of sin(x)/x and cos(x) in x^2, to x^14
SIN_T = (-1 / 6, 1 / 120, -1 / 5040, 1 / 362880, -1 / 39916800, 1 / 6227020800)
COS_T = (-1 / 2, 1 / 24, -1 / 720, 1 / 40320, -1 / 3628800, 1 / 479001600, -1 / 87178291200)


@njit(cache=True, fastmath={"contract"})
def _stage(s0, c0, phi0, dtheta, a, p2):
    """_f at theta + dtheta, i.e. phi = phi0 - dtheta, from sin(phi0) and cos(phi0).

    Within a step theta moves little. The angle-addition formulas with Taylor series of
    sin and cos of dtheta (to dtheta^10 for |dtheta| <= 0.05, to dtheta^14 up to 0.2 rad;
    truncation below 1e-22) replace two libm calls per stage and shorten the chain of
    dependent operations through the stages.
    """
    x = abs(dtheta)
    if x > 0.2:
        phi = phi0 - dtheta
        return -p2 * (math.sin(phi) + a * math.cos(phi))
    x2 = dtheta * dtheta
    if x <= 0.05:
        sd = -dtheta * (1.0 + x2 * (SIN_T[0] + x2 * (SIN_T[1] + x2 * (SIN_T[2] + x2 * SIN_T[3]))))
        cd = 1.0 + x2 * (COS_T[0] + x2 * (COS_T[1] + x2 * (COS_T[2] + x2 * (COS_T[3] + x2 * COS_T[4]))))
    else:
        sd = -dtheta * (
            1.0
            + x2
            * (
                SIN_T[0]
                + x2 * (SIN_T[1] + x2 * (SIN_T[2] + x2 * (SIN_T[3] + x2 * (SIN_T[4] + x2 * SIN_T[5]))))
            )
        )
        cd = 1.0 + x2 * (
            COS_T[0]
            + x2
            * (
                COS_T[1]
                + x2 * (COS_T[2] + x2 * (COS_T[3] + x2 * (COS_T[4] + x2 * (COS_T[5] + x2 * COS_T[6]))))
            )
        )
    return -p2 * (s0 * cd + c0 * sd + a * (c0 * cd - s0 * sd))


@njit(cache=True, fastmath={"contract"})
def _at_stages(c, k, x1, x2, x3, x4, x5, x6, x7, x8, x9, x10, x11, xe):
    """Segment k's polynomial (rows of c) at the 12 stage times, as 12 independent Horner
    chains (the ground accelerations a step needs, horizontal or vertical)."""
    top = c.shape[1] - 1
    a1 = a2 = a3 = a4 = a5 = a6 = a7 = a8 = a9 = a10 = a11 = ae = c[k, top]
    for m in range(top - 1, -1, -1):
        cm = c[k, m]
        a1, a2, a3, a4 = a1 * x1 + cm, a2 * x2 + cm, a3 * x3 + cm, a4 * x4 + cm
        a5, a6, a7, a8 = a5 * x5 + cm, a6 * x6 + cm, a7 * x7 + cm, a8 * x8 + cm
        a9, a10, a11, ae = a9 * x9 + cm, a10 * x10 + cm, a11 * x11 + cm, ae * xe + cm
    return a1, a2, a3, a4, a5, a6, a7, a8, a9, a10, a11, ae


@njit(cache=True, fastmath={"contract"})
def _step(s, th, om, f1, h, side, tc, p2, c, cv, k, scale, s0, c0):
    """One DOP853 step of size h from local time s of segment k (theta, omega, f = omega';
    s0, c0: sin and cos of phi = side theta_c - theta there).

    cv: the vertical acceleration's coefficients on the same segments, or None (none): a
    stage then sees p^2 (1 + a_v) and a_h / (1 + a_v), the same Eq. (2).

    Returns theta, omega, f at the end and the 5th- and 3rd-order error estimates (per unit
    step) of theta and omega. The stages are written out over the tableau's nonzero entries
    (a_i2 = a_i3 = 0 for i > 3 and b2..b5 = 0, 1-based), in scalars: no stage arrays to allocate
    or index in the innermost loop. The figure that holds this choice is the record kernel
    against its floor in ``python -m benchmarks`` (benchmarks/results/evaluate.md: the example's
    exact map at 2.0x the cost of one RK4 step per sample).
    """
    x1, x2, x3, x4 = s + C[1] * h, s + C[2] * h, s + C[3] * h, s + C[4] * h
    x5, x6, x7, x8 = s + C[5] * h, s + C[6] * h, s + C[7] * h, s + C[8] * h
    x9, x10, x11, xe = s + C[9] * h, s + C[10] * h, s + C[11] * h, s + h
    a1, a2, a3, a4, a5, a6, a7, a8, a9, a10, a11, ae = _at_stages(
        c, k, x1, x2, x3, x4, x5, x6, x7, x8, x9, x10, x11, xe
    )
    q1 = q2 = q3 = q4 = q5 = q6 = q7 = q8 = q9 = q10 = q11 = qe = p2
    if cv.shape[0] > 0:
        v1, v2, v3, v4, v5, v6, v7, v8, v9, v10, v11, ve = _at_stages(
            cv, k, x1, x2, x3, x4, x5, x6, x7, x8, x9, x10, x11, xe
        )
        v1, v2, v3, v4, v5, v6 = 1.0 + v1, 1.0 + v2, 1.0 + v3, 1.0 + v4, 1.0 + v5, 1.0 + v6
        v7, v8, v9, v10, v11, ve = 1.0 + v7, 1.0 + v8, 1.0 + v9, 1.0 + v10, 1.0 + v11, 1.0 + ve
        a1, a2, a3, a4, a5, a6 = a1 / v1, a2 / v2, a3 / v3, a4 / v4, a5 / v5, a6 / v6
        a7, a8, a9, a10, a11, ae = a7 / v7, a8 / v8, a9 / v9, a10 / v10, a11 / v11, ae / ve
        q1, q2, q3, q4, q5, q6 = p2 * v1, p2 * v2, p2 * v3, p2 * v4, p2 * v5, p2 * v6
        q7, q8, q9, q10, q11, qe = p2 * v7, p2 * v8, p2 * v9, p2 * v10, p2 * v11, p2 * ve
    phi0 = side * tc - th
    w0, g0 = om, f1
    w1 = om + h * (A[1, 0] * g0)
    dth = h * (A[1, 0] * w0)
    g1 = _stage(s0, c0, phi0, dth, scale * a1, q1)
    w2 = om + h * (A[2, 0] * g0 + A[2, 1] * g1)
    dth = h * (A[2, 0] * w0 + A[2, 1] * w1)
    g2 = _stage(s0, c0, phi0, dth, scale * a2, q2)
    w3 = om + h * (A[3, 0] * g0 + A[3, 2] * g2)
    dth = h * (A[3, 0] * w0 + A[3, 2] * w2)
    g3 = _stage(s0, c0, phi0, dth, scale * a3, q3)
    w4 = om + h * (A[4, 0] * g0 + A[4, 2] * g2 + A[4, 3] * g3)
    dth = h * (A[4, 0] * w0 + A[4, 2] * w2 + A[4, 3] * w3)
    g4 = _stage(s0, c0, phi0, dth, scale * a4, q4)
    w5 = om + h * (A[5, 0] * g0 + A[5, 3] * g3 + A[5, 4] * g4)
    dth = h * (A[5, 0] * w0 + A[5, 3] * w3 + A[5, 4] * w4)
    g5 = _stage(s0, c0, phi0, dth, scale * a5, q5)
    w6 = om + h * (A[6, 0] * g0 + A[6, 3] * g3 + A[6, 4] * g4 + A[6, 5] * g5)
    dth = h * (A[6, 0] * w0 + A[6, 3] * w3 + A[6, 4] * w4 + A[6, 5] * w5)
    g6 = _stage(s0, c0, phi0, dth, scale * a6, q6)
    w7 = om + h * (A[7, 0] * g0 + A[7, 3] * g3 + A[7, 4] * g4 + A[7, 5] * g5 + A[7, 6] * g6)
    dth = h * (A[7, 0] * w0 + A[7, 3] * w3 + A[7, 4] * w4 + A[7, 5] * w5 + A[7, 6] * w6)
    g7 = _stage(s0, c0, phi0, dth, scale * a7, q7)
    w8 = om + h * (A[8, 0] * g0 + A[8, 3] * g3 + A[8, 4] * g4 + A[8, 5] * g5 + A[8, 6] * g6 + A[8, 7] * g7)
    dth = h * (A[8, 0] * w0 + A[8, 3] * w3 + A[8, 4] * w4 + A[8, 5] * w5 + A[8, 6] * w6 + A[8, 7] * w7)
    g8 = _stage(s0, c0, phi0, dth, scale * a8, q8)
    w9 = om + h * (
        A[9, 0] * g0 + A[9, 3] * g3 + A[9, 4] * g4 + A[9, 5] * g5 + A[9, 6] * g6 + A[9, 7] * g7 + A[9, 8] * g8
    )
    dth = h * (
        A[9, 0] * w0 + A[9, 3] * w3 + A[9, 4] * w4 + A[9, 5] * w5 + A[9, 6] * w6 + A[9, 7] * w7 + A[9, 8] * w8
    )
    g9 = _stage(s0, c0, phi0, dth, scale * a9, q9)
    w10 = om + h * (
        A[10, 0] * g0
        + A[10, 3] * g3
        + A[10, 4] * g4
        + A[10, 5] * g5
        + A[10, 6] * g6
        + A[10, 7] * g7
        + A[10, 8] * g8
        + A[10, 9] * g9
    )
    dth = h * (
        A[10, 0] * w0
        + A[10, 3] * w3
        + A[10, 4] * w4
        + A[10, 5] * w5
        + A[10, 6] * w6
        + A[10, 7] * w7
        + A[10, 8] * w8
        + A[10, 9] * w9
    )
    g10 = _stage(s0, c0, phi0, dth, scale * a10, q10)
    w11 = om + h * (
        A[11, 0] * g0
        + A[11, 3] * g3
        + A[11, 4] * g4
        + A[11, 5] * g5
        + A[11, 6] * g6
        + A[11, 7] * g7
        + A[11, 8] * g8
        + A[11, 9] * g9
        + A[11, 10] * g10
    )
    dth = h * (
        A[11, 0] * w0
        + A[11, 3] * w3
        + A[11, 4] * w4
        + A[11, 5] * w5
        + A[11, 6] * w6
        + A[11, 7] * w7
        + A[11, 8] * w8
        + A[11, 9] * w9
        + A[11, 10] * w10
    )
    g11 = _stage(s0, c0, phi0, dth, scale * a11, q11)
    dth = h * (
        B[0] * w0 + B[5] * w5 + B[6] * w6 + B[7] * w7 + B[8] * w8 + B[9] * w9 + B[10] * w10 + B[11] * w11
    )
    wn = om + h * (
        B[0] * g0 + B[5] * g5 + B[6] * g6 + B[7] * g7 + B[8] * g8 + B[9] * g9 + B[10] * g10 + B[11] * g11
    )
    fn = _stage(s0, c0, phi0, dth, scale * ae, qe)
    e5th = (
        E5[0] * w0
        + E5[5] * w5
        + E5[6] * w6
        + E5[7] * w7
        + E5[8] * w8
        + E5[9] * w9
        + E5[10] * w10
        + E5[11] * w11
        + E5[12] * wn
    )
    e5om = (
        E5[0] * g0
        + E5[5] * g5
        + E5[6] * g6
        + E5[7] * g7
        + E5[8] * g8
        + E5[9] * g9
        + E5[10] * g10
        + E5[11] * g11
        + E5[12] * fn
    )
    e3th = (
        E3[0] * w0
        + E3[5] * w5
        + E3[6] * w6
        + E3[7] * w7
        + E3[8] * w8
        + E3[9] * w9
        + E3[10] * w10
        + E3[11] * w11
        + E3[12] * wn
    )
    e3om = (
        E3[0] * g0
        + E3[5] * g5
        + E3[6] * g6
        + E3[7] * g7
        + E3[8] * g8
        + E3[9] * g9
        + E3[10] * g10
        + E3[11] * g11
        + E3[12] * fn
    )
    return th + dth, wn, fn, e5th, e5om, e3th, e3om


@njit(cache=True)
def _controlled_step(s, th, om, f1, hh, side, tc, p, c, cv, k, scale, rtol, atol, s0, c0):
    """A DOP853 step with error control on theta/theta_c and omega/(p theta_c), as scipy's.

    Returns (accepted, theta, omega, f at the end, next step size).
    """
    thn, wn, fn, e5th, e5om, e3th, e3om = _step(s, th, om, f1, hh, side, tc, p * p, c, cv, k, scale, s0, c0)
    sc1 = atol * tc + rtol * max(abs(th), abs(thn))
    sc2 = atol * p * tc + rtol * max(abs(om), abs(wn))
    e5 = (e5th / sc1) ** 2 + (e5om / sc2) ** 2
    e3 = (e3th / sc1) ** 2 + (e3om / sc2) ** 2
    err = hh * e5 / math.sqrt(2.0 * (e5 + 0.01 * e3)) if e5 + e3 > 0.0 else 0.0
    # step factor 0.9 err^(-1/8), in [0.2, 10] (three square roots are cheaper than pow)
    factor = 0.9 / math.sqrt(math.sqrt(math.sqrt(err))) if err > 0.0 else 10.0
    if not (err <= 1.0):  # rejected (NaN included): shrink
        return False, thn, wn, fn, hh * (max(0.2, factor) if err == err else 0.2)
    return True, thn, wn, fn, hh * min(10.0, max(0.2, factor))


@njit(cache=True)
def _guess(which, target, sgn, lo, hi, th, om, f1, thn, wn, fn, hh, side):
    """Where the cubic Hermite model of g over the whole step [0, hh] (end values and slopes
    of theta, or of omega) crosses zero inside (lo, hi): Newton's starting point."""
    if which == 0.0:
        y0, d0, y1, d1 = th, om, thn, wn
    else:
        y0, d0, y1, d1 = om, f1, wn, fn
    q1 = hh * d0
    q2 = 3.0 * (y1 - y0) - hh * (2.0 * d0 + d1)
    q3 = 2.0 * (y0 - y1) + hh * (d0 + d1)
    for _ in range(48):
        mid = 0.5 * (lo + hi)
        x = mid / hh
        if sgn * (side * (y0 + x * (q1 + x * (q2 + x * q3))) - target) > 0.0:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


@njit(cache=True)
def _locate(
    which, target, sgn, lo0, h, s, th, om, f1, thn, wn, fn, hh, side, tc, p2, c, cv, k, scale, s0, c0
):
    """Smallest sigma in (lo0, h] where g = sgn * (side*theta - target) (which=0) or
    g = sgn * (side*omega - target) (which=1) reaches zero from above, inside a step of
    size hh >= h from local time s that ends at (thn, wn, fn).

    Newton on the step map sigma -> step(sigma) from the cubic model's root, safeguarded
    by bisection; g is known to be positive just after sigma = lo0 and at most zero at
    sigma = h. Ends at the Newton iterate once its correction is below 1e-8 h (the next
    would be below rounding), or at the bracket's upper end once it has collapsed.
    Returns (sigma, theta, omega, omega') there, by Taylor's formula from the last
    evaluated point (within 1e-8 h of it: errors below rounding).
    """
    lo, hi = lo0, h
    sig = _guess(which, target, sgn, lo0, h, th, om, f1, thn, wn, fn, hh, side)
    tol = 4e-16 * (abs(s) + h) + 1e-300
    x = hi
    thm, wm, gm = thn, wn, fn
    for _ in range(100):
        thm, wm, gm, _e1, _e2, _e3, _e4 = _step(s, th, om, f1, sig, side, tc, p2, c, cv, k, scale, s0, c0)
        if which == 0.0:
            g, dg = sgn * (side * thm - target), sgn * side * wm
        else:
            g, dg = sgn * (side * wm - target), sgn * side * gm
        if g > 0.0:
            lo = sig
        else:
            hi = sig
        if hi - lo <= tol:
            x = hi
            break
        new = sig - g / dg if dg != 0.0 else 0.5 * (lo + hi)
        if abs(new - sig) <= 1e-8 * h and lo <= new <= hi:
            x = new  # quadratic convergence: the next correction would be rounding
            break
        if not (lo < new < hi):
            new = 0.5 * (lo + hi)
        sig = new
    d = x - sig
    return x, thm + d * (wm + 0.5 * d * gm), wm + d * gm, gm


@njit(cache=True)
def _fill(t_out, th_out, om_out, j, t0, t1, th0, om0, f0, th1, om1, f1):
    """Quintic Hermite interpolation of theta (from theta, omega and omega' at both ends)
    and its derivative for omega, at output times in (t0, t1]."""
    h = t1 - t0
    while j < t_out.size and t_out[j] <= t1:
        if h > 0.0:
            x = (t_out[j] - t0) / h
            x2, x3 = x * x, x * x * x
            x4, x5 = x3 * x, x3 * x2
            th_out[j] = (
                (1 - 10 * x3 + 15 * x4 - 6 * x5) * th0
                + (x - 6 * x3 + 8 * x4 - 3 * x5) * h * om0
                + (0.5 * x2 - 1.5 * x3 + 1.5 * x4 - 0.5 * x5) * h * h * f0
                + (10 * x3 - 15 * x4 + 6 * x5) * th1
                + (-4 * x3 + 7 * x4 - 3 * x5) * h * om1
                + (0.5 * x3 - x4 + 0.5 * x5) * h * h * f1
            )
            om_out[j] = (
                (-30 * x2 + 60 * x3 - 30 * x4) * th0 / h
                + (1 - 18 * x2 + 32 * x3 - 15 * x4) * om0
                + (x - 4.5 * x2 + 6 * x3 - 2.5 * x4) * h * f0
                + (30 * x2 - 60 * x3 + 30 * x4) * th1 / h
                + (-12 * x2 + 28 * x3 - 15 * x4) * om1
                + (1.5 * x2 - 4 * x3 + 2.5 * x4) * h * f1
            )
        else:
            th_out[j], om_out[j] = th1, om1
        j += 1
    return j


@njit(cache=True)
def _hidden_turn(g0, d0, g1, d1, hh):
    """Where to cut a step inside which g = side*omega crosses zero twice unseen at its ends.

    g is modelled by the cubic Hermite of its end values g0, g1 and slopes d0, d1 (rad/s^2);
    when the cubic has an extremum of the other sign than both ends, the step is cut there,
    so that each part holds one turning point. Returns the cut (s) or -1.
    """
    if g0 * g1 < 0.0:
        return -1.0
    slope = (g1 - g0) / hh  # the cubic strays from the chord by at most hh/4 * this bound:
    if min(abs(g0), abs(g1)) > 0.25 * hh * max(abs(d0 - slope), abs(d1 - slope)):
        return -1.0  # too little to reach zero (most steps end here)
    c1 = hh * d0
    c2 = 3.0 * (g1 - g0) - hh * (2.0 * d0 + d1)
    c3 = 2.0 * (g0 - g1) + hh * (d0 + d1)
    s0 = g0 if g0 != 0.0 else d0
    qa, qb, qc = 3.0 * c3, 2.0 * c2, c1  # slope of the cubic in x = sigma / hh
    r1 = r2 = -1.0
    if qa != 0.0:
        disc = qb * qb - 4.0 * qa * qc
        if disc >= 0.0:
            sq = math.sqrt(disc)
            r1, r2 = (-qb - sq) / (2.0 * qa), (-qb + sq) / (2.0 * qa)
            if r2 < r1:
                r1, r2 = r2, r1
    elif qb != 0.0:
        r1 = -qc / qb
    for x in (r1, r2):
        if 1e-9 < x < 1.0 - 1e-9:
            gx = g0 + x * (c1 + x * (c2 + x * c3))
            if gx * s0 < 0.0 and gx * g1 < 0.0:
                return x * hh
    return -1.0


@njit(cache=True)
def _events(s, th, om, f1, thn, wn, fn, hh, side, tc, p2, c, cv, k, scale, s0, c0):
    """Events inside an accepted step of size hh from local time s, ending at (thn, wn, fn).

    Returns (event, sigma, top, theta, omega, omega'): EVENT_NONE, EVENT_IMPACT or EVENT_OVERTURN,
    at sigma (hh if none) with the state there; top is side*theta at a turning point
    (maximum) inside the step, else 0.
    """
    g0, g1 = side * om, side * wn
    s_lo, top = 0.0, 0.0  # s_lo: lower bracket of an impact, past the excursion's top
    if (g0 > 0.0 or (th == 0.0 and om == 0.0)) and g1 <= 0.0:  # a maximum of side*theta
        s_lo, thm, _w, _g = _locate(
            1.0, 0.0, 1.0, 0.0, hh, s, th, om, f1, thn, wn, fn, hh, side, tc, p2, c, cv, k, scale, s0, c0
        )
        top = side * thm
        if top >= 0.5 * math.pi:
            sig, a, b, d = _locate(
                0.0,
                0.5 * math.pi,
                -1.0,
                0.0,
                s_lo,
                s,
                th,
                om,
                f1,
                thn,
                wn,
                fn,
                hh,
                side,
                tc,
                p2,
                c,
                cv,
                k,
                scale,
                s0,
                c0,
            )
            return EVENT_OVERTURN, sig, 0.0, a, b, d
    elif g0 < 0.0 and g1 > 0.0:  # a minimum of side*theta: did it dip through zero?
        s_min, thm, _w, _g = _locate(
            1.0, 0.0, -1.0, 0.0, hh, s, th, om, f1, thn, wn, fn, hh, side, tc, p2, c, cv, k, scale, s0, c0
        )
        if side * thm < -ZERO_TOL * tc:
            sig, a, b, d = _locate(
                0.0,
                0.0,
                1.0,
                0.0,
                s_min,
                s,
                th,
                om,
                f1,
                thn,
                wn,
                fn,
                hh,
                side,
                tc,
                p2,
                c,
                cv,
                k,
                scale,
                s0,
                c0,
            )
            return EVENT_IMPACT, sig, 0.0, a, b, d
    if side * thn < -ZERO_TOL * tc:  # rounding-level values wait for the next step
        sig, a, b, d = _locate(
            0.0, 0.0, 1.0, s_lo, hh, s, th, om, f1, thn, wn, fn, hh, side, tc, p2, c, cv, k, scale, s0, c0
        )
        return EVENT_IMPACT, sig, top, a, b, d
    if side * thn >= 0.5 * math.pi:
        sig, a, b, d = _locate(
            0.0,
            0.5 * math.pi,
            -1.0,
            0.0,
            hh,
            s,
            th,
            om,
            f1,
            thn,
            wn,
            fn,
            hh,
            side,
            tc,
            p2,
            c,
            cv,
            k,
            scale,
            s0,
            c0,
        )
        return EVENT_OVERTURN, sig, top, a, b, d
    return EVENT_NONE, hh, top, thn, wn, fn


ARC_TERMS = 24  # the most Taylor coefficients of theta a series arc may take
# 1/k and 1/((k+1)(k+2)): the recurrences multiply (a division costs several multiplications)
_INV = np.array([0.0] + [1.0 / kk for kk in range(1, ARC_TERMS)])
_INV2 = np.array([1.0 / ((kk + 1) * (kk + 2)) for kk in range(ARC_TERMS)])
_TH, _SN, _CS, _HZ, _VT = 0, 1, 2, 3, 4  # the rows of _arc's work array


@njit(cache=True, fastmath={"contract"})
def _shifted(c, k, s, w, row):
    """Segment k's polynomial re-expanded about local time s (a Taylor shift) into row `row`
    of w: w[row, m] multiplies tau^m, tau = time since s. Returns the degree."""
    d = c.shape[1] - 1
    for m in range(d + 1):
        w[row, m] = c[k, m]
    for i in range(d):
        for m in range(d - 1, i - 1, -1):
            w[row, m] += s * w[row, m + 1]
    return d


@njit(cache=True, fastmath={"contract"})
def _taylor(w, n, x):
    """The series sum(w[_TH, m] tau^m, m <= n) and its first two derivatives at tau = x."""
    y = d1 = d2 = 0.0
    for m in range(n, -1, -1):
        d2 = d2 * x + d1
        d1 = d1 * x + y
        y = y * x + w[_TH, m]
    return y, d1, 2.0 * d2


@njit(cache=True, fastmath={"contract"})
def _series_root(w, n, order, hi, x, sgn):
    """The zero in (0, hi) of the series (order 0) or of its slope (order 1), which falls
    from sgn > 0 just above 0 to sgn < 0 at hi, once: Halley's iteration for the series (its
    second derivative is at hand), Newton's for the slope, safeguarded by bisection; a
    correction below 1e-9 x is the last (the next would be rounding)."""
    lo = 0.0
    for _ in range(60):
        y, d1, d2 = _taylor(w, n, x)
        if sgn * (y if order == 0.0 else d1) > 0.0:
            lo = x
        else:
            hi = x
        if order == 0.0:
            den = 2.0 * d1 * d1 - y * d2
            new = x - 2.0 * y * d1 / den if den != 0.0 else 0.5 * (lo + hi)
        else:
            new = x - d1 / d2 if d2 != 0.0 else 0.5 * (lo + hi)
        if abs(new - x) <= 1e-9 * x and lo <= new <= hi:
            return new
        if not (lo < new < hi):
            new = 0.5 * (lo + hi)
        if hi - lo <= 4e-16 * hi:
            return new
        x = new
    return x


ARC_DECLINED, ARC_SEGMENT, ARC_IMPACT = -1, 0, 1  # what _arc did
ARC_MAX_PH = 0.3  # the longest arc horizon, in 1/p: beyond it the steps are cheaper than the series


@njit(cache=True, inline="always")  # inlined in run_block: a call per arc costs 14 % of a record scan
def _arc(s, th0, v, side, sp, cp, tc, p, c, cv, k, scale, room, rtol, atol, umax, w):
    """The motion from (theta0, omega = v) on pivot `side`, at local time s of segment k, to the
    next impact or to the segment's end (`room` s away), whichever comes first, in one go: the
    Taylor series of Eq. (2) about the start. Its coefficients follow from the recurrences of
    sin and cos of phi = side theta_c - theta, started from sp, cp (no libm call).

    Taken only where it cannot hide an event: the arc is concave (side theta'' < 0, gravity and
    ground pulling back, |theta''| above half its start value over the horizon by a bound on the
    series' tail), so it holds at most one turning point and one return to theta = 0, placed by
    bounds from the start's curvature; and only where the series has converged over the horizon:
    its last two terms below 1 % of the step tolerances (rtol, atol on theta/theta_c and
    omega/(p theta_c), as the steps' error control). That is most of a record's motion: the
    chatter between impacts and the small rocking that follows the strong shaking.

    Returns (what, duration, theta, omega, omega' at its end, its top side*theta or 0 where that
    cannot exceed umax, sin and cos of phi at its end from their series): what is ARC_IMPACT
    (theta = 0 at the end), ARC_SEGMENT (the segment's end) or ARC_DECLINED (take steps).
    w: the work array (5 x ARC_TERMS) for the coefficients of theta, sin, cos and the two
    forcings, rows _TH, _SN, _CS, _HZ, _VT (one array, not five: numba counts the references
    to each array a call passes on, atomically, and those counts took a fifth of a record
    map's time)."""
    declined = (ARC_DECLINED, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    p2 = p * p
    # first the start's curvature alone: most declined arcs are declined here, cheaply
    v0 = 1.0 + (acc(cv, k, s) if cv.shape[0] > 0 else 0.0)
    q = -0.5 * p2 * side * (v0 * sp + scale * acc(c, k, s) * cp)
    u0, w0 = side * th0, side * v  # on the pivot's side: u0 >= 0, q < 0 wanted
    if not (q < 0.0 and u0 >= 0.0 and (u0 > 0.0 or w0 > 0.0)):
        return declined
    a2 = -q
    t_est = (w0 + math.sqrt(w0 * w0 + 4.0 * a2 * u0)) / (2.0 * a2)  # the return at the start's curvature
    t_max = min(room, 2.0 * t_est)  # the horizon over which the series is bounded
    if p * t_max > ARC_MAX_PH:  # a long horizon: the series would need many terms
        return declined
    if c.shape[1] == 2:  # a record: linear between samples
        dh = 1
        w[_HZ, 0], w[_HZ, 1] = scale * (c[k, 0] + s * c[k, 1]), scale * c[k, 1]
    else:
        dh = _shifted(c, k, s, w, _HZ)
        for m in range(dh + 1):
            w[_HZ, m] *= scale
    dv = 0
    if cv.shape[0] > 0:
        dv = _shifted(cv, k, s, w, _VT)
    else:
        w[_VT, 0] = 0.0
    w[_VT, 0] += 1.0  # 1 + a_v: gravity and the vertical
    w[_SN, 0], w[_CS, 0] = sp, cp
    w[_TH, 0], w[_TH, 1] = th0, v
    w[_TH, 2] = -0.5 * p2 * (w[_VT, 0] * w[_SN, 0] + w[_HZ, 0] * w[_CS, 0])
    tail = 0.0  # bounds |theta'' - theta''(0)| / 2 over [0, t_max]
    tol_th = 0.01 * (atol * tc + rtol * (u0 + a2 * t_max * t_max))
    tol_om = 0.01 * (atol * p * tc + rtol * (abs(w0) + 2.0 * a2 * t_max))
    n, term, last_th, last_om = 2, math.inf, math.inf, math.inf
    pw = 1.0  # t_max^(n-2)
    for kk in range(1, ARC_TERMS - 2):
        sk, ck = 0.0, 0.0
        for j in range(1, kk + 1):  # sin' = -cos theta', cos' = sin theta'
            sk -= j * w[_TH, j] * w[_CS, kk - j]
            ck += j * w[_TH, j] * w[_SN, kk - j]
        w[_SN, kk], w[_CS, kk] = sk * _INV[kk], ck * _INV[kk]
        f = w[_VT, 0] * w[_SN, kk]  # 1 + a_v times sin: gravity and the vertical
        for m in range(1, min(dv, kk) + 1):
            f += w[_VT, m] * w[_SN, kk - m]
        if dh == 1:  # a record: linear between samples
            f += w[_HZ, 0] * w[_CS, kk]
            f += w[_HZ, 1] * w[_CS, kk - 1]
        else:
            for m in range(min(dh, kk) + 1):
                f += w[_HZ, m] * w[_CS, kk - m]
        n = kk + 2
        w[_TH, n] = -p2 * f * _INV2[kk]
        pw *= t_max
        term = 0.5 * n * (n - 1) * abs(w[_TH, n]) * pw
        tail += term
        if tail > 0.5 * a2:
            return declined
        d_th = abs(w[_TH, n]) * pw * t_max * t_max  # the last term's share of theta and of omega
        d_om = n * abs(w[_TH, n]) * pw * t_max
        if d_th + last_th <= tol_th and d_om + last_om <= tol_om:  # two terms in a row: a term
            break  # may vanish by symmetry alone
        last_th, last_om = d_th, d_om
    if not (d_th + last_th <= tol_th and d_om + last_om <= tol_om):  # not converged in ARC_TERMS
        return declined
    # with |theta''| >= (1 - tail / a2) |theta''(0)|, the return comes before t_ret
    a_lo = a2 - tail
    t_ret = (w0 + math.sqrt(w0 * w0 + 4.0 * a_lo * u0)) / (2.0 * a_lo) * (1.0 + 1e-9)
    if t_ret <= t_max:
        what, dur = ARC_IMPACT, t_ret
    elif t_max == room:
        what, dur = ARC_SEGMENT, room
        y, wn, fn = _taylor(w, n, room)
        if side * y <= 0.0:  # the return falls inside after all
            what = ARC_IMPACT
    else:
        return declined
    if what == ARC_IMPACT:
        dur = _series_root(w, n, 0.0, dur, min(t_est, 0.999 * dur), side)
        y, wn, fn = _taylor(w, n, dur)
    if side * y >= 0.5 * math.pi:  # lying down: the steps locate the fall
        return declined
    top = 0.0
    # a turning point inside, and one that may raise umax (the rise is at most w0^2 / (4 a_lo))
    if w0 > 0.0 and side * wn < 0.0 and u0 + w0 * w0 / (4.0 * a_lo) * (1.0 + 1e-9) > umax:
        t_top = _series_root(w, n, 1.0, dur, min(w0 / (2.0 * a2), 0.999 * dur), side)
        top = side * _taylor(w, n, t_top)[0]
        if top >= 0.5 * math.pi:
            return declined
    s_end = c_end = 0.0  # sin and cos of phi at the end: their series, to the order of theta's
    for m in range(n - 2, -1, -1):
        s_end, c_end = s_end * dur + w[_SN, m], c_end * dur + w[_CS, m]
    return what, dur, (0.0 if what == ARC_IMPACT else y), wn, fn, top, s_end, c_end


@njit(cache=True)
def _attempt(s, th, om, f1, hh, side, tc, p, c, cv, k, scale, rtol, atol, sp, cp):
    """One controlled step of size hh from local time s and the events inside it.

    Returns (done, h, event, sigma, top, theta, omega, omega'): done is False where the step was
    rejected or is cut before a hidden turn (h: the size to try next), else the step's events
    as _events gives them and h the size the error control proposes next.
    """
    ok, thn, wn, fn, h = _controlled_step(s, th, om, f1, hh, side, tc, p, c, cv, k, scale, rtol, atol, sp, cp)
    if not ok:
        return False, h, EVENT_NONE, 0.0, 0.0, thn, wn, fn
    cut = _hidden_turn(side * om, side * f1, side * wn, side * fn, hh)
    if cut > 0.0:
        return False, cut, EVENT_NONE, 0.0, 0.0, thn, wn, fn
    event, sig, top, thn, wn, fn = _events(
        s, th, om, f1, thn, wn, fn, hh, side, tc, p * p, c, cv, k, scale, sp, cp
    )
    return True, h, event, sig, top, thn, wn, fn


@njit(cache=True)
def friction_ratio(theta, omega, alpha, a, side, tc, p2, av=0.0):
    """|H| / V, the ratio of horizontal to normal contact force the pivot must carry (the
    friction coefficient rocking needs), at state (theta, omega, alpha = theta''), horizontal
    and vertical ground accelerations a and av (g, av upwards). The centre of mass sits at R (-sin phi,
    cos phi) from the pivot, phi = side theta_c - theta, R = 3 g / (4 p^2); H = m (a g + x''),
    V = m ((1 + av) g + y''). Infinite where V <= 0 (the block would leave the ground)."""
    phi = side * tc - theta
    return _friction(math.sin(phi), math.cos(phi), omega, alpha, a, p2, av)


@njit(cache=True)
def _friction(sp, cp, omega, alpha, a, p2, av):
    """friction_ratio from sin and cos of phi."""
    k = 0.75 / p2
    h = a + k * (cp * alpha + sp * omega * omega)
    v = (1.0 + av) + k * (sp * alpha - cp * omega * omega)
    return abs(h) / v if v > 0.0 else math.inf


@njit(cache=True)
def _hold(t_out, th_out, om_out, j, t1, th, om):
    """Constant state (rest, or lying overturned) for output times up to t1."""
    while j < t_out.size and t_out[j] <= t1:
        th_out[j], om_out[j] = th, om
        j += 1
    return j


@njit(cache=True)
def free_verdict(u, v, tc, p2, r):
    """After the shaking: does the free-rocking block overturn, and how?

    u = |theta|, v = outward angular velocity, on the current pivot. Energy
    E = v^2/2 + p^2 cos(theta_c - u) is conserved between impacts and only falls at
    them; the block passes the top (u = theta_c) iff E > p^2 there.
    Returns (overturns, further impacts before overturning or to the largest excursion,
    largest |theta| still to come in rad).
    """
    e = 0.5 * v * v + p2 * math.cos(tc - u)
    if u > tc and (v >= 0.0 or e <= p2):
        return True, 0, math.pi / 2
    if u <= tc and v > 0.0:
        if e > p2:
            return True, 0, math.pi / 2
        umax = tc - math.acos(min(1.0, e / p2))
    else:
        umax = u
    # next impact, then a fresh half-cycle with the energy left after it
    e2 = p2 * math.cos(tc) + r * (e - p2 * math.cos(tc))
    if e2 > p2:
        return True, 1, math.pi / 2
    umax = max(umax, tc - math.acos(min(1.0, e2 / p2)))
    return False, 0, umax


@njit(cache=True)
def carlson_rf(x, y, z):
    """Carlson's symmetric elliptic integral R_F(x, y, z) (x, y, z >= 0, at most one zero), by
    the duplication theorem and its fifth-order series (truncation below 1e-18)."""
    for _ in range(100):
        mu = (x + y + z) / 3.0
        if max(abs(x - mu), abs(y - mu), abs(z - mu)) <= 1e-3 * mu:
            break
        sx, sy, sz = math.sqrt(x), math.sqrt(y), math.sqrt(z)
        lam = sx * sy + sy * sz + sz * sx
        x, y, z = 0.25 * (x + lam), 0.25 * (y + lam), 0.25 * (z + lam)
    mu = (x + y + z) / 3.0
    dx, dy = 1.0 - x / mu, 1.0 - y / mu
    dz = -dx - dy
    e2, e3 = dx * dy - dz * dz, dx * dy * dz
    return (1.0 - e2 / 10.0 + e3 / 14.0 + e2 * e2 / 24.0 - 3.0 * e2 * e3 / 44.0) / math.sqrt(mu)


@njit(cache=True)
def _travel(x, q, kin):
    """p times the free-rocking time from the top's level to x = (u - theta_c) / 2.

    With psi = u - theta_c, Eq. (2) without ground motion is psi'' = p^2 sin(psi); at energy
    E = psi'^2 / 2 + p^2 cos(psi) the time is dt = dx / (p sqrt(q + sin^2 x)), q = (E - p^2)
    / (2 p^2): an incomplete elliptic integral of the first kind. q > 0 (the block passes
    the top): from x = 0, odd in x. q < 0: from the turning point sin(x*)^2 = -q, for |x|.
    kin = q + sin^2 x = psi'^2 / (4 p^2) >= 0, passed in so that no cancellation spoils it
    near a turning point.
    """
    if q > 0.0:
        sx, cx = math.sin(x), math.cos(x)
        return sx * carlson_rf(q * cx * cx, kin, q)
    k2 = -q  # sin(x*)^2; with cos(x) = cos(x*) cos(beta): sin(beta)^2 = kin / cos(x*)^2
    sb2 = min(1.0, kin / (1.0 - k2))
    cx = math.cos(x)
    return math.sqrt(sb2) * carlson_rf(k2 * cx * cx / (1.0 - k2), k2 + kin, k2)


@njit(cache=True)
def fall_time(u, v, tc, p, r, extra):
    """Time (s) for a block overturning in free rocking (free_verdict says so, with `extra`
    impacts first) to reach |theta| = pi/2, from u = side*theta, v = side*omega; -1 near the
    separatrix (E within 1e-9 p^2 of the top's energy), where the caller integrates."""
    p2 = p * p
    xa, x_fall, x_rest = 0.5 * (u - tc), 0.5 * (0.5 * math.pi - tc), -0.5 * tc
    kin_a = v * v / (4.0 * p2)
    q = kin_a - math.sin(xa) ** 2  # (E - p^2) / (2 p^2), free of the cancellation in E - p^2
    if abs(q) < 5e-10:
        return -1.0
    kin_fall = max(0.0, q + math.sin(x_fall) ** 2)
    kin_rest = max(0.0, q + math.sin(x_rest) ** 2)
    if extra == 0:
        if v >= 0.0 or q > 0.0:  # straight out (over the top if q > 0)
            return abs(_travel(x_fall, q, kin_fall) - _travel(xa, q, kin_a)) / p
        # in to the turning point, then out
        return (_travel(xa, q, kin_a) + _travel(x_fall, q, kin_fall)) / p
    # to the impact (out to a turning point first if moving out below the top) ...
    if v > 0.0:
        first = _travel(xa, q, kin_a) + _travel(x_rest, q, kin_rest)
    else:
        first = abs(_travel(x_rest, q, kin_rest) - _travel(xa, q, kin_a))
    # ... then over the top on the other pivot with the energy the impact leaves
    # (E2 - p^2) / (2 p^2) with E2 = p^2 cos(tc) + r (E - p^2 cos(tc)), E - p^2 cos(tc) the
    # kinetic energy at the impact
    q2 = r * (kin_a + math.sin(tc - 0.5 * u) * math.sin(0.5 * u)) - math.sin(x_rest) ** 2
    if q2 < 5e-10:
        return -1.0
    return (
        first
        + _travel(x_fall, q2, q2 + math.sin(x_fall) ** 2)
        - _travel(x_rest, q2, q2 + math.sin(x_rest) ** 2)
    ) / p


@njit(cache=True)
def run_block(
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
    rtol,
    atol,
    rest_tol,
    max_steps,
    series,
    t_out,
    th_out,
    om_out,
    row,
):
    """Simulate one block from rest under scale * forcing; the outcome goes into ``row``
    (BLOCK_DTYPE: t_quiet is the time from which the block rests for good before the ground
    stops, integration skipped, else NaN) and theta/omega at t_out into th_out/om_out.

    cv, vpeak, vbound: the vertical acceleration on the same segments and its bounds (no rows:
    none, its branches not taken); v_after: the vertical acceleration (g) after the last
    node (free rocking then sees p^2 (1 + v_after)). series: concave arcs by their Taylor
    series (_arc) where they apply."""
    p2 = p * p
    n = c.shape[0]
    sqrt_r = math.sqrt(r)
    thr = math.tan(tc)
    w_rest = rest_tol * p * tc
    impacts, steps, status = 0, 0, STATUS_OK
    umax, t_up, t_ov, t_quiet = 0.0, math.nan, math.nan, math.nan
    fr = 0.0  # the largest friction ratio the contact needs while the block rocks
    overturned = False
    j, k = np.int64(0), np.int64(0)  # not literals: one compiled specialization of the callees
    t = tn[0]
    resting = True
    th, om, side = 0.0, 0.0, 1.0
    sp, cp = 0.0, 1.0  # sin and cos of phi = side theta_c - theta, set where theta is
    h = 0.02 / p
    t_stop = t_out[t_out.size - 1] if t_out.size > 0 else -math.inf
    sin_tc, cos_tc = math.sin(tc), math.cos(tc)
    linear = c.shape[1] == 2  # a record: linear between samples
    series_sc = 0  # arcs in a row whose end sin and cos came from their series
    work = np.empty((5, ARC_TERMS))  # _arc's coefficients
    while True:
        if resting:
            if cv.shape[0] > 0:
                k_up, t_u = find_uplift_vertical(tn, c, cv, peak, bound, vpeak, vbound, k, t, scale, thr)
            else:
                k_up, t_u = find_uplift(tn, c, peak, bound, k, t, scale, thr)
            if k_up < 0:
                if t < tn[n]:
                    t_quiet = t  # nothing left in the record can lift it: stop here
                break
            j = _hold(t_out, th_out, om_out, j, t_u, 0.0, 0.0)
            k, t = k_up, t_u
            s0 = t - tn[k]
            side = -1.0 if scale * acc(c, k, s0) > 0.0 else 1.0
            th, om = 0.0, 0.0
            sp, cp = side * sin_tc, cos_tc
            resting = False
            if math.isnan(t_up):
                t_up = t
        tk, t_end_seg = tn[k], tn[k + 1]
        f1 = _rhs_sc(sp, cp, c, cv, k, t - tk, scale, p2)
        while t < t_end_seg:
            if steps >= max_steps:
                status = STATUS_MAX_STEPS
                break
            s = t - tk
            what = ARC_DECLINED
            # a concave arc to the next impact or the segment's end in one go? On a record's
            # linear segments from anywhere; on a pulse's smooth ones, whose steps are long and
            # cheap, only the cycles that follow an impact (the chatter)
            if series and (th == 0.0 or linear):
                what, sig, thn, wn, fn, top, sp_arc, cp_arc = _arc(
                    s, th, om, side, sp, cp, tc, p, c, cv, k, scale, t_end_seg - t, rtol, atol, umax, work
                )
            if what != ARC_DECLINED:
                steps += 1
                event, hh = (EVENT_IMPACT if what == ARC_IMPACT else EVENT_NONE), sig
                if what == ARC_SEGMENT:
                    hh = t_end_seg - t  # ends exactly at the node
            else:
                hh = min(h, t_end_seg - t)
                if hh <= 1e-15 * max(1.0, abs(t)):
                    if t_end_seg - t <= 1e-13 * max(1.0, abs(t)):
                        t = t_end_seg
                        break
                    status = STATUS_STEP_UNDERFLOW
                    break
                done, h, event, sig, top, thn, wn, fn = _attempt(
                    s, th, om, f1, hh, side, tc, p, c, cv, k, scale, rtol, atol, sp, cp
                )
                steps += 1
                if not done:
                    continue
            umax = max(umax, top, side * thn)
            s_end = t + sig - tk
            av = acc(cv, k, s_end) if cv.shape[0] > 0 else 0.0
            if thn == 0.0:  # at an impact: phi = side theta_c
                sp, cp = side * sin_tc, cos_tc
            elif what == ARC_SEGMENT and series_sc < 16:  # from the arc's series, fresh from libm
                sp, cp = sp_arc, cp_arc  # every 16 arcs, so that no drift builds up
                series_sc += 1
            else:  # sin and cos of phi at the step's end serve the friction and the next step
                series_sc = 0
                sp, cp = math.sin(side * tc - thn), math.cos(side * tc - thn)
            fr = max(fr, _friction(sp, cp, wn, fn, scale * acc(c, k, s_end), p2, av))
            if j < t_out.size:  # output times left to fill (a map asks for none)
                j = _fill(t_out, th_out, om_out, j, t, t + sig, th, om, f1, thn, wn, fn)
            t = t + sig if event != EVENT_NONE else (t_end_seg if hh == t_end_seg - t else t + sig)
            th, om, f1 = thn, wn, fn
            if event == EVENT_IMPACT:
                th = 0.0
                impacts += 1
                # the rest threshold follows gravity times 1 + a_v (as p does)
                w = w_rest * math.sqrt(1.0 + acc(cv, k, t - tk)) if cv.shape[0] > 0 else w_rest
                om, side, resting = impact(om, side, sqrt_r, w)
                if resting:
                    break
                sp, cp = side * sin_tc, cos_tc
                f1 = _rhs_sc(sp, cp, c, cv, k, t - tk, scale, p2)
            elif event == EVENT_OVERTURN:
                overturned = True
                t_ov = t
                th = side * 0.5 * math.pi
                break
        if status != STATUS_OK or overturned:
            break
        if resting:
            continue
        k += 1
        if k < n:
            continue
        # The ground has stopped: the free-rocking energy decides (gravity times 1 + v_after).
        p_free = p * math.sqrt(1.0 + v_after)
        ov, extra, um = free_verdict(side * th, side * om, tc, p_free * p_free, r)
        t_fall = fall_time(side * th, side * om, tc, p_free, r, extra) if ov and t_stop <= t else -1.0
        if t_fall >= 0.0:  # no time history wanted: the fall's time in closed form
            t_ov = t + t_fall
        elif ov or t_stop > t:
            f_over, f_imp, f_umax, f_tov, f_steps, j = _free_phase(
                tc,
                p_free,
                r,
                sqrt_r,
                t,
                th,
                om,
                side,
                rtol,
                atol,
                w_rest * (p_free / p),
                max_steps - steps,
                math.inf if ov else t_stop,
                t_out,
                th_out,
                om_out,
                j,
            )
            steps += f_steps
            if ov:
                t_ov = f_tov
            else:
                um = max(um, f_umax)
        if ov:
            overturned = True
            impacts += extra
            th = side * 0.5 * math.pi if extra % 2 == 0 else -side * 0.5 * math.pi
        else:
            umax = max(umax, um)
        break
    j = _hold(t_out, th_out, om_out, j, math.inf, th if overturned else 0.0, 0.0)
    finish(row, overturned, impacts, umax, t_up, t_ov, status, steps, t_quiet)
    row.friction_ratio = fr


@njit(cache=True)
def _free_phase(
    tc, p, r, sqrt_r, t, th, om, side, rtol, atol, w_rest, max_steps, t_stop, t_out, th_out, om_out, j
):
    """Unforced rocking after the shaking, to the fall or to t_stop (for the time history)."""
    # no ground motion: one zero segment, no vertical (arrays and index of the same types as
    # the shaking's, so that the stepper is compiled once)
    none, k0 = np.zeros((1, 2)), np.int64(0)
    no_vertical = np.empty((0, 2))  # not the global: a global array compiles as another type
    p2 = p * p
    steps, impacts = 0, 0
    umax, t_ov = 0.0, math.nan
    h = 0.02 / p
    f1 = _f(th, 0.0, side, tc, p2)
    while steps < max_steps and t < t_stop:
        if om == 0.0 and th == 0.0:
            break
        hh = min(h, t_stop - t)
        sp, cp = math.sin(side * tc - th), math.cos(side * tc - th)
        done, h, event, sig, top, thn, wn, fn = _attempt(
            0.0, th, om, f1, hh, side, tc, p, none, no_vertical, k0, 0.0, rtol, atol, sp, cp
        )
        steps += 1
        if not done:
            continue
        umax = max(umax, top, side * thn)
        if j < t_out.size:
            j = _fill(t_out, th_out, om_out, j, t, t + sig, th, om, f1, thn, wn, fn)
        t += sig
        th, om, f1 = thn, wn, fn
        if event == EVENT_IMPACT:
            th = 0.0
            impacts += 1
            om, side, at_rest = impact(om, side, sqrt_r, w_rest)
            if at_rest:
                break
            f1 = _f(th, 0.0, side, tc, p2)
        elif event == EVENT_OVERTURN:
            t_ov = t
            th = side * 0.5 * math.pi
            return True, impacts, umax, t_ov, steps, _hold(t_out, th_out, om_out, j, math.inf, th, 0.0)
    return False, impacts, umax, t_ov, steps, j


@njit(nogil=True, cache=True)
def run_batch(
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
    rtol,
    atol,
    rest_tol,
    max_steps,
    series,
    t_out,
    rows,
    th_out,
    om_out,
):
    """Many blocks (or amplitude scales) against one forcing (and vertical, see run_block);
    results into rows (BLOCK_DTYPE) and th_out/om_out (blocks x times). It releases the GIL:
    ``common.run_kernel`` runs shares of the blocks on threads (no parfor to compile)."""
    for i in range(tc.size):
        run_block(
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
            rtol,
            atol,
            rest_tol,
            max_steps,
            series,
            t_out,
            th_out[i],
            om_out[i],
            rows[i],
        )


def compile_groups():
    """run_block's largest callees with the argument types it calls them with, in two groups of
    about equal compile time (5-6 s each on 2 cores): ``compiling.compile_kernel`` compiles the
    second in a helper process into numba's cache while this one compiles the first, and
    run_block then links both from the cache instead of compiling them one after the other."""
    from numba import types as nt

    f8, i8 = nt.float64, nt.int64
    a1, a2 = nt.float64[::1], nt.float64[:, ::1]
    return (
        (
            (_attempt, (f8,) * 8 + (a2, a2, i8) + (f8,) * 5),
            (_free_phase, (f8,) * 11 + (i8, f8, a1, a1, a1, i8)),
        ),
        (
            (find_uplift_vertical, (a1, a2, a2, a1, a1, a1, a1, i8, f8, f8, f8)),
            (find_uplift, (a1, a2, a1, a1, i8, f8, f8, f8)),
            (_series_root, (a2, i8, f8, f8, f8, f8)),
            (_taylor, (a2, i8, f8)),
            (fall_time, (f8,) * 5 + (i8,)),
            (free_verdict, (f8,) * 5),
            (_fill, (a1, a1, a1, i8) + (f8,) * 8),
            (_hold, (a1, a1, a1, i8, f8, f8, f8)),
            (_rhs_sc, (f8, f8, a2, a2, i8, f8, f8, f8)),
            (_friction, (f8,) * 7),
        ),
    )


def compile_entry():
    """run_batch with the argument types ``common.run_kernel`` calls it with (compiled last: it
    links every group)."""
    from numba import typeof
    from numba import types as nt

    from ._common_kernel import BLOCK_DTYPE

    f8, a1, a2 = nt.float64, nt.float64[::1], nt.float64[:, ::1]
    rows = typeof(np.empty(1, BLOCK_DTYPE))
    return run_batch, (a1,) * 5 + (a2, a1, a1, a2, a1, a1) + (f8,) * 4 + (
        nt.int64,
        nt.boolean,
        a1,
        rows,
        a2,
        a2,
    )
