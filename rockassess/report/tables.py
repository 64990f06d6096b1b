"""Tidy tables of results, for pandas, a spreadsheet or a GIS: one row per map cell, per scene
block, per fragility level and limit state, with each column's unit in its name.

Written as CSV beside the JSON (the standard library's csv: no dependency), and as Parquet
too where asked (``--parquet``) and pyarrow is installed. The values are the JSON's, so a
table and the report.json of one run agree; booleans are written ``true``/``false`` and a
missing value as an empty field (pandas reads both).
"""

from __future__ import annotations

import math
import numbers
from pathlib import Path
from typing import TYPE_CHECKING

from ..errors import RockassessError
from ..model.block import grid_blocks
from ..model.fields import given

if TYPE_CHECKING:  # the models are imported where a table is made: the CLI's start-up needs none
    from ..model.report import Report
    from .fragility_model import Campaign, Fragility

#: evaluate's map.csv: one row per cell of each component's map.
MAP_COLUMNS = (
    "component",
    "h_over_b",
    "inv_p_s",
    "p_rad_s",
    "theta_c_rad",
    "width_m",
    "height_m",
    "exact_overturned",
    "exact_theta_max_ratio",
    "surrogate_probability",
    "surrogate_in_domain",
    "refined",
)
#: evaluate's blocks.csv: one row per scene block and component (campaign.csv adds the record).
BLOCK_COLUMNS = (
    "component",
    "block",
    "width_m",
    "height_m",
    "b_m",
    "h_m",
    "theta_c_rad",
    "alpha_c",
    "p_rad_s",
    "r",
    "overturned",
    "theta_max_ratio",
    "mode",
    "impacts",
    "margin",
    "surrogate_probability",
    "surrogate_in_domain",
    "disagrees",
)
CAMPAIGN_COLUMNS = ("record", "ok", "error", "pga_g", *BLOCK_COLUMNS)
#: fragility.csv: one row per block, limit state and level; IM columns carry the IM's unit (for
#: IDA the level is the scale factor on every record, ``factor``, and the fitted curve, a
#: function of each record's own IM, is not given per row).
FRAGILITY_COLUMNS = (
    "block",
    "theta_c_rad",
    "p_rad_s",
    "r",
    "limit_state",
    "im",
    "level_{u}",
    "records",
    "observed_fraction",
    "fitted_probability",
    "median_{u}",
    "beta",
    "median_low_{u}",
    "median_high_{u}",
    "flags",
)
#: The IM's unit as a column-name suffix.
_UNIT_SUFFIX = {"g": "_g", "m/s": "_m_s", "m": "_m", "-": ""}


def map_rows(report: Report | dict) -> list[dict]:
    """Every map cell of every component: the block it stands for and what each answer said."""
    from ..model.codec import as_model
    from ..model.report import Report

    rows = []
    for c in as_model(Report, report).components:
        m = c.map
        if not m:
            continue
        blocks = grid_blocks(m.h_over_b, m.inv_p_s)  # the blocks the cells stand for, row-major
        b, h = blocks.half_dimensions_m
        for i, hb in enumerate(m.h_over_b):
            for j, ip in enumerate(m.inv_p_s):
                k = i * len(m.inv_p_s) + j
                rows.append(
                    {
                        "component": c.name,
                        "h_over_b": hb,
                        "inv_p_s": ip,
                        "p_rad_s": float(blocks.p[k]),
                        "theta_c_rad": float(blocks.theta_c[k]),
                        "width_m": float(2 * b[k]),
                        "height_m": float(2 * h[k]),
                        "exact_overturned": _at(m.exact_overturned, i, j),
                        "exact_theta_max_ratio": _at(m.exact_theta_max_ratio, i, j),
                        "surrogate_probability": _at(m.surrogate_probability, i, j),
                        "surrogate_in_domain": _at(m.surrogate_in_domain, i, j),
                        "refined": _at(m.refined_cells, i, j),
                    }
                )
    return rows


def _at(grid, i: int, j: int):
    return grid[i][j] if given(grid) else None


def block_rows(report: Report | dict) -> list[dict]:
    """Every scene block of every component, as report.json gives it."""
    from ..model.codec import as_model
    from ..model.report import Report

    rows = []
    for c in as_model(Report, report).components:
        for b in c.blocks or []:
            row = {k: getattr(b, k, None) for k in BLOCK_COLUMNS}
            row = {k: v if given(v) else None for k, v in row.items()}
            rows.append({**row, "component": c.name, "block": b.name, "alpha_c": b.alpha_c_g})
    return rows


def campaign_rows(campaign: Campaign | dict) -> list[dict]:
    """Every scene block of every component of every record; a failed record is one row."""
    from ..model.codec import as_model
    from .fragility_model import Campaign

    rows = []
    for entry in as_model(Campaign, campaign).records:
        record = Path(entry.record).name
        blocks = block_rows(entry.report) if entry.ok and entry.report else []
        pga = {c.name: c.record.pga_g for c in entry.report.components} if entry.report else {}
        if not blocks:
            rows.append({"record": record, "ok": bool(entry.ok), "error": entry.error})
        for row in blocks:
            rows.append(
                {"record": record, "ok": True, "error": None, "pga_g": pga.get(row["component"]), **row}
            )
    return rows


def fragility_columns(data: Fragility | dict) -> tuple[str, ...]:
    """FRAGILITY_COLUMNS with the IM's unit put in: level_g, median_m_s, or level for pga-star;
    ``factor`` for the level of an IDA."""
    from ..model.codec import as_model
    from .fragility_model import Fragility

    data = as_model(Fragility, data)
    suffix = _unit_suffix(data)
    return tuple(
        "factor" if c == "level_{u}" and data.method == "ida" else c.replace("_{u}", suffix)
        for c in FRAGILITY_COLUMNS
    )


def _unit_suffix(data: Fragility) -> str:
    return _UNIT_SUFFIX.get(data.im_unit, "_" + data.im_unit.replace("/", "_"))


def fragility_rows(data: Fragility | dict) -> list[dict]:
    """Every block's limit states at every level run: the observed share and the fitted curve."""
    from ..model.codec import as_model
    from .fragility_model import Fragility

    data = as_model(Fragility, data)
    suffix = _unit_suffix(data)
    level = "factor" if data.method == "ida" else f"level{suffix}"
    rows = []
    for b in data.blocks:
        for s in b.limit_states:
            band = s.band.median if s.band else (None, None)
            for e in s.empirical:
                fitted = None if s.median is None or data.method == "ida" else float(s.curve(e.level))
                rows.append(
                    {
                        "block": b.name,
                        "theta_c_rad": b.theta_c_rad,
                        "p_rad_s": b.p_rad_s,
                        "r": b.r,
                        "limit_state": s.name,
                        "im": data.im,
                        level: e.level,
                        "records": e.records,
                        "observed_fraction": e.fraction,
                        "fitted_probability": fitted,
                        f"median{suffix}": s.median,
                        "beta": s.beta,
                        f"median_low{suffix}": band[0],
                        f"median_high{suffix}": band[1],
                        "flags": "; ".join(s.flags),
                    }
                )
    return rows


def _cell(value) -> str:
    kind = type(value)
    if kind is float:  # the common case first: a map has thousands of rows
        return repr(value) if math.isfinite(value) else ""
    if value is None:
        return ""
    if kind is bool:
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(float(value))
    if isinstance(value, numbers.Integral):
        return str(int(value))
    return _text(_neutral(str(value)))


#: What a spreadsheet takes for the start of a formula (OWASP's CSV injection rule).
FORMULA_STARTS = ("=", "+", "-", "@", "\t", "\r")


def _neutral(text: str) -> str:
    """A text cell that a spreadsheet would run as a formula (a block named '=HYPERLINK(...)'),
    prefixed with a quote so that it is shown as text; a number ('-0.5') stays as it is."""
    if not text.startswith(FORMULA_STARTS):
        return text
    try:
        float(text)
    except ValueError:
        return "'" + text
    return text


def _text(text: str) -> str:
    """A text field, quoted as the csv module would where it holds a comma, quote or newline."""
    if any(c in text for c in ',"\r\n'):
        return '"' + text.replace('"', '""') + '"'
    return text


def csv_text(rows: list[dict], columns) -> str:
    """The rows as CSV under a header of ``columns`` (a missing key: an empty field)."""
    lines = [",".join(map(_text, columns))]
    lines += [",".join([_cell(row.get(c)) for c in columns]) for row in rows]
    return "\n".join(lines) + "\n"


#: A response history's columns (``rockassess simulate RECORD --history``).
SCENE_HISTORY_COLUMNS = (
    "component",
    "block",
    "t_s",
    "theta_rad",
    "theta_over_theta_c",
    "omega_rad_s",
    "ground_acc_g",
    "event",
)
HISTORY_COLUMNS = (
    "component",
    "t_s",
    "theta_rad",
    "theta_over_theta_c",
    "omega_rad_s",
    "ground_acc_g",
    "event",
)


def history_rows(name: str, history) -> list[dict]:
    """A history's samples as rows, each event named on the sample nearest its time (the solver's
    uplift and overturning times are samples of the history; impacts are its zero crossings)."""
    import numpy as np

    t = np.asarray(history.t_s, float)
    events: dict[int, list[str]] = {}
    for e in history.events:
        events.setdefault(int(np.argmin(np.abs(t - e.t_s))), []).append(e.kind)
    columns = (history.theta_rad, history.theta_ratio, history.omega_rad_s, history.ground_g)
    return [
        {
            "component": name,
            "t_s": float(ti),
            "theta_rad": float(th),
            "theta_over_theta_c": float(ratio),
            "omega_rad_s": float(om),
            "ground_acc_g": float(acc),
            "event": ";".join(events.get(i, [])),
        }
        for i, (ti, th, ratio, om, acc) in enumerate(zip(t, *columns, strict=True))
    ]


def parquet_available() -> bool:
    try:
        import pyarrow.parquet  # noqa: F401
    except ImportError:
        return False
    return True


def require_parquet() -> None:
    """Refuse ``--parquet`` up front, in one line, where pyarrow is not installed."""
    if not parquet_available():
        raise RockassessError(
            "--parquet needs pyarrow (python3 -m pip install pyarrow), or leave --parquet out for CSV alone"
        )


def write(folder: Path, name: str, rows: list[dict], columns, parquet: bool = False) -> list[str]:
    """NAME.csv (and NAME.parquet) in ``folder``; the file names written."""
    (folder / f"{name}.csv").write_text(csv_text(rows, columns))
    if not parquet:
        return [f"{name}.csv"]
    import pyarrow as pa
    import pyarrow.parquet as pq

    table = pa.table({c: pa.array(_column([row.get(c) for row in rows])) for c in columns})
    pq.write_table(table, folder / f"{name}.parquet")
    return [f"{name}.csv", f"{name}.parquet"]


def _column(values: list) -> list:
    """One type per Parquet column: numbers stay numbers (NaN as null); a column that mixes
    kinds (``mode``: 'none' or a count of impacts) is text, as in the CSV."""
    values = [None if isinstance(v, float) and not math.isfinite(v) else v for v in values]
    kinds = {type(v) for v in values if v is not None}
    if kinds <= {bool} or kinds <= {int} or kinds <= {str}:
        return values
    if kinds <= {int, float}:
        return [None if v is None else float(v) for v in values]
    return [None if v is None else _cell(v) for v in values]


__all__ = [
    "HISTORY_COLUMNS",
    "SCENE_HISTORY_COLUMNS",
    "history_rows",
    "BLOCK_COLUMNS",
    "CAMPAIGN_COLUMNS",
    "FRAGILITY_COLUMNS",
    "MAP_COLUMNS",
    "block_rows",
    "campaign_rows",
    "csv_text",
    "fragility_columns",
    "fragility_rows",
    "map_rows",
    "require_parquet",
    "write",
]
