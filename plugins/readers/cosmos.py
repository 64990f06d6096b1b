"""COSMOS strong-motion files (Ver. 1.20, the CESMD's V1/V2 "Corrected acceleration" volumes):
one or more channels, each a 13-line text header, an integer header, a real header, comment
lines and the data blocks (acceleration, then velocity and displacement in a V2), each block
announced by a line saying its count, its unit and its Fortran format.

Read from the header, by COSMOS's own table numbers: the channel's azimuth (integer header 54:
degrees from north, 400-402 vertical), the sample interval (real header 62, in ms), the length
(real header 63, npts x dt), the structure type (integer header 19: 10 a building) and, from the
text header's "Location:" field, where the sensor stands ("Roof", "3rd Floor", "Ground Floor"):
its floor number where the words give one. The acceleration's unit is the data line's physical
units code (2 g, 4 cm/s/s, 10 gal, 11 mg); counts (50) or any other code are refused: never
guessed. A floor channel is used as it is: its record is the floor's absolute acceleration."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from rockassess.plugin import FileRefused, Reader, Record, RecordError, not_applicable, read_text

_MARKERS = ("CORRECTED ACCELERATION", "UNCORRECTED ACCELERATION")
_COUNT = re.compile(r"^\s*(\d+)\s+(Integer-header|Real-header|Comment line)", re.I)
_FORMAT = re.compile(r"\(\s*(\d*)\s*([IFE])\s*(\d+)(?:\.\d+)?\s*\)", re.I)
_DATA = re.compile(r"^\s*(\d+)\s+(acceleration|velocity|displacement)\s+pts", re.I)
_UNITS_CODE = re.compile(r"units\s*=\s*[^()]*\(\s*(\d+)\s*\)", re.I)
#: COSMOS physical units codes of acceleration (Table 2) and the factor that gives g.
ACCELERATION_UNITS = {2: ("g", 1.0), 4: ("cm/s/s", 1 / 980.665), 10: ("gal", 1 / 980.665), 11: ("mg", 1e-3)}
_ORDINALS = re.compile(r"(\d+)\s*(?:st|nd|rd|th)?\s*(?:floor|flr|fl\b|level|story|storey)", re.I)


def floor_of(location: str) -> int | str | None:
    """A sensor location's floor: its number ('3rd Floor' -> 3), 0 for the ground or base,
    'roof' for the roof; None where the words give none."""
    text = location.strip().lower()
    if not text:
        return None
    if "roof" in text:
        return "roof"
    found = _ORDINALS.search(text)
    if found:
        return int(found.group(1))
    if any(w in text for w in ("ground", "base", "basement", "free", "foundation")):
        return 0
    return None


def _fixed(lines: list[str], count: int, fmt_line: str, path, what: str) -> list[str]:
    """``count`` values of a block in the Fortran format its announcing line states."""
    m = _FORMAT.search(fmt_line)
    if not m:
        raise RecordError(path, f"COSMOS {what} line states no format: {fmt_line.strip()!r}")
    per, width = int(m.group(1) or 1), int(m.group(3))
    values: list[str] = []
    for line in lines:
        row = line.rstrip("\n")
        values += [row[k : k + width] for k in range(0, per * width, width) if row[k : k + width].strip()]
        if len(values) >= count:
            break
    if len(values) < count:
        raise RecordError(path, f"COSMOS {what}: {count} values announced, {len(values)} found (truncated)")
    return values[:count]


class CosmosReader(Reader):
    """COSMOS Ver. 1.20 V1/V2 files (CESMD): every acceleration channel, in its stated unit, with
    its azimuth and, in a building, the sensor's location and floor."""

    name = "cosmos"
    priority = 10

    def sniff(self, path: Path, head: bytes) -> bool:
        first = head[:200].decode("latin-1", "replace").split("\n")[0].upper()
        return any(m in first for m in _MARKERS) and "(FORMAT V" in first

    def read(self, path: Path, units=None, inventory=None, sensitivity=None, dt=None, **_) -> list[Record]:
        not_applicable(
            path,
            "COSMOS (units and dt in the header)",
            units=units,
            inventory=inventory,
            sensitivity=sensitivity,
            dt=dt,
        )
        try:
            lines = read_text(path, "record", "latin-1").replace("\r\n", "\n").split("\n")
        except FileRefused as exc:
            raise RecordError(path, exc.problem) from None
        records, i = [], 0
        while i < len(lines) and lines[i].strip():
            record, i = self._channel(path, lines, i)
            if record is not None:
                records.append(record)
            while i < len(lines) and not lines[i].strip():
                i += 1
        if not records:
            raise RecordError(path, "COSMOS file holds no acceleration channel")
        return records

    def _channel(self, path, lines: list[str], start: int):
        text = lines[start : start + 13]
        if len(text) < 13 or not any(m in text[0].upper() for m in _MARKERS):
            raise RecordError(
                path, f"COSMOS channel at line {start + 1} does not open with its 13-line text header"
            )
        i = start + 13
        blocks: dict[str, list[str]] = {}
        for what in ("Integer-header", "Real-header"):
            m = _COUNT.match(lines[i]) if i < len(lines) else None
            if not m or m.group(2).lower() != what.lower():
                raise RecordError(
                    path, f"COSMOS line {i + 1}: the {what} line expected, found {lines[i][:60]!r}"
                )
            n = int(m.group(1))
            said = re.search(r"on\s+(\d+)\s+lines", lines[i], re.I)
            if not said:
                raise RecordError(
                    path, f"COSMOS line {i + 1}: the {what} line does not say on how many lines"
                )
            rows = int(said.group(1))
            blocks[what] = _fixed(lines[i + 1 : i + 1 + rows], n, lines[i], path, what)
            i += 1 + rows
        m = _COUNT.match(lines[i]) if i < len(lines) else None
        if m and m.group(2).lower().startswith("comment"):
            i += 1 + int(m.group(1))
        try:
            ints = [int(x) for x in blocks["Integer-header"]]
            reals = [float(x) for x in blocks["Real-header"]]
        except ValueError:
            raise RecordError(path, "COSMOS header holds a value that is not a number") from None
        if len(ints) < 56 or len(reals) < 63:
            raise RecordError(path, "COSMOS header too short for its channel, interval and length fields")
        said = re.search(r"(-?\d+)\s*,\s*-?[\d.]+\s*$", text[12])  # 'unknown/unspecified: -999, -999.0'
        unknown = int(said.group(1)) if said else -999
        acc, units_code, end = None, None, i
        while end < len(lines):
            d = _DATA.match(lines[end])
            if not d:
                break
            n = int(d.group(1))
            fm = _FORMAT.search(lines[end])
            per = int(fm.group(1) or 1) if fm else 1
            rows = -(-n // per)
            values = _fixed(lines[end + 1 : end + 1 + rows], n, lines[end], path, f"{d.group(2)} block")
            if d.group(2).lower() == "acceleration":
                code = _UNITS_CODE.search(lines[end])
                units_code = int(code.group(1)) if code else None
                try:
                    acc = np.array([float(v) for v in values])
                except ValueError:
                    raise RecordError(
                        path, "COSMOS acceleration block holds a value that is not a number"
                    ) from None
            end += 1 + rows
        if end < len(lines) and lines[end].lower().startswith("end-of-data"):
            end += 1
        if acc is None:
            return None, end
        if units_code not in ACCELERATION_UNITS:
            what = "counts" if units_code == 50 else f"code {units_code}"
            raise RecordError(
                path, f"COSMOS acceleration in {what}, not a physical acceleration unit (g, cm/s/s, gal, mg)"
            )
        unit, factor = ACCELERATION_UNITS[units_code]
        dt_ms, length_s = reals[61], reals[62]
        if dt_ms == unknown or not dt_ms > 0:
            raise RecordError(path, "COSMOS real header 62 (the sample interval, ms) is unknown")
        dt_s = dt_ms / 1000.0
        missing = ()
        if length_s != unknown and length_s > 0:
            expected = int(round(length_s / dt_s))
            if abs(expected - acc.size) > 1:  # COSMOS's length is npts x dt; some writers use (npts - 1) dt
                missing = (
                    f"the header's length {length_s:g} s is {expected} samples; the file holds {acc.size}",
                )
        az = ints[53]
        vertical = az in (400, 401, 402)
        component = "UP" if vertical else (f"{az:03d}" if 0 < az <= 360 else f"H{az}")
        if az == 401:
            acc = -acc  # sensed downwards: positive up, as Eq. 2 takes the vertical
        location = text[8].split("Location:", 1)[1].strip() if "Location:" in text[8] else ""
        floor = floor_of(location)
        code = re.search(r"Code:\s*([A-Za-z0-9_]*)-(\S+)", text[4])  # 'Code:CE-24385'
        station = code.group(2) if code else text[4][28:34].strip()
        structure = "building" if ints[18] == 10 else ""
        where = f"; sensor location {location!r}" if location else ""
        where += (
            f" (floor {floor})" if floor not in (None, "roof") else (" (the roof)" if floor == "roof" else "")
        )
        return (
            Record(
                acc_g=acc * factor,
                dt=dt_s,
                component=component,
                station=station,
                channel=component,
                azimuth_deg=None if vertical or not 0 < az <= 360 else float(az % 360),
                source=str(path),
                format="COSMOS",
                provenance=(
                    f"COSMOS {text[0][:40].strip()}: acceleration in {unit} (units code {units_code}) "
                    f"as its data line states{', converted to g' if unit != 'g' else ''}{where}",
                ),
                meta={"location": location, "floor": floor, "structure": structure, "title": text[0].strip()},
                missing=missing,
            ),
            end,
        )
