"""Numba helpers shared by the exact and linear kernels: forcing evaluation and uplift search.

Arrays and scalars only: no objects, no I/O, no configuration.
"""

import math

import numpy as np
from numba import njit

MODE_NONE = -1  # did not overturn
STATUS_OK, STATUS_MAX_STEPS, STATUS_STEP_UNDERFLOW = 0, 1, 2
ZERO_TOL = 1e-13  # |theta| / theta_c below this, just after leaving theta = 0, is rounding, not an impact


@njit(cache=True)
def acc(c, k, s):
    """Cubic of segment k at local time s (s since the segment's first node)."""
    return c[k, 0] + s * (c[k, 1] + s * (c[k, 2] + s * c[k, 3]))


@njit(cache=True)
def _first_exit(c, k, s0, s1, thr):
    """First local time in [s0, s1] where |cubic_k| > thr on a monotone piece, or -1."""
    a0 = acc(c, k, s0)
    if abs(a0) > thr:
        return s0
    a1 = acc(c, k, s1)
    if abs(a1) <= thr:
        return -1.0
    target = thr if a1 > thr else -thr
    lo, hi = s0, s1
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if mid <= lo or mid >= hi:
            break
        am = acc(c, k, mid)
        if (am - target) * (a1 - target) > 0.0:
            hi = mid
        else:
            lo = mid
    return hi


@njit(cache=True)
def find_uplift(tn, c, peak, k, t, scale, thr):
    """First (segment, time) at or after t in segment k where |scale * a_g| exceeds thr.

    Returns (-1, nan) when nothing in the rest of the forcing can lift the block.
    """
    n = c.shape[0]
    if scale == 0.0:
        return -1, math.nan
    thr = thr / abs(scale)
    while k < n:
        if peak[k] <= thr:
            return -1, math.nan
        h = tn[k + 1] - tn[k]
        s_start = max(0.0, t - tn[k])
        # split at the cubic's stationary points so that each piece is monotone
        cuts = [s_start, h]
        qa, qb, qc = 3.0 * c[k, 3], 2.0 * c[k, 2], c[k, 1]
        if qa != 0.0:
            disc = qb * qb - 4.0 * qa * qc
            if disc > 0.0:
                sq = math.sqrt(disc)
                for root in ((-qb - sq) / (2.0 * qa), (-qb + sq) / (2.0 * qa)):
                    if s_start < root < h:
                        cuts.append(root)
        elif qb != 0.0:
            root = -qc / qb
            if s_start < root < h:
                cuts.append(root)
        cuts.sort()
        for i in range(len(cuts) - 1):
            s = _first_exit(c, k, cuts[i], cuts[i + 1], thr)
            if s >= 0.0:
                return k, tn[k] + s
        k += 1
        t = tn[k] if k < n else t
    return -1, math.nan


@njit(cache=True)
def alloc_outputs(m, n_out):
    """Per-block result arrays of a batch: overturned, mode, impacts, theta_max (rad), t_uplift,
    t_overturn, status, steps, t_quiet, and theta/omega at the n_out output times."""
    return (np.zeros(m, dtype=np.bool_), np.zeros(m, dtype=np.int64), np.zeros(m, dtype=np.int64),
            np.zeros(m), np.zeros(m), np.zeros(m), np.zeros(m, dtype=np.int64),
            np.zeros(m, dtype=np.int64), np.zeros(m), np.zeros((m, n_out)), np.zeros((m, n_out)))


@njit(cache=True)
def store(out, i, res):
    """Write one block's result tuple (as the per-block kernels return it) into row i."""
    out[0][i], out[1][i], out[2][i], out[3][i] = res[0], res[1], res[2], res[3]
    out[4][i], out[5][i], out[6][i], out[7][i] = res[4], res[5], res[6], res[7]
    out[8][i] = res[8]


@njit(cache=True)
def impact(om, side, sqrt_r, w_rest):
    """Eq. (3) at theta = 0: omega keeps its sign, scaled by sqrt(r); the pivot changes side.

    Returns (omega, side, resting): below w_rest (rad/s) the block is put at rest, ending the
    geometric accumulation of impacts near rest.
    """
    om = sqrt_r * om
    if abs(om) <= w_rest:
        return 0.0, -side, True
    return om, -side, False
