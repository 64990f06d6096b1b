"""Rectangular pulse (Housner 1963): constant A for a half-cycle 1/(2f)."""

from __future__ import annotations

import numpy as np

from rockassess.plugin import Pulse, RockassessError


class RectPulse(Pulse):
    """Rectangular pulse: A for 0 <= t <= duration_periods / f (a half-cycle by default)."""

    name = "rect"
    formula = "a(t) = polarity * A, t0 <= t <= t0 + duration_periods/f"
    shape_params = {"duration_periods": 0.5}

    @property
    def duration_s(self) -> float:
        return self.shape["duration_periods"] / self.frequency_hz

    def _validate_shape(self) -> None:
        d = self.shape["duration_periods"]
        if not (np.isfinite(d) and d > 0):
            raise RockassessError(f"rect pulse: duration_periods must be positive, got {d!r}")

    def _unit_shape(self, s):
        return np.ones_like(s), np.zeros_like(s)
