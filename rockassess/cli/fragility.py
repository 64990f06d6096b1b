"""fragility: curves over a record set, and their OpenQuake export."""

from __future__ import annotations

from typing import Annotated

import typer

from .. import cache as caches
from ..assess import gates
from ..errors import RockassessError
from ..model.measures import names_help
from ..report import tables
from .app import app, err, show
from .common import (
    AllowCoarseDt,
    AllowOffsetUnprocessed,
    AllowPartial,
    AsJson,
    Dt,
    NoCache,
    Parquet,
    ReadOptions,
    Sensitivity,
    SolverName,
    Units,
    announce_compiling,
    check_output,
    emit_json,
    parse_range,
    render_table,
    user_errors,
    write_partial,
)


@app.command()
def fragility(
    records: list[str] = typer.Argument(
        ..., help="Record files: the record set (each horizontal component is one record)."
    ),
    scene: str | None = typer.Option(
        None, "--scene", help="TOML scene: the blocks whose fragility is wanted."
    ),
    as_map: bool = typer.Option(False, "--map", help="Every cell of an h/b x 1/p grid instead of a scene."),
    im: str = typer.Option(
        "pga",
        "--im",
        help="Intensity measure: " + names_help() + ".",
    ),
    levels: str = typer.Option(
        ..., "--levels", help="IM levels START:STOP:STEP or a list (msa), or scale factors (ida)."
    ),
    method: str = typer.Option(
        "msa",
        "--method",
        help="msa (records scaled to each IM level) or ida (records scaled by the levels as factors).",
    ),
    thresholds: str = typer.Option(
        "0.1,0.5,1.0",
        "--thresholds",
        help="Rocking limit states theta_max/theta_c > x, comma list (overturning is always one).",
    ),
    surrogate: str | None = typer.Option(
        None,
        "--surrogate",
        help="Answer from each record's equivalent pulse through this surrogate (exact on a subsample).",
    ),
    im_on: str = typer.Option(
        "ground",
        "--im-on",
        help="With a scene's [building]: the IM of the ground record (the field's convention) or of "
        "each block's floor motion (floor).",
    ),
    grid_size: Annotated[
        int, typer.Option("--grid-size", min=2, max=100, help="Map cells per axis with --map.")
    ] = 20,
    executor: str = typer.Option("local", "--executor", help="serial, local (process pool) or dask."),
    scheduler: str | None = typer.Option(
        None, "--scheduler", help="Dask scheduler address (default: a LocalCluster)."
    ),
    workers: Annotated[int, typer.Option("--workers", min=1, max=256, help="Processes or Dask workers.")] = 2,
    out: str = typer.Option(
        "rockassess-fragility", "--out", help="Folder for fragility.json, .md, junit.xml, plots."
    ),
    fail_on: str | None = typer.Option(
        None,
        "--fail-on",
        help="Exit 1 when met: p(LIMIT)@LEVEL>X, or LIMIT@LEVEL:X without quoting (overturn@0.4:0.1).",
    ),
    no_plots: bool = typer.Option(False, "--no-plots", help="Write no PNG files."),
    solver: SolverName = "exact",
    units: Units = None,
    sensitivity: Sensitivity = None,
    dt: Dt = None,
    allow_partial: AllowPartial = False,
    allow_offset: AllowOffsetUnprocessed = False,
    allow_coarse_dt: AllowCoarseDt = False,
    no_cache: NoCache = False,
    parquet: Parquet = False,
    openquake: str | None = typer.Option(
        None,
        "--openquake",
        help="Also write the fitted curves as an OpenQuake fragility model (NRML 0.5), "
        "one function per block, its id the block's taxonomy.",
    ),
    hazard: str | None = typer.Option(
        None,
        "--hazard",
        help="Also integrate the curves over this hazard (as rockassess risk): annual rates, return "
        "periods and probabilities over --years, in fragility.json and risk.*.",
    ),
    years: float = typer.Option(50.0, "--years", help="With --hazard: years the probabilities are over."),
    as_json: AsJson = False,
):
    """Fragility curves over a record set: P(overturn) and P(theta_max/theta_c > x) against an IM."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    from ..fragility import analysis as frag
    from ..fragility.measures import check_fragility_gate
    from ..report import fragility as fragility_report

    with user_errors(), caches.bypass(no_cache):
        condition = gates.fragility_condition(fail_on)
        check_fragility_gate(condition, _numbers(thresholds))  # before any work
        if parquet:
            tables.require_parquet()
        check_output(openquake, ".xml", "--openquake writes an NRML (XML) file")
        if hazard is not None:  # a bad hazard file is refused before any work
            from ..risk.hazard import read_hazard

            read_hazard(hazard)
        if openquake and scene:  # an export that cannot be made is refused before any work
            from ..assess.scenes import load_scene
            from ..fragility.analysis import taxonomy_id
            from ..fragility.nrml import check_taxonomies

            check_taxonomies([s.taxonomy or taxonomy_id(s.name) for s in load_scene(scene).blocks])
        reading = ReadOptions(
            units=units,
            sensitivity=sensitivity,
            dt=dt,
            allow_partial=allow_partial,
            allow_offset=allow_offset,
            allow_coarse_dt=allow_coarse_dt,
        )
        recs = reading.read(records)  # a bad record is refused before compiling is announced
        announce_compiling(solver)
        columns = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn())
        with (
            Progress(*columns, console=err, transient=True, disable=as_json) as bar,
            write_partial(
                lambda part: fragility_report.write(
                    {**part, "fail_on": gates.fragility_decide(part, condition)}, out, plots=False
                )
            ),
        ):
            task = bar.add_task("fragility tasks", total=None)
            result = frag.run(
                recs,
                scene=scene,
                grid_size=grid_size if as_map else None,
                im=im,
                levels=parse_range(levels),
                method=method,
                thresholds=_numbers(thresholds),
                surrogate=surrogate,
                solver=solver,
                im_on=im_on,
                executor=executor,
                workers=workers,
                scheduler=scheduler,
                progress=lambda total=None: bar.update(task, total=total) if total else bar.advance(task),
            )
        result["fail_on"] = gates.fragility_decide(result, condition)
        model = None
        if openquake:  # built first: an analysis that cannot be exported writes nothing
            from ..files import write_atomically
            from ..fragility import nrml
            from ..report.writers import plain

            model = nrml.fragility_model(plain(result))
        if hazard is not None:
            from ..model.codec import encode
            from ..report.writers import plain
            from ..risk.analysis import risk as compute_risk

            result["risk"] = encode(compute_risk(plain(result), hazard, years))
        written = fragility_report.write(result, out, plots=not no_plots, parquet=parquet)
        if model is not None:
            write_atomically(openquake, model.encode())
    if as_json:
        emit_json(result)
    else:
        summary = fragility_report.typed(result)
        render_table(
            fragility_report.summary_title(summary),
            fragility_report.SUMMARY_COLUMNS,
            fragility_report.summary_table(summary),
        )
        for line in fragility_report.summary_lines(summary):
            show.print(line, highlight=False)
        show.print(f"written to {written[0].parent}/ ({', '.join(p.name for p in written)})", highlight=False)
        if openquake:
            show.print(f"OpenQuake fragility model written to {openquake}", highlight=False)
        if summary.risk:
            for site in summary.risk.sites:
                for b in site.blocks:
                    show.print(f"risk at {site.site}: {b.summary}", highlight=False)
    if result["fail_on"] and result["fail_on"]["met"]:
        raise typer.Exit(code=1)


def _numbers(text: str) -> tuple[float, ...]:
    """A comma list of numbers ('0.1,0.5,1.0'); empty for an empty string."""
    try:
        return tuple(float(x) for x in text.split(",") if x.strip())
    except ValueError:
        raise RockassessError(f"expected a comma list of numbers, got {text!r}") from None
