"""Plain text and CSV records: time and acceleration columns, or one column with ``dt``.

Units must be given (``units``); comment lines (``#``, ``%``, ``//``), one header line,
a byte-order mark and comma, semicolon, tab or blank separators are accepted.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from rockassess.records import Reader, Record, RecordError, unit_factor

_SEP = re.compile(r"[,;\s]+")
_COMMENT = ("#", "%", "//")


def _rows(text: str):
    """(line number, fields) of the data lines, after comments and at most one header."""
    rows, header_seen = [], False
    for num, line in enumerate(text.splitlines(), start=1):
        line = line.strip()
        if not line or line.startswith(_COMMENT):
            continue
        fields = [f for f in _SEP.split(line) if f]
        try:
            rows.append((num, [float(f) for f in fields]))
        except ValueError:
            if rows or header_seen:  # only the first non-comment line may be a header
                raise ValueError((num, line)) from None
            header_seen = True
    return rows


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

    def read(self, path: Path, units=None, dt=None, **_) -> list[Record]:
        try:
            text = Path(path).read_bytes().decode("utf-8-sig")
        except UnicodeDecodeError:
            raise RecordError(path, "is not UTF-8 text") from None
        try:
            rows = _rows(text)
        except ValueError as exc:
            num, line = exc.args[0]
            raise RecordError(path, f"line {num} is not numeric: {line[:60]!r}") from None
        if len(rows) < 2:
            raise RecordError(path, "holds fewer than 2 data lines")
        width = len(rows[0][1])
        odd = [n for n, f in rows if len(f) != width]
        if width not in (1, 2) or odd:
            where = f"line {odd[0]} has {len(dict(rows)[odd[0]])}" if odd else f"line {rows[0][0]} has {width}"
            raise RecordError(path, f"expects 1 or 2 columns in every data line ({where})")
        data = np.array([f for _, f in rows], dtype=np.float64)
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
        return [Record(acc_g=acc * factor, dt=float(dt), component=Path(path).stem, source=str(path),
                       format="text", provenance=(f"text samples taken as {units} (--units), {how_dt}",))]
