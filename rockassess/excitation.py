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

from .errors import RockassessError


@dataclass(frozen=True)
class Forcing:
    """Piecewise-polynomial ground acceleration: nodes ``t`` (s, n+1) and coefficients ``c``
    (n, degree + 1) in g, lowest power first, in the time since each segment's first node."""

    t: np.ndarray
    c: np.ndarray
    bound: np.ndarray = field(init=False)
    """bound[k]: an upper bound (exact for linear segments, tight for curved ones) of |a_g| (g)
    on segment k, so a solver skips segments that cannot lift a block."""
    peak: np.ndarray = field(init=False)
    """peak[k]: the largest bound over segments k..n-1, so a solver knows when nothing can lift
    a block again."""

    def __post_init__(self):
        t = np.ascontiguousarray(self.t, dtype=np.float64)
        c = np.ascontiguousarray(self.c, dtype=np.float64)
        if t.ndim != 1 or t.size < 2 or c.ndim != 2 or c.shape[0] != t.size - 1 or c.shape[1] < 2:
            raise RockassessError("forcing needs n+1 nodes and an (n, degree + 1) coefficient "
                                  "array, degree >= 1")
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


__all__ = ["Forcing", "chebyshev_interpolation"]
