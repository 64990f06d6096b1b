"""evaluate and campaign: reports for people and CI."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import numpy as np
import typer

from .. import cache as caches
from ..assess import gates
from ..errors import RockassessError
from ..report import folders, tables
from .app import app, err, show
from .common import (
    AllowCoarseDt,
    AllowOffset,
    AllowOffsetUnprocessed,
    AllowPartial,
    AsJson,
    BuildingSpec,
    Component,
    Dt,
    FloorNumber,
    HeightRatio,
    Inventory,
    NoCache,
    Parquet,
    Process,
    ReadOptions,
    Sensitivity,
    SolverName,
    SolverOptions,
    Units,
    announce_compiling,
    emit_json,
    parse_building,
    parse_options,
    parse_range,
    progress_line,
    render_table,
    user_errors,
    write_partial,
)


def _figures_epilog() -> str:
    from ..model.glossary import SHORT

    return "Figures: " + " | ".join(SHORT[k] for k in ("overturned_fraction", "agreement", "margin", "mode"))


@app.command(epilog=_figures_epilog())
def evaluate(
    records: list[str] | None = typer.Argument(None, help="Record file(s); or those the scene names."),
    scene: str | None = typer.Option(None, "--scene", help="TOML scene: named blocks and outputs."),
    out: str = typer.Option("rockassess-report", "--out", help="Report folder (json, md, junit, png)."),
    fast: bool = typer.Option(
        False,
        "--fast",
        help="The map from the record surrogate (no exact map, no "
        "fitted pulse, no spectra), its least sure cells settled exactly (--refine), "
        "with an exact spot check of 100 of its cells.",
    ),
    surrogate: str = typer.Option("rocknet", "--surrogate", help="Pulse surrogate plugin name."),
    record_surrogate: str = typer.Option(
        "recordnet", "--record-surrogate", help="Record surrogate plugin that answers --fast."
    ),
    refine: Annotated[
        int | None,
        typer.Option(
            "--refine",
            min=0,
            help="--fast: cells settled by exact simulation where the surrogate is least "
            "sure and along its mistakes (default: 1/9 of the map, up to 1/3 while its mistakes run on; "
            "0: the surrogate alone).",
        ),
    ] = None,
    solver: SolverName = "exact",
    solver_option: SolverOptions = None,
    fail_on: str | None = typer.Option(
        None,
        "--fail-on",
        help="Exit 1 when met: " + gates.EVALUATE_HELP + ".",
    ),
    r: float | None = typer.Option(
        None, "--r", help="One restitution for every block (default: Housner per block)."
    ),
    borderline: float | None = typer.Option(
        None,
        "--borderline",
        help="A scene block's verdict that flips within this share of the record's amplitude of 1x "
        "is borderline (default 0.05; from the margin scan).",
    ),
    building: BuildingSpec = None,
    floor: FloorNumber = None,
    height_ratio: HeightRatio = None,
    margin_scan: str = typer.Option(
        "auto",
        "--margin-scan",
        help="The margin scan: fine (0.5 % steps from the uplift), adaptive (inventories, about a "
        "quarter of the simulations) or auto (fine up to 200 distinct blocks).",
    ),
    grid_size: Annotated[
        int, typer.Option("--grid-size", min=2, max=400, help="Map cells per axis (2-400).")
    ] = 60,
    h_over_b: str | None = typer.Option(
        None, "--h-over-b", help="Map slenderness axis: START:STOP:STEP or a list."
    ),
    inv_p: str | None = typer.Option(
        None, "--inv-p", help="Map size axis 1/p (s): START:STOP:STEP or a list."
    ),
    no_plots: bool = typer.Option(False, "--no-plots", help="Write no PNG files."),
    samples: Annotated[
        int | None,
        typer.Option(
            "--samples",
            min=1,
            max=100_000,
            help="Draws per scene block with uncertain r, size or friction (default: rounds of 200 "
            "until the 95 % interval decides, at most 3200).",
        ),
    ] = None,
    histories: bool = typer.Option(
        False,
        "--histories",
        help="With a scene: each block's response history in histories.csv (and .parquet with "
        "--parquet), the governing blocks' drawn in the report.",
    ),
    friction: float | None = typer.Option(
        None,
        "--friction",
        help="Friction coefficient mu of the base: "
        "flag the map cells where sliding may govern (scene blocks take "
        "'friction').",
    ),
    orientations: Annotated[
        int,
        typer.Option(
            "--orientations",
            min=0,
            max=36,
            help="Exact maps at N azimuths "
            "over 0-180 deg from a pair of horizontals: the envelope, the "
            "share of angles and the governing one (default 0: off).",
        ),
    ] = 0,
    vertical: bool = typer.Option(
        False,
        "--vertical",
        help="Carry each station's vertical component in the exact map, scene "
        "verdicts and orientation scan (Eq. 2, gravity times 1 + a_v); the map without it is reported too.",
    ),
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
    parquet: Parquet = False,
    as_json: AsJson = False,
):
    """Risk maps, scene verdicts and margins for each horizontal component; reports for people and CI."""
    from ..assess import pipeline as assess
    from ..assess.scenes import load_scene
    from ..dynamics import maps
    from ..io.records import Motion
    from ..report import drawing
    from ..report import writers as reports

    with user_errors(junit_in=out), caches.bypass(no_cache):
        gates.evaluate_condition(fail_on, scene is not None)  # a bad condition fails before any work
        if parquet:
            tables.require_parquet()
        folders.target(out)  # a file or a dangling link there is refused before any work
        scn = load_scene(scene) if scene else None
        paths = list(records or []) or (scn.records if scn else [])
        if not paths:
            raise RockassessError("give a record file (or a scene with records = [...])")
        hb = parse_range(h_over_b) if h_over_b else np.linspace(*maps.DEFAULT_H_OVER_B, grid_size)
        ip = parse_range(inv_p) if inv_p else np.linspace(*maps.DEFAULT_INV_P_S, grid_size)
        hb, ip = maps.grid_axes(hb, ip)  # the grid's bounds are checked before any file is read
        reading = ReadOptions(
            component=component,
            units=units,
            inventory=inventory,
            sensitivity=sensitivity,
            dt=dt,
            process=process,
            allow_partial=allow_partial,
            allow_offset=allow_offset,
            allow_coarse_dt=allow_coarse_dt,
        )
        recs = reading.read_motions(paths)
        request = assess.make_request(
            scene=scn,
            motions=[m for m in recs if isinstance(m, Motion)],
            fast=fast,
            solver=solver,
            surrogate=surrogate,
            record_surrogate=record_surrogate,
            refine_cells=refine,
            r=r,
            h_over_b=hb,
            inv_p_s=ip,
            fail_on=fail_on,
            orientations=orientations,
            friction=friction,
            vertical=vertical,
            solver_options=parse_options(solver_option),
            borderline=borderline,
            margin_scan=margin_scan,
            building=parse_building(building),
            floor=floor,
            height_ratio=height_ratio,
            histories=histories,
            samples=samples,
        )
        drawer = drawing.Drawer() if not no_plots and drawing.wanted() else None
        try:
            announce_compiling(solver, "exact")
            with progress_line("evaluating") as say:
                report = assess.evaluate(
                    recs, request, progress=say, on_component=drawer.submit if drawer else None
                )
                say("writing the report")
                if drawer:
                    drawer.wait()  # the figures it drew are in the figure cache
                written = reports.write(report, out, plots=not no_plots, parquet=parquet)
        finally:
            if drawer:
                drawer.close()
    if as_json:
        emit_json(reports.report_json(report), versioned=False)
    else:
        _print_summary(report.report, written)
    if report.report.fail_on and report.report.fail_on.met:
        raise typer.Exit(code=1)


def _print_blocks(c) -> None:
    """A scene's blocks in a table: name, size, verdict, the band it holds in, borderline,
    P(overturn) under uncertainty (where the scene gives it) and the surrogate's P."""
    from ..model.fields import given

    if not c.blocks:
        return

    def band(b) -> str:
        if not given(b.verdict_band):
            return "-"
        low, high = b.verdict_band
        return f"{'0' if low is None else f'{low:.3g}'}-{'20' if high is None else f'{high:.3g}'} x"

    render_table(
        f"{c.name}: scene blocks",
        ("block", "size (m)", "verdict", "holds over", "borderline", "P (uncertain, 95 %)", "P (surrogate)"),
        [
            (
                b.name,
                f"{b.width_m:.3g} x {b.height_m:.3g}",
                "-" if not given(b.overturned) else ("overturns" if b.overturned else "survives"),
                band(b),
                "-" if not given(b.borderline) else ("BORDERLINE" if b.borderline else "no"),
                "-"
                if not given(b.uncertainty)
                else f"{b.uncertainty.probability:.2f} ({b.uncertainty.low:.2f}-{b.uncertainty.high:.2f})",
                f"{b.surrogate_probability:.2f}" if given(b.surrogate_probability) else "-",
            )
            for b in c.blocks
        ],
    )


def _print_summary(report, written) -> None:
    """What matters first: the verdict (the scene blocks that overturn, named with their full
    size, how and margin; the maps' shares; --fail-on), then the table, disagreements, what was
    skipped, definitions."""
    from ..model.fields import given
    from ..model.glossary import SHORT
    from ..report import text as report_text

    cells = []
    for c in report.components:
        fit = c.fit.pulse if c.fit else None
        m, blocks = c.map, c.blocks or []
        cells.append(
            (
                c.name,
                f"{c.record.pga_g:.3f}",
                "-"
                if fit is None
                else f"{fit.pulse} {fit.amplitude_g:.3f} g {fit.frequency_hz:.3f} Hz "
                f"({c.fit.stands_for_record})",
                f"{100 * m.overturned_fraction:.1f} % of map" if m and given(m.overturned_fraction) else "-",
                f"{100 * m.agreement:.1f} %" if m and given(m.agreement) else "-",
                "-" if not blocks else f"{sum(bool(b.overturned) for b in blocks)} of {len(blocks)}",
            )
        )
    for line in report_text.verdict_lines(report, plain=True):  # the verdict first
        show.print(f"verdict: {line}", highlight=False)
    render_table(
        f"rockassess: governing component {report.governing.component}",
        ("component", "PGA (g)", "equivalent pulse", "exact overturned", "agreement", "blocks overturned"),
        cells,
    )
    for c in report.components:
        if c.nothing_lifts:
            show.print(f"{c.name}: {c.nothing_lifts}", highlight=False)
        for line in (
            report_text.floor_line(c),
            report_text.pulses_line(c),
            report_text.errors_line(c),
            report_text.spot_check_line(c),
            report_text.vertical_line(c),
        ):
            if line:
                show.print(f"{c.name}: {line}", highlight=False)
        _print_blocks(c)
        for b in c.blocks or []:
            if b.disagrees:
                show.print(
                    f"{c.name}: {b.name}: the surrogate (P = {b.surrogate_probability:.2f}) "
                    f"and the exact verdict ({'overturns' if b.overturned else 'survives'}) "
                    "disagree",
                    highlight=False,
                )
    sk = report.skipped
    scene_only = [o for o in sk.not_computed if o in ("blocks", "margin", "surrogate")]
    other = [o for o in sk.not_computed if o not in scene_only]
    show.print(
        f"skipped: {sk.no_uplift_blocks} block(s) below uplift, {sk.cached_fits} cached fit(s), "
        f"{sk.cached_maps} cached map(s)"
        + (
            f"; also available with a scene: {', '.join(scene_only)}"
            if scene_only and not report.inputs.scene
            else ""
        )
        + (f"; not computed: {', '.join(other)}" if other else ""),
        highlight=False,
    )
    shown = ["pga_g", "equivalent_pulse", "overturned_fraction", "agreement", "errors"]
    if any(c.blocks for c in report.components):
        shown += ["blocks_overturned", "margin", "mode"]
    for key in shown:
        show.print(f"  {SHORT[key]}", style="dim", highlight=False, markup=False)
    show.print(
        f"report written to {written[0].parent}/ ({', '.join(p.name for p in written)})", highlight=False
    )


@app.command()
def campaign(
    records: list[str] = typer.Argument(..., help="Record files: one task each."),
    scene: str = typer.Option(..., "--scene", help="TOML scene: the blocks every record is assessed for."),
    executor: str = typer.Option("local", "--executor", help="local (process pool) or dask."),
    scheduler: str | None = typer.Option(
        None, "--scheduler", help="Dask scheduler address (default: a LocalCluster)."
    ),
    workers: Annotated[
        int, typer.Option("--workers", min=1, max=256, help="Processes (local) or LocalCluster workers.")
    ] = 2,
    out: str = typer.Option(
        "rockassess-campaign", "--out", help="Folder for campaign.json, .md and junit.xml."
    ),
    surrogate: str = typer.Option("rocknet", "--surrogate", help="Surrogate plugin name."),
    fast: bool = typer.Option(
        False,
        "--fast",
        help="Each record's map from the record surrogate (with its "
        "spot check), as evaluate --fast; the scene's blocks stay exact.",
    ),
    solver: SolverName = "exact",
    fail_on: str | None = typer.Option(
        None, "--fail-on", help="Exit 1 when met: overturn (a scene block overturns under some record)."
    ),
    worker_timeout: Annotated[
        float,
        typer.Option(
            "--worker-timeout",
            min=1.0,
            max=86400.0,
            help="Dask: seconds to wait for a scheduler "
            "and for each next result before the records without one are reported as failed.",
        ),
    ] = 120.0,
    units: Units = None,
    sensitivity: Sensitivity = None,
    allow_partial: AllowPartial = False,
    allow_offset: AllowOffsetUnprocessed = False,
    allow_coarse_dt: AllowCoarseDt = False,
    no_cache: NoCache = False,
    parquet: Parquet = False,
    as_json: AsJson = False,
):
    """Assess many records against one scene. A record that cannot be assessed is reported and the
    others go on; the exit code is then 2 (after everything is written), else 1 when --fail-on is
    met, else 0."""
    from ..assess import campaign as running
    from ..report import campaign as camp

    with user_errors(), caches.bypass(no_cache):  # the workers read it from the environment
        read = {
            k: v
            for k, v in (
                ("units", units),
                ("sensitivity", sensitivity),
                ("allow_partial", allow_partial or None),
            )
            if v is not None
        }
        folders.target(out)  # a file or a dangling link there is refused before any work
        if parquet:
            tables.require_parquet()
        announce_compiling(solver, "exact")  # here, once: the workers then load it from the cache
        with (
            progress_line(f"campaign: 0 of {len(records)} record(s) done") as say,
            write_partial(lambda part: camp.write(part, out)),
        ):
            result = running.run_campaign(
                records,
                scene,
                executor=executor,
                scheduler=scheduler,
                workers=workers,
                options={
                    "read": read,
                    "evaluate": {"solver": solver, "surrogate": surrogate, "fast": fast},
                    "checks": {"allow_offset": allow_offset, "allow_coarse_dt": allow_coarse_dt},
                },
                fail_on=fail_on,
                worker_timeout_s=worker_timeout,
                progress=lambda done, total: say(f"campaign: {done} of {total} record(s) done"),
            )
        written = camp.write(result, out, parquet=parquet)
    summary = camp.typed(result)
    code = 2 if summary.failed else (1 if summary.fail_on and summary.fail_on.met else 0)
    if as_json:
        emit_json(result, versioned=False)
        if code:
            raise typer.Exit(code=code)
        return
    render_table(
        f"campaign: {len(summary.records)} record(s), {len(summary.failed)} failed",
        camp.SUMMARY_COLUMNS,
        camp.summary_table(summary),
    )
    show.print(f"written: {', '.join(str(p) for p in written)}", highlight=False)
    if summary.skipped:
        skipped = ", ".join(Path(p).name for p in summary.skipped)
        err.print(
            f"rockassess: note: skipped {len(summary.skipped)} file(s) that hold only vertical "
            f"components (nothing rocks on them): {skipped}",
            highlight=False,
        )
    if summary.failed:
        err.print(
            f"rockassess: {len(summary.failed)} record(s) could not be assessed (exit 2): "
            + "; ".join(r.error for r in summary.records if r.error)[:500],
            highlight=False,
        )
    elif code == 1:
        show.print(f"--fail-on {fail_on} met by {', '.join(summary.fail_on.tripped_by)}", highlight=False)
    if code:
        raise typer.Exit(code=code)
