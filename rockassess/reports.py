"""Report files of evaluate: report.json, report.md, junit.xml and the plots, written atomically.

Everything is written into a temporary folder beside the output folder and moved into place
only when all of it succeeded, so a failure leaves nothing half-written.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import tempfile
from importlib import resources
from pathlib import Path
from xml.sax.saxutils import escape, quoteattr

import numpy as np

from .errors import RockassessError


def schema() -> dict:
    """The JSON Schema of report.json (shipped with the package)."""
    return json.loads(resources.files("rockassess").joinpath("schemas/report.schema.json").read_text())


def _plain(obj):
    if isinstance(obj, dict):
        return {k: _plain(v) for k, v in obj.items() if not k.startswith("_")}
    if isinstance(obj, (list, tuple)):
        return [_plain(v) for v in obj]
    if isinstance(obj, np.generic):
        return _plain(obj.item())
    if isinstance(obj, np.ndarray):
        return _plain(obj.tolist())
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def report_json(report: dict) -> dict:
    """The report as plain JSON data (no artefacts, no NaN)."""
    return _plain(report)


def _fmt(x, spec=".3g"):
    return "-" if x is None else format(x, spec)


def markdown(report: dict, plots: dict) -> str:
    """report.md: headline, per component the fit, the map agreement, the blocks, and the plots."""
    s = report["summary"]
    lines = ["# rockassess report", "",
             f"Records: {', '.join(report['inputs']['records'])}  ",
             f"Governing component: **{report['governing']['component']}** ({report['governing']['reason']})  ",
             f"Any overturn: **{s['any_overturned']}**; highest surrogate probability: "
             f"{_fmt(s['max_surrogate_probability'])}", ""]
    fo = report.get("fail_on")
    if fo:
        lines += [f"Fail-on `{fo['condition']}`: **{'met' if fo['met'] else 'not met'}**", ""]
    for c in report["components"]:
        lines += [f"## {c['name']}", "", f"PGA {c['record']['pga_g']:.3f} g, {c['record']['npts']} samples "
                  f"at {c['record']['dt_s']:g} s; units: {c['record']['provenance'][0]}", ""]
        if c["fit"]:
            p = c["fit"]["pulse"]
            lines += [f"Equivalent pulse: **{p['pulse']}** {p['amplitude_g']:.3f} g, {p['frequency_hz']:.3f} Hz "
                      f"(from {p['t0_s']:.2f} s, polarity {p['polarity']:+d}, method {p['method']}); "
                      f"{c['fit']['trust']}", ""]
        if c["map"]:
            m = c["map"]
            lines += [f"Risk map {len(m['h_over_b'])} x {len(m['inv_p_s'])} (h/b {m['h_over_b'][0]:g}-"
                      f"{m['h_over_b'][-1]:g}, 1/p {m['inv_p_s'][0]:g}-{m['inv_p_s'][-1]:g} s): "
                      f"exact overturned {_fmt(m.get('overturned_fraction'), '.1%')}, agreement with the "
                      f"surrogate {_fmt(m['agreement'], '.1%')}, safe islands {m.get('safe_islands', '-')}", ""]
        if c["blocks"]:
            lines += ["| block | h/b | 1/p (s) | r | overturned | mode | theta_max/theta_c | margin | P(surrogate) |",
                      "|---|---|---|---|---|---|---|---|---|"]
            for b in c["blocks"]:
                prob = _fmt(b.get("surrogate_probability")) + ("" if b.get("surrogate_in_domain", True) else " *")
                lines.append(f"| {b['name']} | {1 / b['alpha_c_g']:.2f} | {1 / b['p_rad_s']:.3f} | {b['r']:.3f} | "
                             f"{b.get('overturned', '-')} | {b.get('mode', '-')} | {_fmt(b.get('theta_max_ratio'))} | "
                             f"{_fmt(b.get('margin'))} | {prob} |")
            if any(not b.get("surrogate_in_domain", True) for b in c["blocks"]):
                lines.append("\n\\* outside the surrogate's input ranges: not trustworthy")
            lines.append("")
        for name in plots.get(c["name"], []):
            lines += [f"![{name}]({name})", ""]
    sk = report["skipped"]
    lines += ["## Work skipped", "", f"- blocks answered without integration (PGA below uplift): {sk['no_uplift_blocks']}",
              f"- blocks integrated: {sk['integrated_blocks']}, of which {sk['stopped_at_overturn']} stopped at "
              f"overturning and {sk['stopped_at_rest']} at a final rest before the record ended",
              f"- fits read from the cache: {sk['cached_fits']}",
              f"- exact maps read from the cache: {sk['cached_maps']}",
              f"- outputs not requested: {', '.join(sk['not_computed']) or 'none'}", ""]
    return "\n".join(lines)


def junit(report: dict) -> str:
    """junit.xml: a test case per block (or map) and component; an overturn is a failure."""
    cases, failures = [], 0
    for c in report["components"]:
        items = c["blocks"] or ([{"name": "risk map", "overturned": bool(np.any(c["map"]["exact_overturned"]))}]
                                if c["map"] and c["map"]["exact_overturned"] is not None else [])
        for b in items:
            name = quoteattr(f"{c['name']}: {b['name']}")
            if b.get("overturned"):
                failures += 1
                msg = quoteattr(f"overturns (mode {b.get('mode', '-')}, margin {_fmt(b.get('margin'))})")
                cases.append(f'  <testcase classname="rockassess.{escape(c["name"])}" name={name}>'
                             f'<failure message={msg}/></testcase>')
            else:
                cases.append(f'  <testcase classname="rockassess.{escape(c["name"])}" name={name}/>')
    head = (f'<?xml version="1.0" encoding="utf-8"?>\n<testsuite name="rockassess" tests="{len(cases)}" '
            f'failures="{failures}" errors="0">')
    return "\n".join([head, *cases, "</testsuite>"]) + "\n"


def _plots(report: dict, folder: Path) -> dict:
    from .fitting import fitted_pulse
    from .plots import plot_fit, plot_maps, plot_rocking_spectra

    made = {}
    for c, art in zip(report["components"], report["_artefacts"]):
        names = []
        safe = "".join(ch if ch.isalnum() or ch in "-_." else "_" for ch in c["name"])
        if c["map"]:
            name = f"map_{safe}.png"
            plot_maps(c["map"], str(folder / name), title=c["name"])
            names.append(name)
        if c["fit"] and art.get("fit") is not None:
            name = f"fit_{safe}.png"
            plot_fit(art["record"], art["fit"].fits[:1], str(folder / name), fitted_pulse)
            names.append(name)
        if c["spectra"]:
            name = f"spectra_{safe}.png"
            plot_rocking_spectra(c["spectra"], str(folder / name), title=c["name"])
            names.append(name)
        made[c["name"]] = names
    return made


def write(report: dict, out_dir, plots: bool = True) -> list[Path]:
    """Write the whole report folder; returns the paths written. Appends to GITHUB_STEP_SUMMARY."""
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise RockassessError(f"{out}: exists and is not a folder; give --out a folder name")
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=out.parent))
    except OSError as exc:
        raise RockassessError(f"{out}: cannot write the report there ({exc.strerror})") from None
    try:
        made = _plots(report, tmp) if plots else {}
        data = report_json(report)
        (tmp / "report.json").write_text(json.dumps(data, indent=1) + "\n")
        md = markdown(data, made)
        (tmp / "report.md").write_text(md)
        (tmp / "junit.xml").write_text(junit(data))
        out.mkdir(exist_ok=True)
        written = []
        for f in sorted(tmp.iterdir()):
            os.replace(f, out / f.name)
            written.append(out / f.name)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    summary_file = os.environ.get("GITHUB_STEP_SUMMARY")
    if summary_file:
        with open(summary_file, "a", encoding="utf-8") as fh:
            fh.write(md + "\n")
    return written


__all__ = ["junit", "markdown", "report_json", "schema", "write"]
