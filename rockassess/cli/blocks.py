"""Commands on blocks and pulses: simulate, spectrum."""

from __future__ import annotations

from typing import Annotated

import numpy as np
import typer

from ..dynamics.simulate import simulate as run_simulation
from ..dynamics.spectra import check_spectrum_size, overturning_spectrum
from ..errors import RockassessError
from ..model.pulses import pulse as make_pulse
from .app import app, show
from .common import (
    AlphaC,
    AsJson,
    BHalf,
    Height,
    HHalf,
    PRad,
    Restitution,
    Shape,
    SolverName,
    SolverOptions,
    VerticalG,
    Width,
    announce_compiling,
    band_label,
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
    pulse: str = typer.Option(..., "--pulse", help="Pulse plugin name (sine, cosine, ricker, ...)."),
    amplitude: float = typer.Option(..., "--amplitude", help="Pulse amplitude A_PG in g."),
    frequency: float = typer.Option(..., "--frequency", help="Pulse frequency f in Hz."),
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
    as_json: AsJson = False,
):
    """Rocking response of one block to one idealised pulse."""
    with user_errors():
        block = make_block(b, h, alpha_c, p, r, width, height)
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
