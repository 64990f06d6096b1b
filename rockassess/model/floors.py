"""The floor records of the reports: the building a block stands in, its floor's motion against the
ground's (peak, amplification, ASCE 7-22's Hf, the modes, the spectra), for report.json's
components and ``rockassess floor --json``."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from .fields import doc


@dataclass(kw_only=True)
class BuildingInfo:
    """A linear elastic building with classical modal damping (rockassess.building.Building)."""

    model: Literal["shear", "flexural-shear"] = doc(
        "shear: a uniform shear building; flexural-shear: Miranda & Taghavi's (2005) continuum"
    )
    storeys: int = doc("storeys N: floors 0 (ground) to N (roof)", minimum=1)
    period_s: float = doc("its first mode's period T1 (s)")
    damping: float = doc("the damping ratio of every mode")
    alpha0: float = doc("flexural-shear: the lateral stiffness ratio alpha0", optional=True)
    modes: int = doc("the modes kept, where set (else all for shear, 95 % of the mass)", optional=True)


@dataclass(kw_only=True)
class FloorSpectrum:
    """The floor's response spectrum against the ground's: 5 %-damped pseudo-acceleration."""

    damping: float = doc("damping ratio (0.05)")
    periods_s: list[float] = doc("oscillator periods (s)")
    ground_sa_g: list[float] = doc("the ground's Sa (g) at each period")
    floor_sa_g: list[float] = doc("the floor's Sa (g) at each period")


@dataclass(kw_only=True)
class FloorInfo:
    """Where the blocks stand: a floor of a building, its absolute acceleration from the ground
    record by modal superposition, and how much it amplifies the ground's."""

    building: BuildingInfo = doc("the building")
    floor: int | None = doc("the floor (0 ground .. N roof); null where a height ratio was given")
    height_ratio: float = doc("its height ratio z/H (0 ground, 1 roof)")
    pga_g: float = doc("the ground's peak acceleration (g)")
    pfa_g: float = doc("the floor's peak absolute acceleration (g)")
    amplification: float = doc("PFA / PGA")
    hf_asce7: float = doc("ASCE 7-22's Hf = 1 + a1 z/h + a2 (z/h)^10 at the same height and period")
    governing_mode: int = doc("the mode whose share of the floor's acceleration peaks highest (1 first)")
    periods_s: list[float] = doc("the periods of the modes used (s)")
    modal_factors: list[float] = doc("each mode's Gamma_j phi_j(z): its share of the floor's motion")
    ring_down_s: float = doc("seconds the floor runs on after the record while the building rings down")
    spectrum: FloorSpectrum = doc("the floor's response spectrum against the ground's", optional=True)


__all__ = ["BuildingInfo", "FloorInfo", "FloorSpectrum"]
