"""The plugin API: everything a pulse, solver, surrogate or reader plugin needs, in one module.

Plugins import from here and nowhere else in rockassess (a test holds the built-in plugins and
the example plugin to it), so the core can move its modules without breaking them. The promise:
within one ``API_VERSION`` a name here keeps its meaning and signature; a change that breaks a
plugin raises ``API_VERSION`` and is listed in the README. A plugin declares the version it was
written for (``api_version``); the registry refuses one written for another.

- every plugin: ``API_VERSION``, ``RockassessError``, ``G`` (m/s^2), ``Note`` (a warning that
  informs), ``cache_dir`` (a folder of the user's cache for a plugin's own files), ``read_bytes`` and
  ``read_text`` (the checked opener every file a user names goes through: regular files only,
  a size bound per kind; ``FileRefused`` its refusal);
- pulses: ``Pulse``;
- solvers: ``Solver``, ``Capabilities``, ``UnsupportedCaseError``, ``Blocks``, ``Forcing``,
  ``Vertical``, ``forcing_of``, ``on_common_nodes``, ``blocks_done`` (progress between kernel
  calls, where a signal's stop is raised);
- surrogates: ``Surrogate``, and the inputs of the shipped networks (``rocknet_features``,
  ``rocknet_feature_transform``; ``recordnet_branch_input``, ``recordnet_block_features``,
  ``RECORDNET_BRANCH_DT_S``, ``RECORDNET_BRANCH_SAMPLES``);
- readers: ``Reader``, ``Record``, ``Motion``, ``RecordError``, ``unit_factor``,
  ``not_applicable``, ``azimuth_from_name``, ``group_motions``;
- the contract kit for a plugin's own tests: ``testing`` (``rockassess.testing``).

Names are imported on first use (PEP 562): importing this module costs nothing.
"""

from __future__ import annotations

import importlib

#: Public name -> (module, its name there).
_NAMES = {
    "API_VERSION": ("constants", "API_VERSION"),
    "G": ("constants", "G"),
    "RockassessError": ("errors", "RockassessError"),
    "UnsupportedCaseError": ("errors", "UnsupportedCaseError"),
    "Note": ("errors", "Note"),
    "cache_dir": ("cache", "cache_dir"),
    "read_bytes": ("files", "read_bytes"),
    "read_text": ("files", "read_text"),
    "FileRefused": ("files", "FileRefused"),
    "Pulse": ("model.pulses", "Pulse"),
    "Solver": ("dynamics.simulate", "Solver"),
    "Capabilities": ("dynamics.simulate", "Capabilities"),
    "forcing_of": ("dynamics.simulate", "forcing_of"),
    "Blocks": ("model.block", "Blocks"),
    "Forcing": ("model.excitation", "Forcing"),
    "Vertical": ("model.excitation", "Vertical"),
    "on_common_nodes": ("model.excitation", "on_common_nodes"),
    "blocks_done": ("run.progress", "blocks_done"),
    "Surrogate": ("surrogate.contract", "Surrogate"),
    "rocknet_features": ("training.rocknet", "FEATURES"),
    "rocknet_feature_transform": ("training.rocknet", "feature_transform"),
    "recordnet_branch_input": ("surrogate.features", "branch_input"),
    "recordnet_block_features": ("surrogate.features", "block_features"),
    "RECORDNET_BRANCH_DT_S": ("surrogate.features", "BRANCH_DT_S"),
    "RECORDNET_BRANCH_SAMPLES": ("surrogate.features", "BRANCH_SAMPLES"),
    "Reader": ("io.reading", "Reader"),
    "Record": ("io.records", "Record"),
    "Motion": ("io.records", "Motion"),
    "RecordError": ("io.records", "RecordError"),
    "unit_factor": ("io.records", "unit_factor"),
    "not_applicable": ("io.reading", "not_applicable"),
    "azimuth_from_name": ("io.components", "azimuth_from_name"),
    "group_motions": ("io.records", "group_motions"),
    "testing": ("testing", None),
}

__all__ = sorted(_NAMES)


def __getattr__(name: str):
    if name in _NAMES:
        module, attribute = _NAMES[name]
        found = importlib.import_module(f"rockassess.{module}")
        value = found if attribute is None else getattr(found, attribute)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'rockassess.plugin' has no attribute {name!r}")


def __dir__():
    return __all__
