"""evaluate: plan what a request needs, compute it in named stages, assemble the report data.

``evaluate`` is a short pipeline. Per record component: fit (the equivalent pulse), exact
map, surrogate map, scene (verdicts, margins, surrogate), spectra; then the report and the
``--fail-on`` decision. Each stage takes the component and the Request and returns its part of
the report as a typed record (``model.report``) and the work it did (``Counts``), changing
nothing it is given; the report is the typed ``Report``, encoded to JSON only by the writers.

The planner's skips (each counted in the report's ``skipped``):
- outputs that were not asked for are not computed (no exact map for a surrogate-only
  request, no spectra unless asked, no fit unless something uses the fitted pulse);
- blocks the record cannot lift (the solver reports no uplift) are not integrated;
- integration stops at overturning, and once a block rests and the rest of the record cannot
  lift it again (the solver reports ``t_quiet``; both stops are counted);
- fits and exact maps are cached by content, so a repeated run reads them back.
"""

from __future__ import annotations

import dataclasses
import datetime
import math

import numpy as np

from .._version import __version__
from ..constants import SCHEMA_VERSION, G
from ..dynamics import maps
from ..errors import RockassessError
from ..io.checks import check_ground_motion
from ..io.records import Motion, shown_name
from ..model import report as model
from ..model.codec import as_record, plain_record
from ..model.fields import ABSENT, given
from .floors import floor_components, mark_floor
from .gates import map_share
from .outputs import DEFAULT_OUTPUTS, OUTPUTS, needs, plan
from .request import (
    Artefacts,
    Assessment,
    ComponentInput,
    ComponentResult,
    Counts,
    Request,
    components_to_assess,
    make_request,
    vertical_for,
)
from .stages import (
    equivalence_target,
    exact_map_stage,
    fast_spot_check,
    fit_stage,
    history_stage,
    map_errors,
    map_sliding,
    nothing_lifts,
    orientation_stage,
    pair_pulse_likeness,
    record_map_stage,
    refine_stage,
    scene_stage,
    scene_verdicts,
    spectra_stage,
    surrogate_map_stage,
    uncertainty_stage,
    vertical_stage,
)


def assess_component(comp: ComponentInput, req: Request, say) -> ComponentResult:
    """All stages for one component: its report entry, its artefacts and the work done."""
    rec = comp.record
    entry = model.Component(
        record=as_record(model.RecordInfo, rec.describe()),
        component=rec.component,
        name=rec.name,
        fit=None,
        map=None,
        blocks=None,
        spectra=None,
    )
    art, counts, pulse = Artefacts(record=rec), Counts(), None
    still = nothing_lifts(comp, req)
    if still:
        say(f"{rec.name}: {still}")
        entry.nothing_lifts = still
        if req.scene is not None and needs(req.wanted, "needs_scene"):
            entry.blocks, counts = scene_verdicts(comp, req)
        return ComponentResult(entry, art, counts)
    if "exact-map" in req.wanted:
        say(f"{rec.name}: exact map {len(req.h_over_b)} x {len(req.inv_p_s)}")
        art.exact, done = exact_map_stage(comp, req)
        counts += done
    if comp.vertical is not None:
        entry.vertical, done = vertical_stage(comp, req, art.exact, say)
        counts += done
    scene_rows = None
    if req.scene is not None and "blocks" in req.wanted:  # the record's verdicts come first
        say(f"{rec.name}: {len(req.scene.blocks)} scene block(s)")
        scene_rows, done = scene_verdicts(comp, req)
        counts += done
    rocking_on_map = None
    if needs(req.wanted, "needs_fit"):
        exact = art.exact
        # one equivalent pulse everywhere, the map grid's; --fast computes no exact map (the
        # kinematic pulse stands, and the report says why)
        if exact is None and not req.fast:
            say(f"{rec.name}: exact map {len(req.h_over_b)} x {len(req.inv_p_s)} for the rocking equivalent")
            exact, done = exact_map_stage(comp, req)
            counts += done
        say(f"{rec.name}: fitting the equivalent pulses (kinematic, rocking)")
        target = equivalence_target(req, exact)
        fitted, done = fit_stage(comp, req, target)
        entry.fit, pulse, counts = fitted.entry, fitted.pulse, counts + done
        art.pulse, art.fit, art.fit_traces = fitted.pulse, fitted.fit, fitted.traces
        if fitted.verdicts is not None and target is not None and target.shape is not None:
            rocking_on_map = fitted.verdicts.reshape(target.shape)
    if "surrogate-map" in req.wanted:
        say(f"{rec.name}: surrogate map")
        art.surrogate, done = surrogate_map_stage(comp, req, pulse)
        counts += done
    refined = None  # the fast map's exact refinement, where one is made
    if "record-map" in req.wanted:
        say(f"{rec.name}: record-surrogate map")
        art.surrogate, done = record_map_stage(comp, req)
        counts += done
        if art.exact is None:  # a fast answer: its least sure cells settled exactly
            say(f"{rec.name}: exact refinement of the fast map")
            (refined, art.surrogate), done = refine_stage(comp, req, art.surrogate)
            counts += done
    if art.exact is not None or art.surrogate is not None:
        entry.map, done = map_stage(comp, req, art, pulse, rocking_on_map, refined, say)
        counts += done
    if req.scene is not None and needs(req.wanted, "needs_scene"):
        entry.blocks, done = scene_stage(comp, req, pulse, scene_rows, say)
        counts += done
    if entry.blocks and "blocks" in req.wanted and any(s.spreads for s in req.scene_blocks):
        say(f"{rec.name}: verdicts under uncertainty (seeded exact simulations)")
        entry.blocks, done = uncertainty_stage(comp, req, entry.blocks)
        counts += done
    if req.histories:
        say(f"{rec.name}: response histories of {len(req.scene_blocks)} scene block(s)")
        art.histories, done = history_stage(comp, req)
        counts += done
    if "spectra" in req.wanted:
        say(f"{rec.name}: spectra")
        entry.spectra, done = spectra_stage(comp, req, pulse)
        counts += done
    return ComponentResult(entry, art, counts)


def map_stage(
    comp: ComponentInput, req: Request, art: Artefacts, pulse, rocking_on_map, refined, say
) -> tuple[model.RiskMap, Counts]:
    """The component's risk map from its exact and surrogate arrays, with its honest figures:
    the errors, and on a fast answer its refinement and spot check; the sliding cells with
    --friction."""
    risk_map = maps.map_payload(req.h_over_b, req.inv_p_s, art.exact, art.surrogate)
    if art.surrogate is not None:
        risk_map.errors = (
            map_errors(pulse, req, art.exact, art.surrogate, rocking_on_map)
            if pulse is not None
            else model.MapErrors(pulse=None, surrogate=None, equivalence=None, total=None)
        )
        if art.exact is None:  # a fast answer: checked by exact simulation of a sample of cells
            if "record-map" in req.wanted:
                risk_map.refined = refined
                if refined is not None:
                    risk_map.refined_cells = np.asarray(art.surrogate.settled).tolist()
            say(f"{comp.name}: spot check of the fast map")
            risk_map.errors.spot_check, _ = fast_spot_check(comp, req, art.surrogate)
    if req.friction is not None and art.exact is not None:
        risk_map = map_sliding(comp.record, req, art.exact, risk_map)
    return risk_map, Counts()


def evaluate(
    records,
    request: Request | None = None,
    *,
    progress=None,
    on_component=None,
    vertical: bool = False,
    **options,
) -> Assessment:
    """Assess records (already read: Records, one per horizontal component, or Motions, whose
    horizontals are assessed) as ``request`` asks, and return the report.

    request: the one validated Request (``make_request``); without it, ``options`` are
    ``make_request``'s keywords (scene, outputs, fast, solver, surrogate, r, h_over_b, inv_p_s,
    fail_on, stamp, solver_options, orientations, friction, vertical, record_surrogate,
    refine_cells), and the Motions among ``records`` serve the orientation scan.
    progress: optional callable(message) called before each stage.
    on_component: optional callable(entry, artefacts) called as each component is done (its
    figures can be drawn while the next one is assessed).

    With orientations N > 0 and one station's pair of horizontals, the exact map at N azimuths
    over 0-180 degrees is reported under ``orientation`` and the governing orientation is
    assessed as one more component (its fit follows it). With vertical, each station's vertical
    is carried in the exact map, the scene verdicts and the orientation scan (Eq. 2 with
    gravity times 1 + a_v); each component then reports the map without it too. The fit,
    surrogate and spectra stay horizontal.
    Returns an Assessment: the typed report (``.report``), read as a dict report.json's data,
    with the figures' objects in ``.artefacts``.
    """
    if request is not None and not isinstance(request, Request):
        raise TypeError(
            f"evaluate's second argument is a Request (make_request), got {type(request).__name__}"
        )
    items = list(records)
    motions = [m for m in items if isinstance(m, Motion)]
    with_vertical = request.with_vertical if request is not None else bool(vertical)
    records = [check_ground_motion(r) for r in components_to_assess(items, with_vertical=with_vertical)]
    if not records:
        raise RockassessError(
            "no horizontal record component to evaluate (vertical components are not assessed for rocking)"
        )
    req = request if request is not None else make_request(motions=motions, vertical=vertical, **options)
    if "exact-map" in req.wanted or needs(req.wanted, "needs_fit"):  # the fit's target is an exact map too
        for rec in records:
            maps.check_map_work(f"{shown_name(rec.source)}: {rec.name}", rec.npts, len(req.grid))
    verticals = vertical_for(items, records) if req.with_vertical else [None] * len(records)
    say = progress or (lambda _msg: None)
    done = on_component or (lambda _entry, _artefacts: None)
    comps = [ComponentInput(r, v) for r, v in zip(records, verticals, strict=True)]
    if req.building is not None:  # one component per floor the blocks stand on
        results = []
        floors = floor_components(comps, req)
        records = [comp.record for comp, _, _ in floors]
        for comp, sub, fm in floors:
            say(f"{comp.name}: floor motion (PFA {fm.pfa_g:.3g} g, {fm.amplification:.2f} x the PGA)")
            res = assess_component(comp, sub, say)
            mark_floor(res.entry, comp, fm, sub)
            res.artefacts.floor = fm
            results.append(res)
            done(res.entry, res.artefacts)
    else:
        results = []
        for comp in comps:
            results.append(assess_component(comp, req, say))
            done(results[-1].entry, results[-1].artefacts)
    orientation = None
    if req.orientations:
        orientation, governing_comp, work = orientation_stage(motions[0], req, verticals[0], say)
        more = assess_component(governing_comp, req, say)  # the fit follows it
        more.entry.governing_orientation = True
        results.append(dataclasses.replace(more, counts=more.counts + work))
        done(more.entry, more.artefacts)
    components = [res.entry for res in results]
    _pair_pulse_likeness(motions, records, components)
    report = assemble(req, components, sum((res.counts for res in results), Counts()))
    if orientation is not None:
        report.orientation = orientation
    if req.condition is not None:
        req.condition.decide(report)  # the verdict recorded: the report, each case that trips it
    return Assessment(plain_record(report), [res.artefacts for res in results])


def _pair_pulse_likeness(motions, records, components: list[model.Component]) -> None:
    """Each fitted component's pulse-likeness gains its station pair's (over every orientation),
    only where a fit is reported: a fast answer has none, and the pair's CWT would cost it time."""
    pairs = pair_pulse_likeness(motions) if any(c.fit for c in components) else {}
    for rec, c in zip(records, components, strict=False):
        if rec.name in pairs and c.fit:
            c.fit.pulse_likeness.pair = dataclasses.replace(pairs[rec.name])  # its own copy


def assemble(req: Request, components: list[model.Component], counts: Counts) -> model.Report:
    """The typed report from the components and the work done."""
    uses_surrogate = needs(req.wanted, "needs_surrogate")
    report = model.Report(
        schema_version=SCHEMA_VERSION,
        tool=model.Tool(name="rockassess", version=__version__),
        created=(datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds") if req.stamp else None),
        inputs=model.Inputs(
            records=sorted({c.record.source for c in components}),
            scene=req.scene.path if req.scene else None,
            outputs=list(req.wanted),  # type: ignore[arg-type]  # the planner's names: the schema's enum
            solver=req.solver,
            surrogate=req.surrogate if uses_surrogate else None,
            r=req.r if req.r is not None else "Housner (Eq. 4) per block",
            g_m_s2=G,
            vertical=req.with_vertical,
            borderline=req.borderline if "margin" in req.wanted else ABSENT,
            margin_scan=req.margin_scan if "margin" in req.wanted else ABSENT,
        ),
        components=components,
        governing=governing(components),
        skipped=model.Skipped(
            **dataclasses.asdict(counts), not_computed=[o for o in OUTPUTS if o not in req.wanted]
        ),
        summary=summary(components),
    )
    return report


def governing(components: list[model.Component]) -> model.Governing:
    """The component that governs: smallest margin, else most overturned blocks or map cells."""

    def key(c: model.Component):
        if c.blocks:
            found = [m for b in c.blocks if (m := b.margin) is not None and given(m)]
            over = sum(bool(b.overturned) for b in c.blocks)
            return (
                over,
                -min(found) if found else -math.inf,
            ), "scene blocks overturned, then smallest margin"
        if c.map and c.map.exact_overturned is not None:
            return (c.map.overturned_fraction, 0.0), "largest overturned share of the exact map"
        if c.map and c.map.surrogate_probability is not None:
            prob = np.asarray(c.map.surrogate_probability)
            return (float(np.mean(prob > 0.5)), 0.0), "largest overturned share of the surrogate map"
        return (0.0, 0.0), "no comparable output"

    scored = [(key(c), c.name) for c in components]
    (best_key, reason), name = max(scored, key=lambda s: s[0][0])
    return model.Governing(component=name, reason=reason)


def summary(components: list[model.Component]) -> model.Summary:
    """Headline numbers that a CI gate reads: scene blocks that overturn (named), the highest
    surrogate probability, the largest overturned share of a map, the largest error a fast
    map's spot check estimates, surrogate disagreements."""
    overturned, named, probs, shares, disagree, fast_errors = [], [], [], [], [], []
    near: list[str] = []
    for c in components:
        for b in c.blocks or []:
            if b.borderline:
                near.append(f"{c.name}: {b.name}")
            if b.overturned is not ABSENT:
                overturned.append(bool(b.overturned))
                if b.overturned:
                    named.append(f"{c.name}: {b.name}")
            if b.surrogate_probability is not ABSENT:
                probs.append(b.surrogate_probability)
            if b.disagrees:
                disagree.append(f"{c.name}: {b.name}")
        if not c.blocks and c.map:
            if c.map.exact_overturned is not None:
                overturned.append(bool(np.any(c.map.exact_overturned)))
            if c.map.surrogate_probability is not None:
                probs.append(float(np.max(c.map.surrogate_probability)))
        if c.map:
            shares.append(map_share(c.map))
            check = c.map.errors.spot_check if given(c.map.errors) else ABSENT
            if given(check) and check.error.estimate is not None:
                fast_errors.append(check.error.estimate)
    return model.Summary(
        any_overturned=any(overturned) if overturned else None,
        overturned_blocks=named,
        max_surrogate_probability=max(probs) if probs else None,
        max_map_share=max((x for x in shares if x is not None), default=None),
        max_fast_error=max(fast_errors, default=None),
        disagreements=disagree,
        components=len(components),
        borderline_blocks=near
        if any(given(b.borderline) for c in components for b in c.blocks or [])
        else ABSENT,
    )


__all__ = [
    "Counts",
    "DEFAULT_OUTPUTS",
    "Assessment",
    "Request",
    "SCHEMA_VERSION",
    "assemble",
    "assess_component",
    "evaluate",
    "governing",
    "make_request",
    "plan",
    "summary",
]
