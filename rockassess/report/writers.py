"""Report files of evaluate: report.json, report.md, report.html, junit.xml and the plots.

They are written through ``folders.write_folder``, which updates the report folder in place:
the new artefacts replace the old report's, files that are not ours stay untouched.
"""

from __future__ import annotations

import functools
import importlib
import operator
import os
import re
from pathlib import Path
from xml.sax.saxutils import escape, quoteattr

import numpy as np

from ..constants import SCHEMA_VERSION
from ..errors import RockassessError
from ..jsondata import dumps, plain
from ..model.codec import encode, typed
from ..model.fields import given
from ..model.report import BlockVerdict, Component, Report
from . import folders
from .folders import write_folder
from .terminal import md
from .text import _fmt, caption, sections, shown_path

#: The JSON Schemas, each generated from its model: name -> (title, module (relative to this package),
#: its model classes (one of them), what it describes).
SCHEMAS = {
    "report": (
        "rockassess evaluate report",
        "..model.report",
        ("Report",),
        "report.json of evaluate (and evaluate --json)",
    ),
    "campaign": (
        "rockassess campaign (campaign.json, --json)",
        "fragility_model",
        ("Campaign",),
        "campaign.json of campaign (and campaign --json)",
    ),
    "fit": ("rockassess fit --json", "command_model", ("Fit", "Fits"), "fit --json"),
    "inspect": ("rockassess inspect --json", "command_model", ("Inspection",), "inspect --json"),
    "floor": ("rockassess floor --json", "command_model", ("FloorMotions",), "floor --json"),
    "risk": (
        "rockassess risk (risk.json, --json)",
        "risk_model",
        ("Risk",),
        "risk.json of risk (and risk --json)",
    ),
    "simulate": (
        "rockassess simulate --json",
        "command_model",
        ("Simulation", "Simulations"),
        "simulate --json",
    ),
    "spectrum": ("rockassess spectrum --json", "command_model", ("Spectrum",), "spectrum --json"),
    "predict": ("rockassess predict --json", "command_model", ("Prediction",), "predict --json"),
    "plugins": ("rockassess plugins --json", "command_model", ("Plugins",), "plugins --json"),
    "train": ("rockassess train --json", "command_model", ("Models",), "train --json"),
    "fragility": (
        "rockassess fragility (fragility.json, --json)",
        "fragility_model",
        ("Fragility",),
        "fragility.json of fragility (and fragility --json)",
    ),
}

#: Where the generated schemas' $id lie (each named with its schema_version: report-1.json).
SCHEMA_BASE = "https://rockassess.invalid/schemas"


def schema(name: str = "report") -> dict:
    """A command's JSON Schema (see SCHEMAS), generated from its model; report.json's by default."""
    from ..model.codec import json_schema

    if name not in SCHEMAS:
        raise RockassessError(f"no schema named {name!r}; schemas: {', '.join(SCHEMAS)}")
    title, module, classes, _ = SCHEMAS[name]
    models = [
        getattr(importlib.import_module(module if module.startswith(".") else f".{module}", __package__), c)
        for c in classes
    ]
    model = functools.reduce(operator.or_, models)
    return json_schema(model, title=title, schema_id=f"{SCHEMA_BASE}/{name}-{SCHEMA_VERSION}.json")


def report_json(report) -> dict:
    """The report as plain JSON data (no artefacts, no NaN): an evaluate result's typed report
    encoded, or report data as given."""
    own = getattr(report, "report", None)
    return plain(encode(own) if isinstance(own, Report) else report)


def markdown(report: Report | dict, plots: dict) -> str:
    """report.md: the verdict, per component the fit, the map, the blocks and the plots (each
    with its caption), the work skipped, and last how to read it."""
    lines = ["# rockassess report", ""]
    for title, body in sections(typed(report)):
        lines += [f"## {md(title)}", "", *body, ""]
        for name in plots.get(title, []):
            lines += [f"![{name}]({name})", "", f"_Figure: {md(caption(name))}_", ""]
    return "\n".join(lines)


_XML_INVALID = re.compile("[^\u0009\u000a\u000d\u0020-\ud7ff\ue000-\ufffd\U00010000-\U0010ffff]")


def xml_safe(text) -> str:
    """Text with the characters XML 1.0 cannot hold (control characters, lone surrogates)
    removed, so that junit.xml stays well-formed whatever a record's header holds."""
    return _XML_INVALID.sub("", str(text))


def xml_attr(text) -> str:
    """An XML attribute value (quoted) of any text."""
    return quoteattr(xml_safe(text))


def _verdict(c: Component, b: BlockVerdict | None) -> dict:
    """A junit case's verdicts, for its properties and system-out."""
    if b is not None:
        keys = ("overturned", "mode", "margin", "borderline", "surrogate_probability", "theta_max_ratio")
        return {k: getattr(b, k) for k in keys if given(getattr(b, k))}
    m, out = c.map, dict[str, float | None]()
    if m is None:
        return out
    if given(m.overturned_fraction):
        out["exact_overturned_share"] = m.overturned_fraction
    if m.surrogate_probability is not None:
        out["surrogate_overturned_share"] = float(np.mean(np.asarray(m.surrogate_probability) > 0.5))
    if m.errors and m.errors.spot_check:
        out["fast_error_estimate"] = m.errors.spot_check.error.estimate
    return out


def junit(report: Report | dict) -> str:
    """junit.xml: a test case per scene block and map, per component, its verdicts in its
    properties and system-out. A case fails exactly when it is what tripped --fail-on: without
    --fail-on, or when it is not met, no case fails (the exit code and junit agree)."""
    report = typed(report)
    condition = report.fail_on.condition if report.fail_on and report.fail_on.met else None
    cases, failures = [], 0
    for c in report.components:
        items = [*(c.blocks or []), *([None] if c.map else [])]  # the blocks, and the map (None)
        for k, b in enumerate(items):
            label = f"{c.name}: {b.name if b is not None else 'risk map'}"
            verdict = _verdict(c, b)
            shown = {k: _fmt(v) if isinstance(v, float) else v for k, v in verdict.items()}
            props = "".join(f"<property name={xml_attr(k)} value={xml_attr(v)}/>" for k, v in shown.items())
            said = "; ".join(f"{k} = {v}" for k, v in shown.items())
            case = b if b is not None else c.map
            tripped = case.fail_on_tripped if case is not None else None  # the verdict the report records
            why = tripped if condition and given(tripped) else None
            failure = ""
            if why:
                failures += 1
                failure = f"<failure message={xml_attr(f'--fail-on {condition}: {why}')}/>"
            cls = xml_attr("rockassess." + c.name)
            cases.append(
                f"  <testcase classname={cls} name={xml_attr(label)}>"
                f"<properties>{props}</properties>{failure}"
                f"<system-out>{escape(xml_safe(said))}</system-out></testcase>"
            )
    return junit_document("rockassess", cases, failures, 0)


def junit_document(suite: str, cases: list[str], failures: int, errors: int) -> str:
    """A junit.xml test suite around its <testcase> lines (evaluate and campaign)."""
    head = (
        f'<?xml version="1.0" encoding="utf-8"?>\n<testsuite name={xml_attr(suite)} tests="{len(cases)}" '
        f'failures="{failures}" errors="{errors}">'
    )
    return "\n".join([head, *cases, "</testsuite>"]) + "\n"


def governing_histories(c: Component, histories: list, most: int = 3) -> list:
    """The histories the report draws: the scene blocks that overturn, then the borderline ones,
    then the highest theta_max/theta_c, at most ``most``."""
    rows = {b.name: b for b in c.blocks or []}

    def rank(item):
        b = rows.get(item[0])
        if b is None:
            return (0, 0, 0.0)
        ratio = b.theta_max_ratio if given(b.theta_max_ratio) and b.theta_max_ratio is not None else 0.0
        return (bool(b.overturned), bool(b.borderline), ratio)

    return sorted(histories, key=rank, reverse=True)[:most]


def _history_rows(model: Report, artefacts: list) -> list[dict]:
    from . import tables

    return [
        {**row, "block": name}
        for c, art in zip(model.components, artefacts, strict=True)
        for name, h in getattr(art, "histories", None) or []
        for row in tables.history_rows(c.name, h)
    ]


def component_plots(c: Component, art, folder: Path) -> list[str]:
    """One component's figures (its map, its fit, its rocking spectra, its floor, its histories)
    written into ``folder``: their file names. The fit figure draws the record and the pulses,
    which ride in the artefacts (``art``, None where there are none)."""
    from .plots import plot_fit, plot_maps, plot_rocking_spectra

    names = []
    safe = "".join(ch if ch.isalnum() or ch in "-_." else "_" for ch in c.name)
    if c.map:
        marks = [
            (b.name, b.h_m / b.b_m, 1.0 / b.p_rad_s, b.overturned if given(b.overturned) else None)
            for b in c.blocks or []
        ]
        plot_maps(c.map, str(folder / f"map_{safe}.png"), title=c.name, blocks=marks)
        names.append(f"map_{safe}.png")
    traces = getattr(art, "fit_traces", None)  # the arrays drawn, computed by the assessment
    if c.fit and traces is not None:
        plot_fit(traces, str(folder / f"fit_{safe}.png"))
        names.append(f"fit_{safe}.png")
    if c.spectra:
        plot_rocking_spectra(c.spectra, str(folder / f"spectra_{safe}.png"), title=c.name)
        names.append(f"spectra_{safe}.png")
    floor = getattr(art, "floor", None)
    if floor is not None and c.floor and c.floor.height_ratio > 0 and c.floor.spectrum:
        from .plots import plot_floor_motions

        sp = c.floor.spectrum
        spectra = [(sp.periods_s, sp.floor_sa_g, sp.ground_sa_g)]
        plot_floor_motions([floor], spectra, str(folder / f"floor_{safe}.png"))
        names.append(f"floor_{safe}.png")
    histories = getattr(art, "histories", None) or []
    if histories:
        from .plots import plot_histories

        plot_histories(governing_histories(c, histories), str(folder / f"history_{safe}.png"))
        names.append(f"history_{safe}.png")
    return names


def _plots(model: Report, artefacts: list | None, folder: Path) -> dict:
    """The figures of each component and of the orientation scan: file names by section title."""
    made = {
        c.name: component_plots(c, art, folder)
        for c, art in zip(model.components, artefacts or [None] * len(model.components), strict=True)
    }
    if model.orientation:
        from .plots import plot_orientation

        plot_orientation(model.orientation, str(folder / "orientation.png"))
        made["Orientation"] = ["orientation.png"]
    return made


def write(report: dict, out_dir, plots: bool = True, parquet: bool = False) -> list[Path]:
    """Write the whole report folder; returns the paths written. Appends to GITHUB_STEP_SUMMARY.
    Beside report.json: map.csv and blocks.csv (``tables``; also Parquet with ``parquet``)."""
    from . import tables
    from .html import page

    model = typed(report)  # every writer below reads the typed model (evaluate's own: not decoded)

    artefacts = getattr(report, "artefacts", None)

    def fill(tmp: Path) -> None:
        made = _plots(model, artefacts, tmp) if plots else {}
        (tmp / "report.json").write_text(dumps(encode(model), indent=1) + "\n")
        (tmp / "report.md").write_text(markdown(model, made))
        (tmp / "report.html").write_text(page(model, tmp, made))
        (tmp / "junit.xml").write_text(junit(model))
        if any(c.map for c in model.components):
            tables.write(tmp, "map", tables.map_rows(model), tables.MAP_COLUMNS, parquet)
        if any(c.blocks for c in model.components):
            tables.write(tmp, "blocks", tables.block_rows(model), tables.BLOCK_COLUMNS, parquet)
        histories = _history_rows(model, artefacts) if artefacts else []
        if histories:
            tables.write(tmp, "histories", histories, tables.SCENE_HISTORY_COLUMNS, parquet)

    written = write_folder(out_dir, fill)
    summary_file = os.environ.get("GITHUB_STEP_SUMMARY")
    if summary_file:  # the step summary cannot resolve the report folder's images: none, and a note
        note = (
            f"\n_Plots are in the report folder ({shown_path(str(out_dir))}), not in this summary._\n"
            if any(p.suffix == ".png" for p in written)
            else ""
        )
        try:
            with open(summary_file, "a", encoding="utf-8") as fh:
                fh.write(markdown(model, {}) + note + "\n")
        except OSError as exc:  # the report stands; CI's summary is extra: a warning, not a failure
            import warnings

            warnings.warn(
                f"cannot append to GITHUB_STEP_SUMMARY {summary_file} ({exc.strerror}); the report "
                f"is in {shown_path(str(out_dir))}",
                UserWarning,
                stacklevel=2,
            )
    return written


def error_junit(message: str) -> str:
    """junit.xml for a run stopped by bad input: one error case with the one-line message."""
    case = f'  <testcase classname="rockassess" name="input"><error message={xml_attr(message)}/></testcase>'
    return junit_document("rockassess", [case], 0, 1)


def write_error(out_dir, message: str) -> None:
    """After bad input, an existing report folder holds only junit.xml with the error; nothing
    is created where there was no folder (``folders.write_error``)."""
    folders.write_error(out_dir, message, error_junit(message))


__all__ = [
    "SCHEMAS",
    "error_junit",
    "junit",
    "junit_document",
    "markdown",
    "plain",
    "report_json",
    "schema",
    "write",
    "write_error",
    "write_folder",
]
