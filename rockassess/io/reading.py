"""Reading records: the one ``read_record`` (and ``read_motion``) that hides the reader plugins.

Like ``obspy.read``, ``read_record`` asks each installed reader (entry-point group
``rockassess.readers``) whether it recognises the file's content, in the readers'
priority order, and lets the first that does read it. Readers return Records in g;
counts are never taken for acceleration: a reader that cannot establish physical units
raises a RecordError that says which option to give. Compressed and special files are refused
before any reader sees them; a file's completeness is judged after.
"""

from __future__ import annotations

import math
import warnings
from pathlib import Path
from typing import ClassVar

from .. import registry
from ..constants import API_VERSION
from ..errors import Note, RockassessError
from ..files import FileRefused, read_head
from .components import is_vertical
from .records import (
    DroppedComponentWarning,
    Motion,
    Record,
    RecordError,
    VerticalOnlyError,
    group_motions,
    shown_name,
    unit_factor,
)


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
    """The first 4 KiB of a regular record file (the checked opener: special files refused unread)."""
    try:
        head = read_head(path, "record")
    except FileRefused as exc:
        raise RecordError(path, exc.problem) from None
    if not head:
        raise RecordError(path, "is empty")
    return head


_broken_sniffers: set[str] = set()


def _sniffs(reader: Reader, path: Path, head: bytes) -> bool:
    """Whether ``reader`` recognises the file; a reader whose ``sniff`` raises is skipped with one
    note naming it, and the other readers still read."""
    try:
        return bool(reader.sniff(path, head))
    except Exception as exc:  # noqa: BLE001 - a plugin's bug must not stop the readers after it
        if reader.name not in _broken_sniffers:
            _broken_sniffers.add(reader.name)
            warnings.warn(
                f"reader plugin {reader.name!r} was skipped: its sniff raised {type(exc).__name__}: {exc}",
                Note,
                stacklevel=2,
            )
        return False


def _read_one(path: Path, format: str | None, options: dict) -> list[Record]:
    head = _open_head(path)
    packed = compression(head)
    if format:
        reader = registry.instance("reader", format)
    else:
        candidates = [r for r in _readers() if r.compressed or not packed]
        reader = next((r for r in candidates if _sniffs(r, path, head)), None)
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
    "Reader",
    "compression",
    "name_left_out",
    "not_applicable",
    "only_verticals",
    "read_motion",
    "read_record",
]
