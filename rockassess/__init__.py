"""rockassess: overturning assessment of free-standing rigid blocks under near-fault ground motion.

Public API: Block, Blocks, pulse, simulate, read_record, read_motion, fit_pulse, predict,
overturning_spectrum, rotation_spectrum, plugins, and the error types. Names are imported on
first use (PEP 562), so ``import rockassess`` and the CLI's start-up stay fast.
"""

from __future__ import annotations

import importlib

from ._version import __version__
from .dynamics.simulate import (
    simulate as simulate,  # eager: the name is also its module's, which would shadow it
)

#: Public name -> the module that holds it.
_PUBLIC = {
    "Block": "model.block",
    "Blocks": "model.block",
    "housner_r": "model.block",
    "API_VERSION": "constants",
    "G": "constants",
    "PluginLoadError": "errors",
    "PluginNotFoundError": "errors",
    "RockassessError": "errors",
    "UnsupportedCaseError": "errors",
    "Forcing": "model.excitation",
    "fit_pulse": "equivalent.fitting",
    "Pulse": "model.pulses",
    "pulse": "model.pulses",
    "pulse_names": "model.pulses",
    "Motion": "io.records",
    "Reader": "io.reading",
    "Record": "io.records",
    "RecordError": "io.records",
    "read_motion": "io.reading",
    "read_record": "io.reading",
    "Result": "model.results",
    "Capabilities": "dynamics.simulate",
    "Solver": "dynamics.simulate",
    "Surrogate": "surrogate.contract",
    "predict": "surrogate.contract",
    "overturning_spectrum": "dynamics.spectra",
    "rotation_spectrum": "dynamics.spectra",
}

__all__ = sorted([*_PUBLIC, "simulate"]) + ["__version__"]


def __getattr__(name: str):
    if name in _PUBLIC:
        value = getattr(importlib.import_module(f".{_PUBLIC[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'rockassess' has no attribute {name!r}")


def __dir__():
    return __all__
