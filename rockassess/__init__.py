"""rockassess: overturning assessment of free-standing rigid blocks under near-fault ground motion.

Public API: Block, Blocks, pulse, simulate, overturning_spectrum, rotation_spectrum,
plugins, and the error types.
"""

from .block import Block, Blocks, housner_r
from .constants import API_VERSION, G
from .errors import PluginLoadError, PluginNotFoundError, RockassessError, UnsupportedCaseError
from .excitation import Forcing, Pulse
from .fitting import fit_pulse
from .pulses import pulse, pulse_names
from .records import Motion, Reader, Record, RecordError, read_motion, read_record
from .results import Result
from .simulate import Capabilities, Solver, simulate
from .surrogates import Surrogate, predict
from .spectra import overturning_spectrum, rotation_spectrum

from ._version import __version__

__all__ = [
    "API_VERSION", "G", "Block", "Capabilities", "Motion", "Blocks", "Forcing", "PluginLoadError", "PluginNotFoundError",
    "Pulse", "Reader", "Record", "RecordError", "Result", "RockassessError", "Solver", "Surrogate", "UnsupportedCaseError", "fit_pulse", "housner_r",
    "overturning_spectrum", "predict", "pulse", "pulse_names", "read_motion", "read_record", "rotation_spectrum", "simulate",
]
