"""Excitations as solvers see them: piecewise-polynomial ground acceleration in g.

Every excitation (an idealised pulse or a sampled record) hands solvers a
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
from typing import ClassVar

import numpy as np

from .constants import API_VERSION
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
    def linear(cls, t0: float, dt: float, acc_g: np.ndarray) -> "Forcing":
        """Samples acc_g (g) at t0 + k dt joined by straight lines (a record)."""
        acc_g = np.asarray(acc_g, dtype=np.float64)
        t = t0 + dt * np.arange(acc_g.size)
        return cls(t, np.column_stack([acc_g[:-1], np.diff(acc_g) / dt]))

    @classmethod
    def hermite(cls, t: np.ndarray, a0, d0, a1, d1) -> "Forcing":
        """Cubic Hermite segments from values a (g) and slopes d (g/s) at each segment's ends."""
        h = np.diff(t)
        delta = (a1 - a0) / h
        c = np.column_stack([a0, d0, (3 * delta - 2 * d0 - d1) / h, (d0 + d1 - 2 * delta) / h**2])
        return cls(t, c)

    @property
    def degree(self) -> int:
        """Polynomial degree of the segments."""
        return self.c.shape[1] - 1

    def padded(self, degree: int) -> "Forcing":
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


@functools.lru_cache(maxsize=None)
def _chebyshev_interpolation(degree: int) -> tuple[np.ndarray, np.ndarray]:
    """Chebyshev points u on (0, 1) and the Vandermonde matrix of the powers of u there."""
    u = 0.5 - 0.5 * np.cos(np.pi * (np.arange(degree + 1) + 0.5) / (degree + 1))
    return u, u[:, None] ** np.arange(degree + 1)


@functools.lru_cache(maxsize=None)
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


class Pulse:
    """Base class of idealised pulse plugins: amplitude (g), frequency (Hz), polarity, start time.

    A plugin sets ``name``, ``formula`` and ``shape_params`` (shape name -> default) and
    implements ``duration_s`` and ``_unit_shape(s)``, which returns the unit-amplitude shape
    and its slope d/ds (1/s) at times s (s) since the pulse start, for 0 <= s <= duration.
    Interior kinks are listed by ``_kinks()`` (seconds since the start).
    """

    name: ClassVar[str] = ""
    api_version: ClassVar[int] = API_VERSION
    formula: ClassVar[str] = ""
    shape_params: ClassVar[dict[str, float]] = {}
    fittable: ClassVar[tuple[str, ...]] = ()

    def __init__(self, amplitude: float, frequency: float, polarity: int = 1,
                 t0: float = 0.0, **shape):
        amplitude, frequency, t0 = float(amplitude), float(frequency), float(t0)
        if not (math.isfinite(amplitude) and amplitude >= 0):
            raise RockassessError(f"pulse amplitude must be a finite number >= 0 (g), got {amplitude!r}")
        if not (math.isfinite(frequency) and frequency > 0):
            raise RockassessError(f"pulse frequency must be a positive finite number (Hz), got {frequency!r}")
        if polarity not in (1, -1):
            raise RockassessError(f"pulse polarity must be +1 or -1, got {polarity!r}")
        if not math.isfinite(t0):
            raise RockassessError(f"pulse start time t0 must be finite (s), got {t0!r}")
        unknown = set(shape) - set(self.shape_params)
        if unknown:
            allowed = ", ".join(self.shape_params) or "none"
            raise RockassessError(f"pulse {self.name!r} has no shape parameter "
                                  f"{', '.join(sorted(unknown))}; its shape parameters: {allowed}")
        self.amplitude_g = amplitude
        self.frequency_hz = frequency
        self.polarity = int(polarity)
        self.t0_s = t0
        self.shape = {**self.shape_params, **{k: float(v) for k, v in shape.items()}}
        self._validate_shape()

    # -- what a plugin provides -------------------------------------------------------------
    @property
    def duration_s(self) -> float:  # pragma: no cover - abstract
        raise NotImplementedError

    def _unit_shape(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:  # pragma: no cover
        raise NotImplementedError

    def _kinks(self) -> list[float]:
        return []

    def _validate_shape(self) -> None:
        """Check shape parameters; raise RockassessError with the reason."""

    # -- shared behaviour -------------------------------------------------------------------
    @property
    def omega(self) -> float:
        """Circular frequency 2 pi f in rad/s."""
        return 2.0 * math.pi * self.frequency_hz

    @property
    def t_end_s(self) -> float:
        """Time (s) at which the pulse ends."""
        return self.t0_s + self.duration_s

    def _signed(self, t, which: int) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        s = t - self.t0_s
        inside = (s >= 0) & (s <= self.duration_s)
        val = self._unit_shape(np.where(inside, s, 0.0))[which]
        return np.where(inside, self.polarity * self.amplitude_g * val, 0.0)

    def acceleration(self, t) -> np.ndarray:
        """Ground acceleration (g) at times t (s); zero outside the pulse."""
        return self._signed(t, 0)

    def rate(self, t) -> np.ndarray:
        """Time derivative of the ground acceleration (g/s) at times t (s)."""
        return self._signed(t, 1)

    def with_(self, **changes) -> "Pulse":
        """A copy with some of amplitude, frequency, polarity, t0 or shape parameters changed."""
        kw = dict(amplitude=self.amplitude_g, frequency=self.frequency_hz,
                  polarity=self.polarity, t0=self.t0_s, **self.shape)
        kw.update(changes)
        return type(self)(**kw)

    def forcing(self, nodes_per_period: int = 256, degree: int = 3) -> Forcing:
        """Forcing with nodes at every kink and ``nodes_per_period`` segments per 1/f.

        degree 3: cubic Hermite segments from the shape and its slope; degree 4-15:
        Chebyshev interpolation of the shape on each segment. Built once per setting and
        kept: a pulse does not change after construction (``with_`` makes a new one),
        and spectra call the solver many times with one pulse.
        """
        nodes_per_period, degree = int(nodes_per_period), int(degree)
        if nodes_per_period < 1 or not 3 <= degree <= 15:
            raise RockassessError(f"pulse forcing needs nodes_per_period >= 1 and degree 3-15, "
                                  f"got {nodes_per_period} and {degree}")
        cache = self.__dict__.setdefault("_forcing_cache", {})
        key = (nodes_per_period, degree)
        if key not in cache:
            cache[key] = self._build_forcing(nodes_per_period, degree)
        return cache[key]

    def _build_forcing(self, nodes_per_period: int, degree: int) -> Forcing:
        dur = self.duration_s
        cuts = sorted({0.0, dur, *[k for k in self._kinks() if 0.0 < k < dur]})
        pieces = []
        for a, b in zip(cuts[:-1], cuts[1:]):
            m = max(2 if degree == 3 else 1, math.ceil((b - a) * self.frequency_hz * nodes_per_period))
            pieces.append(np.linspace(a, b, m + 1)[:-1])
        s = np.concatenate(pieces + [np.array([dur])])
        k = self.polarity * self.amplitude_g
        if degree > 3:
            return Forcing(self.t0_s + s, k * self._chebyshev_coefficients(s, degree))
        # Evaluate each segment's ends from the inside, so jumps at kinks are honoured.
        eps = 1e-13 * max(dur, 1e-300)
        left, right = s[:-1] + eps, s[1:] - eps
        a0, d0 = self._unit_shape(left)
        a1, d1 = self._unit_shape(right)
        return Forcing.hermite(self.t0_s + s, k * a0, k * d0, k * a1, k * d1)

    def _chebyshev_coefficients(self, s: np.ndarray, degree: int) -> np.ndarray:
        """Per-segment coefficients (in time since the segment start) of the polynomial that
        interpolates the unit shape at the segment's Chebyshev points (all interior)."""
        u, vandermonde = _chebyshev_interpolation(degree)
        h = np.diff(s)
        values = self._unit_shape((s[:-1, None] + h[:, None] * u).ravel())[0]
        # one LU for all segments: backward stable, unlike multiplying by the inverse
        beta = np.linalg.solve(vandermonde, values.reshape(h.size, degree + 1).T).T
        return beta / h[:, None] ** np.arange(degree + 1)

    def describe(self) -> dict:
        """Plain description of the pulse with units in the keys."""
        return {"pulse": self.name, "amplitude_g": self.amplitude_g,
                "frequency_hz": self.frequency_hz, "polarity": self.polarity,
                "t0_s": self.t0_s, "duration_s": self.duration_s, "shape": dict(self.shape),
                "formula": self.formula}

    def __repr__(self) -> str:
        shape = "".join(f", {k}={v:g}" for k, v in self.shape.items())
        return (f"{type(self).__name__}(amplitude={self.amplitude_g:g} g, frequency="
                f"{self.frequency_hz:g} Hz, polarity={self.polarity:+d}, t0={self.t0_s:g} s{shape})")
