"""Commands on risk: risk (a fragility model over a site's hazard curve)."""

from __future__ import annotations

import typer

from .app import app, show
from .common import AsJson, check_png, emit_json, render_table, user_errors


@app.command()
def risk(
    fragility: str = typer.Argument(
        ..., help="A fragility model: fragility.json of rockassess fragility, or OpenQuake NRML."
    ),
    hazard: str = typer.Option(
        ...,
        "--hazard",
        help="Hazard curves: OpenQuake's hazard-curve CSV or NRML, or a CSV 'PGA,annual_rate' "
        "(PGA and SA in g, PGV in cm/s).",
    ),
    years: float = typer.Option(50.0, "--years", help="Years the probabilities are over."),
    steps_per_interval: int = typer.Option(
        1,
        "--steps-per-interval",
        help="OpenQuake's steps_per_interval: above 1, the hazard is interpolated onto the fragility's "
        "levels, each interval cut in this many (1: the sum over the hazard's own levels).",
    ),
    discretization: int = typer.Option(
        20,
        "--discretization",
        help="OpenQuake's continuous_fragility_discretization: a continuous function's levels with "
        "--steps-per-interval above 1.",
    ),
    out: str | None = typer.Option(
        None, "--out", help="Report folder: risk.json, risk.md, risk.csv, damage_states.csv, the figure."
    ),
    plot: str | None = typer.Option(None, "--plot", help="Where each rate comes from, as PNG."),
    as_json: AsJson = False,
):
    """Annual rate of each limit state of each block at each site, its return period and its
    probability over --years, the damage states' probabilities, by OpenQuake's classical_damage
    sum (the continuous integral beside it), and where the rate comes from."""
    from ..model.codec import encode
    from ..report import risk as risk_report
    from ..risk.analysis import risk as compute

    with user_errors():
        check_png(plot)
        result = compute(
            fragility, hazard, years, steps_per_interval=steps_per_interval, discretization=discretization
        )
        written = risk_report.write(result, out, plots=True) if out else []
        if plot is not None:
            risk_report.plot_disaggregation(result, plot)
    if as_json:
        emit_json(encode(result), versioned=False)
        return
    print_risk(result)
    if written:
        show.print(f"written to {written[0].parent}/ ({', '.join(p.name for p in written)})", highlight=False)
    if plot is not None:
        show.print(f"written: {plot}", highlight=False)


def print_risk(result) -> None:
    """Each block's deepest limit state in words, then the rates' table."""
    for site in result.sites:
        for b in site.blocks:
            show.print(f"{site.site}: {b.summary}", highlight=False)
            for f in b.flags:
                show.print(f"{site.site}: {b.name}: {f}", highlight=False)
    rows = [
        (
            site.site,
            b.name,
            s.name,
            f"{s.annual_rate:.4g}",
            f"{s.return_period_years:,.0f}" if s.return_period_years else "-",
            f"{100 * s.probability_in_years:.3g} %",
        )
        for site in result.sites
        for b in site.blocks
        for s in b.limit_states
    ]
    render_table(
        f"annual risk ({result.inputs.imt}; probabilities over {result.inputs.years:g} years)",
        ("site", "block", "limit state", "annual rate", "return period (yr)", "P over the years"),
        rows,
    )
    for f in result.flags:
        show.print(f"note: {f}", highlight=False)
