"""`rockassess.pulse(name, ...)`: idealised pulses found through the plugin registry."""

from __future__ import annotations

from . import registry
from .excitation import Pulse


def pulse_names() -> list[str]:
    """Names of the installed pulse plugins."""
    return registry.names("pulse")


def pulse(name: str, amplitude: float, frequency: float, polarity: int = 1, t0: float = 0.0,
          **shape) -> Pulse:
    """An idealised pulse: amplitude in g, frequency in Hz, polarity +1/-1, start time t0 in s.

    ``shape`` holds the pulse's own shape parameters (see its ``shape_params``).
    """
    cls = registry.load("pulse", name)
    return cls(amplitude=amplitude, frequency=frequency, polarity=polarity, t0=t0, **shape)
