"""The report's text, shared by report.md, report.html, the CI step summary and the terminal:
the sections (the verdict first, then each component, the glossary last), the lines that
describe a component's pulses, errors and spot check, and the figures' captions.
"""

from __future__ import annotations

import os

import numpy as np

from ..model.fields import given
from ..model.floors import FloorInfo
from ..model.report import BlockVerdict, Component, Report, Shares, SpotCheck
from .command_model import ComponentFit
from .terminal import md


def _fmt(x, spec=".3g"):
    return format(x, spec) if given(x) else "-"


def yes_no(value) -> str:
    """yes / no / - (never a Python literal)."""
    return ("yes" if value else "no") if given(value) else "-"


def shown_path(path: str) -> str:
    """A file name as a reader of the report knows it: relative to the working directory when
    it lies below it, else its name alone (no machine's absolute paths)."""
    try:
        rel = os.path.relpath(path)
    except ValueError:
        return os.path.basename(path)
    return os.path.basename(path) if rel.startswith("..") else rel


def sections(report: Report) -> list[tuple[str, list[str]]]:
    """report.md and report.html share these: (title, Markdown lines) per section, the
    component sections in order, with the plots' places marked as ``![name](name)``."""
    from ..model.glossary import define

    s = report.summary
    head = [
        f"Records: {', '.join(md(shown_path(r)) for r in report.inputs.records)}  ",
        f"Governing component: **{md(report.governing.component)}** ({report.governing.reason})  ",
    ]
    if s.max_surrogate_probability is not None:
        head.append(f"Highest surrogate probability: {_fmt(s.max_surrogate_probability)}  ")
    if s.disagreements:
        head.append(f"Surrogate and exact disagree on: {', '.join(md(x) for x in s.disagreements)}  ")
    keys = [
        "overturned",
        "mode",
        "theta_max_ratio",
        "margin",
        "overturning_factors",
        "surrogate_probability",
        "in_domain",
        "disagrees",
        "agreement",
        "equivalence_error",
        "surrogate_error",
        "total_error",
        "missed",
        "false_alarm",
        "rocking_pulse",
        "kinematic_pulse",
        "overturned_fraction",
        "safe_islands",
        "h_over_b",
        "inv_p_s",
        "size_m",
        "equivalent_pulse",
    ]
    out = [("Verdict", verdict_lines(report) + [""] + head)]
    for c in report.components:
        out.append((c.name, _component_lines(c)))
    if report.orientation:
        out.append(("Orientation", _orientation_lines(report)))
    sk = report.skipped
    scene_only = [o for o in sk.not_computed if o in ("blocks", "margin", "surrogate")]
    other = [o for o in sk.not_computed if o not in scene_only]
    work = [
        f"- blocks answered without integration (PGA below uplift): {sk.no_uplift_blocks}",
        f"- blocks integrated: {sk.integrated_blocks}, of which {sk.stopped_at_overturn} stopped at "
        f"overturning and {sk.stopped_at_rest} at a final rest before the record ended",
        f"- fits read from the cache: {sk.cached_fits}",
        f"- exact maps read from the cache: {sk.cached_maps}",
    ]
    if scene_only and not report.inputs.scene:
        work.append(f"- also available with a scene (--scene FILE): {', '.join(scene_only)}")
    if other:
        work.append(f"- not computed in this run: {', '.join(other)}")
    out.append(("Work skipped", work))
    out.append((GLOSSARY_TITLE, [f"- {line}" for line in define(*keys)]))  # last: the verdict comes first
    return out


GLOSSARY_TITLE = "How to read this report"


def how_it_overturns(mode) -> str:
    """The overturning mode in words: 'in its first excursion', or 'after N impacts'."""
    if mode == "no-impact":
        return "in its first excursion"
    return f"after {mode} impact{'' if mode == 1 else 's'}"


def verdict_lines(report: Report, plain: bool = False) -> list[str]:
    """What a reader wants first: the scene blocks that overturn (full size, how, margin), each
    map's overturned share, the error of whatever stood in for the record, and what tripped
    --fail-on. Markdown list items; ``plain`` for the terminal (no escapes, no emphasis)."""
    esc = str if plain else md

    def strong(text: str) -> str:
        return text if plain else f"**{text}**"

    bullet = "" if plain else "- "
    lines = []
    blocks = [(c.name, b) for c in report.components for b in (c.blocks or [])]
    for comp, b in blocks:
        if b.overturned:
            size = f"{b.width_m:.3g} m wide x {b.height_m:.3g} m tall"
            margin = f"; margin {b.margin:.3g}" if given(b.margin) else ""
            what = strong(esc(comp) + ": " + esc(b.name) + f" ({size}) OVERTURNS")
            lines.append(f"{bullet}{what} ({how_it_overturns(b.mode)}){margin}")
    if blocks and not any(b.overturned for _, b in blocks):
        margins = [(b.margin, f"{comp}: {b.name}") for comp, b in blocks if given(b.margin)]
        least = (
            f"; the smallest margin is {_fmt(min(margins)[0])} ({esc(min(margins)[1])})" if margins else ""
        )
        lines.append(f"{bullet}{strong('No scene block overturns')}{least}")
    for comp, b in blocks:  # a verdict that flips within the tolerance is no verdict to sign
        if b.borderline:
            lines.append(f"{bullet}{strong(esc(comp) + ': ' + esc(b.name))}: {esc(b.borderline_note)}")
        if given(b.uncertainty):
            lines.append(
                f"{bullet}{esc(comp)}: {esc(b.name)} under its uncertain parameters: "
                f"{esc(b.uncertainty.note)}"
            )
    for c in report.components:
        m = c.map
        if m is None:
            continue
        errors = m.errors or None
        if given(m.overturned_fraction):
            line = f"{bullet}{esc(c.name)}: {m.overturned_fraction:.1%} of the map's blocks overturn (exact)"
            if errors and errors.total:
                line += (
                    f"; the surrogate on the equivalent pulse is wrong on {errors.total.fraction:.1%} of "
                    "its cells"
                )
            lines.append(line)
        elif m.surrogate_probability is not None:
            share = float(np.mean(np.asarray(m.surrogate_probability, float) > 0.5))
            line = f"{bullet}{esc(c.name)}: {share:.1%} of the map's blocks overturn (fast map)"
            if errors and errors.spot_check:
                e = errors.spot_check.error
                line += (
                    f"; its spot check estimates {e.estimate:.1%} of the cells wrong (95 % interval "
                    f"{e.low:.1%}-{e.high:.1%})"
                )
            lines.append(line)
    for c in report.components:
        if c.map is None and not c.blocks and given(c.nothing_lifts):
            lines.append(f"{bullet}{esc(c.name)}: {strong('nothing lifts')}, so nothing overturns")
    fo = report.fail_on
    if fo:
        by = report.fail_on_detail.tripped_by if report.fail_on_detail else []
        lines.append(
            f"{bullet}--fail-on {esc(fo.condition)}: {strong('MET' if fo.met else 'not met')}"
            + (f" by {'; '.join(esc(x) for x in by)}" if by else "")
        )
    return lines or [f"{bullet}nothing was assessed that gives a verdict"]


def _orientation_lines(report: Report) -> list[str]:
    o = report.orientation
    recorded = [
        c.map.overturned_fraction
        for c in report.components
        if c.map and not c.governing_orientation and given(c.map.overturned_fraction)
    ]
    lines = [
        f"Exact maps at {len(o.azimuths_deg)} azimuths over 0-180 degrees ({o.note}): the envelope "
        f"(overturned at some azimuth) covers {o.envelope_fraction:.1%} of the map"
        + (f", against {max(recorded):.1%} for the worse recorded component" if recorded else "")
        + f"; the governing azimuth is {o.governing_azimuth_deg:g} degrees (clockwise from north), "
        f"assessed above as its own component.",
        "",
    ]
    lines += [
        "| azimuth (deg) | " + " | ".join(f"{a:g}" for a in o.azimuths_deg) + " |",
        "|---|" + "---|" * len(o.azimuths_deg),
        "| map overturned | " + " | ".join(f"{x:.1%}" for x in o.share_of_map_by_azimuth) + " |",
        "",
    ]
    for b in o.blocks:
        where = ", ".join(f"{a:g}" for a, v in zip(b.azimuths_deg, b.overturned, strict=True) if v)
        lines.append(
            f"- {md(b.name)}: {'overturns at ' + where + ' deg' if where else 'survives at every azimuth'}"
            + (" (its own azimuth)" if b.own_azimuth else "")
        )
    return lines


def _share(e: Shares | None) -> str:
    if e is None:
        return "-"
    return f"{e.fraction:.1%} (missed {e.missed:.1%}, false alarms {e.false_alarm:.1%})"


def errors_line(c: Component) -> str | None:
    """One sentence with the map's three errors (equivalence, surrogate, total), or None."""
    e = c.map.errors if c.map else None
    if not e or (e.equivalence is None and e.surrogate is None and e.total is None):
        return None  # a record surrogate's map: its spot check says how wrong it is
    return (
        f"equivalence error {_share(e.equivalence)}, surrogate error {_share(e.surrogate)}, "
        f"total {_share(e.total)} of the map's cells"
    )


def describe_spot_check(check: SpotCheck) -> str:
    """The spot check for people: the estimate, its interval and its split."""
    e, m, f = check.error, check.missed, check.false_alarm
    return (
        f"spot check of {check.cells} exact cells: the fast map is wrong on {e.estimate:.0%} "
        f"(95 % interval {e.low:.0%}-{e.high:.0%}; missed overturns {m.estimate:.0%}, "
        f"false alarms {f.estimate:.0%})"
    )


def spot_check_line(c: Component) -> str | None:
    """The fast map's spot check in one sentence (with the warning when its estimate exceeds
    the threshold), or None where the map was computed exactly."""
    m = c.map
    check = m.errors.spot_check if m and m.errors else None
    if m is None or not check:
        return None
    parts = []
    if given(m.surrogate_validated_error):
        parts.append(
            f"{m.surrogate} answered the map from the record (validated on recorded motions: "
            f"{m.surrogate_validated_error:.1%} of cells wrong, median)"
        )
    if m.refined:
        parts.append(
            f"{m.refined.cells} of its least sure cells settled by exact simulation "
            f"({m.refined.changed} verdicts changed)"
        )
    text = "; ".join([*parts, describe_spot_check(check)])
    if m.surrogate_record_outside:
        text += "; the record lies outside its training domain: " + "; ".join(m.surrogate_record_outside)
    if check.exceeds_threshold:
        text += (
            f"; above the {check.threshold:.0%} threshold: do not rely on the fast map, run without "
            "--fast for the exact one"
        )
    return text


def pulses_line(c: Component) -> str | None:
    """The two equivalent pulses in one sentence, or None."""
    fit = c.fit
    if not fit:
        return None

    def show(p):
        return f"{p.pulse} {p.amplitude_g:.3f} g {p.frequency_hz:.3f} Hz"

    rock = fit.rocking
    if rock is None:
        return f"kinematic pulse {show(fit.kinematic)} stands for the record ({fit.rocking_note})"
    text = f"rocking pulse {show(rock)} (over the {rock.target}), kinematic pulse {show(fit.kinematic)}"
    if rock.at_bound:
        text += "; " + "; ".join(rock.at_bound)
    dom = rock.surrogate_in_domain_fraction
    if dom is not None and given(dom) and dom < 1:
        text += f"; the rocking pulse lies outside the surrogate's ranges on {1 - dom:.0%} of the cells"
    if given(fit.motion_note):
        text += f"; {fit.motion_note}"
    return text


def vertical_line(c: Component) -> str | None:
    """One sentence on what the component's vertical changed (``--vertical``), or None."""
    v = c.vertical
    if not v:
        return None
    where = ", ".join(v.carried_in) or "-"
    text = f"vertical {v.component} (peak {v.pga_g:.3f} g) carried in {where}"
    if given(v.overturned_fraction):
        text += (
            f": exact map {v.overturned_fraction:.1%} overturned with it, "
            f"{v.overturned_fraction_horizontal_only:.1%} without; "
            f"{v.cells_overturned_only_with_vertical} cell(s) overturn only with it, "
            f"{v.cells_overturned_only_without_vertical} only without"
        )
    return text + f" ({v.not_in} stay horizontal)"


def floor_line(c: Component, name=str) -> str | None:
    """One sentence on the floor a component's blocks stand on (with a building), or None;
    ``name`` writes a block's name (``md`` in Markdown)."""
    return floor_text(c.floor, c.blocks or [], name) if c.floor else None


def floor_text(f: FloorInfo, blocks=(), name=str) -> str:
    """A floor motion in words: where, its peak and amplification against ASCE 7-22's Hf, the
    governing mode, and the ``blocks`` whose verdict differs from the ground's."""
    b = f.building
    where = f"floor {f.floor}" if f.floor is not None else "height"
    if f.height_ratio == 0:
        return (
            f"on the ground (floor 0) of a {b.storeys}-storey {b.model} building: the ground's "
            f"motion, PGA {f.pga_g:.3f} g"
        )
    text = (
        f"on {where} (z/H {f.height_ratio:.3g}) of a {b.storeys}-storey {b.model} building "
        f"(T1 {b.period_s:g} s, damping {b.damping:g}"
        + (f", alpha0 {b.alpha0:g}" if given(b.alpha0) else "")
        + f"): peak floor acceleration {f.pfa_g:.3f} g, {f.amplification:.2f} x the ground's PGA "
        f"{f.pga_g:.3f} g (ASCE 7-22 Hf {f.hf_asce7:.2f})"
    )
    mode = f.governing_mode
    text += f"; mode {mode} (T {f.periods_s[mode - 1]:.3g} s) governs"
    differ = [
        f"{name(r.name)} {'overturns' if r.overturned else 'survives'} here but "
        f"{'overturns' if r.ground_overturned else 'survives'} on the ground"
        for r in blocks
        if r.differs_from_ground
    ]
    return text + ("; " + "; ".join(differ) if differ else "")


def _component_lines(c: Component) -> list[str]:
    rec = c.record
    lines = [
        f"PGA {rec.pga_g:.3f} g, {rec.npts} samples at {rec.dt_s:g} s; "
        f"units: {md(rec.provenance[0]) if rec.provenance else 'as given (no provenance)'}",
        "",
    ]
    if rec.missing:
        missing = "; ".join(md(x) for x in rec.missing)
        lines += [f"**Incomplete record** (read with --allow-partial): {missing}", ""]
    if c.nothing_lifts:
        lines += [f"**{c.nothing_lifts[0].upper()}{c.nothing_lifts[1:]}.**", ""]
    for line in (floor_line(c, md), pulses_line(c), errors_line(c), spot_check_line(c), vertical_line(c)):
        if line:
            lines += [line[0].upper() + line[1:] + ".", ""]
    if c.fit:
        p = c.fit.pulse
        lines += [
            f"Equivalent pulse ({c.fit.stands_for_record}, it stands for the record): "
            f"**{p.pulse}** {p.amplitude_g:.3f} g, {p.frequency_hz:.3f} Hz "
            f"(from {p.t0_s:.2f} s, polarity {p.polarity:+d}, method {p.method}); "
            f"{c.fit.trust}",
            "",
        ]
        like = c.fit.pulse_likeness
        if like.classification:
            text = f"Pulse-likeness of this component alone: {like.classification} (Tp {like.tp_s:.2f} s)"
            pair = like.pair
            if pair:
                text += (
                    f"; of the station's pair over every orientation (Shahi & Baker 2014): "
                    f"**{pair.classification}**, strongest at azimuth {pair.azimuth_deg:g} deg"
                    f"{' (azimuths assumed)' if pair.azimuths_assumed else ''}, "
                    f"Tp {pair.tp_s:.2f} s, pulse peak velocity {pair.pulse_pgv_cm_s:.1f} cm/s"
                )
            lines += [text + ".", ""]
    if c.map:
        m = c.map
        inside = m.surrogate_in_domain_fraction if given(m.surrogate_in_domain_fraction) else 1
        lines += [
            f"Risk map {len(m.h_over_b)} x {len(m.inv_p_s)} (h/b {m.h_over_b[0]:g}-"
            f"{m.h_over_b[-1]:g}, 1/p {m.inv_p_s[0]:g}-{m.inv_p_s[-1]:g} s): "
            f"exact overturned {_fmt(m.overturned_fraction, '.1%')}, agreement with the "
            f"surrogate {_fmt(m.agreement, '.1%')} of all cells"
            + (
                f" ({m.agreement_in_domain:.1%} of those inside its ranges)"
                if given(m.agreement_in_domain) and inside < 1
                else ""
            )
            + (
                f", {m.safe_islands} cells survive above the boundary (safe islands)"
                if given(m.safe_islands)
                else ""
            ),
            "",
        ]
    if c.blocks:
        lines += [
            "| block | size (m, w x h) | h/b | 1/p (s) | r | overturned | how | theta_max/theta_c "
            "| margin | overturns at (x the record) | P(surrogate) |",
            "|---|---|---|---|---|---|---|---|---|---|---|",
        ]
        notes = []
        outside = [b.name for b in c.blocks if b.surrogate_in_domain is False]
        for b in c.blocks:
            prob = _fmt(b.surrogate_probability)
            if b.surrogate_in_domain is False:
                prob += " *"
            if b.disagrees:
                prob += " (disagrees)"
            lines.append(
                f"| {md(b.name)} | {b.width_m:.3g} x {b.height_m:.3g} | {1 / b.alpha_c_g:.2f} | "
                f"{1 / b.p_rad_s:.3f} | {b.r:.3f} | {yes_no(b.overturned)} | "
                f"{how_it_overturns(b.mode) if b.overturned else '-'} | "
                f"{'overturned' if b.overturned else _fmt(b.theta_max_ratio)} | "
                f"{_fmt(b.margin)} | "
                f"{_factors(b)} | {prob} |"
            )
            if b.margin is not None and given(b.margin) and b.margin < 1 and not b.overturned:
                notes.append(
                    f"{md(b.name)} survives the record (1 x) although its margin is "
                    f"{b.margin:.3g} "
                    f"< 1: overturning is not monotonic in amplitude, and the scan finds it "
                    f"overturning at {_factors(b)} x the record (it may survive between scan "
                    "points, as it does at 1 x)."
                )
        if outside:
            notes.append("\\* outside the surrogate's input ranges: not trustworthy")
        lines += ["", *notes, ""] if notes else [""]
    return lines


def _factors(block: BlockVerdict) -> str:
    bands = block.overturning_factors
    if not given(bands):
        return "-"
    if not bands:
        return "none up to 20"
    return ", ".join(f"{lo:.3g}" if hi <= lo * 1.0001 else f"{lo:.3g}-{hi:.3g}" for lo, hi in bands)


def fit_table(fit: ComponentFit) -> tuple[str, tuple[str, ...], list[tuple[str, ...]]]:
    """The fit command's table of one component: (title, columns, a row per pulse type)."""
    rows: list[tuple[str, ...]] = []
    for f in fit.fits:
        rock = f.quality.rocking
        rows.append(
            (
                f.pulse,
                f"{f.amplitude_g:.3f}",
                f"{f.frequency_hz:.3f}",
                f"{f.t0_s:.2f}",
                f"{f.polarity:+d}",
                f.method or "-",
                _fmt(f.quality.acc_correlation, ".2f"),
                _fmt(f.quality.vel_correlation, ".2f"),
                f"{100 * rock.verdict_agreement:.1f} %" if rock else "-",
                yes_no(f.rocking_equivalent),
            )
        )
    equivalent = fit.equivalents.rocking
    if equivalent is not None:
        title = (
            f"{fit.record} component {fit.component}: best {equivalent.pulse} {equivalent.amplitude_g:.3f} g "
            f"{equivalent.frequency_hz:.3f} Hz, the rocking equivalent (as evaluate names it); each type's "
            "fit below is an alternative (rocking-equivalent types first, then by acceleration correlation)"
        )
    else:
        title = (
            f"{fit.record} component {fit.component}: best {fit.best} (rocking-equivalent types first, "
            "then by acceleration correlation)"
        )
    columns = (
        "pulse",
        "A (g)",
        "f (Hz)",
        "t0 (s)",
        "pol",
        "method",
        "acc corr",
        "vel corr",
        "rocking agreement",
        "rocking-equivalent",
    )
    return title, columns, rows


def fit_lines(fit: ComponentFit, cached: bool = False) -> list[str]:
    """The fit command's lines under the table: pulse-likeness (the component's, its pair's)
    and the two named equivalents."""
    like, baker = fit.pulse_likeness, fit.pulse_likeness.baker_2007
    by_baker = (
        f"{baker.classification}, PI {_fmt(baker.pulse_indicator, '.2f')}, Tp {_fmt(baker.tp_s, '.2f')} s"
        if baker
        else "-"
    )
    lines = [
        f"pulse-likeness of this component: {like.classification} (Shahi & Baker 2014 score "
        f"{_fmt(like.score, '.2f')}, Tp {_fmt(like.tp_s, '.2f')} s; Baker 2007 {by_baker}); {fit.trust}"
        + (" [cached]" if cached else "")
    ]
    pair = like.pair
    if pair:
        lines.append(
            f"pulse-likeness of the station's pair over every orientation: {pair.classification}, "
            f"strongest at azimuth {pair.azimuth_deg:g} deg, Tp {pair.tp_s:.2f} s, pulse peak velocity "
            f"{pair.pulse_pgv_cm_s:.1f} cm/s"
        )
    k = fit.equivalents.kinematic
    lines.append(
        f"kinematic equivalent: {k.pulse} {k.amplitude_g:.3f} g {k.frequency_hz:.3f} Hz (the waveform fit)"
    )
    rock = fit.equivalents.rocking
    if rock is not None:
        e = rock.errors
        lines.append(
            f"rocking equivalent: {rock.pulse} {rock.amplitude_g:.3f} g {rock.frequency_hz:.3f} Hz, "
            f"equivalence error {e.fraction:.1%} of the {rock.target} (missed {e.missed:.1%}, "
            f"false alarms {e.false_alarm:.1%})" + ("; " + "; ".join(rock.at_bound) if rock.at_bound else "")
        )
    return lines


#: What each figure shows, by its file name's prefix: the caption under it.
CAPTIONS = {
    "map_": "Risk map, slenderness h/b against size 1/p: the exact verdicts on the record (blue "
    "survives, orange overturns) and the surrogate's probability of overturning, with the "
    "boundaries between the blocks that overturn and those that survive.",
    "fit_": "The record's acceleration and velocity with the equivalent pulse fitted to them.",
    "spectra_": "Rocking spectra (paper Fig. 6): theta_max/theta_c and the least PGA that overturns, "
    "against the period 2 pi / p of the block, under the record and under its equivalent pulse.",
    "history_": "Response histories of the governing scene blocks (those that overturn, then the "
    "borderline, then the largest rotation): theta/theta_c against time over the ground "
    "acceleration, the free rocking after the shaking shaded.",
    "orientation": "The worst orientation: the blocks that overturn at some azimuth of the record, "
    "and the share of azimuths that overturn each block.",
}


def caption(name: str) -> str:
    """The caption of a figure file of ours."""
    return next((text for prefix, text in CAPTIONS.items() if name.startswith(prefix)), "")
