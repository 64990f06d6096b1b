"""Buildings below the assessment: linear elastic models with classical modal damping whose floors
filter and amplify the ground motion (a uniform shear building, the Miranda & Taghavi
flexural-shear continuum, or a floor motion recorded in the building), the floor's absolute
acceleration by modal superposition, and ASCE 7-22's amplification Hf beside it."""

from .codes import asce7_hf
from .floors import Building, FloorMotion, floor_info, floor_motion
from .modes import Modes, flexural_shear_modes, shear_modes

__all__ = [
    "Building",
    "FloorMotion",
    "Modes",
    "asce7_hf",
    "flexural_shear_modes",
    "floor_info",
    "floor_motion",
    "shear_modes",
]
