"""Cycloidal pulses: one-cycle sine and one-cycle cosine (paper Fig. 1)."""

from __future__ import annotations

import numpy as np

from rockassess.plugin import Pulse, RockassessError


class _Harmonic(Pulse):
    shape_params = {"cycles": 1.0}
    fittable = ()

    @property
    def duration_s(self) -> float:
        return self.shape["cycles"] / self.frequency_hz

    def _validate_shape(self) -> None:
        if not (self.shape["cycles"] > 0 and np.isfinite(self.shape["cycles"])):
            raise RockassessError(f"{self.name} pulse: cycles must be positive, got {self.shape['cycles']!r}")


class SinePulse(_Harmonic):
    """One-cycle sine pulse A sin(w t), 0 <= t <= 1/f."""

    name = "sine"
    formula = "a(t) = polarity * A * sin(2 pi f (t - t0)), t0 <= t <= t0 + cycles/f"

    def _unit_shape(self, s):
        w = self.omega
        return np.sin(w * s), w * np.cos(w * s)


class CosinePulse(_Harmonic):
    """One-cycle cosine pulse A cos(w t), 0 <= t <= 1/f (jumps to A at the start)."""

    name = "cosine"
    formula = "a(t) = polarity * A * cos(2 pi f (t - t0)), t0 <= t <= t0 + cycles/f"

    def _unit_shape(self, s):
        w = self.omega
        return np.cos(w * s), -w * np.sin(w * s)
