"""Commands on buildings: floor (a floor's absolute acceleration from a ground record)."""

from __future__ import annotations

import typer

from ..errors import RockassessError
from .app import app, show
from .common import (
    AllowCoarseDt,
    AllowOffset,
    AllowPartial,
    AsJson,
    Component,
    Dt,
    Inventory,
    Process,
    ReadOptions,
    Sensitivity,
    Units,
    check_output,
    check_png,
    emit_json,
    user_errors,
)


@app.command()
def floor(
    record: str = typer.Argument(..., help="A ground record file: each horizontal component's floor motion."),
    storeys: int = typer.Option(
        ..., "--storeys", min=1, max=200, help="Storeys N: floors 0 (ground) to N (roof)."
    ),
    period: float = typer.Option(..., "--period", help="The building's first-mode period T1 (s)."),
    damping: float = typer.Option(0.05, "--damping", help="Damping ratio of every mode."),
    floor_number: int | None = typer.Option(None, "--floor", min=0, help="The floor K (0 ground .. N roof)."),
    model: str = typer.Option("shear", "--model", help="shear (uniform shear building) or flexural-shear."),
    alpha0: float | None = typer.Option(
        None,
        "--alpha0",
        help="flexural-shear: lateral stiffness ratio (0 flexural .. 30 and up nearly shear).",
    ),
    height_ratio: float | None = typer.Option(None, "--height-ratio", help="Or the height ratio z/H (0-1)."),
    modes: int | None = typer.Option(
        None, "--modes", help="Modes kept (default: all for shear, 95 % of the mass for flexural-shear)."
    ),
    out: str | None = typer.Option(
        None, "--out", help="Write the floor's absolute acceleration as a CSV record (time_s, acc_g)."
    ),
    plot: str | None = typer.Option(
        None, "--plot", help="The floor's acceleration and spectrum against the ground's, as PNG."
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
    as_json: AsJson = False,
):
    """A building's floor motion from a ground record: the floor's absolute acceleration by modal
    superposition (each mode exact for input linear between samples), written as a record every
    command reads (--out), with its peak, its ratio to the PGA, ASCE 7-22's Hf beside it and its
    response spectrum against the ground's (--plot)."""
    from ..building import Building, floor_info, floor_motion
    from ..model.codec import encode
    from ..report import text as report_text

    with user_errors():
        check_output(out, ".csv", "--out writes the floor record as CSV")
        check_png(plot)
        building = Building(model, storeys, period, damping, alpha0, modes)
        building.height_ratio(floor_number, height_ratio)  # checked before any reading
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
        records = reading.read([record])
        motions = [floor_motion(rec, building, floor_number, height_ratio) for rec in records]
        files = _write_floor_records(out, motions)
        if plot is not None:
            import numpy as np

            from ..io.response import pseudo_acceleration_g
            from ..report.plots import plot_floor_motions

            periods = np.geomspace(0.02, 5.0, 80)
            spectra = [
                (
                    periods,
                    pseudo_acceleration_g(fm.record, periods),
                    pseudo_acceleration_g(fm.ground, periods),
                )
                for fm in motions
            ]
            plot_floor_motions(motions, spectra, plot)
        infos = [floor_info(fm) for fm in motions]
    if as_json:
        emit_json(
            {
                "components": [
                    {"record": fm.ground.describe(), "floor": encode(info), "file": f}
                    for fm, info, f in zip(motions, infos, files, strict=True)
                ],
                "plot": plot,
            }
        )
        return
    for fm, info, f in zip(motions, infos, files, strict=True):
        show.print(f"{fm.ground.name}: {report_text.floor_text(info)}", highlight=False)
        if f is not None:
            show.print(f"written: {f}", highlight=False)
    if plot is not None:
        show.print(f"written: {plot}", highlight=False)


def _write_floor_records(out: str | None, motions) -> list[str | None]:
    """Each floor motion as CSV (time_s, then the acceleration in g under a header naming the
    component and the floor, e.g. E_floor5_g) with its provenance as comment lines: ``out`` for
    one component, ``out`` with the component's code before .csv for several."""
    if out is None:
        return [None] * len(motions)
    from pathlib import Path

    from ..files import write_atomically

    names = (
        [out]
        if len(motions) == 1
        else [
            str(Path(out).with_name(f"{Path(out).stem}.{fm.ground.component or i}.csv"))
            for i, fm in enumerate(motions)
        ]
    )
    if len(set(names)) != len(names):
        raise RockassessError(f"{out}: the components' floor records would share a file name")
    for name, fm in zip(names, motions, strict=True):
        rec = fm.record
        lines = [f"# rockassess floor motion of {fm.ground.source} ({fm.ground.name})"]
        lines += [f"# {step}" for step in rec.provenance]
        where = f"floor{fm.floor}" if fm.floor is not None else f"z{fm.height_ratio:g}"
        lines.append(f"time_s,{fm.ground.component or 'H'}_{where}_g".replace(" ", "_"))
        lines += [f"{k * rec.dt:.6f},{a:.9e}" for k, a in enumerate(rec.acc_g)]
        write_atomically(name, "\n".join(lines) + "\n")
    return names
