"""Fast overturning surrogates: the plugin contract and the one ``predict`` entry.

A surrogate answers "does this block overturn under this idealised pulse?" without
integrating. It receives arrays (one entry per case) in physical units and returns the
probability of overturning and whether each case lies inside the domain it was trained on
(cases outside are flagged, never silently extrapolated).
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from . import registry
from .block import Block, Blocks
from .constants import API_VERSION
from .errors import RockassessError
from .pulses import Pulse
from .results import Result, squeeze


class Surrogate:
    """Base class of surrogate plugins.

    The contract: class attributes ``name``, ``api_version`` and ``pulses`` (the pulse names
    it answers); ``predict_arrays(pulse, amplitude_g, omega_rad_s, theta_c, p, r)`` takes
    equal-length float arrays (A_PG in g, pulse w in rad/s, theta_c in rad, p in rad/s, r)
    and returns a dict with ``probability`` (of overturning, in [0, 1]) and ``in_domain``
    (bool); optional extra outputs (e.g. ``theta_max_ratio``) have the same length.
    ``card()`` returns the model card as a dict.
    """

    name: ClassVar[str] = ""
    api_version: ClassVar[int] = API_VERSION
    pulses: ClassVar[tuple[str, ...]] = ()

    def predict_arrays(self, pulse: str, amplitude_g, omega_rad_s, theta_c, p, r) -> dict:
        raise NotImplementedError  # pragma: no cover - abstract

    def card(self) -> dict:
        return {}


def get_surrogate(surrogate) -> Surrogate:
    """A surrogate instance from a registered name, a class or an instance."""
    surrogate = registry.instance("surrogate", surrogate)
    if not callable(getattr(surrogate, "predict_arrays", None)):
        raise RockassessError(f"{surrogate!r} is not a surrogate (it has no predict_arrays method)")
    return surrogate


def predict(block, excitation: Pulse, surrogate="rocknet", *, amplitude_scale=1.0,
            threshold: float = 0.5) -> Result:
    """Surrogate verdicts for one block or a batch of blocks under one idealised pulse.

    Returns a Result with ``probability``, ``overturned`` (probability > threshold) and
    ``in_domain`` (scalars for a single Block, arrays for a batch).
    """
    if not isinstance(excitation, Pulse):
        raise RockassessError("surrogates answer idealised pulses; fit a pulse to a record first "
                              "(rockassess.fit_pulse) or use simulate() on the record")
    model = get_surrogate(surrogate)
    if excitation.name not in model.pulses:
        raise RockassessError(f"surrogate {model.name!r} has no model for pulse {excitation.name!r}; "
                              f"it answers {', '.join(model.pulses)}")
    blocks = Blocks.of(block)
    n = len(blocks)
    scale = np.broadcast_to(np.asarray(amplitude_scale, dtype=float), (n,))
    amp = np.abs(scale) * excitation.amplitude_g
    out = model.predict_arrays(excitation.name, amp, np.full(n, excitation.omega),
                               blocks.theta_c, blocks.p, blocks.r)
    prob = np.asarray(out["probability"], dtype=float)
    res = Result(probability=prob, overturned=prob > threshold,
                 in_domain=np.asarray(out["in_domain"], dtype=bool), surrogate=model.name)
    for key, value in out.items():
        res.setdefault(key, np.asarray(value))
    return squeeze(res) if isinstance(block, Block) else res


__all__ = ["Surrogate", "get_surrogate", "predict"]
