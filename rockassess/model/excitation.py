"""Excitations as solvers see them: piecewise-polynomial ground acceleration in g.

Every excitation (an idealised pulse, see ``pulses.Pulse``, or a sampled record) hands solvers a
``Forcing``: nodes t_k (s) and per-segment polynomial coefficients so that
a_g(t_k + s) = c0 + c1 s + ... + cd s^d (g) for 0 <= s <= t_{k+1} - t_k,
and a_g = 0 outside [t_0, t_n]. A record is piecewise linear (exact between its
samples). A pulse is interpolated from its analytic form: at degree 3 by cubic
Hermite segments (value and slope; what the linearised solver needs), at higher
degree by Chebyshev interpolation on each segment (the exact solver's default,
degree 9 at 16 segments per period, is within 1e-13 of the amplitude). Non-smooth points of a pulse are always
nodes, so solvers never step across a kink.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import RockassessError


@dataclass(frozen=True)
class Forcing:
    """Piecewise-polynomial ground acceleration: nodes ``t`` (s, n+1) and coefficients ``c``
    (n, degree + 1) in g, lowest power first, in the time since each segment's first node."""

    t: np.ndarray
    c: np.ndarray
    bound: np.ndarray = field(init=False)
    """bound[k]: an upper bound (exact for linear segments, tight for curved ones) of ``|a_g|`` (g)
    on segment k, so a solver skips segments that cannot lift a block."""
    peak: np.ndarray = field(init=False)
    """peak[k]: the largest bound over segments k..n-1, so a solver knows when nothing can lift
    a block again."""

    def __post_init__(self):
        t = np.ascontiguousarray(self.t, dtype=np.float64)
        c = np.ascontiguousarray(self.c, dtype=np.float64)
        if t.ndim != 1 or t.size < 2 or c.ndim != 2 or c.shape[0] != t.size - 1 or c.shape[1] < 2:
            raise RockassessError(
                "forcing needs n+1 nodes and an (n, degree + 1) coefficient array, degree >= 1"
            )
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(c))):
            raise RockassessError("forcing holds NaN or infinite values")
        if not np.all(np.diff(t) > 0):
            raise RockassessError("forcing nodes must increase strictly")
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "c", c)
        seg = _segment_peaks(t, c)
        object.__setattr__(self, "bound", seg)
        object.__setattr__(self, "peak", np.maximum.accumulate(seg[::-1])[::-1].copy())

    @classmethod
    def linear(cls, t0: float, dt: float, acc_g: np.ndarray) -> Forcing:
        """Samples acc_g (g) at t0 + k dt joined by straight lines (a record)."""
        acc_g = np.asarray(acc_g, dtype=np.float64)
        t = t0 + dt * np.arange(acc_g.size)
        return cls(t, np.column_stack([acc_g[:-1], np.diff(acc_g) / dt]))

    @classmethod
    def hermite(cls, t: np.ndarray, a0, d0, a1, d1) -> Forcing:
        """Cubic Hermite segments from values a (g) and slopes d (g/s) at each segment's ends."""
        h = np.diff(t)
        delta = (a1 - a0) / h
        c = np.column_stack([a0, d0, (3 * delta - 2 * d0 - d1) / h, (d0 + d1 - 2 * delta) / h**2])
        return cls(t, c)

    @property
    def degree(self) -> int:
        """Polynomial degree of the segments."""
        return self.c.shape[1] - 1

    def padded(self, degree: int) -> Forcing:
        """The same forcing with zero coefficients up to ``degree`` (for kernels of fixed degree)."""
        if degree < self.degree:
            raise RockassessError(f"forcing of degree {self.degree} cannot be written at degree {degree}")
        if degree == self.degree:
            return self
        return Forcing(self.t, np.pad(self.c, ((0, 0), (0, degree - self.degree))))

    def __call__(self, t) -> np.ndarray:
        """Evaluate a_g (g) at times t (s); zero outside the nodes."""
        t = np.asarray(t, dtype=float)
        k = np.clip(np.searchsorted(self.t, t, side="right") - 1, 0, self.c.shape[0] - 1)
        a = _horner(self.c[k], t - self.t[k])
        return np.where((t >= self.t[0]) & (t <= self.t[-1]), a, 0.0)


def _horner(c: np.ndarray, s) -> np.ndarray:
    """Polynomials with coefficients c[..., :] (lowest power first) at s."""
    out = np.zeros(np.shape(s)) + c[..., -1]
    for j in range(c.shape[-1] - 2, -1, -1):
        out = out * s + c[..., j]
    return out


@functools.cache
def chebyshev_interpolation(degree: int) -> tuple[np.ndarray, np.ndarray]:
    """Chebyshev points u on (0, 1) and the Vandermonde matrix of the powers of u there."""
    u = 0.5 - 0.5 * np.cos(np.pi * (np.arange(degree + 1) + 0.5) / (degree + 1))
    return u, u[:, None] ** np.arange(degree + 1)


@functools.cache
def _to_bernstein(degree: int) -> np.ndarray:
    """Matrix taking power coefficients in u on [0, 1] to Bernstein coefficients: b = beta @ M."""
    m = np.zeros((degree + 1, degree + 1))
    for j in range(degree + 1):  # M[j, i] = C(i, j) / C(degree, j) for i >= j
        for i in range(j, degree + 1):
            m[j, i] = math.comb(i, j) / math.comb(degree, j)
    return m


def _segment_peaks(t: np.ndarray, c: np.ndarray) -> np.ndarray:
    """An upper bound of max |polynomial| over each segment (exact for linear segments).

    The largest |Bernstein coefficient|: a polynomial lies in the convex hull of its
    Bernstein coefficients. Solvers use the bound only to stop searching for an uplift,
    so a bound slightly above the maximum costs a little search, never a missed uplift.
    """
    h = np.diff(t)
    d = c.shape[1] - 1
    beta = c * h[:, None] ** np.arange(d + 1)  # coefficients in u = s / h on [0, 1]
    return np.abs(beta @ _to_bernstein(d)).max(axis=1)


@dataclass(frozen=True)
class Vertical:
    """Vertical ground acceleration (g, positive upwards: it adds to gravity): ``forcing`` over
    its span and ``outside_g`` elsewhere (0 for a record; the value itself for a constant,
    with no forcing). Eq. (2) then reads theta'' = -p^2 [(1 + a_v) sin(phi) + a_h cos(phi)]."""

    forcing: Forcing | None = None
    outside_g: float = 0.0

    def lowest_g(self) -> float:
        """A lower bound of a_v (g) over all time: 1 + a_v must stay positive."""
        if self.forcing is None:
            return self.outside_g
        low = float(np.min(_segment_lows(self.forcing.t, self.forcing.c)))
        return min(low, self.outside_g)

    def describe(self) -> dict:
        """Plain data for reports."""
        if self.forcing is None:
            return {"kind": "constant", "value_g": self.outside_g}
        return {
            "kind": "time history",
            "peak_g": float(self.forcing.peak[0]),
            "duration_s": float(self.forcing.t[-1] - self.forcing.t[0]),
        }


def vertical_of(vertical, excitation) -> Vertical | None:
    """A Vertical from what ``simulate(vertical=...)`` accepts: None, a constant (g), a record
    component (its samples from t = 0, as the horizontal's), a Forcing, or an array of
    accelerations (g) on the excitation's time base (a record's samples or a Forcing's nodes)."""
    if vertical is None or isinstance(vertical, Vertical):
        return vertical
    if hasattr(vertical, "acc_g") and hasattr(vertical, "forcing"):  # a record component
        out = Vertical(vertical.forcing())
    elif isinstance(vertical, Forcing):
        out = Vertical(vertical)
    elif np.ndim(vertical) == 0:
        value = float(vertical)
        if not math.isfinite(value):
            raise RockassessError(f"vertical acceleration must be finite, got {vertical!r} g")
        out = Vertical(None, value)
    else:
        out = Vertical(_on_time_base(np.asarray(vertical, dtype=float), excitation))
    if out.lowest_g() <= -1.0:
        raise RockassessError(
            f"the vertical acceleration reaches {out.lowest_g():.3g} g: at -1 g or below the ground "
            "falls faster than gravity and the block leaves it, which rocking does not cover"
        )
    return out


def _on_time_base(values: np.ndarray, excitation) -> Forcing:
    """Samples of a vertical acceleration (g) joined by straight lines on the excitation's times."""
    if values.ndim != 1:
        raise RockassessError("a vertical acceleration array must be 1-d (g at each time)")
    if isinstance(excitation, Forcing):
        t = excitation.t
    elif hasattr(excitation, "dt") and hasattr(excitation, "npts"):
        t = None  # a record's samples: as its own forcing is made
    else:
        raise RockassessError(
            "a vertical acceleration array needs the excitation's time base (a "
            "record or a Forcing); for a pulse give a constant, a Record or a Forcing"
        )
    n = excitation.npts if t is None else t.size
    if values.size != n:
        raise RockassessError(
            f"the vertical acceleration has {values.size} values; the excitation's time base has {n}"
        )
    if not np.all(np.isfinite(values)):
        raise RockassessError("the vertical acceleration holds NaN or infinite values")
    if t is None:
        return Forcing.linear(0.0, excitation.dt, values)
    return Forcing(t, np.column_stack([values[:-1], np.diff(values) / np.diff(t)]))


def on_common_nodes(horizontal: Forcing, vertical: Vertical) -> tuple[Forcing, Forcing, float]:
    """The horizontal and vertical forcings on one node set (the horizontal's, plus the
    vertical's ends and nodes inside it), so that a kernel reads both on the same segments.

    The horizontal is zero past its end, up to the vertical's end. Returns (horizontal,
    vertical, a_v after the last node in g). Where the node sets agree (one record's
    components), the horizontal's coefficients are untouched.

    Parameters
    ----------
    horizontal : Forcing
        The horizontal ground acceleration (g).
    vertical : Vertical
        The vertical ground acceleration (g, upwards positive).

    Returns
    -------
    tuple of (Forcing, Forcing, float)
        The horizontal and the vertical on the common nodes, and a_v after the last node (g).
    """
    h = horizontal
    if vertical.forcing is None:
        c = np.zeros((h.c.shape[0], 2))  # degree 1: a Forcing's least
        c[:, 0] = vertical.outside_g
        return h, Forcing(h.t, c), vertical.outside_g
    v = vertical.forcing
    t = h.t
    if not (v.t.size == t.size and np.array_equal(v.t, t)):
        inside = v.t[(v.t > t[0])]
        t = np.unique(np.concatenate([t, inside]))
    return _restrict(h, t, 0.0), _restrict(v, t, vertical.outside_g), vertical.outside_g


def _restrict(f: Forcing, t: np.ndarray, outside_g: float) -> Forcing:
    """f written on the segments of nodes t (a refinement of f's nodes where they overlap);
    outside_g where f is not defined. Coefficients are Taylor-shifted to each new segment's start."""
    if t.size == f.t.size and np.array_equal(t, f.t):
        return f
    start = t[:-1]
    k = np.clip(np.searchsorted(f.t, start, side="right") - 1, 0, f.c.shape[0] - 1)
    delta = start - f.t[k]
    d = f.degree
    c = np.zeros((start.size, d + 1))
    for j in range(d + 1):  # c_j' = sum_i C(i, j) c_i delta^(i - j)
        for i in range(j, d + 1):
            c[:, j] += math.comb(i, j) * f.c[k, i] * delta ** (i - j)
    outside = (start < f.t[0]) | (start >= f.t[-1])
    c[outside] = 0.0
    c[outside, 0] = outside_g
    return Forcing(t, c)


def _segment_lows(t: np.ndarray, c: np.ndarray) -> np.ndarray:
    """A lower bound of the polynomial on each segment (its smallest Bernstein coefficient)."""
    h = np.diff(t)
    d = c.shape[1] - 1
    beta = c * h[:, None] ** np.arange(d + 1)
    return (beta @ _to_bernstein(d)).min(axis=1)


__all__ = ["Forcing", "Vertical", "chebyshev_interpolation", "on_common_nodes", "vertical_of"]
