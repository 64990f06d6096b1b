"""Files of a risk calculation: risk.json (schema ``risk``), risk.md (each block's deepest limit
state in words, then every limit state's rate), risk.csv (one row per site, block and limit
state), damage_states.csv (one row per site, block and damage state) and the disaggregation
figure (each hazard level's share of the rate)."""

from __future__ import annotations

from pathlib import Path

from ..model.codec import encode
from ..report.risk_model import Risk
from ..report.terminal import md
from ..report.writers import dumps, write_folder

RISK_COLUMNS = (
    "site",
    "lon",
    "lat",
    "block",
    "taxonomy",
    "limit_state",
    "annual_rate",
    "return_period_years",
    "probability_in_years",
    "annual_rate_integral",
)
DAMAGE_COLUMNS = ("site", "lon", "lat", "block", "taxonomy", "damage_state", "probability")


def markdown(data: Risk, plots: list[str]) -> str:
    """risk.md: what was asked, each block's deepest limit state in words, then the table."""
    i = data.inputs
    lines = [
        "# Annual risk of overturning",
        "",
        f"Fragility: {md(i.fragility)}; hazard: {md(i.hazard)} ({i.imt}"
        + (f", investigation time {i.investigation_time_years:g} years" if i.investigation_time_years else "")
        + f"); probabilities over {i.years:g} years.",
        "",
        "Annual rates by OpenQuake's classical_damage sum over the hazard's levels; beside them the "
        "continuous integral (the hazard interpolated log-log, power laws beyond its ends): the two "
        "differ by the sum's discretisation.",
        "",
    ]
    for site in data.sites:
        lines += [f"## Site {md(site.site)}", ""]
        lines += [f"- {md(b.summary)}" for b in site.blocks]
        lines += [
            "",
            f"| block | limit state | annual rate | return period (years) | P in {i.years:g} years | "
            "continuous integral |",
            "|---|---|---|---|---|---|",
        ]
        for b in site.blocks:
            for s in b.limit_states:
                rp = f"{s.return_period_years:,.0f}" if s.return_period_years else "-"
                lines.append(
                    f"| {md(b.name)} | {md(s.name)} | {s.annual_rate:.4g} | {rp} | "
                    f"{100 * s.probability_in_years:.3g} % | {s.annual_rate_integral:.4g} |"
                )
        flags = [f for b in site.blocks for f in b.flags]
        if flags:
            lines += ["", *[f"- {md(b.name)}: {md(f)}" for b in site.blocks for f in b.flags]]
        lines.append("")
    lines += [f"- {md(f)}" for f in data.flags]
    lines += [f"![{p}]({p})" for p in plots]
    return "\n".join(lines) + "\n"


def risk_rows(data: Risk) -> list[dict]:
    """risk.csv's rows."""
    return [
        {
            "site": site.site,
            "lon": site.lon,
            "lat": site.lat,
            "block": b.name,
            "taxonomy": b.taxonomy,
            "limit_state": s.name,
            "annual_rate": s.annual_rate,
            "return_period_years": s.return_period_years,
            "probability_in_years": s.probability_in_years,
            "annual_rate_integral": s.annual_rate_integral,
        }
        for site in data.sites
        for b in site.blocks
        for s in b.limit_states
    ]


def damage_rows(data: Risk) -> list[dict]:
    """damage_states.csv's rows."""
    return [
        {
            "site": site.site,
            "lon": site.lon,
            "lat": site.lat,
            "block": b.name,
            "taxonomy": b.taxonomy,
            "damage_state": name,
            "probability": p,
        }
        for site in data.sites
        for b in site.blocks
        for name, p in b.damage_states.items()
    ]


def plot_disaggregation(data: Risk, path: str) -> None:
    """Each hazard level's share of each block's deepest limit state's rate, per site."""
    from .plots import figure, save_atomically

    n = len(data.sites)
    fig, axes = figure(n, 1, 8, 3.4 * n, top_in=0.35)
    import numpy as np

    for ax, site in zip(np.atleast_1d(axes), data.sites, strict=True):
        for b in site.blocks:
            s = b.limit_states[-1]
            ax.plot(site.levels, s.contributions, marker="o", ms=3, lw=1, label=f"{b.name}: {s.name}")
        ax.set_xscale("log")
        ax.set_xlabel(f"{data.inputs.imt} level")
        ax.set_ylabel("share of the annual rate")
        ax.set_title(f"site {site.site}: where the rate comes from", fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    save_atomically(fig, path)


def write(data: Risk, out_dir, plots: bool = True) -> list[Path]:
    """The risk folder, updated in place (``folders.write_folder``)."""
    from . import tables

    def fill(tmp: Path) -> None:
        made = []
        if plots:
            plot_disaggregation(data, str(tmp / "disaggregation.png"))
            made.append("disaggregation.png")
        (tmp / "risk.json").write_text(dumps(encode(data), indent=1) + "\n")
        (tmp / "risk.md").write_text(markdown(data, made))
        (tmp / "risk.csv").write_text(tables.csv_text(risk_rows(data), RISK_COLUMNS))
        (tmp / "damage_states.csv").write_text(tables.csv_text(damage_rows(data), DAMAGE_COLUMNS))

    return write_folder(out_dir, fill)


__all__ = ["damage_rows", "markdown", "plot_disaggregation", "risk_rows", "write"]
