"""Accelerogram records in g: ``Record`` (one component, its provenance and what it lacks),
``Motion`` (a station's components on one time base, any direction of its horizontal pair),
their units and alignment, and the errors and notes of reading them. Reading itself, the one
``read_record`` that hides the reader plugins, is ``io.reading``'s.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..constants import G
from ..errors import Note, RockassessError
from ..model.excitation import Forcing
from .components import is_vertical

#: Factor from each accepted physical unit to g.
UNITS_TO_G = {"g": 1.0, "m/s2": 1.0 / G, "cm/s2": 0.01 / G, "gal": 0.01 / G}
_UNIT_ALIASES = {
    "m/s^2": "m/s2",
    "m/s**2": "m/s2",
    "cm/s^2": "cm/s2",
    "cm/s**2": "cm/s2",
    "mps2": "m/s2",
    "cmps2": "cm/s2",
}
#: Sampling intervals (s) of an accelerogram: 1 MHz to one sample a minute and a half.
DT_RANGE_S = (1e-6, 100.0)


class RecordError(RockassessError):
    """A record file that cannot be read honestly; the message starts with the file's name."""

    def __init__(self, path, problem: str):
        super().__init__(f"{path}: {problem}")
        self.path = str(path)
        self.problem = problem


def unit_factor(units: str, path="") -> float:
    """Factor from ``units`` ('m/s2', 'cm/s2', 'gal' or 'g') to g.

    Parameters
    ----------
    units : str
        The acceleration unit of the samples.
    path : str
        The file, named in the error for an unknown unit.

    Returns
    -------
    float
        What multiplies the samples to give g.
    """
    key = _UNIT_ALIASES.get(str(units).strip().lower(), str(units).strip().lower())
    if key not in UNITS_TO_G:
        raise RecordError(path or "--units", f"unknown units {units!r}; use one of " + ", ".join(UNITS_TO_G))
    return UNITS_TO_G[key]


def upward(vertical: Record) -> Record:
    """A vertical component with positive upwards (the sign Eq. 2 takes): a PEER 'DWN'/'DOWN'
    component is positive downwards and is flipped, said in its provenance."""
    if vertical.component.strip().upper().rstrip("0123456789") in ("DWN", "DOWN"):
        return vertical.with_(
            acc_g=-vertical.acc_g,
            step="sign flipped: a DWN component is positive downwards; Eq. (2) takes the vertical upwards",
        )
    return vertical


@dataclass(frozen=True, eq=False)
class Record:
    """One component of a ground-acceleration record, in g, sampled every ``dt`` seconds.

    ``provenance`` lists, in order, how the units were obtained and each processing step.
    ``missing`` says what the file or its metadata promised and the data lack (a record read
    with ``allow_partial``); empty for a complete record. ``azimuth_deg`` is the direction of
    positive motion (degrees clockwise from north) where the inventory or header gives it.
    """

    acc_g: np.ndarray
    dt: float
    component: str = ""
    station: str = ""
    network: str = ""
    channel: str = ""
    start_time: str = ""
    source: str = ""
    format: str = ""
    provenance: tuple[str, ...] = ()
    meta: dict = field(default_factory=dict)
    missing: tuple[str, ...] = ()
    azimuth_deg: float | None = None

    def __post_init__(self):
        acc = np.ascontiguousarray(np.asarray(self.acc_g, dtype=np.float64))
        object.__setattr__(self, "acc_g", acc)
        where = self.source or "record"
        if acc.ndim != 1 or acc.size < 2:
            raise RecordError(where, f"needs at least 2 samples, found {acc.size}")
        if not (math.isfinite(self.dt) and self.dt > 0):
            raise RecordError(where, f"sampling interval dt must be positive, got {self.dt!r} s")
        if not DT_RANGE_S[0] <= self.dt <= DT_RANGE_S[1]:
            raise RecordError(
                where,
                f"sampling interval dt = {self.dt:.3g} s is outside {DT_RANGE_S[0]:g}-"
                f"{DT_RANGE_S[1]:g} s: not an accelerogram's (check --dt)",
            )
        bad = np.flatnonzero(~np.isfinite(acc))
        if bad.size:
            raise RecordError(
                where,
                f"{bad.size} NaN or infinite sample(s), the first at "
                f"index {bad[0]} (t = {bad[0] * self.dt:g} s)",
            )

    @property
    def npts(self) -> int:
        """Samples."""
        return int(self.acc_g.size)

    @property
    def duration_s(self) -> float:
        """Duration from the first sample to the last (s)."""
        return (self.npts - 1) * self.dt

    @property
    def time_s(self) -> np.ndarray:
        """Sample times (s) from the record's first sample."""
        return self.dt * np.arange(self.npts)

    @property
    def pga_g(self) -> float:
        """Peak ground acceleration (g)."""
        return float(np.max(np.abs(self.acc_g)))

    @property
    def name(self) -> str:
        """A short label: station.component (or the file name); a rotated component reads
        'station, 75 deg' (never 'Array #4.75deg', which reads as a number)."""
        if self.station and self.component.endswith("deg") and self.azimuth_deg is not None:
            return f"{self.station}, {self.azimuth_deg:g} deg"
        label = ".".join(x for x in (self.station, self.component) if x)
        return label or Path(self.source).name

    @property
    def units(self) -> str:
        """How the units were obtained (the first provenance line)."""
        return self.provenance[0] if self.provenance else ""

    def forcing(self) -> Forcing:
        """The ground acceleration (g) as straight lines between samples, from t = 0."""
        return Forcing.linear(0.0, self.dt, self.acc_g)

    def with_(self, acc_g=None, step: str | None = None, **changes) -> Record:
        """A copy with new samples and/or fields; ``step`` is appended to the provenance."""
        if acc_g is not None:
            changes["acc_g"] = acc_g
        if step:
            changes["provenance"] = self.provenance + (step,)
        return dataclasses.replace(self, **changes)

    def describe(self) -> dict:
        """Plain-data summary for reports (no samples)."""
        return {
            "source": self.source,
            "format": self.format,
            "station": self.station,
            "network": self.network,
            "channel": self.channel,
            "component": self.component,
            "start_time": self.start_time,
            "npts": self.npts,
            "dt_s": self.dt,
            "duration_s": self.duration_s,
            "pga_g": self.pga_g,
            "provenance": list(self.provenance),
            "missing": list(self.missing),
            "azimuth_deg": self.azimuth_deg,
        }


@dataclass(frozen=True, eq=False)
class Motion:
    """The components of one recording (one station, one time base): the horizontals with
    their azimuths and an optional vertical, all in g.

    ``along(azimuth_deg)`` gives the horizontal acceleration in any direction from a pair of
    orthogonal horizontals, as pyrotd's orientation scan does from its pair of components.
    Where a pair's azimuths are unknown, the first is taken as 0 and the second as 90 degrees,
    and ``assumed_azimuths`` says so.
    """

    horizontals: tuple[Record, ...]
    vertical: Record | None = None

    def __post_init__(self):
        object.__setattr__(self, "horizontals", tuple(self.horizontals))
        if not self.horizontals and self.vertical is None:
            raise RockassessError("a motion needs at least one component")

    @property
    def components(self) -> list[Record]:
        """Every component, the horizontals first."""
        return [*self.horizontals, *([self.vertical] if self.vertical is not None else [])]

    @property
    def name(self) -> str:
        """The station (network.station), or the file where no station is named."""
        first = self.components[0]
        return ".".join(x for x in (first.network, first.station) if x) or Path(first.source).name

    @property
    def assumed_azimuths(self) -> bool:
        """True where a horizontal's azimuth was unknown (the pair taken as 0 and 90 degrees)."""
        return any(r.azimuth_deg is None for r in self.horizontals)

    def azimuths_deg(self) -> list[float]:
        """The horizontals' azimuths (degrees clockwise from north): given, else 0 and 90."""
        return [
            r.azimuth_deg if r.azimuth_deg is not None else 90.0 * i for i, r in enumerate(self.horizontals)
        ]

    def along(self, azimuth_deg: float) -> Record:
        """The horizontal acceleration (g) along ``azimuth_deg``: a_N cos(theta) + a_E sin(theta)
        after rotating the pair to north and east (the pair must be orthogonal)."""
        if len(self.horizontals) != 2:
            raise RockassessError(
                f"{self.name}: an orientation needs two horizontal components, found {len(self.horizontals)}"
            )
        a, b = self.horizontals
        if abs(a.dt - b.dt) > 1e-9 * a.dt:
            raise RockassessError(f"{self.name}: the horizontals are sampled at {a.dt:g} and {b.dt:g} s")
        alpha, beta = self.azimuths_deg()
        gap = (beta - alpha) % 180.0
        if abs(gap - 90.0) > 1.0:
            raise RockassessError(
                f"{self.name}: the horizontals at {alpha:g} and {beta:g} degrees are not orthogonal"
            )
        n = min(a.npts, b.npts)
        th = math.radians(azimuth_deg)
        acc = a.acc_g[:n] * math.cos(th - math.radians(alpha)) + b.acc_g[:n] * math.cos(
            th - math.radians(beta)
        )
        label = f"{azimuth_deg:g}deg"
        return a.with_(
            acc_g=acc,
            component=label,
            channel=label,
            azimuth_deg=float(azimuth_deg),
            step=f"rotated to azimuth {azimuth_deg:g} deg from {a.component} ({alpha:g}) "
            f"and {b.component} ({beta:g})"
            + (" (azimuths assumed 0 and 90)" if self.assumed_azimuths else ""),
        )


def group_motions(records: list[Record]) -> list[Motion]:
    """Records grouped into motions: one per station (network.station, or the file where no
    station is named) and sampling interval, in the order first seen, its components aligned
    on their start times (``aligned``). A second record of a station's component (another
    event at the same station) starts a motion of its own, named apart ("Duzce (2)"), so that
    no result or figure of one overwrites the other's.

    Parameters
    ----------
    records : list of Record
        Components as read, in g.

    Returns
    -------
    list of Motion
        One per station and sampling interval.
    """
    groups: dict[tuple, list[Record]] = {}
    for rec in records:
        knet = rec.channel.rstrip("0123456789") in ("EW", "NS", "UD")  # K-NET/KiK-net, not SEED codes
        band = rec.channel[:2] if len(rec.channel) == 3 and rec.channel[:2].isalpha() and not knet else ""
        dt = round(rec.dt, 12)
        key = (rec.network, rec.station, band, dt) if rec.station else (rec.source, dt)
        copy = 1
        while any(r.component == rec.component for r in groups.get((*key, copy), ())):
            copy += 1
        if copy > 1 and rec.station:
            rec = rec.with_(
                station=f"{rec.station} ({copy})",
                step=f"named {rec.station} ({copy}): record {copy} of station {rec.station}, "
                f"component {rec.component} ({shown_name(rec.source)})",
            )
        groups.setdefault((*key, copy), []).append(rec)
    out = []
    for members in groups.values():
        members = aligned(members)
        vertical = [r for r in members if is_vertical(r.component)]
        out.append(
            Motion(
                tuple(r for r in members if not is_vertical(r.component)), vertical[0] if vertical else None
            )
        )
    return out


def _start_s(rec: Record) -> float | None:
    """The record's start time as POSIX seconds, or None where the file gives none."""
    import datetime

    if not rec.start_time:
        return None
    try:
        return datetime.datetime.fromisoformat(rec.start_time.replace("Z", "+00:00")).timestamp()
    except ValueError:
        return None


def aligned(members: list[Record]) -> list[Record]:
    """The components of one recording on one time base: where their start times differ, each
    is trimmed to the samples they all cover (said in its provenance), before any rotation
    pairs their samples; start times that differ by a fraction of a sample are an error (the
    components would need resampling)."""
    given = [_start_s(r) for r in members]
    if len(members) < 2 or any(t is None for t in given):
        return members
    starts = [float(t) for t in given if t is not None]
    dt = members[0].dt
    first = max(starts)
    shifts = [(first - t) / dt for t in starts]
    for rec, shift in zip(members, shifts, strict=True):
        if abs(shift - round(shift)) > 0.01:
            raise RecordError(
                rec.source or "record",
                f"{rec.component} starts {first - starts[0]:.6g} s "
                "from its pair, a fraction of a sample apart: resample the components onto "
                "one time base first",
            )
    skip = [int(round(k)) for k in shifts]
    if all(k == 0 for k in skip):  # one start: each keeps its samples (an orientation takes the overlap)
        return members
    n = min(r.npts - k for r, k in zip(members, skip, strict=True))
    if n < 2:
        raise RecordError(members[0].source or "record", "the components do not overlap in time")
    out = []
    for rec, k in zip(members, skip, strict=True):
        if k == 0 and rec.npts == n:
            out.append(rec)
            continue
        out.append(
            rec.with_(
                acc_g=rec.acc_g[k : k + n],
                start_time=members[starts.index(first)].start_time,
                step=f"aligned on the components' start times: the first {k} samples "
                f"({k * dt:g} s) and the last {rec.npts - k - n} trimmed to the "
                f"{n} samples all components cover",
            )
        )
    return out


class DroppedComponentWarning(Note):
    """Components a file holds that the request leaves out (verticals, for rocking)."""


class VerticalOnlyError(RecordError):
    """A file that holds vertical components alone: nothing to rock (a campaign skips it)."""


def shown_name(path: str) -> str:
    """A file's name as given, or its base name when it is absolute (no machine paths in messages)."""
    return Path(path).name if Path(path).is_absolute() else str(path)


__all__ = [
    "DroppedComponentWarning",
    "Motion",
    "Record",
    "RecordError",
    "UNITS_TO_G",
    "VerticalOnlyError",
    "aligned",
    "group_motions",
    "is_vertical",
    "shown_name",
    "unit_factor",
    "upward",
]
