"""Commands on blocks and pulses: simulate, spectrum."""

from __future__ import annotations

from typing import Annotated

import numpy as np
import typer

from ..constants import SCHEMA_VERSION
from ..dynamics.simulate import simulate as run_simulation
from ..dynamics.spectra import check_spectrum_size, overturning_spectrum
from ..errors import RockassessError
from ..model.pulses import pulse as make_pulse
from .app import app, show
from .common import (
    AllowCoarseDt,
    AllowOffset,
    AllowPartial,
    AlphaC,
    AsJson,
    BHalf,
    Component,
    Dt,
    Height,
    HHalf,
    Inventory,
    PRad,
    Process,
    ReadOptions,
    Restitution,
    Sensitivity,
    Shape,
    SolverName,
    SolverOptions,
    Units,
    VerticalG,
    Width,
    announce_compiling,
    band_label,
    check_output,
    check_png,
    emit_json,
    finite_or_none,
    make_block,
    parse_options,
    parse_range,
    parse_shape,
    progress_line,
    render_table,
    user_errors,
)


@app.command()
def simulate(
    record: str | None = typer.Argument(
        None, help="A record file: the block under each horizontal component, with its history."
    ),
    pulse: str | None = typer.Option(None, "--pulse", help="Pulse plugin name (sine, cosine, ricker, ...)."),
    amplitude: float | None = typer.Option(None, "--amplitude", help="Pulse amplitude A_PG in g."),
    frequency: float | None = typer.Option(None, "--frequency", help="Pulse frequency f in Hz."),
    polarity: int = typer.Option(1, "--polarity", help="+1 or -1."),
    t0: float = typer.Option(0.0, "--t0", help="Pulse start time (s)."),
    shape: Shape = None,
    b: BHalf = None,
    h: HHalf = None,
    width: Width = None,
    height: Height = None,
    alpha_c: AlphaC = None,
    p: PRad = None,
    r: Restitution = None,
    solver: SolverName = "exact",
    solver_option: SolverOptions = None,
    vertical: VerticalG = None,
    component: Component = None,
    units: Units = None,
    inventory: Inventory = None,
    sensitivity: Sensitivity = None,
    dt: Dt = None,
    process: Process = None,
    allow_partial: AllowPartial = False,
    allow_offset: AllowOffset = False,
    allow_coarse_dt: AllowCoarseDt = False,
    history: str | None = typer.Option(
        None, "--history", help="With RECORD: write the response history (time, theta, omega, events) as CSV."
    ),
    plot: str | None = typer.Option(
        None, "--plot", help="With RECORD: theta/theta_c over the ground acceleration, as PNG."
    ),
    as_json: AsJson = False,
):
    """Rocking response of one block to one idealised pulse (--pulse), or to a recorded motion
    (RECORD: its response history, until the block rests or overturns)."""
    with user_errors():
        block = make_block(b, h, alpha_c, p, r, width, height)
        if record is not None:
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
            _simulate_record(record, block, reading, solver, solver_option, vertical, history, plot, as_json)
            return
        if pulse is None or amplitude is None or frequency is None:
            raise RockassessError("give a RECORD file, or a pulse: --pulse, --amplitude and --frequency")
        if history is not None or plot is not None:
            raise RockassessError("--history and --plot draw a record's response: give a RECORD file")
        exc = make_pulse(
            pulse, amplitude=amplitude, frequency=frequency, polarity=polarity, t0=t0, **parse_shape(shape)
        )
        announce_compiling(solver)
        res = run_simulation(block, exc, solver=solver, vertical=vertical, **parse_options(solver_option))
        if not res.success:
            raise RockassessError(f"solver {res.solver!r} failed: {res.message}")
        out = {
            "block": block.as_dict(),
            "excitation": exc.describe(),
            "vertical_g": vertical,
            "solver": res.solver,
            "overturned": res.overturned,
            "mode": res.mode,
            "impacts": res.impacts,
            "theta_max_ratio": res.theta_max_ratio,
            "t_uplift_s": finite_or_none(res.t_uplift),
            "t_overturn_s": finite_or_none(res.t_overturn),
        }
    if as_json:
        emit_json(out)
        return
    verdict = "OVERTURNS" if res.overturned else "survives"
    with_v = "" if vertical is None else f" with a vertical {vertical:+g} g"
    show.print(
        f"{exc!r}{with_v} on block b={block.b:.4g} m, h={block.h:.4g} m "
        f"(alpha_c={block.alpha_c:.4g} g, p={block.p:.4g} rad/s, r={block.r:.4g}): "
        f"{verdict}; mode {res.mode}, impacts {res.impacts}, "
        f"theta_max/theta_c = {res.theta_max_ratio:.6g}"
    )


def _simulate_record(path, block, reading, solver, solver_option, vertical, history, plot, as_json) -> None:
    """simulate RECORD: the block's response history under each horizontal component, its
    verdict and events printed (or --json), the history as CSV (--history) and a figure (--plot)."""
    from ..dynamics.histories import response_history
    from ..files import write_atomically
    from ..report import tables

    check_output(history, ".csv", "--history writes a CSV table")
    check_png(plot)
    options = parse_options(solver_option) | ({} if vertical is None else {"vertical": vertical})
    records = reading.read([path])
    announce_compiling(solver)
    runs = []
    with progress_line("simulating") as say:
        for rec in records:
            say(f"{rec.name}: response history")
            runs.append((rec, response_history(block, rec, solver, **options)))
    rows = [row for rec, h in runs for row in tables.history_rows(rec.name, h)]
    if history is not None:
        write_atomically(history, tables.csv_text(rows, tables.HISTORY_COLUMNS))
    if plot is not None:
        from ..report.plots import plot_histories

        plot_histories([(rec.name, h) for rec, h in runs], plot)
    out = [_history_payload(block, rec, h, solver, vertical, history) for rec, h in runs]
    if as_json:
        emit_json({"components": out})
        return
    for rec, h in runs:
        res = h.result
        said = {e.kind: e.t_s for e in h.events if e.kind != "impact"}
        when = "; ".join(f"{k} at {t:.3f} s" for k, t in said.items())
        show.print(
            f"{rec.name}: block b={block.b:.4g} m, h={block.h:.4g} m, r={block.r:.4g}: "
            f"{'OVERTURNS' if res.overturned[0] else 'survives'}; mode {res.mode[0]}, impacts "
            f"{int(res.impacts[0])}, theta_max/theta_c = {float(res.theta_max_ratio[0]):.6g}"
            + (f"; {when}" if when else "")
            + f"; history to {h.t_s[-1]:.2f} s ({h.ends}; the shaking ends at {h.shaking_ends_s:.2f} s)",
            highlight=False,
        )
    for name in (history, plot):
        if name is not None:
            show.print(f"written: {name}", highlight=False)


def _history_payload(block, rec, h, solver, vertical, history) -> dict:
    """simulate RECORD --json: one component's Simulation with its history."""
    res = h.result
    return {
        "schema_version": SCHEMA_VERSION,  # each component a whole simulate document
        "block": block.as_dict(),
        "excitation": rec.describe(),
        "vertical_g": vertical,
        "solver": res.solver,
        "overturned": bool(res.overturned[0]),
        "mode": res.mode[0],
        "impacts": int(res.impacts[0]),
        "theta_max_ratio": float(res.theta_max_ratio[0]),
        "t_uplift_s": finite_or_none(res.t_uplift[0]),
        "t_overturn_s": finite_or_none(res.t_overturn[0]),
        "history": {
            "file": history,
            "samples": int(h.t_s.size),
            "dt_s": float(rec.dt),
            "end_s": float(h.t_s[-1]),
            "shaking_ends_s": float(h.shaking_ends_s),
            "ends": h.ends,
            "peak_theta_ratio": h.peak_ratio,
            "events": [{"kind": e.kind, "t_s": e.t_s} for e in h.events],
        },
    }


@app.command()
def spectrum(
    pulse: str = typer.Option(..., "--pulse", help="Pulse plugin name."),
    omega_ratio: str = typer.Option(
        "0.5:8:0.25", "--omega-ratio", help="w/p values: START:STOP:STEP or a comma list."
    ),
    b: BHalf = None,
    h: HHalf = None,
    width: Width = None,
    height: Height = None,
    alpha_c: AlphaC = None,
    p: PRad = None,
    r: Restitution = None,
    solver: SolverName = "exact",
    solver_option: SolverOptions = None,
    a_max: Annotated[
        float, typer.Option("--a-max", min=1.0001, max=1000.0, help="Highest amplification scanned (1-1000).")
    ] = 10.0,
    n_scan: Annotated[
        int,
        typer.Option(
            "--n-scan", min=3, max=100_000, help="Amplitude scan points before refinement (3-100000)."
        ),
    ] = 400,
    shape: Shape = None,
    vertical: VerticalG = None,
    plot: str | None = typer.Option(None, "--plot", help="Write the spectrum as a PNG."),
    as_json: AsJson = False,
):
    """Overturning-amplification spectrum: every overturning band against w/p (paper Fig. 3, 9)."""
    with user_errors():
        block = make_block(b, h, alpha_c, p, r, width, height)
        ratios = parse_range(omega_ratio)
        check_spectrum_size(ratios.size, n_scan)  # a bad request is refused before compiling is announced
        check_png(plot)
        announce_compiling(solver)
        with progress_line(
            f"overturning spectrum: {ratios.size} w/p x {n_scan} amplitudes, then the band edges"
        ):
            spec = overturning_spectrum(
                pulse,
                block,
                ratios,
                solver=solver,
                a_max=a_max,
                n_scan=n_scan,
                pulse_shape=parse_shape(shape),
                vertical=vertical,
                **parse_options(solver_option),
            )
        if plot is not None:
            from ..report.plots import plot_spectrum

            plot_spectrum(
                spec,
                plot,
                title=f"{pulse} pulse, alpha_c={block.alpha_c:.3g}, p={block.p:.3g} rad/s, r={block.r:.3g}",
            )
    rows = [
        {
            "omega_ratio": float(x),
            "frequency_hz": float(x * block.p / (2 * np.pi)),
            "min_amplification": finite_or_none(m),
            "min_amplitude_g": finite_or_none(mg),
            "bands": bands,
        }
        for x, m, mg, bands in zip(
            spec.omega_ratio, spec.min_amplification, spec.min_amplitude_g, spec.bands, strict=True
        )
    ]
    if as_json:
        emit_json(
            {
                "pulse": pulse,
                "solver": spec.solver,
                "block": block.as_dict(),
                "amplitude_unit_g": spec.amplitude_unit_g,
                "a_max": spec.a_max,
                "vertical_g": vertical,
                "spectrum": rows,
                "plot": plot,
            }
        )
        return
    cells = []
    for row in rows:
        bands = "; ".join(band_label(bd) for bd in row["bands"]) or f"none up to {a_max:g}"
        mg = row["min_amplitude_g"]
        cells.append(
            (
                f"{row['omega_ratio']:.3g}",
                f"{row['frequency_hz']:.3g}",
                "-" if mg is None else f"{mg:.4f}",
                bands,
            )
        )
    render_table(
        f"Overturning amplification a_p/(g {spec.uplift_model}), {pulse} pulse, solver {spec.solver}"
        + ("" if vertical is None else f", vertical {vertical:+g} g"),
        ("w/p", "f (Hz)", "min a_p (g)", "overturning bands (amplification: mode)"),
        cells,
    )
    if plot:
        show.print(f"plot written to {plot}")
