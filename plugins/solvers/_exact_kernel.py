"""Numba kernel of the exact solver: paper Eq. (2) with impacts by Eq. (3).

Adaptive Dormand-Prince 5(4) steps, clipped to the forcing's nodes so no step
crosses a kink of the excitation. Impacts (theta = 0), overturning
(|theta| = pi/2) and turning points (omega = 0) are located on the step map
itself by safeguarded Newton iteration, to near machine precision. Near rest the
impacts accumulate geometrically; below a velocity threshold the block is put
at rest and waits for a fresh uplift (|a_g| > g tan theta_c). Once the ground
stops, the free-rocking energy (which only falls at impacts) decides.

State per block: theta (rad), omega (rad/s) and the pivot side (+1 or -1).
"""

import math

from numba import njit, prange

from ._common_kernel import (MODE_NONE, STATUS_MAX_STEPS, STATUS_OK, STATUS_STEP_UNDERFLOW,
                             ZERO_TOL, alloc_outputs, find_uplift, impact, store)

# Dormand-Prince 5(4) tableau (checked against scipy's RK45 in the tests)
C2, C3, C4, C5 = 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0
A21 = 1.0 / 5.0
A31, A32 = 3.0 / 40.0, 9.0 / 40.0
A41, A42, A43 = 44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0
A51, A52, A53, A54 = 19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0
A61, A62, A63, A64, A65 = (9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0,
                           -5103.0 / 18656.0)
B1, B3, B4, B5, B6 = 35.0 / 384.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0
E1, E3, E4, E5, E6, E7 = (71.0 / 57600.0, -71.0 / 16695.0, 71.0 / 1920.0, -17253.0 / 339200.0,
                          22.0 / 525.0, -1.0 / 40.0)


@njit(cache=True)
def _f(theta, a, side, tc, p2):
    """Angular acceleration (rad/s^2) of Eq. (2) about the pivot on `side`, ground acceleration a in g."""
    phi = side * tc - theta
    return -p2 * (math.sin(phi) + a * math.cos(phi))


@njit(cache=True)
def _a(s, c0, c1, c2, c3, scale):
    return scale * (c0 + s * (c1 + s * (c2 + s * c3)))


@njit(cache=True)
def _step(s, th, om, f1, h, side, tc, p2, c0, c1, c2, c3, scale):
    """One DP5 step of size h from local time s. Returns theta, omega, f at the end, errors."""
    w1, g1 = om, f1
    th2 = th + h * A21 * w1
    w2 = om + h * A21 * g1
    g2 = _f(th2, _a(s + C2 * h, c0, c1, c2, c3, scale), side, tc, p2)
    th3 = th + h * (A31 * w1 + A32 * w2)
    w3 = om + h * (A31 * g1 + A32 * g2)
    g3 = _f(th3, _a(s + C3 * h, c0, c1, c2, c3, scale), side, tc, p2)
    th4 = th + h * (A41 * w1 + A42 * w2 + A43 * w3)
    w4 = om + h * (A41 * g1 + A42 * g2 + A43 * g3)
    g4 = _f(th4, _a(s + C4 * h, c0, c1, c2, c3, scale), side, tc, p2)
    th5 = th + h * (A51 * w1 + A52 * w2 + A53 * w3 + A54 * w4)
    w5 = om + h * (A51 * g1 + A52 * g2 + A53 * g3 + A54 * g4)
    g5 = _f(th5, _a(s + C5 * h, c0, c1, c2, c3, scale), side, tc, p2)
    th6 = th + h * (A61 * w1 + A62 * w2 + A63 * w3 + A64 * w4 + A65 * w5)
    w6 = om + h * (A61 * g1 + A62 * g2 + A63 * g3 + A64 * g4 + A65 * g5)
    g6 = _f(th6, _a(s + h, c0, c1, c2, c3, scale), side, tc, p2)
    thn = th + h * (B1 * w1 + B3 * w3 + B4 * w4 + B5 * w5 + B6 * w6)
    wn = om + h * (B1 * g1 + B3 * g3 + B4 * g4 + B5 * g5 + B6 * g6)
    g7 = _f(thn, _a(s + h, c0, c1, c2, c3, scale), side, tc, p2)
    eth = h * (E1 * w1 + E3 * w3 + E4 * w4 + E5 * w5 + E6 * w6 + E7 * wn)
    eom = h * (E1 * g1 + E3 * g3 + E4 * g4 + E5 * g5 + E6 * g6 + E7 * g7)
    return thn, wn, g7, eth, eom


@njit(cache=True)
def _controlled_step(s, th, om, f1, hh, side, tc, p, c0, c1, c2, c3, scale, rtol, atol):
    """A DP5 step with error control on theta/theta_c and omega/(p theta_c).

    Returns (accepted, theta, omega, f at the end, next step size).
    """
    thn, wn, fn, eth, eom = _step(s, th, om, f1, hh, side, tc, p * p, c0, c1, c2, c3, scale)
    sc1 = atol * tc + rtol * max(abs(th), abs(thn))
    sc2 = atol * p * tc + rtol * max(abs(om), abs(wn))
    err = math.sqrt(0.5 * ((eth / sc1) ** 2 + (eom / sc2) ** 2))
    if not (err <= 1.0):  # rejected (NaN included): shrink
        return False, thn, wn, fn, (hh * max(0.2, 0.9 * err ** -0.2) if err == err else 0.2 * hh)
    return True, thn, wn, fn, (hh * min(5.0, max(0.2, 0.9 * err ** -0.2)) if err > 0.0 else 5.0 * hh)


@njit(cache=True)
def _locate(which, target, sgn, lo0, s, th, om, f1, h, side, tc, p2, c0, c1, c2, c3, scale):
    """Smallest sigma in (0, h] where g = sgn * (side*theta - target) (which=0) or
    g = sgn * (side*omega - target) (which=1) reaches zero from above.

    Newton on the step map sigma -> step(sigma), safeguarded by bisection; g is known to
    be positive just after sigma = lo0 and at most zero at sigma = h.
    """
    lo, hi = lo0, h
    sig = 0.5 * (lo0 + h)
    tol = 4e-16 * (abs(s) + h) + 1e-300
    for _ in range(100):
        thn, wn, gn, _e1, _e2 = _step(s, th, om, f1, sig, side, tc, p2, c0, c1, c2, c3, scale)
        if which == 0:
            g, dg = sgn * (side * thn - target), sgn * side * wn
        else:
            g, dg = sgn * (side * wn - target), sgn * side * gn
        if g > 0.0:
            lo = sig
        else:
            hi = sig
        if hi - lo <= tol:
            break
        new = sig - g / dg if dg != 0.0 else 0.5 * (lo + hi)
        if not (lo < new < hi):
            new = 0.5 * (lo + hi)
        if abs(new - sig) <= tol:
            sig = new
            # one last evaluation decides on which side of the root `new` lies
            thn, wn, gn, _e1, _e2 = _step(s, th, om, f1, sig, side, tc, p2, c0, c1, c2, c3, scale)
            g = sgn * (side * thn - target) if which == 0 else sgn * (side * wn - target)
            if g <= 0.0:
                hi = sig
            break
        sig = new
    return hi


@njit(cache=True)
def _fill(t_out, th_out, om_out, j, t0, t1, th0, om0, f0, th1, om1, f1):
    """Cubic Hermite interpolation of theta and omega for output times in (t0, t1]."""
    h = t1 - t0
    while j < t_out.size and t_out[j] <= t1:
        if h > 0.0:
            x = (t_out[j] - t0) / h
            h00, h10 = (1 + 2 * x) * (1 - x) ** 2, x * (1 - x) ** 2
            h01, h11 = x * x * (3 - 2 * x), x * x * (x - 1)
            th_out[j] = h00 * th0 + h10 * h * om0 + h01 * th1 + h11 * h * om1
            om_out[j] = h00 * om0 + h10 * h * f0 + h01 * om1 + h11 * h * f1
        else:
            th_out[j], om_out[j] = th1, om1
        j += 1
    return j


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
def run_block(tc, p, r, scale, tn, c, peak, rtol, atol, rest_tol, max_steps, t_out,
              th_out, om_out):
    """Simulate one block from rest under scale * forcing. Returns (overturned, mode, impacts,
    theta_max (rad), t_uplift, t_overturn, status, steps, t_quiet); t_quiet is the time from
    which the block rests for good before the ground stops (integration skipped), else NaN."""
    p2 = p * p
    n = c.shape[0]
    sqrt_r = math.sqrt(r)
    thr = math.tan(tc)
    w_rest = rest_tol * p * tc
    impacts, steps, status = 0, 0, STATUS_OK
    umax, t_up, t_ov, t_quiet = 0.0, math.nan, math.nan, math.nan
    overturned = False
    j = 0
    t, k = tn[0], 0
    resting = True
    th, om, side = 0.0, 0.0, 1.0
    h = 0.02 / p
    t_stop = t_out[t_out.size - 1] if t_out.size > 0 else -math.inf
    while True:
        if resting:
            k_up, t_u = find_uplift(tn, c, peak, k, t, scale, thr)
            if k_up < 0:
                if t < tn[n]:
                    t_quiet = t  # nothing left in the record can lift it: stop here
                break
            j = _hold(t_out, th_out, om_out, j, t_u, 0.0, 0.0)
            k, t = k_up, t_u
            s0 = t - tn[k]
            side = -1.0 if _a(s0, c[k, 0], c[k, 1], c[k, 2], c[k, 3], scale) > 0.0 else 1.0
            th, om = 0.0, 0.0
            resting = False
            if math.isnan(t_up):
                t_up = t
        tk, t_end_seg = tn[k], tn[k + 1]
        c0, c1, c2, c3 = c[k, 0], c[k, 1], c[k, 2], c[k, 3]
        f1 = _f(th, _a(t - tk, c0, c1, c2, c3, scale), side, tc, p2)
        while t < t_end_seg:
            if steps >= max_steps:
                status = STATUS_MAX_STEPS
                break
            hh = min(h, t_end_seg - t)
            if hh <= 1e-15 * max(1.0, abs(t)):
                if t_end_seg - t <= 1e-13 * max(1.0, abs(t)):
                    t = t_end_seg
                    break
                status = STATUS_STEP_UNDERFLOW
                break
            s = t - tk
            ok, thn, wn, fn, h = _controlled_step(s, th, om, f1, hh, side, tc, p, c0, c1, c2, c3,
                                                  scale, rtol, atol)
            steps += 1
            if not ok:
                continue
            event, sig = 0, hh
            s_lo = 0.0  # lower bracket of an impact: past the excursion's top, never the start
            if (side * om > 0.0 or (th == 0.0 and om == 0.0)) and side * wn <= 0.0:
                s_lo = _locate(1, 0.0, 1.0, 0.0, s, th, om, f1, hh, side, tc, p2,
                               c0, c1, c2, c3, scale)
            if side * thn < -ZERO_TOL * tc:  # rounding-level values wait for the next step
                event = 1
                sig = _locate(0, 0.0, 1.0, s_lo, s, th, om, f1, hh, side, tc, p2, c0, c1, c2, c3, scale)
            elif side * thn >= 0.5 * math.pi:
                event = 2
                sig = _locate(0, 0.5 * math.pi, -1.0, 0.0, s, th, om, f1, hh, side, tc, p2,
                              c0, c1, c2, c3, scale)
            if event != 0:
                thn, wn, fn, eth, eom = _step(s, th, om, f1, sig, side, tc, p2,
                                              c0, c1, c2, c3, scale)
            if s_lo > 0.0 and s_lo <= sig:  # the turning point inside this step
                thm, _w, _g, _e1, _e2 = _step(s, th, om, f1, s_lo, side, tc, p2,
                                              c0, c1, c2, c3, scale)
                umax = max(umax, side * thm)
            umax = max(umax, side * thn)
            j = _fill(t_out, th_out, om_out, j, t, t + sig, th, om, f1, thn, wn, fn)
            t = t + sig if event != 0 else (t_end_seg if hh == t_end_seg - t else t + sig)
            th, om, f1 = thn, wn, fn
            if event == 1:
                th = 0.0
                impacts += 1
                om, side, resting = impact(om, side, sqrt_r, w_rest)
                if resting:
                    break
                f1 = _f(th, _a(t - tk, c0, c1, c2, c3, scale), side, tc, p2)
            elif event == 2:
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
        # The ground has stopped: the free-rocking energy decides.
        ov, extra, um = free_verdict(side * th, side * om, tc, p2, r)
        if ov or t_stop > t:
            f_over, f_imp, f_umax, f_tov, f_steps, j = _free_phase(
                tc, p, r, sqrt_r, t, th, om, side, rtol, atol, w_rest, max_steps - steps,
                math.inf if ov else t_stop, t_out, th_out, om_out, j)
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
    if overturned:
        return True, impacts, impacts, 0.5 * math.pi, t_up, t_ov, status, steps, t_quiet
    return False, MODE_NONE, impacts, umax, t_up, t_ov, status, steps, t_quiet


@njit(cache=True)
def _free_phase(tc, p, r, sqrt_r, t, th, om, side, rtol, atol, w_rest, max_steps, t_stop,
                t_out, th_out, om_out, j):
    """Unforced rocking after the shaking, to the fall or to t_stop (for the time history)."""
    p2 = p * p
    steps, impacts = 0, 0
    umax, t_ov = 0.0, math.nan
    h = 0.02 / p
    f1 = _f(th, 0.0, side, tc, p2)
    while steps < max_steps and t < t_stop:
        if om == 0.0 and th == 0.0:
            break
        hh = min(h, t_stop - t)
        ok, thn, wn, fn, h = _controlled_step(0.0, th, om, f1, hh, side, tc, p, 0.0, 0.0, 0.0, 0.0,
                                              0.0, rtol, atol)
        steps += 1
        if not ok:
            continue
        sig, event = hh, 0
        s_lo = 0.0
        if side * om > 0.0 and side * wn <= 0.0:
            s_lo = _locate(1, 0.0, 1.0, 0.0, 0.0, th, om, f1, hh, side, tc, p2, 0.0, 0.0, 0.0, 0.0, 0.0)
        if side * thn < -ZERO_TOL * tc:
            event = 1
            sig = _locate(0, 0.0, 1.0, s_lo, 0.0, th, om, f1, hh, side, tc, p2, 0.0, 0.0, 0.0, 0.0, 0.0)
        elif side * thn >= 0.5 * math.pi:
            event = 2
            sig = _locate(0, 0.5 * math.pi, -1.0, 0.0, 0.0, th, om, f1, hh, side, tc, p2,
                          0.0, 0.0, 0.0, 0.0, 0.0)
        if event != 0:
            thn, wn, fn, eth, eom = _step(0.0, th, om, f1, sig, side, tc, p2, 0.0, 0.0, 0.0, 0.0, 0.0)
        umax = max(umax, side * thn)
        j = _fill(t_out, th_out, om_out, j, t, t + sig, th, om, f1, thn, wn, fn)
        t += sig
        th, om, f1 = thn, wn, fn
        if event == 1:
            th = 0.0
            impacts += 1
            om, side, at_rest = impact(om, side, sqrt_r, w_rest)
            if at_rest:
                break
            f1 = _f(th, 0.0, side, tc, p2)
        elif event == 2:
            t_ov = t
            th = side * 0.5 * math.pi
            return True, impacts, umax, t_ov, steps, _hold(t_out, th_out, om_out, j, math.inf, th, 0.0)
    return False, impacts, umax, t_ov, steps, j


@njit(parallel=True, cache=True)
def run_batch(tc, p, r, scale, tn, c, peak, rtol, atol, rest_tol, max_steps, t_out):
    """Many blocks (or amplitude scales) against one forcing, in parallel over blocks."""
    out = alloc_outputs(tc.size, t_out.size)
    for i in prange(tc.size):
        store(out, i, run_block(tc[i], p[i], r[i], scale[i], tn, c, peak, rtol, atol, rest_tol,
                                max_steps, t_out, out[9][i], out[10][i]))
    return out
