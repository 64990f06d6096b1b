"""Ricker wavelet and the T-Ricker (truncated Ricker) pulse.

The paper names the T-Ricker a "truncated Ricker" representing fling and says it is
unidirectional, without a formula. Our definition (a documented choice): the
Ricker's central lobe alone, |t'| <= truncation / (sqrt(2) pi f), which is
one-signed for the default truncation = 1 (the lobe ends where the Ricker
crosses zero). Larger truncations let in part of the negative side lobes.
"""

from __future__ import annotations

import math

import numpy as np

from rockassess.plugin import Pulse, RockassessError


def _ricker(u):
    """Unit Ricker (1 - 2u^2) exp(-u^2) and its derivative in u."""
    e = np.exp(-u * u)
    return (1.0 - 2.0 * u * u) * e, 2.0 * u * (2.0 * u * u - 3.0) * e


class RickerPulse(Pulse):
    """Symmetric Ricker wavelet A (1 - 2 pi^2 f^2 t'^2) exp(-pi^2 f^2 t'^2), centred after its start."""

    name = "ricker"
    formula = (
        "a(t) = polarity * A * (1 - 2 pi^2 f^2 t'^2) exp(-pi^2 f^2 t'^2), "
        "t' = t - t0 - half_periods/f, t0 <= t <= t0 + 2 half_periods/f"
    )
    shape_params = {"half_periods": 2.0}
    """Half-duration in periods 1/f: the centre sits half_periods/f after the start (2/f cuts
    the tails at 1e-17 of the amplitude)."""

    @property
    def duration_s(self) -> float:
        return 2.0 * self.shape["half_periods"] / self.frequency_hz

    def _validate_shape(self) -> None:
        hp = self.shape["half_periods"]
        if not (np.isfinite(hp) and hp >= 0.5):
            raise RockassessError(f"ricker pulse: half_periods must be >= 0.5, got {hp!r}")

    def _unit_shape(self, s):
        k = math.pi * self.frequency_hz
        val, du = _ricker(k * (s - self.shape["half_periods"] / self.frequency_hz))
        return val, k * du


class TRickerPulse(Pulse):
    """T-Ricker: the Ricker's central lobe alone (unidirectional fling-type pulse; our definition)."""

    name = "tricker"
    formula = (
        "a(t) = polarity * A * (1 - 2 pi^2 f^2 t'^2) exp(-pi^2 f^2 t'^2), "
        "|t'| <= truncation/(sqrt(2) pi f), t' = t - t0 - truncation/(sqrt(2) pi f)"
    )
    shape_params = {"truncation": 1.0}
    """Half-width of the kept window in units of the lobe half-width 1/(sqrt(2) pi f)."""

    def _validate_shape(self) -> None:
        tr = self.shape["truncation"]
        if not (np.isfinite(tr) and 0.1 <= tr <= 5.0):
            raise RockassessError(f"tricker pulse: truncation must lie in [0.1, 5], got {tr!r}")

    @property
    def _half_s(self) -> float:
        return self.shape["truncation"] / (math.sqrt(2.0) * math.pi * self.frequency_hz)

    @property
    def duration_s(self) -> float:
        return 2.0 * self._half_s

    def _unit_shape(self, s):
        k = math.pi * self.frequency_hz
        val, du = _ricker(k * (s - self._half_s))
        return val, k * du
