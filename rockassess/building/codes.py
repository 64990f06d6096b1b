"""Code amplification of a component's demand with height: ASCE 7-22 Chapter 13, Eq. 13.3-4."""

from __future__ import annotations


def asce7_hf(z_over_h: float, period_s: float | None) -> float:
    """ASCE 7-22's Hf = 1 + a1 (z/h) + a2 (z/h)^10, a1 = min(1/Ta, 2.5), a2 = max(0, 1 - (0.4/Ta)^2),
    for a component at height ratio z/h of a building of fundamental period Ta (s); where the
    period is unknown (None) the code's 1 + 2.5 z/h."""
    z = min(max(float(z_over_h), 0.0), 1.0)
    if period_s is None:
        return 1.0 + 2.5 * z
    ta = float(period_s)
    a1 = min(1.0 / ta, 2.5)
    a2 = max(0.0, 1.0 - (0.4 / ta) ** 2)
    return 1.0 + a1 * z + a2 * z**10


__all__ = ["asce7_hf"]
