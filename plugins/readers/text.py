"""Plain text and CSV records: time and acceleration columns, or one column with ``dt``.

Units must be given (``units``); comment lines (``#``, ``%``, ``//``), one header line,
a byte-order mark and comma, semicolon, tab or blank separators are accepted.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from rockassess.records import Reader, Record, RecordError, not_applicable, unit_factor

_SEP = re.compile(r"[,;\s]+")
_TO_SPACE = str.maketrans(",;\t", "   ")
_COMMENT = ("#", "%", "//")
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
                    names = [f for f in _SEP.split(lines[0][1]) if f]
                    lines = lines[1:]  # the one header line
            if lines:
                data = _parse_block(lines, width)
                width = data.shape[1]
                blocks.append(data)
    if not blocks:
        return np.empty((0, 1)), names
    return (blocks[0] if len(blocks) == 1 else np.concatenate(blocks)), names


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
        for ln in data[:20]:
            fields = [f for f in _SEP.split(ln) if f]
            try:
                [float(f) for f in fields]
            except ValueError:
                continue
            if 1 <= len(fields) <= 2:
                numeric += 1
        return numeric >= 2

    def read(self, path: Path, units=None, dt=None, inventory=None, sensitivity=None, **_) -> list[Record]:
        not_applicable(path, "text", inventory=inventory, sensitivity=sensitivity)
        try:
            data, names = read_columns(path)
        except UnicodeDecodeError:
            raise RecordError(path, "is not UTF-8 text") from None
        except ValueError as exc:
            num, line, why = exc.args[0]
            if why == "not numeric":
                raise RecordError(path, f"line {num} is not numeric: {line[:60]!r}") from None
            raise RecordError(path, f"expects 1 or 2 columns in every data line (line {num} {why})") from None
        if len(data) < 2:
            raise RecordError(path, "holds fewer than 2 data lines")
        if units is None:
            raise RecordError(path, "text records carry no units; give --units m/s2|cm/s2|gal|g")
        factor = unit_factor(units, path)
        if data.shape[1] == 2:
            t, acc = data[:, 0], data[:, 1]
            steps = np.diff(t)
            step = float(np.median(steps))
            if not np.all(np.isfinite(t)):
                raise RecordError(path, "the time column holds NaN or infinite values")
            if step <= 0 or np.any(steps <= 0):
                raise RecordError(path, "the time column does not increase (zero or negative dt)")
            worst = float(np.max(np.abs(steps - step)))
            if worst > 1e-4 * step + 1e-9:
                i = int(np.argmax(np.abs(steps - step)))
                raise RecordError(path, f"non-uniform sampling: step {steps[i]:g} s at t = {t[i]:g} s "
                                  f"against the usual {step:g} s")
            if dt is not None and abs(dt - step) > 1e-6 * step:
                raise RecordError(path, f"--dt {dt:g} s disagrees with the time column's {step:g} s")
            how_dt = "dt from the time column"
            dt = float((t[-1] - t[0]) / (t.size - 1))
        else:
            if dt is None:
                raise RecordError(path, "a single-column text record needs --dt SECONDS")
            acc = data[:, 0]
            how_dt = "dt given"
        component = names[-1] if names else ""  # the header's name; numbered by read_record otherwise
        return [Record(acc_g=acc * factor, dt=float(dt), component=component, source=str(path),
                       format="text", provenance=(f"text samples taken as {units} (--units), {how_dt}",))]
