"""Accelerogram records and the one ``read_record`` that hides the reader plugins.

Like ``obspy.read``, ``read_record`` asks each installed reader (entry-point group
``rockassess.readers``) whether it recognises the file's content, in the readers'
priority order, and lets the first that does read it. Readers return Records in g;
counts are never taken for acceleration: a reader that cannot establish physical units
raises a RecordError that says which option to give.
"""

from __future__ import annotations

import dataclasses
import math
import stat
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import ClassVar

import numpy as np

from .. import registry
from ..constants import API_VERSION, G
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


class Reader:
    """Base class of reader plugins.

    The contract: class attributes ``name``, ``api_version``, ``priority`` (lower is asked
    first; specific formats before generic ones); ``sniff(path, head)`` says from the
    file's first bytes (and the path) whether this reader recognises it; ``read(path,
    **options)`` returns a list of Records in g or raises RecordError. Options: units,
    inventory, sensitivity, dt (a reader ignores those that do not apply to it).
    Completeness: a reader compares what it read with what the file and its metadata promise
    (header NPTS or duration, the inventory's channels, record integrity) and puts each
    shortfall, naming both counts, in the Records' ``missing``; ``read_record`` makes that an
    error unless ``allow_partial``. Compressed files reach a reader only if it sets
    ``compressed = True``.
    """

    name: ClassVar[str] = ""
    api_version: ClassVar[int] = API_VERSION
    priority: ClassVar[int] = 50
    compressed: ClassVar[bool] = False

    def sniff(self, path: Path, head: bytes) -> bool:
        """Whether this reader reads the file, from its path and its first bytes (``head``)."""
        raise NotImplementedError  # pragma: no cover - abstract

    def read(self, path: Path, **options) -> list[Record]:
        """The file's components as Records in g, with their provenance (``options``: units,
        inventory, sensitivity, dt, ...; one a reader cannot use is named by ``not_applicable``)."""
        raise NotImplementedError  # pragma: no cover - abstract


def _readers() -> list[Reader]:
    found = []
    for name in registry.usable("reader"):
        found.append(registry.instance("reader", name))
    return sorted(found, key=lambda r: (r.priority, r.name))


#: Magic bytes of compressed files and archives (offset, bytes, name); none is unpacked.
_COMPRESSED = (
    (0, b"\x1f\x8b", "gzip-compressed"),
    (0, b"BZh", "bzip2-compressed"),
    (0, b"\xfd7zXZ\x00", "xz-compressed"),
    (0, b"PK\x03\x04", "a zip archive"),
    (0, b"(\xb5/\xfd", "zstd-compressed"),
    (0, b"7z\xbc\xaf\x27\x1c", "a 7z archive"),
    (257, b"ustar", "a tar archive"),
)


def compression(head: bytes) -> str | None:
    """What kind of compressed file or archive ``head`` starts, or None."""
    return next((name for off, magic, name in _COMPRESSED if head[off : off + len(magic)] == magic), None)


def _open_head(path: Path) -> bytes:
    """The first 4 KiB of a regular file; special files (FIFOs, devices) are refused unread."""
    try:
        mode = path.stat().st_mode
    except FileNotFoundError:
        raise RecordError(path, "no such file") from None
    except OSError as exc:
        raise RecordError(path, f"cannot be opened ({exc.strerror})") from None
    if stat.S_ISDIR(mode):
        raise RecordError(path, "is a directory, not a record file")
    if not stat.S_ISREG(mode):
        kind = (
            "a FIFO"
            if stat.S_ISFIFO(mode)
            else "a device"
            if stat.S_ISCHR(mode) or stat.S_ISBLK(mode)
            else "a socket"
            if stat.S_ISSOCK(mode)
            else "not a regular file"
        )
        raise RecordError(path, f"is {kind}, not a record file")
    try:
        with open(path, "rb") as fh:
            head = fh.read(4096)
    except OSError as exc:
        raise RecordError(path, f"cannot be opened ({exc.strerror})") from None
    if not head:
        raise RecordError(path, "is empty")
    return head


def _read_one(path: Path, format: str | None, options: dict) -> list[Record]:
    head = _open_head(path)
    packed = compression(head)
    if format:
        reader = registry.instance("reader", format)
    else:
        candidates = [r for r in _readers() if r.compressed or not packed]
        reader = next((r for r in candidates if r.sniff(path, head)), None)
    if packed and (reader is None or not reader.compressed):
        raise RecordError(
            path,
            f"is {packed}; unpack it first (no installed reader reads "
            f"compressed files, and none is unpacked in memory)",
        )
    if reader is None:
        names = ", ".join(registry.names("reader"))
        raise RecordError(path, f"is not a record format any installed reader recognises (readers: {names})")
    records = [
        r
        for item in reader.read(path, **options)
        for r in (item.components if isinstance(item, Motion) else [item])
    ]
    if not records:
        raise RecordError(path, "holds no samples")
    return records


def not_applicable(path, reader: str, **options) -> None:
    """Options a reader cannot use are named in a warning, never silently ignored.

    Parameters
    ----------
    path : str or path-like
        The file being read (named in the warning).
    reader : str
        The reader's name.
    **options
        The options given; those not None are named.

    Returns
    -------
    None
    """
    given = [f"--{k.replace('_', '-')}" for k, v in options.items() if v is not None]
    if given:
        warnings.warn(
            f"{shown_name(str(path))}: {' and '.join(given)} do{'es' if len(given) == 1 else ''} not "
            f"apply to {reader} files and {'is' if len(given) == 1 else 'are'} ignored",
            UserWarning,
            stacklevel=3,
        )


def _check_complete(path, records: list[Record], allow_partial: bool) -> list[Record]:
    """A record that lacks what its file promised is an error, or, with allow_partial, is
    kept with the shortfall in its provenance."""
    missing = list(dict.fromkeys(m for r in records for m in r.missing))
    if not missing:
        return records
    if not allow_partial:
        raise RecordError(
            path,
            f"incomplete: {missing[0]}"
            + (f" (and {len(missing) - 1} more)" if len(missing) > 1 else "")
            + "; pass --allow-partial (allow_partial=True) to assess what was read",
        )
    return [r.with_(step="PARTIAL: " + "; ".join(r.missing)) if r.missing else r for r in records]


def read_record(
    path,
    component: str | None = None,
    units: str | None = None,
    inventory=None,
    sensitivity: float | None = None,
    dt: float | None = None,
    format: str | None = None,
    vertical: bool = False,
    allow_partial: bool = False,
) -> list[Record]:
    """Read the horizontal components of one or more record files, in g.

    Parameters
    ----------
    path : path or list of paths
        A file or a list of files (e.g. three single-component files).
    component : str, optional
        Keep only the component(s) whose name ends with this (e.g. 'E', '180', 'NS').
    units : str, optional
        'm/s2', 'cm/s2', 'gal' or 'g' for data already in physical units.
    inventory : path or obspy Inventory, optional
        StationXML whose response turns counts into m/s^2; by default a sibling file with the
        record's stem and '.xml' is used when present.
    sensitivity : float, optional
        Counts per m/s^2, for counts without a StationXML.
    dt : float, optional
        Sampling interval (s), for single-column text.
    format : str, optional
        A reader name, to skip content detection.
    vertical : bool
        Keep vertical components too (they are left out of rocking by default).
    allow_partial : bool
        Keep a record that lacks samples or channels its file or metadata promise (otherwise
        an error naming both counts); the shortfall is in its ``missing``.

    Returns
    -------
    list of Record
        One per component, in g, with its provenance.
    """
    paths = _paths(path)
    options = _options(units, inventory, sensitivity, dt)
    records = [
        rec for p in paths for rec in _check_complete(p, _read_one(Path(p), format, options), allow_partial)
    ]
    records = _name_unnamed(_drop_verticals(records, vertical, paths[0], quiet=component is not None))
    return _select(records, component, paths[0])


def read_motion(path, component: str | None = None, **options) -> list[Motion]:
    """Read record files as motions: each station's horizontals (with azimuths) and vertical.

    Parameters
    ----------
    path : path or list of paths
        One file, or the single-component files of one or more stations (two PEER AT2 files,
        three K-NET files make one motion).
    component : str, optional
        Keep only the components whose name ends with this.
    **options
        The options of ``read_record`` (units, inventory, sensitivity, dt, format,
        allow_partial).

    Returns
    -------
    list of Motion
        One per station, its components in g on one time base.
    """
    options.pop("vertical", None)
    records = read_record(path, component=component, vertical=True, **options)
    return group_motions(records)


def _paths(path) -> list:
    paths = [path] if isinstance(path, (str, Path)) else list(path)
    if not paths:
        raise RockassessError("no record file given")
    return paths


def _options(units, inventory, sensitivity, dt) -> dict:
    """The reading options, each checked before any file is opened."""
    if units is not None:
        unit_factor(units)  # fail early on a bad flag
    if sensitivity is not None and not (math.isfinite(sensitivity) and sensitivity > 0):
        raise RockassessError(
            f"--sensitivity must be a positive number of counts per m/s^2, got {sensitivity!r}"
        )
    if dt is not None and not (math.isfinite(dt) and dt > 0):
        raise RockassessError(f"--dt must be a positive number of seconds, got {dt!r}")
    return dict(units=units, inventory=inventory, sensitivity=sensitivity, dt=dt)


class DroppedComponentWarning(Note):
    """Components a file holds that the request leaves out (verticals, for rocking)."""


def _drop_verticals(records: list[Record], vertical: bool, first_path, quiet: bool = False) -> list[Record]:
    """The horizontals (and the verticals too with ``vertical``); a dropped vertical is named
    (unless ``quiet``: the user chose the components)."""
    kept = [r for r in records if vertical or not is_vertical(r.component)]
    dropped = [r for r in records if not any(r is k for k in kept)]
    if not kept:
        raise only_verticals(first_path, dropped)
    for rec in [] if quiet else dropped:
        name_left_out(rec)
    return kept


class VerticalOnlyError(RecordError):
    """A file that holds vertical components alone: nothing to rock (a campaign skips it)."""


def only_verticals(path, verticals: list[Record]) -> RecordError:
    """The error for a request whose file holds vertical components alone."""
    names = ", ".join(r.component for r in verticals)
    return VerticalOnlyError(
        path,
        f"holds only vertical components ({names}); rocking is assessed on "
        "horizontal ones (rockassess inspect --vertical shows them; in Python, "
        "read_record(..., vertical=True))",
    )


def name_left_out(vertical: Record) -> None:
    """Name, as a DroppedComponentWarning, a vertical component that rocking leaves out."""
    warnings.warn(
        f"{shown_name(vertical.source)}: vertical component {vertical.component} is not assessed for "
        "rocking (rockassess inspect --vertical shows it)",
        DroppedComponentWarning,
        stacklevel=4,
    )


def _name_unnamed(records: list[Record]) -> list[Record]:
    """Components a file does not name (a header-less text column) are numbered 1, 2, ..."""
    count, out = 0, []
    for rec in records:
        if not rec.component:
            count += 1
            rec = rec.with_(component=str(count), channel=str(count))
        out.append(rec)
    return out


def shown_name(path: str) -> str:
    """A file's name as given, or its base name when it is absolute (no machine paths in messages)."""
    return Path(path).name if Path(path).is_absolute() else str(path)


def _select(records: list[Record], component: str | None, first_path) -> list[Record]:
    if component is None:
        return records
    want = component.strip().upper()
    chosen = [r for r in records if r.component.upper().endswith(want) or r.channel.upper().endswith(want)]
    if not chosen:
        have = ", ".join(r.component for r in records)
        raise RecordError(first_path, f"has no component {component!r} (components: {have})")
    return chosen


__all__ = [
    "Motion",
    "Reader",
    "Record",
    "RecordError",
    "VerticalOnlyError",
    "UNITS_TO_G",
    "compression",
    "group_motions",
    "is_vertical",
    "upward",
    "read_motion",
    "read_record",
    "unit_factor",
]
