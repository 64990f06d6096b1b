"""Commands on records: inspect, fit."""

from __future__ import annotations

from typing import Annotated

import typer

from .. import cache as caches
from .app import app, show
from .common import (
    AllowCoarseDt,
    AllowOffset,
    AllowPartial,
    AsJson,
    Component,
    Dt,
    Inventory,
    NoCache,
    Process,
    ReadOptions,
    Sensitivity,
    Units,
    Vertical,
    announce_compiling,
    check_png,
    emit_json,
    progress_line,
    render_table,
    user_errors,
)


@app.command()
def inspect(
    records: list[str] = typer.Argument(..., help="Record file(s)."),
    component: Component = None,
    units: Units = None,
    inventory: Inventory = None,
    sensitivity: Sensitivity = None,
    dt: Dt = None,
    vertical: Vertical = False,
    process: Process = None,
    allow_partial: AllowPartial = False,
    plot: str | None = typer.Option(
        None,
        "--plot",
        help="Write acceleration, velocity and displacement traces, the 5 %-damped "
        "response spectrum and the Fourier amplitude spectrum as a PNG.",
    ),
    as_json: AsJson = False,
):
    """Format, components, sampling, peak values, Arias intensity and unit provenance of records;
    with --json also Sa (5 % damped) at the periods of rockassess.io.response.SPECTRUM_PERIODS_S."""
    from ..io.processing import intensity_measures
    from ..io.response import spectrum_entry

    with user_errors():
        check_png(plot)
        recs = ReadOptions(
            component=component,
            units=units,
            inventory=inventory,
            sensitivity=sensitivity,
            dt=dt,
            vertical=vertical,
            process=process,
            allow_partial=allow_partial,
        ).read(records, assessing=False)  # inspect shows a file as it is
        rows = [{**rec.describe(), **intensity_measures(rec)} for rec in recs]
        if plot is not None:
            from ..io.traces import record_traces
            from ..report.plots import plot_record

            plot_record(record_traces(recs), plot)
    if as_json:
        for row, rec in zip(rows, recs, strict=True):
            row["response_spectrum"] = spectrum_entry(rec)
        emit_json({"records": rows, "plot": plot})
        return
    render_table(
        ", ".join(dict.fromkeys(row["source"] for row in rows)),
        (
            "format",
            "component",
            "npts",
            "dt (s)",
            "duration (s)",
            "PGA (g)",
            "PGV (cm/s)",
            "PGD (cm)",
            "Arias (m/s)",
            "D5-95 (s)",
        ),
        [
            (
                row["format"],
                f"{row['station']}.{row['component']}",
                str(row["npts"]),
                f"{row['dt_s']:g}",
                f"{row['duration_s']:.2f}",
                f"{row['pga_g']:.4f}",
                f"{row['pgv_cm_s']:.2f}",
                f"{row['pgd_cm']:.2f}",
                f"{row['arias_m_s']:.3f}",
                f"{row['d5_95_s']:.2f}",
            )
            for row in rows
        ],
    )
    for row in rows:
        show.print(
            f"{row['station']}.{row['component']}: " + "; ".join(row["provenance"]),
            markup=False,
            highlight=False,
        )
        if row.get("pgd_note"):
            show.print(
                f"{row['station']}.{row['component']}: {row['pgd_note']}", markup=False, highlight=False
            )
    if plot:
        show.print(f"plot written to {plot}")


@app.command()
def fit(
    records: list[str] = typer.Argument(..., help="Record file(s)."),
    pulse: list[str] | None = typer.Option(None, "--pulse", help="Pulse type(s) to fit (default: all)."),
    component: Component = None,
    units: Units = None,
    inventory: Inventory = None,
    sensitivity: Sensitivity = None,
    dt: Dt = None,
    process: Process = None,
    allow_partial: AllowPartial = False,
    allow_offset: AllowOffset = False,
    allow_coarse_dt: AllowCoarseDt = False,
    no_cache: NoCache = False,
    plot: str | None = typer.Option(None, "--plot", help="Overlay record and fitted pulses (PNG)."),
    rocking_grid: Annotated[
        int,
        typer.Option(
            "--rocking-grid",
            min=0,
            max=100,
            help="Cells per axis of the default map (h/b 2-12, 1/p 0.1-1 s) whose exact verdicts "
            "the rocking equivalent matches: evaluate's default map, so that both name the same "
            "pulse (0: off).",
        ),
    ] = 60,  # maps.DEFAULT_SIZE, evaluate's --grid-size default
    as_json: AsJson = False,
):
    """Fit the idealised pulses to each horizontal component. Listed best first: the rocking-
    equivalent types (verdict agreement within 5 points of the best) first, then by how well the
    acceleration correlates with the record. Then the two named equivalents: kinematic (the
    waveform fit) and rocking (the pulse whose exact map best matches the record's)."""
    from ..assess.fits import fit_components
    from ..model.codec import as_model
    from ..report import text
    from ..report.command_model import ComponentFit
    from ..report.writers import plain

    with user_errors(), caches.bypass(no_cache):
        check_png(plot)
        recs = ReadOptions(
            component=component,
            units=units,
            inventory=inventory,
            sensitivity=sensitivity,
            dt=dt,
            process=process,
            allow_partial=allow_partial,
            allow_offset=allow_offset,
            allow_coarse_dt=allow_coarse_dt,
        ).read(records)
        announce_compiling("exact")
        with progress_line("fitting") as say:
            results = fit_components(recs, pulse or None, rocking_grid, say)
        if plot is not None:
            from ..equivalent.traces import fit_traces
            from ..report.plots import plot_fits

            drawn = [fit_traces(r, res["equivalents"]) for r, res in zip(recs, results, strict=True)]
            plot_fits(drawn, plot)  # every component fitted, the pulse named best first
    payload = [{k: v for k, v in res.items() if k != "cached"} for res in results]
    if as_json:
        emit_json(payload[0] if len(payload) == 1 else {"components": payload})
        return
    for res, data in zip(results, payload, strict=True):
        fitted = as_model(ComponentFit, plain(data))
        render_table(*text.fit_table(fitted))
        for line in text.fit_lines(fitted, cached=res.cached):
            show.print(line, markup=False, highlight=False)
    if plot:
        show.print(f"plot written to {plot}")
