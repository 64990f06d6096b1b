"""PEER NGA ``.AT2`` acceleration files (values in g, or the unit line 3 names).

Both headers: NGA-West2 ("PEER NGA STRONG MOTION DATABASE RECORD", line 4
``NPTS=..., DT=... SEC``) and the older PEER one (line 3 gives PGA/PGV/PGD, line 4 adds
the filter poles after NPTS and DT). The header's NPTS must match the samples found.
The unit is read from line 3's ``UNITS OF ...`` (g, gal, cm/s^2, m/s^2, as PEER and the
agencies spell them); any other unit, or none, is an error: it is never guessed.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from rockassess.plugin import (
    FileRefused,
    Reader,
    Record,
    RecordError,
    azimuth_from_name,
    not_applicable,
    read_text,
    unit_factor,
)

_NPTS_DT = re.compile(r"NPTS\s*=\s*([-+0-9.eE]+)\s*,\s*DT\s*=\s*([-+0-9.eE]+)", re.I)
_OLD_NPTS_DT = re.compile(r"^\s*(\d+)\s+([-+0-9.eE]+)\s")
_PGA = re.compile(r"PGA\s*=\s*([-+0-9.eE]+)\s*G\b", re.I)
_UNITS = re.compile(r"\bUNITS\s+OF\s+([^,;]+?)\s*(?:[,;]|$)", re.I)
#: The spellings of line 3's unit, upper case without spaces, to the units of unit_factor.
PEER_UNITS = {
    "G": "g",
    "GAL": "gal",
    "GALS": "gal",
    "CM/S/S": "cm/s2",
    "CM/SEC/SEC": "cm/s2",
    "CM/S2": "cm/s2",
    "CM/SEC2": "cm/s2",
    "CM/S**2": "cm/s2",
    "CM/S^2": "cm/s2",
    "M/S/S": "m/s2",
    "M/SEC/SEC": "m/s2",
    "M/S2": "m/s2",
    "M/SEC2": "m/s2",
    "M/S**2": "m/s2",
    "M/S^2": "m/s2",
}


def header_units(path, line: str) -> str:
    """The unit that line 3 of a PEER file states (a key of unit_factor), or a RecordError."""
    m = _UNITS.search(line)
    if not m:
        raise RecordError(path, f"PEER AT2 line 3 names no unit ('UNITS OF ...'): {line.strip()!r}")
    spelled = m.group(1).upper().replace(" ", "")
    if spelled not in PEER_UNITS:
        raise RecordError(
            path,
            f"PEER AT2 line 3 gives units {m.group(1).strip()!r}, not an acceleration "
            "unit rockassess knows (G, GAL, CM/S/S, M/S/S)",
        )
    return PEER_UNITS[spelled]


class PeerAT2Reader(Reader):
    """PEER NGA .AT2 acceleration time series (both header generations), in the unit of line 3."""

    name = "peer-at2"
    priority = 10

    def sniff(self, path: Path, head: bytes) -> bool:
        text = head[:600].decode("latin-1", "replace").upper()
        lines = text.replace("\r\n", "\n").split("\n")
        return (
            len(lines) >= 4
            and ("PEER" in lines[0] or "PACIFIC ENGINEERING" in lines[0])
            and "ACCELERATION" in lines[2]
        )

    def read(self, path: Path, units=None, inventory=None, sensitivity=None, dt=None, **_) -> list[Record]:
        not_applicable(
            path,
            "PEER AT2 (values in g, dt in the header)",
            units=units,
            inventory=inventory,
            sensitivity=sensitivity,
            dt=dt,
        )
        try:
            # lines end at \n alone: a title's form feed or vertical tab is text, not a line break
            lines = read_text(path, "record", "latin-1").replace("\r\n", "\n").split("\n")
        except FileRefused as exc:
            raise RecordError(path, exc.problem) from None
        if len(lines) < 4:
            raise RecordError(path, "PEER AT2 header is truncated (fewer than 4 lines)")
        units = header_units(path, lines[2])
        m = _NPTS_DT.search(lines[3]) or _OLD_NPTS_DT.match(lines[3])
        if not m:
            raise RecordError(path, f"PEER AT2 line 4 has no NPTS and DT: {lines[3].strip()!r}")
        try:
            npts, dt = int(float(m.group(1))), float(m.group(2))
        except ValueError:
            raise RecordError(path, f"PEER AT2 line 4 has unreadable NPTS/DT: {lines[3].strip()!r}") from None
        if dt <= 0:
            raise RecordError(path, f"PEER AT2 header gives DT = {dt:g} s; it must be positive")
        tokens = " ".join(lines[4:]).split()
        try:
            acc = np.array([float(t) for t in tokens], dtype=np.float64) * unit_factor(units, path)
        except ValueError as exc:
            raise RecordError(path, f"PEER AT2 data holds a value that is not a number ({exc})") from None
        if acc.size != npts:
            raise RecordError(
                path,
                f"PEER AT2 header says NPTS = {npts} but the file holds "
                f"{acc.size} values (truncated or corrupt)",
            )
        pga = _PGA.search(lines[2])  # stated in g
        if pga and acc.size and np.all(np.isfinite(acc)):
            stated = float(pga.group(1))
            found = float(np.max(np.abs(acc)))
            if stated > 0 and abs(found - stated) > 0.01 * stated:
                raise RecordError(
                    path, f"PEER AT2 header says PGA = {stated:g} g but the data peak at {found:g} g"
                )
        title = lines[1].strip()
        component = title.rsplit(",", 1)[-1].strip() if "," in title else ""
        station = title.split(",")[-2].strip() if title.count(",") >= 2 else ""
        header = "NGA-West2" if "PEER NGA" in lines[0].upper() else "older PEER"
        return [
            Record(
                acc_g=acc,
                dt=dt,
                component=component,
                station=station,
                channel=component,
                azimuth_deg=azimuth_from_name(component),
                source=str(path),
                format="PEER AT2",
                provenance=(
                    f"PEER AT2 ({header} header): values in {units} as stated on line 3"
                    + ("" if units == "g" else ", converted to g"),
                ),
                meta={"title": title},
            )
        ]
