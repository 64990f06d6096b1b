"""Floor motions: the absolute acceleration of a building's floor from the ground record, by modal
superposition, each mode's absolute acceleration integrated exactly for a ground acceleration
linear between samples (the first-order-hold discretisation, Nigam & Jennings' exact recursion
for piecewise-linear input). Floor response spectra are io.response's, the ground's."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import RockassessError
from ..io.records import Record
from ..model.codec import as_record
from ..model.floors import BuildingInfo, FloorInfo, FloorSpectrum
from .codes import asce7_hf
from .modes import Modes, flexural_shear_modes, shear_modes

MODELS = ("shear", "flexural-shear")
#: Flexural-shear modes kept by default: the fewest whose effective masses reach this share of
#: the total (at least 3); the mass the truncated modes miss moves with the ground (the
#: static correction), so the floor's acceleration stays exact at low frequency.
MASS_SHARE = 0.95
MAX_MODES = 20
#: After the record the building rings down: the floor motion runs on with the ground at rest
#: until the first mode has decayed to this share of its amplitude (at most 4 record lengths).
RING_DOWN = 1e-3


@dataclass(frozen=True)
class Building:
    """A linear elastic building with classical modal damping: ``model`` "shear" (N equal storeys,
    fixed base) or "flexural-shear" (Miranda & Taghavi's continuum, lateral stiffness ratio
    ``alpha0``), first-mode period ``period_s`` (s), damping ratio ``damping`` in every mode,
    ``modes`` kept (None: all N for shear, MASS_SHARE of the mass for flexural-shear).
    Floors are numbered 0 (ground) to ``storeys`` (roof), at z/H = floor / storeys."""

    model: str = "shear"
    storeys: int = 1
    period_s: float = 0.5
    damping: float = 0.05
    alpha0: float | None = None
    modes: int | None = None

    def __post_init__(self):
        where = "building"
        if self.model not in MODELS:
            raise RockassessError(f"{where}: model must be one of {', '.join(MODELS)}, got {self.model!r}")
        if (
            isinstance(self.storeys, bool)
            or not isinstance(self.storeys, int | np.integer)
            or not 1 <= self.storeys <= 200
        ):
            raise RockassessError(f"{where}: storeys must be a whole number 1-200, got {self.storeys!r}")
        if not (math.isfinite(self.period_s) and 0.02 <= self.period_s <= 20.0):
            raise RockassessError(
                f"{where}: period_s (the first mode's, s) must be 0.02-20 s, got {self.period_s!r}"
            )
        if not (math.isfinite(self.damping) and 0.0 < self.damping < 1.0):
            raise RockassessError(
                f"{where}: damping must be a ratio in (0, 1), e.g. 0.05, got {self.damping!r}"
            )
        if self.model == "flexural-shear":
            if self.alpha0 is None or not (math.isfinite(self.alpha0) and 0.0 <= self.alpha0 <= 1e4):
                raise RockassessError(
                    f"{where}: a flexural-shear building needs alpha0, its lateral stiffness ratio "
                    f"(0: flexural cantilever; 30 and above: nearly a shear beam), got {self.alpha0!r}"
                )
        elif self.alpha0 is not None:
            raise RockassessError(f"{where}: alpha0 belongs to the flexural-shear model, not {self.model!r}")
        limit = self.storeys if self.model == "shear" else MAX_MODES
        if self.modes is not None and not 1 <= self.modes <= limit:
            raise RockassessError(f"{where}: modes must be 1-{limit} for this building, got {self.modes!r}")

    @classmethod
    def of(cls, table: dict, where: str = "building") -> Building:
        """A Building from a scene's [building] table or --building's key=value pairs."""
        known = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(table) - known)
        if unknown:
            raise RockassessError(
                f"{where}: unknown key(s) {', '.join(unknown)} (known: {', '.join(sorted(known))})"
            )
        values: dict[str, Any] = dict(table)
        try:
            for k in ("storeys", "modes"):
                if k in values and values[k] is not None:
                    number = float(values[k])
                    if number != int(number) or isinstance(values[k], bool):
                        raise ValueError(f"{k} must be a whole number, got {values[k]!r}")
                    values[k] = int(number)
            for k in ("period_s", "damping", "alpha0"):
                if k in values and values[k] is not None:
                    values[k] = float(values[k])
            return cls(**values)
        except (TypeError, ValueError) as err:
            raise RockassessError(f"{where}: {err}") from None
        except RockassessError as err:
            raise RockassessError(f"{where}: {str(err).removeprefix('building: ')}") from None

    def height_ratio(self, floor: int | None = None, height_ratio: float | None = None) -> float:
        """z/H of a floor (0 ground .. storeys roof), or the height ratio itself (0-1)."""
        if floor is not None and height_ratio is not None:
            raise RockassessError("give a floor or a height ratio z/H, not both")
        if floor is not None:
            if not 0 <= floor <= self.storeys:
                raise RockassessError(
                    f"floor {floor}: this building's floors are 0 (ground) to {self.storeys} (roof)"
                )
            return floor / self.storeys
        if height_ratio is None:
            raise RockassessError("give a floor (0 = ground .. storeys = roof) or a height ratio z/H")
        z = float(height_ratio)
        if not 0.0 <= z <= 1.0:
            raise RockassessError(f"height ratio z/H must be 0 (ground) to 1 (roof), got {height_ratio!r}")
        if self.model == "shear" and abs(z * self.storeys - round(z * self.storeys)) > 1e-9:
            raise RockassessError(
                f"a shear building's masses are at its floors: z/H = {z:g} is not one of k/{self.storeys}"
            )
        return z

    def modal(self, height_ratio: float) -> Modes:
        """The modes kept, with their shapes at ``height_ratio``."""
        if self.model == "shear":
            full = shear_modes(self.storeys, self.period_s)
            k = self.modes or self.storeys
            return Modes(
                full.periods_s[:k], full.heights, full.shapes[:k], full.participation[:k], full.mass_share[:k]
            )
        alpha0 = float(self.alpha0 or 0.0)
        if self.modes is not None:
            return flexural_shear_modes(alpha0, self.period_s, self.modes, [height_ratio])
        full = flexural_shear_modes(alpha0, self.period_s, MAX_MODES, [height_ratio])
        k = max(3, int(np.searchsorted(np.cumsum(full.mass_share), MASS_SHARE) + 1))
        return Modes(
            full.periods_s[:k], full.heights, full.shapes[:k], full.participation[:k], full.mass_share[:k]
        )

    def describe(self) -> dict:
        """Plain data for reports."""
        return {k: v for k, v in dataclasses.asdict(self).items() if v is not None}


@dataclass(frozen=True)
class FloorMotion:
    """A floor's absolute acceleration as a record (g, the ground's time base, run on while the
    building rings down) and what it is: the floor, z/H, peak floor acceleration, its ratio to
    the PGA, ASCE 7-22's Hf at the same height and period, the modes used and the one whose
    contribution peaks highest."""

    record: Record
    ground: Record
    building: Building
    floor: int | None
    height_ratio: float
    pfa_g: float
    pga_g: float
    hf_asce7: float
    periods_s: list[float]
    factors: list[float]
    governing_mode: int
    ring_down_s: float

    @property
    def amplification(self) -> float:
        """PFA / PGA."""
        return self.pfa_g / self.pga_g if self.pga_g > 0 else math.nan


def sdof_absolute_acceleration(acc_g: np.ndarray, dt: float, period_s, damping: float) -> np.ndarray:
    """Absolute acceleration (g; oscillators x samples) of damped linear oscillators of the given
    periods, from rest, under the ground acceleration ``acc_g`` (g) taken linear between samples:
    x'' + 2 zeta w x' + w^2 x = -a_g integrated by its first-order-hold discretisation, exact
    for that input (Nigam & Jennings 1969; scipy.signal.lsim), all oscillators in one system."""
    from scipy import signal  # a second of imports: only where a floor is computed

    w = 2.0 * math.pi / np.atleast_1d(np.asarray(period_s, float))
    m = w.size
    a = np.zeros((2 * m, 2 * m))
    c = np.zeros((m, 2 * m))
    for i, wi in enumerate(w):
        a[2 * i : 2 * i + 2, 2 * i : 2 * i + 2] = [[0.0, 1.0], [-wi * wi, -2.0 * damping * wi]]
        c[i, 2 * i : 2 * i + 2] = [-wi * wi, -2.0 * damping * wi]
    b = np.tile([[0.0], [-1.0]], (m, 1))
    t = dt * np.arange(acc_g.size)
    _, y, _ = signal.lsim((a, b, c, np.zeros((m, 1))), acc_g, t, interp=True)
    return np.asarray(y, float).reshape(acc_g.size, m).T


def floor_motion(
    record, building: Building, floor: int | None = None, height_ratio: float | None = None
) -> FloorMotion:
    """The absolute acceleration of a floor (or of the height ratio z/H) of ``building`` under the
    ground ``record``: sum_j Gamma_j phi_j(z) A_j(t) + (1 - sum_j Gamma_j phi_j(z)) a_g(t), A_j each
    mode's absolute acceleration (exact for input linear between samples; the second term the
    mass of the modes not kept, moving with the ground: zero when every mode is kept). The
    ground is held at rest after the record while the building rings down (RING_DOWN)."""
    z = building.height_ratio(floor, height_ratio)
    modes = building.modal(z)
    factors = modes.factors_at(z) if building.model == "shear" else modes.participation * modes.shapes[:, 0]
    w1 = 2.0 * math.pi / building.period_s
    ring = min(math.log(1.0 / RING_DOWN) / (building.damping * w1), 4.0 * record.duration_s)
    pad = int(math.ceil(ring / record.dt)) if z > 0 else 0
    ground = np.concatenate([record.acc_g, np.zeros(pad)])
    if z == 0.0:
        acc, modal = ground, np.zeros((len(factors), ground.size))
    else:
        modal = sdof_absolute_acceleration(ground, record.dt, modes.periods_s, building.damping)
        acc = factors @ modal + (1.0 - factors.sum()) * ground
    label = f"floor {floor}" if floor is not None else f"z/H {z:g}"
    rec = record.with_(
        acc_g=acc,
        step=f"floor motion: {label} of a {building.storeys}-storey {building.model} building "
        f"(T1 {building.period_s:g} s, damping {building.damping:g}"
        + (f", alpha0 {building.alpha0:g}" if building.alpha0 is not None else "")
        + f"; {len(factors)} modes), {pad * record.dt:.1f} s of ring-down after the record",
        component=f"{record.component or 'H'} {label}".strip(),
        meta={**record.meta, "floor": floor, "height_ratio": z, "building": building.describe()},
    )
    peaks = np.abs(factors[:, None] * modal).max(axis=1) if modal.size else np.zeros(len(factors))
    return FloorMotion(
        record=rec,
        ground=record,
        building=building,
        floor=floor,
        height_ratio=z,
        pfa_g=float(np.max(np.abs(acc))),
        pga_g=record.pga_g,
        hf_asce7=asce7_hf(z, building.period_s),
        periods_s=[float(t) for t in modes.periods_s],
        factors=[float(f) for f in factors],
        governing_mode=int(np.argmax(peaks)) + 1,
        ring_down_s=pad * record.dt,
    )


def floor_info(fm: FloorMotion, spectrum: bool = True) -> FloorInfo:
    """The report's record of a floor motion, with the floor's 5 %-damped spectrum against the
    ground's at io.response's periods (``spectrum``)."""
    from ..io.response import DAMPING, SPECTRUM_PERIODS_S, pseudo_acceleration_g

    info = FloorInfo(
        building=as_record(BuildingInfo, fm.building.describe()),
        floor=fm.floor,
        height_ratio=fm.height_ratio,
        pga_g=fm.pga_g,
        pfa_g=fm.pfa_g,
        amplification=fm.amplification,
        hf_asce7=fm.hf_asce7,
        governing_mode=fm.governing_mode,
        periods_s=fm.periods_s,
        modal_factors=fm.factors,
        ring_down_s=fm.ring_down_s,
    )
    if spectrum:
        periods = list(SPECTRUM_PERIODS_S)
        info.spectrum = FloorSpectrum(
            damping=DAMPING,
            periods_s=periods,
            ground_sa_g=[float(x) for x in pseudo_acceleration_g(fm.ground, periods)],
            floor_sa_g=[float(x) for x in pseudo_acceleration_g(fm.record, periods)],
        )
    return info


__all__ = [
    "MODELS",
    "Building",
    "FloorMotion",
    "floor_motion",
    "sdof_absolute_acceleration",
]
