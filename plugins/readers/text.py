"""Plain text and CSV records: time and acceleration columns, or one column with ``dt``.

Units come from the header line where its names carry them (``time_ms``, ``t [s]``,
``acc_cm_s2``, ``acc (g)``), else from ``units``; a header unit and a ``units`` that disagree
are an error, and so is a header unit that is not one of time or acceleration (``acc_mg``,
``vel_m_s``): it is never guessed. A time column without a unit is in seconds. Comment lines
(``#``, ``%``, ``//``), one header line, a byte-order mark and comma, semicolon, tab or blank
separators are accepted.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from rockassess.plugin import Reader, Record, RecordError, not_applicable, unit_factor

_SEP = re.compile(r"[,;\s]+")
_TO_SPACE = str.maketrans(",;\t", "   ")
_COMMENT = ("#", "%", "//")
#: Header unit spellings (lower case; ``/``, ``^``, ``*`` and blanks as ``_``) to the units of
#: unit_factor, and of time to seconds.
ACC_UNITS = {
    "g": "g",
    "gal": "gal",
    "cm_s2": "cm/s2",
    "cm_s_s": "cm/s2",
    "cm_s_2": "cm/s2",
    "cm_sec2": "cm/s2",
    "cms2": "cm/s2",
    "m_s2": "m/s2",
    "m_s_s": "m/s2",
    "m_s_2": "m/s2",
    "m_sec2": "m/s2",
    "mps2": "m/s2",
}
TIME_UNITS_S = {"s": 1.0, "sec": 1.0, "secs": 1.0, "seconds": 1.0, "ms": 1e-3, "msec": 1e-3, "min": 60.0}
#: Units a header may name that are neither: refused rather than read as something else.
OTHER_UNITS = (
    "mg",
    "ug",
    "in_s2",
    "ft_s2",
    "m_s",
    "cm_s",
    "mm_s",
    "mm_s2",
    "m",
    "cm",
    "mm",
    "counts",
    "count",
    "v",
    "mv",
    "us",
)


def header_unit(name: str) -> str | None:
    """The unit a header name carries (normalised: ``cm_s2``), in brackets, parentheses or as an
    underscore suffix; None where it names none."""
    text = name.strip().lower()
    m = re.search(r"[\[(]\s*([^\])]+?)\s*[\])]\s*$", text)
    if m:
        return re.sub(r"[/^*\s]+", "_", m.group(1)).strip("_")
    tokens = re.sub(r"[/^*\s]+", "_", text).split("_")
    known = {*ACC_UNITS, *TIME_UNITS_S, *OTHER_UNITS}
    for k in range(len(tokens) - 1, 0, -1):  # the longest known suffix after a quantity's name
        suffix = "_".join(tokens[k:])
        if suffix in known:
            return suffix
    return None


def _column_units(path, names: list[str], width: int, units: str | None):
    """(acceleration unit, its source, time factor to s) from the header and ``units``."""
    acc_name = names[-1] if names else ""
    time_name = names[0] if width == 2 and len(names) == 2 else ""
    acc_unit = header_unit(acc_name) if acc_name else None
    time_factor = 1.0
    if time_name:
        tu = header_unit(time_name)
        if tu is not None and tu not in TIME_UNITS_S:
            raise RecordError(
                path,
                f"time column {time_name!r} names unit {tu!r}, not one of time ({', '.join(TIME_UNITS_S)})",
            )
        time_factor = TIME_UNITS_S.get(tu, 1.0)
    if acc_unit is not None and acc_unit not in ACC_UNITS:
        raise RecordError(
            path,
            f"column {acc_name!r} names unit {acc_unit!r}, not an acceleration unit "
            "rockassess reads (g, gal, cm/s2, m/s2); convert it or rename the column",
        )
    if acc_unit is None:
        if units is None:
            raise RecordError(
                path,
                "text records carry no units; give --units m/s2|cm/s2|gal|g "
                "(or name them in the header, e.g. acc_cm_s2)",
            )
        return units, f"taken as {units} (--units)", time_factor
    stated = ACC_UNITS[acc_unit]
    if units is not None and unit_factor(units, path) != unit_factor(stated, path):
        raise RecordError(path, f"--units {units} contradicts the header's column {acc_name!r} ({stated})")
    return stated, f"in {stated} as the header's column {acc_name!r} says", time_factor


#: Text is parsed in blocks of about this many characters, so memory stays a small multiple
#: of the samples (8 bytes each) whatever the file's size.
BLOCK_CHARS = 1 << 22


def _numbers(line: str):
    return [float(f) for f in _SEP.split(line.strip()) if f]


def _parse_block(lines: list[tuple[int, str]], width: int | None) -> np.ndarray:
    """The block's data lines as a (rows x width) array; ValueError((line number, text, why))."""
    try:
        data = np.loadtxt([text.translate(_TO_SPACE) for _, text in lines], ndmin=2, dtype=np.float64)
        if data.shape[1] == width or width is None and data.shape[1] in (1, 2):
            return data
    except ValueError:
        pass
    for num, text in lines:  # locate the offending line for the error message
        try:
            fields = _numbers(text)
        except ValueError:
            raise ValueError((num, text, "not numeric")) from None
        if width is not None and len(fields) != width or width is None and len(fields) not in (1, 2):
            raise ValueError((num, text, f"has {len(fields)} columns"))
    raise ValueError((lines[0][0], lines[0][1], "cannot be parsed"))


def read_columns(path) -> tuple[np.ndarray, list[str]]:
    """The numeric columns of a text record (rows x 1 or 2), after comments and at most one
    header line, parsed block by block, and the header's column names (empty without one);
    ValueError((line number, text, why)) on a bad line."""
    blocks, width, header_done, num, names = [], None, False, 0, []
    with open(path, encoding="utf-8-sig") as fh:
        while True:
            chunk = fh.readlines(BLOCK_CHARS)
            if not chunk:
                break
            lines = []
            for text in chunk:
                num += 1
                stripped = text.strip()
                if stripped and not stripped.startswith(_COMMENT):
                    lines.append((num, stripped))
            if not header_done and lines:
                header_done = True
                try:
                    _numbers(lines[0][1])
                except ValueError:
                    header = lines[0][1]
                    # with commas, semicolons or tabs, "acc (g)" is one name
                    sep = re.compile(r"[,;\t]") if re.search(r"[,;\t]", header) else _SEP
                    names = [f.strip() for f in sep.split(header) if f.strip()]
                    lines = lines[1:]  # the one header line
            if lines:
                data = _parse_block(lines, width)
                width = data.shape[1]
                blocks.append(data)
    if not blocks:
        return np.empty((0, 1)), names
    return (blocks[0] if len(blocks) == 1 else np.concatenate(blocks)), names


_DECIMAL_COMMA = re.compile(r"^\s*[-+]?\d+,\d+(\s*[;\t ]\s*[-+]?\d+,\d+)+\s*$")


def _decimal_comma(path, lines: int = 50) -> str | None:
    """The first number written with a decimal comma ('0,01;0,0023'), or None: a comma that
    separates the digits of one number is not a column separator."""
    try:
        with open(path, encoding="utf-8-sig") as fh:
            for _, text in zip(range(lines), fh, strict=False):
                if _DECIMAL_COMMA.match(text):
                    return re.split(r"[;\t ]", text.strip())[0]
    except (OSError, UnicodeDecodeError):
        return None
    return None


class TextReader(Reader):
    """Two-column (time s, acceleration) or one-column (acceleration, with dt) text/CSV."""

    name = "text"
    priority = 90

    def sniff(self, path: Path, head: bytes) -> bool:
        if b"\0" in head:
            return False
        try:
            text = head.decode("utf-8-sig")
        except UnicodeDecodeError:
            return False
        lines = [ln.strip() for ln in text.splitlines()[:-1] or text.splitlines()]
        data = [ln for ln in lines if ln and not ln.startswith(_COMMENT)]
        numeric = 0
        for ln in data[:20]:  # a table of numbers, of any width: read() says what does not fit
            fields = [f for f in _SEP.split(ln) if f]
            try:
                [float(f) for f in fields]
            except ValueError:
                continue
            numeric += bool(fields)
        return numeric >= 2

    def read(self, path: Path, units=None, dt=None, inventory=None, sensitivity=None, **_) -> list[Record]:
        not_applicable(path, "text", inventory=inventory, sensitivity=sensitivity)
        comma = _decimal_comma(path)
        if comma:
            raise RecordError(
                path,
                f"writes decimal commas ({comma!r}); rockassess reads decimal points "
                "(0.01): convert the file",
            )
        try:
            data, names = read_columns(path)
        except UnicodeDecodeError:
            raise RecordError(path, "is not UTF-8 text") from None
        except ValueError as exc:
            num, line, why = exc.args[0]
            if why == "not numeric":
                raise RecordError(path, f"line {num} is not numeric: {line[:60]!r}") from None
            raise RecordError(
                path,
                f"a text record has 2 columns (time, acceleration) or 1 (acceleration, "
                f"with --dt); line {num} {why}: keep only those columns",
            ) from None
        if len(data) < 2:
            raise RecordError(path, "holds fewer than 2 data lines")
        units, how_units, time_factor = _column_units(path, names, data.shape[1], units)
        factor = unit_factor(units, path)
        if data.shape[1] == 2:
            t, acc = data[:, 0] * time_factor, data[:, 1]
            steps = np.diff(t)
            step = float(np.median(steps))
            if not np.all(np.isfinite(t)):
                raise RecordError(path, "the time column holds NaN or infinite values")
            if step <= 0 or np.any(steps <= 0):
                raise RecordError(path, "the time column does not increase (zero or negative dt)")
            worst = float(np.max(np.abs(steps - step)))
            if worst > 1e-4 * step + 1e-9:
                i = int(np.argmax(np.abs(steps - step)))
                raise RecordError(
                    path,
                    f"non-uniform sampling: step {steps[i]:g} s at t = {t[i]:g} s "
                    f"against the usual {step:g} s",
                )
            if dt is not None and abs(dt - step) > 1e-6 * step:
                raise RecordError(path, f"--dt {dt:g} s disagrees with the time column's {step:g} s")
            how_dt = "dt from the time column" + (
                f" (its header's unit: {time_factor:g} s)" if time_factor != 1 else ""
            )
            dt = float((t[-1] - t[0]) / (t.size - 1))
        else:
            if dt is None:
                raise RecordError(path, "a single-column text record needs --dt SECONDS")
            acc = data[:, 0]
            how_dt = "dt given"
        component = names[-1] if names else ""  # the header's name; numbered by read_record otherwise
        return [
            Record(
                acc_g=acc * factor,
                dt=float(dt),
                component=component,
                source=str(path),
                format="text",
                provenance=(f"text samples {how_units}, {how_dt}",),
            )
        ]
