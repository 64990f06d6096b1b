"""The Mavroeidis & Papageorgiou (2003) pulse, in acceleration, as a rockassess pulse plugin.

Their pulse is defined in velocity, v(t') = V/2 [1 + cos(2 pi f t' / gamma)] cos(2 pi f t' + nu)
for |t'| <= gamma / (2 f), t' measured from the pulse centre. rockassess pulses are ground
accelerations with amplitude = peak |a| in g, so the plugin differentiates v and scales the
result to a unit peak. gamma (> 1) sets the number of half cycles, nu (rad) the phase.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import minimize_scalar

from rockassess.plugin import Pulse, RockassessError


def _shape(tc, f, gamma, nu):
    """Unnormalised acceleration and its slope at t' = tc (s) from the centre (V = 2)."""
    w = 2 * np.pi * f
    k = w / gamma
    c1, s1 = np.cos(k * tc), np.sin(k * tc)
    c2, s2 = np.cos(w * tc + nu), np.sin(w * tc + nu)
    a = -k * s1 * c2 - w * (1 + c1) * s2
    jerk = -k * k * c1 * c2 + 2 * k * w * s1 * s2 - w * w * (1 + c1) * c2
    return a, jerk


class MavroeidisPulse(Pulse):
    """Mavroeidis & Papageorgiou (2003) near-fault pulse, scaled to a peak acceleration A (g)."""

    name = "mavroeidis"
    formula = (
        "a(t) = polarity * A * d/dt{[1 + cos(2 pi f t'/gamma)] cos(2 pi f t' + nu)} / peak, "
        "t' = t - t0 - gamma/(2 f), |t'| <= gamma/(2 f)"
    )
    shape_params = {"gamma": 2.0, "nu": 0.0}

    @property
    def duration_s(self) -> float:
        return self.shape["gamma"] / self.frequency_hz

    def _validate_shape(self) -> None:
        if not (self.shape["gamma"] > 1 and np.isfinite(self.shape["gamma"])):
            raise RockassessError(f"mavroeidis pulse: gamma must be > 1, got {self.shape['gamma']!r}")
        if not np.isfinite(self.shape["nu"]):
            raise RockassessError("mavroeidis pulse: nu must be finite (rad)")
        half = 0.5 * self.duration_s
        grid = np.linspace(-half, half, 4001)
        args = (self.frequency_hz, self.shape["gamma"], self.shape["nu"])
        i = int(np.argmax(np.abs(_shape(grid, *args)[0])))
        step = grid[1] - grid[0]
        best = minimize_scalar(
            lambda x: -abs(_shape(x, *args)[0]),
            method="bounded",
            bounds=(grid[i] - step, grid[i] + step),
            options={"xatol": 1e-13},
        )
        self._peak = float(abs(_shape(best.x, *args)[0]))  # the peak, to rounding

    def _unit_shape(self, s):
        a, jerk = _shape(s - 0.5 * self.duration_s, self.frequency_hz, self.shape["gamma"], self.shape["nu"])
        return a / self._peak, jerk / self._peak
