"""Files of a fragility analysis: fragility.json (schema ``fragility``), fragility.md,
fragility.html (the same, with each block's curves as an interactive chart), fragility.csv,
the plots (one figure per block, an overview, and for a map the median capacity) and
junit.xml (its ``--fail-on`` gate is ``gates.fragility_decide``'s)."""

from __future__ import annotations

from pathlib import Path

from ..constants import SCHEMA_VERSION
from ..model.codec import as_model, encode
from ..report.fragility_model import Fragility
from ..report.terminal import md
from ..report.writers import dumps, plain, write_folder


def markdown(data: Fragility | dict, plots: list[str]) -> str:
    """fragility.md: what was run, then per block its limit states (median, beta, band, flags)."""
    data = typed(data)
    lines = [
        "# rockassess fragility",
        "",
        f"Intensity measure **{im_label(data)}**, {data.method.upper()} over "
        f"{len(data.levels)} levels ({data.levels[0]:g}-{data.levels[-1]:g}) and "
        f"{len(data.records)} record(s); lognormal fit by maximum likelihood (Baker 2015), "
        f"90 % bootstrap band over records.",
        "",
    ]
    fo = data.fail_on
    if fo:
        by = ", ".join(f"{t.block} (p = {t.probability:.2f})" for t in fo.tripped_by)
        lines += [
            f"Fail-on `{fo.condition}`: **{'met' if fo.met else 'not met'}**" + (f" by {by}" if by else ""),
            "",
        ]
    for f in data.failed:
        lines.append(f"- failed: {f.record}: {f.error}")
    lines += [
        "| block | limit state | median | beta | 90 % band (median) | flags |",
        "|---|---|---|---|---|---|",
    ]
    for block in data.blocks:
        for s in block.limit_states:
            band = f"{s.band.median[0]:.3g}-{s.band.median[1]:.3g}" if s.band else "-"
            lines.append(
                f"| {md(block.name)} | {state_label(s.name)} | {_num(s.median)} | {_num(s.beta)} | {band} | "
                f"{'; '.join(s.flags) or '-'} |"
            )
    sur = data.surrogate
    if sur:
        check = sur.exact_subsample
        lines += [
            "",
            f"Surrogate `{sur.name}` on each record's equivalent pulse (overturning only), against "
            f"the exact answer on {len(check.records)} record(s) ({check.rule}):",
            "",
            "| block | exact median | surrogate median | exact beta | surrogate beta |",
            "|---|---|---|---|---|",
        ]
        for d in check.comparison:
            lines.append(
                f"| {d.block} | {_num(d.exact_median)} | {_num(d.surrogate_median)} | "
                f"{_num(d.exact_beta)} | {_num(d.surrogate_beta)} |"
            )
    lines += [""]
    if data.risk:
        r = data.risk
        lines += [
            "## Annual risk",
            "",
            f"The curves over the hazard {md(r.inputs.hazard)} ({r.inputs.imt}), as `rockassess risk` "
            "integrates them (risk.md, risk.csv, damage_states.csv); probabilities over "
            f"{r.inputs.years:g} years:",
            "",
            *[f"- site {md(site.site)}: {md(b.summary)}" for site in r.sites for b in site.blocks],
            "",
        ]
    for p in plots:
        lines += [f"![{p}]({p})", "", f"_Figure: {figure_caption(p)}_", ""]
    return "\n".join(lines) + "\n"


def _num(x) -> str:
    return "-" if x is None else f"{x:.3g}"


def junit(data: Fragility | dict) -> str:
    """One test case per block; a failure exactly where --fail-on tripped."""
    data = typed(data)
    from ..report.writers import junit_document, xml_attr

    tripped = {t.block: t.probability for t in (data.fail_on.tripped_by if data.fail_on else [])}
    cases = []
    for block in data.blocks:
        name = xml_attr(block.name)
        if block.name in tripped:
            condition = data.fail_on.condition if data.fail_on else ""
            msg = xml_attr(f"{condition}: p = {tripped[block.name]:.3f}")
            failure = f"<failure message={msg}/>"
            cases.append(f'  <testcase classname="rockassess.fragility" name={name}>{failure}</testcase>')
        else:
            cases.append(f'  <testcase classname="rockassess.fragility" name={name}/>')
    return junit_document("rockassess fragility", cases, len(tripped), 0)


def figure_caption(name: str) -> str:
    """What a fragility figure shows, by its file name."""
    if name == "fragility_overview.png":
        return "the fitted overturning curve of every block, against the intensity measure."
    if name == "fragility_map.png":
        return "the median overturning intensity of every cell of the map, h/b against 1/p."
    return (
        "one block: the fitted curve of each limit state (the share of records reaching it at each "
        "level as dots, the 90 % band of the median shaded), and where the fit should not be trusted."
    )


def im_label(data: Fragility | dict) -> str:
    """The IM written out with its unit: 'PGA (g)', 'Sa(1 s, 5 % damped) (g)', never 'sa:1 (g)';
    of a fragility result, or of its im and im_unit alone (its measure's declared label)."""
    from ..model.measures import MEASURES

    name, unit = (data["im"], data["im_unit"]) if isinstance(data, dict) else (data.im, data.im_unit)
    key, _, period = name.partition(":")
    m = MEASURES.get(key)
    return (m.label.format(T=period or "T") if m else name.upper()) + f" ({unit})"


def state_label(name: str) -> str:
    """A limit state written out: 'theta_max/theta_c > 0.1', 'overturning'."""
    return "overturning" if name == "overturn" else name.replace("theta>", "theta_max/theta_c > ")


def plot(data: Fragility | dict, folder: Path, grid=None) -> list[str]:
    """Per block: the fitted curves with the empirical shares; an overview of every block's
    overturning curve; for a map, the median overturning capacity over h/b x 1/p."""
    data = typed(data)
    import numpy as np

    from ..report.plots import figure, save_atomically

    made = []
    levels = np.asarray(data.levels)
    x = np.geomspace(levels[0] / 2, levels[-1] * 1.5, 200)
    blocks = data.blocks if grid is None else []
    for i, block in enumerate(blocks):
        fig, ax = figure(1, 1, 6, 4)
        for k, s in enumerate(block.limit_states):
            colour = f"C{k}"
            emp = s.empirical
            ax.plot([e.level for e in emp], [e.fraction for e in emp], "o", color=colour, ms=4)
            if s.median is not None:
                ax.plot(
                    x,
                    s.curve(x),
                    "-",
                    color=colour,
                    label=f"{state_label(s.name)}: median {s.median:.3g}, beta {s.beta:.2f}",
                )
                if s.band and s.beta:  # the 90 % band of the median, at the fitted beta
                    lo, hi = s.band.median
                    ax.fill_between(
                        x,
                        s.curve(x, median=hi),
                        s.curve(x, median=lo),
                        color=colour,
                        alpha=0.18,
                        lw=0,
                    )
            else:
                ax.plot([], [], "o", color=colour, label=f"{state_label(s.name)}: no fit")
        flags = sorted({f for s in block.limit_states for f in s.flags})
        if flags:  # where the fit should not be trusted, on the figure itself
            ax.text(
                0.02,
                0.98,
                "\n".join(f"! {f}" for f in flags),
                transform=ax.transAxes,
                fontsize=6,
                va="top",
                ha="left",
                color="0.25",
                wrap=True,
            )
        ax.set(
            xlabel=im_label(data),
            ylabel="P(limit state reached); band: 90 % of the median",
            ylim=(-0.03, 1.03),
            title=f"{block.name}: fragility ({data.method.upper()}, {len(data.records)} records)",
        )
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
        name = f"fragility_{i + 1:02d}.png"
        save_atomically(fig, str(folder / name), dpi=110)
        made.append(name)
    if blocks:
        fig, ax = figure(1, 1, 6, 4)
        for k, block in enumerate(blocks):
            s = block.limit_states[-1]
            if s.median is not None:
                ax.plot(x, s.curve(x), color=f"C{k % 10}", label=block.name)
        ax.set(
            xlabel=im_label(data),
            ylabel="P(overturn)",
            ylim=(-0.03, 1.03),
            title="Overturning fragility of every block",
        )
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
        save_atomically(fig, str(folder / "fragility_overview.png"), dpi=110)
        made.append("fragility_overview.png")
    if grid is not None:
        hb, ip = grid
        med = np.array(
            [
                [
                    np.nan if b.limit_states[-1].median is None else b.limit_states[-1].median
                    for b in data.blocks[i * len(ip) : (i + 1) * len(ip)]
                ]
                for i in range(len(hb))
            ]
        )
        fig, ax = figure(1, 1, 6, 4.5, right_in=1.0)
        im = ax.imshow(
            med, origin="lower", aspect="auto", cmap="cividis", extent=(ip[0], ip[-1], hb[0], hb[-1])
        )
        fig.colorbar(im, ax=ax, label=f"median overturning {im_label(data)}")
        ax.set(
            xlabel="1/p (s): block size", ylabel="h/b (slenderness, -)", title="Median overturning capacity"
        )
        save_atomically(fig, str(folder / "fragility_map.png"), dpi=110)
        made.append("fragility_map.png")
    return made


#: Blocks drawn as interactive charts in fragility.html (a map's thousands of cells are not).
CHART_BLOCKS = 50


def html_page(data: Fragility | dict, folder: Path, plots: list[str], grid=None) -> str:
    """fragility.html: fragility.md's text and figures, then every block's curves as a chart."""
    data = typed(data)
    import numpy as np

    from ..report.html import SERIES_COLOURS, chart, document, markdown_body

    lines = [line for line in markdown(data, plots).splitlines()[1:] if not line.startswith("_Figure: ")]
    parts = [markdown_body(lines, folder, figure_caption)]
    levels = np.asarray(data.levels)
    x = np.geomspace(levels[0] / 2, levels[-1] * 1.5, 80)
    for block in [] if grid is not None else data.blocks[:CHART_BLOCKS]:
        series = []
        for k, s in enumerate(block.limit_states):
            colour = SERIES_COLOURS[(k + 1) % len(SERIES_COLOURS)]
            name = state_label(s.name)
            if s.median is not None:
                fitted = {
                    "label": f"{name}: median {s.median:.3g}, beta {s.beta:.2f}",
                    "colour": colour,
                    "kind": "line",
                    "x": x.tolist(),
                    "y": s.curve(x).tolist(),
                }
                if s.band and s.beta:
                    lo, hi = s.band.median
                    fitted["lo"] = s.curve(x, median=hi).tolist()
                    fitted["hi"] = s.curve(x, median=lo).tolist()
                series.append(fitted)
            series.append(
                {
                    "label": "" if s.median is not None else f"{name}: no fit",
                    "colour": colour,
                    "kind": "points",
                    "x": [e.level for e in s.empirical],
                    "y": [e.fraction for e in s.empirical],
                }
            )
        parts.append(
            chart(
                f"Fragility: {block.name}",
                f"Fitted lognormal curves (lines, with the 90 % band of the median) and the share of records "
                f"reaching each limit state at each level run (points); x: {im_label(data)}, logarithmic.",
                {
                    "x_label": im_label(data),
                    "y_label": "P(limit state reached)",
                    "x_name": "IM",
                    "y_name": "P",
                    "log_x": True,
                    "y_min": 0,
                    "y_max": 1,
                    "series": series,
                },
            )
        )
    return document("rockassess fragility", parts)


def write(data: dict, out_dir, plots: bool = True, parquet: bool = False) -> list[Path]:
    """The fragility folder, updated in place (``folders.write_folder``); fragility.csv holds one
    row per block, limit state and level (also Parquet with ``parquet``)."""
    from ..report import tables

    payload = plain({"schema_version": SCHEMA_VERSION, **data})
    model = typed(payload)  # the writers below read the typed model
    grid = (model.map.h_over_b, model.map.inv_p_s) if model.map else None

    def fill(tmp: Path) -> None:
        made = plot(model, tmp, grid) if plots else []
        (tmp / "fragility.json").write_text(dumps(encode(model), indent=1) + "\n")
        (tmp / "fragility.md").write_text(markdown(model, made))
        (tmp / "fragility.html").write_text(html_page(model, tmp, made, grid))
        (tmp / "junit.xml").write_text(junit(model))
        tables.write(tmp, "fragility", tables.fragility_rows(model), tables.fragility_columns(model), parquet)
        if model.risk:  # --hazard: the risk files beside, as rockassess risk writes them
            from . import risk

            (tmp / "risk.json").write_text(dumps(encode(model.risk), indent=1) + "\n")
            (tmp / "risk.md").write_text(risk.markdown(model.risk, []))
            (tmp / "risk.csv").write_text(tables.csv_text(risk.risk_rows(model.risk), risk.RISK_COLUMNS))
            damage = tables.csv_text(risk.damage_rows(model.risk), risk.DAMAGE_COLUMNS)
            (tmp / "damage_states.csv").write_text(damage)

    return write_folder(out_dir, fill)


#: The terminal's summary table: its columns, and the blocks it shows at most.
SUMMARY_COLUMNS = ("block", "limit state", "median", "beta", "flags")
SUMMARY_BLOCKS = 40


def summary_title(data: Fragility) -> str:
    """The summary table's title: the IM, the records, the method."""
    return f"fragility: {data.im} ({data.im_unit}), {len(data.records)} record(s), {data.method.upper()}"


def summary_table(data: Fragility) -> list[tuple[str, ...]]:
    """A row per limit state of the first SUMMARY_BLOCKS blocks: median, beta, flags."""
    return [
        (
            block.name,
            s.name,
            "-" if s.median is None else f"{s.median:.3g}",
            "-" if s.beta is None else f"{s.beta:.2f}",
            "; ".join(s.flags) or "-",
        )
        for block in data.blocks[:SUMMARY_BLOCKS]
        for s in block.limit_states
    ]


def summary_lines(data: Fragility) -> list[str]:
    """The lines under the table: the tasks, and the --fail-on verdict."""
    t = data.tasks
    lines = [f"tasks: {t.computed} computed, {t.cached} from the cache; failed records: {len(data.failed)}"]
    fo = data.fail_on
    if fo:
        by = ", ".join(x.block for x in fo.tripped_by)
        lines.append(
            f"--fail-on {fo.condition}: {'MET' if fo.met else 'not met'}" + (f" by {by}" if by else "")
        )
    return lines


def typed(data: Fragility | dict) -> Fragility:
    """The typed fragility result (``report.fragility_model.Fragility``) of its data, as
    ``analysis.run`` returns it (the schema version put in); a Fragility stays as it is."""
    if isinstance(data, Fragility):
        return data
    return as_model(Fragility, plain({"schema_version": SCHEMA_VERSION, **data}))


__all__ = [
    "SUMMARY_COLUMNS",
    "html_page",
    "junit",
    "markdown",
    "plot",
    "summary_lines",
    "summary_table",
    "summary_title",
    "typed",
    "write",
]
