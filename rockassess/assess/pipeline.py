"""evaluate: plan what a request needs, compute it in named stages, assemble the report data.

``evaluate`` is a short pipeline. Per record component: fit (the equivalent pulse), exact
map, surrogate map, scene (verdicts, margins, surrogate), spectra; then the report and the
``--fail-on`` decision. Each stage is a function of plain inputs that returns its part of
the report and the work it did (``Counts``); nothing is accumulated in a shared dict.

The planner's skips (each counted in ``report["skipped"]``):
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
from ..equivalent.traces import fit_traces
from ..errors import RockassessError
from ..io.checks import check_ground_motion
from ..io.records import Motion, shown_name
from .gates import check_gate, evaluate_condition, map_share
from .outputs import DEFAULT_OUTPUTS, OUTPUTS, needs, plan
from .request import Assessment, Counts, Request, components_to_assess, make_request, vertical_for
from .stages import (
    equivalence_target,
    exact_map_stage,
    fast_spot_check,
    fit_stage,
    map_errors,
    map_sliding,
    nothing_lifts,
    orientation_stage,
    pair_pulse_likeness,
    refine_stage,
    scene_stage,
    scene_verdicts,
    spectra_stage,
    surrogate_map_stage,
    vertical_stage,
)


def assess_component(rec, req: Request, say):
    """All stages for one component: its report entry, its artefacts and the work done."""
    entry = {
        "record": rec.describe(),
        "component": rec.component,
        "name": rec.name,
        "fit": None,
        "map": None,
        "blocks": None,
        "spectra": None,
    }
    art = {"record": rec, "pulse": None, "fit": None, "exact": None, "surrogate": None}
    counts, pulse = Counts(), None
    still = nothing_lifts(rec, req)
    if still:
        say(f"{rec.name}: {still}")
        entry["nothing_lifts"] = still
        if req.scene is not None and needs(req.wanted, "needs_scene"):
            entry["blocks"], counts = scene_verdicts(
                rec, req.scene.blocks, req.solver, req.simulate_options()
            )
        return entry, art, counts
    if "exact-map" in req.wanted:
        say(f"{rec.name}: exact map {len(req.h_over_b)} x {len(req.inv_p_s)}")
        art["exact"], done = exact_map_stage(rec, req)
        counts += done
    if req.vertical is not None:
        entry["vertical"], done = vertical_stage(rec, req, art["exact"], say)
        counts += done
    scene_rows = None
    if req.scene is not None and "blocks" in req.wanted:  # the record's verdicts come first
        say(f"{rec.name}: {len(req.scene.blocks)} scene block(s)")
        scene_rows, done = scene_verdicts(rec, req.scene.blocks, req.solver, req.simulate_options())
        counts += done
    rocking_on_map = None
    if needs(req.wanted, "needs_fit"):
        exact = art["exact"]
        # one equivalent pulse everywhere, the map grid's; --fast computes no exact map (the
        # kinematic pulse stands, and the report says why)
        if exact is None and not req.fast:
            say(f"{rec.name}: exact map {len(req.h_over_b)} x {len(req.inv_p_s)} for the rocking equivalent")
            exact, done = exact_map_stage(rec, req)
            counts += done
        say(f"{rec.name}: fitting the equivalent pulses (kinematic, rocking)")
        target = equivalence_target(req, exact)
        entry["fit"], pulse, art["fit"], verdicts, done = fit_stage(rec, req, target)
        art["pulse"], counts = pulse, counts + done
        art["fit_traces"] = fit_traces(rec, entry["fit"])  # what the fit figure draws
        if verdicts is not None and target.shape is not None:
            rocking_on_map = verdicts.reshape(target.shape)
    if "surrogate-map" in req.wanted:
        say(f"{rec.name}: surrogate map")
        art["surrogate"] = surrogate_map_stage(pulse, req)
    refined = None  # the fast map's exact refinement, where one is made
    if "record-map" in req.wanted:
        say(f"{rec.name}: record-surrogate map")
        art["surrogate"] = maps.record_surrogate_map(
            rec, req.h_over_b, req.inv_p_s, req.r, req.record_surrogate
        )
        if art["exact"] is None:  # a fast answer: its least sure cells settled exactly
            say(f"{rec.name}: exact refinement of the fast map")
            refined, art["surrogate"] = refine_stage(rec, req, art["surrogate"])
    if art["exact"] is not None or art["surrogate"] is not None:
        entry["map"] = maps.map_payload(req.h_over_b, req.inv_p_s, art["exact"], art["surrogate"])
        if art["surrogate"] is not None:
            entry["map"]["errors"] = (
                map_errors(pulse, req, art["exact"], art["surrogate"], rocking_on_map)
                if pulse is not None
                else {"pulse": None, "surrogate": None, "equivalence": None, "total": None}
            )
            if art["exact"] is None:  # a fast answer: checked by exact simulation of a sample of cells
                if "record-map" in req.wanted:
                    entry["map"]["refined"] = refined
                    if refined is not None:
                        entry["map"]["refined_cells"] = np.asarray(art["surrogate"]["settled"]).tolist()
                say(f"{rec.name}: spot check of the fast map")
                entry["map"]["errors"]["spot_check"] = fast_spot_check(rec, req, art["surrogate"])
        if req.friction is not None and art["exact"] is not None:
            entry["map"].update(map_sliding(rec, req, art["exact"]))
    if req.scene is not None and needs(req.wanted, "needs_scene"):
        entry["blocks"], done = scene_stage(rec, pulse, req, scene_rows)
        counts += done
    if "spectra" in req.wanted:
        say(f"{rec.name}: spectra")
        entry["spectra"] = spectra_stage(rec, pulse)
    return entry, art, counts


def evaluate(
    records,
    scene=None,
    outputs=None,
    *,
    fast: bool = False,
    solver: str = "exact",
    surrogate: str = "rocknet",
    r: float | None = None,
    h_over_b=None,
    inv_p_s=None,
    fail_on: str | None = None,
    progress=None,
    stamp: bool = True,
    solver_options: dict | None = None,
    orientations: int = 0,
    friction: float | None = None,
    vertical: bool = False,
    record_surrogate: str = "recordnet",
    refine_cells: int | None = None,
) -> Assessment:
    """Assess records (already read: Records, one per horizontal component, or Motions, whose
    horizontals are assessed) and return the report.

    scene: a Scene (blocks and outputs) or None for the default map and spectra.
    fail_on: a --fail-on condition ('overturn' or 'probability>X'), decided here and stated
    in ``report["fail_on"]``. progress: optional callable(message) called before each stage.
    stamp: record the creation time (off for results that must compare equal across runs).
    solver_options: accuracy settings of the solver for the map and the scene verdicts.
    orientations: with N > 0 and one station's pair of horizontals, the exact map at N azimuths
    over 0-180 degrees, reported under ``orientation``; the governing orientation is assessed
    as one more component (its fit follows it).
    friction: a friction coefficient for the map: cells where sliding may govern are flagged.
    vertical: carry each station's vertical component in the exact map, the scene verdicts
    and the orientation scan (Eq. 2 with gravity times 1 + a_v); each component then reports
    the map without it too (``vertical``). The fit, surrogate and spectra stay horizontal.
    refine_cells: the cells of a fast record-surrogate map settled by exact simulation where
    the surrogate is least sure (``refine``; None: 1/9 of the map, 0: none); more, up to a
    third of the map, while its mistakes' front still runs.
    Returns an Assessment: the JSON-ready report data, with the plots' objects in ``report.artefacts``.
    """
    items = list(records)
    records = [check_ground_motion(r) for r in components_to_assess(items, with_vertical=vertical)]
    if not records:
        raise RockassessError(
            "no horizontal record component to evaluate (vertical components are not assessed for rocking)"
        )
    condition = evaluate_condition(fail_on, scene is not None)
    motions = [m for m in items if isinstance(m, Motion)]
    req = make_request(
        scene=scene,
        outputs=outputs,
        fast=fast,
        solver=solver,
        surrogate=surrogate,
        r=r,
        h_over_b=h_over_b,
        inv_p_s=inv_p_s,
        solver_options=solver_options,
        record_surrogate=record_surrogate,
        refine_cells=refine_cells,
        orientations=orientations,
        motions=motions,
        friction=friction,
        with_vertical=vertical,
    )
    check_gate(condition, req.wanted)
    if "exact-map" in req.wanted or needs(req.wanted, "needs_fit"):  # the fit's target is an exact map too
        for rec in records:
            maps.check_map_work(f"{shown_name(rec.source)}: {rec.name}", rec.npts, len(req.grid))
    verticals = vertical_for(items, records) if vertical else [None] * len(records)
    say = progress or (lambda _msg: None)
    components, artefacts, counts = [], [], Counts()
    for rec, vert in zip(records, verticals, strict=True):
        entry, art, done = assess_component(rec, dataclasses.replace(req, vertical=vert), say)
        components.append(entry)
        artefacts.append(art)
        counts += done
    orientation = None
    if req.orientations:
        req = dataclasses.replace(req, vertical=verticals[0] if vertical else None)
        orientation, governing_rec, done = orientation_stage(motions[0], req, say)
        entry, art, more = assess_component(governing_rec, req, say)  # the fit follows it
        entry["governing_orientation"] = True
        components.append(entry)
        artefacts.append(art)
        counts += done + more
    # only where a fit is reported: a fast answer has none, and the pair's CWT would cost it time
    pairs = pair_pulse_likeness(motions) if any(entry.get("fit") for entry in components) else {}
    for rec, entry in zip(records, components, strict=False):  # the pair's verdict beside each one's
        if rec.name in pairs and entry.get("fit"):
            entry["fit"]["pulse_likeness"] = {**entry["fit"]["pulse_likeness"], "pair": pairs[rec.name]}
    report = assemble(req, components, counts, stamp)
    if orientation is not None:
        report["orientation"] = orientation
    if condition is not None:
        condition.decide(report)  # the verdict recorded: the report, each case that trips it
    return Assessment(report, artefacts)


def assemble(req: Request, components: list[dict], counts: Counts, stamp: bool) -> dict:
    """The report's data from the components and the work done."""
    uses_surrogate = needs(req.wanted, "needs_surrogate")
    report = {
        "schema_version": SCHEMA_VERSION,
        "tool": {"name": "rockassess", "version": __version__},
        "created": (datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds") if stamp else None),
        "inputs": {
            "records": sorted({c["record"]["source"] for c in components}),
            "scene": req.scene.path if req.scene else None,
            "outputs": list(req.wanted),
            "solver": req.solver,
            "surrogate": req.surrogate if uses_surrogate else None,
            "r": req.r if req.r is not None else "Housner (Eq. 4) per block",
            "g_m_s2": G,
            "vertical": req.with_vertical,
        },
        "components": components,
        "governing": governing(components),
        "skipped": {
            **dataclasses.asdict(counts),
            "not_computed": [o for o in OUTPUTS if o not in req.wanted],
        },
    }
    report["summary"] = summary(report)
    return report


def governing(components: list[dict]) -> dict:
    """The component that governs: smallest margin, else most overturned blocks or map cells."""

    def key(c):
        if c["blocks"]:
            margins = [b.get("margin") for b in c["blocks"] if b.get("margin") is not None]
            over = sum(bool(b.get("overturned")) for b in c["blocks"])
            return (
                over,
                -min(margins) if margins else -math.inf,
            ), "scene blocks overturned, then smallest margin"
        if c["map"] and c["map"]["exact_overturned"] is not None:
            return (c["map"]["overturned_fraction"], 0.0), "largest overturned share of the exact map"
        if c["map"] and c["map"]["surrogate_probability"] is not None:
            prob = np.asarray(c["map"]["surrogate_probability"])
            return (float(np.mean(prob > 0.5)), 0.0), "largest overturned share of the surrogate map"
        return (0.0, 0.0), "no comparable output"

    scored = [(key(c), c["name"]) for c in components]
    (best_key, reason), name = max(scored, key=lambda s: s[0][0])
    return {"component": name, "reason": reason}


def summary(report: dict) -> dict:
    """Headline numbers that a CI gate reads: scene blocks that overturn (named), the highest
    surrogate probability, the largest overturned share of a map, the largest error a fast
    map's spot check estimates, surrogate disagreements."""
    overturned, named, probs, shares, disagree, fast_errors = [], [], [], [], [], []
    for c in report["components"]:
        for b in c["blocks"] or []:
            if "overturned" in b:
                overturned.append(bool(b["overturned"]))
                if b["overturned"]:
                    named.append(f"{c['name']}: {b['name']}")
            if "surrogate_probability" in b:
                probs.append(b["surrogate_probability"])
            if b.get("disagrees"):
                disagree.append(f"{c['name']}: {b['name']}")
        if not c["blocks"] and c["map"]:
            if c["map"]["exact_overturned"] is not None:
                overturned.append(bool(np.any(c["map"]["exact_overturned"])))
            if c["map"]["surrogate_probability"] is not None:
                probs.append(float(np.max(c["map"]["surrogate_probability"])))
        if c["map"]:
            shares.append(map_share(c["map"]))
            check = (c["map"].get("errors") or {}).get("spot_check")
            if check and check["error"]["estimate"] is not None:
                fast_errors.append(check["error"]["estimate"])
    return {
        "any_overturned": any(overturned) if overturned else None,
        "overturned_blocks": named,
        "max_surrogate_probability": max(probs) if probs else None,
        "max_map_share": max((x for x in shares if x is not None), default=None),
        "max_fast_error": max(fast_errors, default=None),
        "disagreements": disagree,
        "components": len(report["components"]),
    }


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
