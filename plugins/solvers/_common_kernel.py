"""Numba helpers shared by the exact and linear kernels: forcing evaluation and uplift search.

The forcing is piecewise polynomial: c[k, m] multiplies s^m on segment k, s the local time.

Arrays and scalars only: no objects, no I/O, no configuration.
"""

import math

import numpy as np
from numba import njit

MODE_NONE = -1  # did not overturn
STATUS_OK, STATUS_MAX_STEPS, STATUS_STEP_UNDERFLOW = 0, 1, 2
EVENT_NONE, EVENT_IMPACT, EVENT_OVERTURN = 0, 1, 2  # what ended a step early

#: The per-block outputs of every kernel, declared once: (name, dtype, meaning, value for a
#: block that never lifts). A batch
#: kernel writes them by name into its block's row of a structured array of BLOCK_DTYPE;
#: ``block_outputs`` hands every field to the solver contract. A new output is one line here
#: and the assignment in the kernel.
BLOCK_OUTPUTS = (
    ("overturned", np.bool_, "overturned during the shaking or after it", False),
    ("mode", np.int64, "MODE_NONE, or the impacts before overturning (0: without impact)", -1),
    ("impacts", np.int64, "impacts counted", 0),
    ("theta_max", np.float64, "largest |theta| (rad); pi/2 when overturned", 0.0),
    ("t_uplift", np.float64, "first uplift (s); NaN if none", np.nan),
    ("t_overturn", np.float64, "overturning time (s); NaN if none", np.nan),
    ("status", np.int64, "STATUS_OK, STATUS_MAX_STEPS or STATUS_STEP_UNDERFLOW", 0),
    ("steps", np.int64, "steps or sub-intervals taken", 0),
    ("t_quiet", np.float64, "from when the block rests for good before the ground stops (s); NaN", 0.0),
    (
        "friction_ratio",
        np.float64,
        "largest |H|/V the pivot needs while the block rocks and the ground "
        "moves (at step ends; 0 if it never lifts; NaN where not computed)",
        0.0,
    ),
)
#: What the solvers declare as ``Solver.at_rest``: each output of a block that never leaves rest
#: (``simulate`` answers those without a kernel call; theta_max as its ratio to theta_c).
AT_REST = {("theta_max_ratio" if name == "theta_max" else name): rest for name, _, _, rest in BLOCK_OUTPUTS}
#: Outputs a kernel may leave unset start as NaN ("not computed"), not as a plausible 0.
NOT_COMPUTED = ("friction_ratio",)
BLOCK_DTYPE = np.dtype([(name, dtype) for name, dtype, _, _ in BLOCK_OUTPUTS])


def new_outputs(m: int, n_out: int):
    """A batch's result rows (BLOCK_DTYPE) and theta/omega (rad, rad/s) at n_out output times."""
    rows = np.zeros(m, dtype=BLOCK_DTYPE)
    for name in NOT_COMPUTED:
        rows[name] = np.nan
    return rows, np.zeros((m, n_out)), np.zeros((m, n_out))


def block_outputs(blocks, rows, theta, omega, t_eval) -> dict:
    """Result rows of a batch -> the solver contract's dict: every declared field, with
    theta_max as theta_max_ratio (theta_max / theta_c), and theta/omega when t_eval was given."""
    out = {name: np.ascontiguousarray(rows[name]) for name in BLOCK_DTYPE.names if name != "theta_max"}
    out["theta_max_ratio"] = rows["theta_max"] / blocks.theta_c
    if t_eval is not None:
        out.update(theta=theta, omega=omega, t=t_eval)
    return out


#: Integer arguments between kernels are typed values, not literals: a literal 0 would compile
#: a second specialization of the callee (and of all it calls).
ZERO = np.int64(0)
ZERO_TOL = 1e-13  # |theta| / theta_c below this, just after leaving theta = 0, is rounding, not an impact


@njit(cache=True)
def acc(c, k, s):
    """Polynomial of segment k at local time s (s since the segment's first node)."""
    d = c.shape[1] - 1
    v = c[k, d]
    for m in range(d - 1, -1, -1):
        v = v * s + c[k, m]
    return v


@njit(cache=True)
def _poly(D, level, x):
    """Row `level` of D (coefficients of a derivative, lowest power first) at x."""
    d = D.shape[1] - 1 - level
    v = D[level, d]
    for m in range(d - 1, -1, -1):
        v = v * x + D[level, m]
    return v


@njit(cache=True)
def _newton_root(D, level, a, b, ga, tol, shift):
    """The root of (derivative `level`) - shift in (a, b), where it changes sign (ga: its value
    at a): Newton, safeguarded by bisection."""
    x = 0.5 * (a + b)
    for _ in range(100):
        gx = _poly(D, level, x) - shift
        if gx * ga > 0.0:
            a = x
        else:
            b = x
        dg = _poly(D, level + 1, x)
        nx = x - gx / dg if dg != 0.0 else 0.5 * (a + b)
        if abs(nx - x) <= tol:  # converged (gx may be exactly zero)
            return min(max(nx, a), b)
        if not (a < nx < b):
            nx = 0.5 * (a + b)
        if b - a <= tol:
            return nx
        x = nx
    return x


@njit(cache=True)
def _first_exit(D, s0, s1, thr, tol):
    """First local time in [s0, s1] where |a| > thr on a monotone piece of the polynomial in
    row 0 of D (its derivatives below), or -1."""
    a0 = _poly(D, ZERO, s0)
    if abs(a0) > thr:
        return s0
    a1 = _poly(D, ZERO, s1)
    if abs(a1) <= thr:
        return -1.0
    target = thr if a1 > thr else -thr
    return _newton_root(D, ZERO, s0, s1, a0 - target, tol, target)


@njit(cache=True)
def stationary_points(c, k, s0, s1, cuts, D):
    """Local times in (s0, s1) where segment k's slope vanishes, ascending, written to cuts[1:];
    cuts[0] = s0 and the last written entry is s1. Returns how many entries were written.

    Root isolation by derivatives: the order-j derivative is monotone between the roots of
    the order-(j+1) one, so each level's roots are bracketed by the level above and found
    by safeguarded Newton, from the highest derivative (linear) down to the slope.
    D ((d+1) x (d+1)) is work space for the derivatives' coefficients.
    """
    d = c.shape[1] - 1
    for m in range(d + 1):
        D[0, m] = c[k, m]
    for level in range(1, d + 1):
        for m in range(d + 1):
            D[level, m] = (m + 1) * D[level - 1, m + 1] if m + level <= d else 0.0
    while d > 0 and D[0, d] == 0.0:
        d -= 1
    nroots = 0  # roots of the derivative of order `level + 1`, kept in cuts[1:]
    tol = 1e-15 * (abs(s0) + abs(s1))
    for level in range(d - 1, 0, -1):
        nnew, lo = 0, s0
        glo = _poly(D, level, lo)
        for i in range(nroots + 1):
            hi = cuts[1 + i] if i < nroots else s1
            ghi = _poly(D, level, hi)
            root = -1.0
            if glo == 0.0 and lo > s0:
                root = lo
            elif glo * ghi < 0.0:
                root = _newton_root(D, level, lo, hi, glo, tol, 0.0)
            if root >= 0.0:
                cuts[1 + d + nnew] = root  # park the new roots past the old ones
                nnew += 1
            lo, glo = hi, ghi
        for i in range(nnew):
            cuts[1 + i] = cuts[1 + d + i]
        nroots = nnew
    cuts[0] = s0
    cuts[nroots + 1] = s1
    return nroots + 2


@njit(cache=True)
def find_uplift(tn, c, peak, bound, k, t, scale, thr):
    """First (segment, time) at or after t in segment k where |scale * a_g| exceeds thr.

    peak and bound: the forcing's suffix maximum and per-segment bounds of |a_g| (g).

    Returns (-1, nan) when nothing in the rest of the forcing can lift the block.
    """
    n, d = c.shape[0], c.shape[1] - 1
    if scale == 0.0:
        return -1, math.nan
    thr = thr / abs(scale)
    cuts, D = np.empty(2 * d + 2), np.empty((d + 1, d + 1))
    while k < n:
        if peak[k] <= thr:
            return -1, math.nan
        h = tn[k + 1] - tn[k]
        if bound[k] > thr:  # else nothing in this segment can lift it
            s_start = max(0.0, t - tn[k])
            # split at the polynomial's stationary points so that each piece is monotone
            ncut = stationary_points(c, k, s_start, h, cuts, D)
            tol = 1e-15 * (s_start + h)
            for i in range(ncut - 1):
                s = _first_exit(D, cuts[i], cuts[i + 1], thr, tol)
                if s >= 0.0:
                    return k, tn[k] + s
        k += 1
        t = tn[k] if k < n else t
    return -1, math.nan


@njit(cache=True)
def _first_positive(D, s0, s1, tol):
    """First local time in [s0, s1] where the polynomial in row 0 of D, monotone there, is
    positive, or -1."""
    g0 = _poly(D, ZERO, s0)
    if g0 > 0.0:
        return s0
    if _poly(D, ZERO, s1) <= 0.0:
        return -1.0
    return _newton_root(D, ZERO, s0, s1, g0, tol, 0.0)


@njit(cache=True)
def find_uplift_vertical(tn, c, cv, peak, bound, vpeak, vbound, k, t, scale, thr):
    """find_uplift with a vertical ground acceleration: the first (segment, time) at or after t
    where |scale * a_h| exceeds thr * (1 + a_v), a_v = cv's polynomial on the same segments.

    On each segment the two polynomials +-scale * a_h - thr * (1 + a_v) are split at their
    stationary points and searched for their first positive value. vpeak/vbound bound |a_v|
    (suffix maximum and per segment), so that 1 + a_v >= 1 - vbound prunes as peak does.
    """
    n, dh, dv = c.shape[0], c.shape[1] - 1, cv.shape[1] - 1
    if scale == 0.0:
        return -1, math.nan
    d = max(dh, dv)
    g = np.empty((1, d + 1))
    cuts, D = np.empty(2 * d + 2), np.empty((d + 1, d + 1))
    a = abs(scale)
    while k < n:
        if a * peak[k] <= thr * (1.0 - vpeak[k]):
            return -1, math.nan
        h = tn[k + 1] - tn[k]
        if a * bound[k] > thr * (1.0 - vbound[k]):
            s_start = max(0.0, t - tn[k])
            tol = 1e-15 * (s_start + h)
            first = math.inf
            for sgn in (1.0, -1.0):
                for m in range(d + 1):
                    hm = sgn * scale * c[k, m] if m <= dh else 0.0
                    g[0, m] = hm - (thr * cv[k, m] if m <= dv else 0.0)
                g[0, 0] -= thr
                ncut = stationary_points(g, ZERO, s_start, h, cuts, D)
                for i in range(ncut - 1):
                    s = _first_positive(D, cuts[i], cuts[i + 1], tol)
                    if s >= 0.0:
                        first = min(first, s)
                        break
            if first < math.inf:
                return k, tn[k] + first
        k += 1
        t = tn[k] if k < n else t
    return -1, math.nan


@njit(cache=True)
def finish(row, overturned, impacts, theta_max, t_uplift, t_overturn, status, steps, t_quiet):
    """Write one block's outcome into its row (BLOCK_DTYPE) by name; the mode follows."""
    row.overturned = overturned
    row.mode = impacts if overturned else MODE_NONE
    row.impacts = impacts
    row.theta_max = 0.5 * math.pi if overturned else theta_max
    row.t_uplift = t_uplift
    row.t_overturn = t_overturn
    row.status = status
    row.steps = steps
    row.t_quiet = t_quiet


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
