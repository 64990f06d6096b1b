"""Idealised pulses: the ``Pulse`` base class of pulse plugins, and ``rockassess.pulse(name, ...)``,
which finds them through the plugin registry."""

from __future__ import annotations

import math
from typing import Any, ClassVar

import numpy as np

from .. import registry
from ..constants import API_VERSION
from ..errors import RockassessError
from .excitation import Forcing, chebyshev_interpolation

#: The most piecewise-polynomial segments a pulse's forcing may take (about 1 GB at degree 9).
MAX_FORCING_SEGMENTS = 10_000_000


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

    def __init__(self, amplitude: float, frequency: float, polarity: int = 1, t0: float = 0.0, **shape):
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
            raise RockassessError(
                f"pulse {self.name!r} has no shape parameter "
                f"{', '.join(sorted(unknown))}; its shape parameters: {allowed}"
            )
        self.amplitude_g = amplitude
        self.frequency_hz = frequency
        self.polarity = int(polarity)
        self.t0_s = t0
        self.shape = {**self.shape_params, **{k: float(v) for k, v in shape.items()}}
        self._validate_shape()

    # -- what a plugin provides -------------------------------------------------------------
    @property
    def duration_s(self) -> float:  # pragma: no cover - abstract
        """The pulse's duration (s), from t0 to where it ends."""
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

    def with_(self, **changes) -> Pulse:
        """A copy with some of amplitude, frequency, polarity, t0 or shape parameters changed."""
        kw: dict[str, Any] = dict(
            amplitude=self.amplitude_g,
            frequency=self.frequency_hz,
            polarity=self.polarity,
            t0=self.t0_s,
            **self.shape,
        )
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
            raise RockassessError(
                f"pulse forcing needs nodes_per_period >= 1 and degree 3-15, "
                f"got {nodes_per_period} and {degree}"
            )
        segments = self.duration_s * self.frequency_hz * nodes_per_period
        if not segments <= MAX_FORCING_SEGMENTS:
            raise RockassessError(
                f"{self.name} pulse: {self.duration_s * self.frequency_hz:.3g} periods long, which would "
                f"take {segments:.3g} forcing segments (at most {MAX_FORCING_SEGMENTS:,}); "
                "give a shorter shape"
            )
        cache = self.__dict__.setdefault("_forcing_cache", {})
        key = (nodes_per_period, degree)
        if key not in cache:
            cache[key] = self._build_forcing(nodes_per_period, degree)
        return cache[key]

    def _build_forcing(self, nodes_per_period: int, degree: int) -> Forcing:
        dur = self.duration_s
        cuts = sorted({0.0, dur, *[k for k in self._kinks() if 0.0 < k < dur]})
        pieces = []
        for a, b in zip(cuts[:-1], cuts[1:], strict=True):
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
        u, vandermonde = chebyshev_interpolation(degree)
        h = np.diff(s)
        values = self._unit_shape((s[:-1, None] + h[:, None] * u).ravel())[0]
        # one LU for all segments: backward stable, unlike multiplying by the inverse
        beta = np.linalg.solve(vandermonde, values.reshape(h.size, degree + 1).T).T
        return beta / h[:, None] ** np.arange(degree + 1)

    def describe(self) -> dict:
        """Plain description of the pulse with units in the keys."""
        return {
            "pulse": self.name,
            "amplitude_g": self.amplitude_g,
            "frequency_hz": self.frequency_hz,
            "polarity": self.polarity,
            "t0_s": self.t0_s,
            "duration_s": self.duration_s,
            "shape": dict(self.shape),
            "formula": self.formula,
        }

    def __repr__(self) -> str:
        shape = "".join(f", {k}={v:g}" for k, v in self.shape.items())
        return (
            f"{type(self).__name__}(amplitude={self.amplitude_g:g} g, frequency="
            f"{self.frequency_hz:g} Hz, polarity={self.polarity:+d}, t0={self.t0_s:g} s{shape})"
        )


def pulse_names() -> list[str]:
    """Names of the installed pulse plugins that load (a broken one is skipped with a warning).

    Returns
    -------
    list of str
        The pulse names ``pulse`` accepts.
    """
    return registry.usable("pulse")


def pulse(
    name: str, amplitude: float, frequency: float, polarity: int = 1, t0: float = 0.0, **shape
) -> Pulse:
    """An idealised pulse: amplitude in g, frequency in Hz, polarity +1/-1, start time t0 in s.

    Parameters
    ----------
    name : str
        A pulse plugin's name (``pulse_names()``).
    amplitude : float
        Peak ground acceleration A_PG (g).
    frequency : float
        Frequency f (Hz).
    polarity : int
        +1 or -1.
    t0 : float
        Start time (s).
    **shape
        The pulse's own shape parameters (see its ``shape_params``).

    Returns
    -------
    Pulse
        The pulse, whose ``acceleration(t)`` is in g.
    """
    cls = registry.load("pulse", name)
    return cls(amplitude=amplitude, frequency=frequency, polarity=polarity, t0=t0, **shape)


__all__ = ["Pulse", "pulse", "pulse_names"]
