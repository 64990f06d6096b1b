"""The stages of evaluate, each a function of its inputs returning its part of the report as a typed
record (``model.report``) and the work it did (``Counts``), changing nothing it is given: the exact
map, the fits and the rocking equivalent, the surrogate maps, their refinement and spot check, the
scene's verdicts and margins, sliding, the vertical, the orientation scan, the rocking spectra."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Literal

import numpy as np

from ..dynamics import maps
from ..dynamics.histories import response_history
from ..dynamics.maps import ExactMap, SurrogateMap
from ..dynamics.margins import borderline, margins, overturns_at_one
from ..dynamics.simulate import get_solver, simulate
from ..dynamics.sliding import sliding_check, sliding_governs
from ..equivalent.equivalence import PULSE_FIELDS, Target, errors, net_velocity_note, rocking_equivalent
from ..equivalent.fitting import (
    agreement_blocks,
    fit_pulse,
    fitted_pulse,
)
from ..equivalent.rocking_spectra import rocking_spectra
from ..equivalent.traces import fit_traces
from ..model import report as model
from ..model.block import Blocks
from ..model.codec import as_record
from ..model.fields import ABSENT, given
from ..surrogate.contract import get_surrogate, predict
from .outputs import needs
from .request import ComponentInput, Counts, Request
from .uncertainty import UNCERTAIN_BAND, estimate


def pair_pulse_likeness(motions) -> dict[str, model.PulseLikeness]:
    """Where a station's two horizontals are given, their pulse-likeness over every orientation
    (Shahi & Baker 2014), to stand beside each component's own: {component name: the pair's
    indicator}, its orientation also as an azimuth (degrees clockwise from north, 0-180), with
    Tp and the pulse's peak velocity."""
    from ..equivalent.pulse_likeness import cached_pulse_indicator

    found = {}
    for motion in motions:
        if len(motion.horizontals) != 2:
            continue
        a, b = motion.horizontals
        pair = as_record(model.PulseLikeness, cached_pulse_indicator([a, b]))
        alpha, beta = motion.azimuths_deg()
        turn = 1.0 if (beta - alpha) % 360.0 == 90.0 else -1.0  # from the first toward the second
        pair.azimuth_deg = float((alpha + turn * (pair.orientation_deg or 0.0)) % 180.0)
        pair.azimuths_assumed = bool(motion.assumed_azimuths)
        found[a.name] = found[b.name] = pair
    return found


@dataclass
class Fitted:
    """What the fit stage hands on beside the report's Fit: the pulse that stands for the record,
    the waveform fit, the rocking pulse's exact verdicts on the target (or None) and the fit
    figure's traces."""

    entry: model.Fit
    pulse: object
    fit: object
    verdicts: np.ndarray | None
    traces: object


def fit_stage(comp: ComponentInput, req: Request, target=None) -> tuple[Fitted, Counts]:
    """The two equivalent pulses: the kinematic one (the waveform fit, among the types the
    surrogate answers when one is used) and, where the record's exact verdicts exist
    (``target``: the map's cells or the scene's blocks), the rocking one (``equivalence``),
    which then stands for the record. Returns the report's Fit with what the later stages use
    (``Fitted``), and the work done."""
    rec = comp.record
    names = get_surrogate(req.surrogate).pulses if needs(req.wanted, "needs_surrogate") else None
    fit = fit_pulse(rec, names, rocking=False)
    best = fit.fits[0]
    kinematic = {k: best[k] for k in PULSE_FIELDS}
    rocking, verdicts, cached = None, None, int(fit.cached)
    if target is not None and rec.pga_g > 0:
        found = rocking_equivalent(rec, target, fit.fits, surrogate=req.surrogate, **req.solver_options)
        rocking, verdicts, cached = found.fields, found.verdicts, cached + int(found.cached)
    used = rocking or kinematic
    why = "--fast computes no exact map" if req.fast else "the record has no acceleration"
    pulse = fitted_pulse(used)
    stands = as_record(model.PulseFit, {k: used[k] for k in PULSE_FIELDS})
    entry = model.Fit(
        best=stands.pulse,
        pulse=stands,
        rocking=None if rocking is None else as_record(model.RockingFit, rocking),
        kinematic=as_record(model.PulseFit, kinematic),
        stands_for_record="rocking" if rocking else "kinematic",
        rocking_note=None
        if rocking
        else f"{why} to match a rocking equivalent to: the kinematic pulse stands for the record",
        motion_note=(net_velocity_note(rec, pulse) or ABSENT) if rocking else ABSENT,
        quality=as_record(model.FitQuality, best["quality"]),
        pulse_likeness=as_record(model.PulseLikeness, fit.pulse_likeness),
        trust=fit.trust,
        alternatives=[
            as_record(model.OtherPulse, {k: f[k] for k in ("pulse", "amplitude_g", "frequency_hz")})
            for f in fit.fits[1:]
        ],
    )
    traces = fit_traces(rec, {"rocking": rocking, "kinematic": kinematic})  # what the fit figure draws
    return Fitted(entry, pulse, fit, verdicts, traces), Counts(cached_fits=cached)


def exact_map_stage(comp: ComponentInput, req: Request) -> tuple[ExactMap, Counts]:
    """The exact verdicts over the grid (cached by content) and the work they took."""
    exact = maps.exact_map(
        comp.record, req.h_over_b, req.inv_p_s, r=req.r, solver=req.solver, **comp.simulate_options(req)
    )
    if exact.cached:
        return exact, Counts(no_uplift_blocks=exact.no_uplift, cached_maps=1)
    return exact, Counts(
        no_uplift_blocks=exact.no_uplift,
        integrated_blocks=exact.integrated,
        stopped_at_overturn=exact.stopped_at_overturn,
        stopped_at_rest=exact.stopped_at_rest,
    )


def surrogate_map_stage(comp: ComponentInput, req: Request, pulse) -> tuple[SurrogateMap, Counts]:
    """The pulse surrogate's map on the equivalent pulse (no exact work)."""
    found = maps.surrogate_map(pulse, req.h_over_b, req.inv_p_s, r=req.r, surrogate=req.surrogate)
    return found, Counts()


def record_map_stage(comp: ComponentInput, req: Request) -> tuple[SurrogateMap, Counts]:
    """The record surrogate's map, answered from the record itself (no exact work)."""
    found = maps.record_surrogate_map(comp.record, req.h_over_b, req.inv_p_s, req.r, req.record_surrogate)
    return found, Counts()


def _blocks_table(scene_blocks) -> Blocks:
    return Blocks.of([s.block for s in scene_blocks])


def _row(s) -> model.BlockVerdict:
    """A scene block's row, its geometry only."""
    return model.BlockVerdict(name=s.name, **s.block.as_dict())


def scene_verdicts(comp: ComponentInput, req: Request) -> tuple[list[model.BlockVerdict], Counts]:
    """Verdict, mode and theta_max/theta_c per scene block (a BlockVerdict each), and the work it took."""
    scene_blocks = req.scene_blocks
    res = simulate(_blocks_table(scene_blocks), comp.record, req.solver, **comp.simulate_options(req))
    lifted = np.isfinite(res.t_uplift)
    ratios = np.asarray(res.get("friction_ratio", np.full(lifted.size, np.nan)), float)
    rows = []
    for i, s in enumerate(scene_blocks):
        row = _row(s)
        row.uplifts, row.overturned = bool(lifted[i]), bool(res.overturned[i])
        row.mode, row.impacts = res.mode[i], int(res.impacts[i])
        row.theta_max_ratio = float(res.theta_max_ratio[i])
        row.friction_ratio = float(ratios[i]) if np.isfinite(ratios[i]) else None
        if s.friction is not None:
            row.sliding = as_record(
                model.Sliding, sliding_check(comp.record, s.block, s.friction, ratios[i], row.overturned)
            )
        rows.append(row)
    quiet = np.isfinite(res.get("t_quiet", np.full(lifted.size, np.nan))) & lifted
    return rows, Counts(
        no_uplift_blocks=int(np.sum(~lifted)),
        integrated_blocks=int(np.sum(lifted)),
        stopped_at_overturn=int(np.sum(res.overturned)),
        stopped_at_rest=int(np.sum(quiet)),
    )


def uncertainty_stage(comp: ComponentInput, req: Request, rows: list) -> tuple[list, Counts]:
    """The rows with, for each scene block that has spreads, its verdict under uncertainty
    (``uncertainty.estimate``: seeded exact simulations, batched over every uncertain block);
    new rows, those given are left as they were. Its draws are not among the report's counted
    integrations (those of the maps and the verdicts)."""
    options = comp.simulate_options(req)
    found = {
        e.name: e
        for e in estimate(
            req.scene_blocks, lambda blocks: simulate(blocks, comp.record, req.solver, **options), req.samples
        )
    }
    out = []
    for s, row in zip(req.scene_blocks, rows, strict=True):
        row = dataclasses.replace(row)
        e = found.get(s.name)
        if e is not None:
            p, (lo, hi) = e.probability, e.interval
            verdict: Literal["overturns", "survives", "uncertain"] = (
                "overturns" if p > UNCERTAIN_BAND[1] else "survives" if p < UNCERTAIN_BAND[0] else "uncertain"
            )
            effects = e.effects()
            moves = (
                effects[0][0] if effects and abs(np.nan_to_num(effects[0][2] - effects[0][1])) > 0 else None
            )
            row.uncertainty = model.Uncertainty(
                probability=p,
                low=lo,
                high=hi,
                confidence=0.95,
                samples=e.samples,
                seed=e.seed,
                verdict=verdict,
                moves_most=moves,
                parameters=[
                    model.ParameterEffect(
                        parameter=name,
                        spread=s.spreads[name].words(" m" if name in ("b", "h", "width", "height") else ""),
                        p_below_median=None if np.isnan(a) else a,
                        p_above_median=None if np.isnan(b) else b,
                    )
                    for name, a, b in effects
                ],
                note=f"P(overturn) = {p:.2f} (95 % {lo:.2f}-{hi:.2f}, {e.samples} exact simulations)"
                + (": the verdict is uncertain" if verdict == "uncertain" else f": it {verdict}")
                + (f"; {moves} moves it most" if moves else ""),
            )
            mu = e.drawn.get("friction", None if s.friction is None else np.full(e.samples, s.friction))
            if mu is not None:
                before, during = sliding_governs(
                    e.theta_c, mu, comp.record.pga_g, e.friction_ratio, e.overturned
                )
                row.uncertainty.sliding_probability = float(np.mean(before | during))
        out.append(row)
    return out, Counts()


def history_stage(comp: ComponentInput, req: Request) -> tuple[list, Counts]:
    """Each scene block's response history under the component (``dynamics.histories``):
    (name, History) per block, for the report's files and figure."""
    options = comp.simulate_options(req)
    found = [
        (s.name, response_history(s.block, comp.record, req.solver, **options)) for s in req.scene_blocks
    ]
    return found, Counts()


def map_sliding(record, req: Request, exact: ExactMap, risk_map: model.RiskMap) -> model.RiskMap:
    """The map with, per cell, whether sliding may govern for friction ``req.friction``
    (``sliding_governs``): a copy; ``risk_map`` is left as it was given."""
    mu = req.friction
    if mu is None:
        return risk_map
    tc = np.arctan(1.0 / np.asarray(req.h_over_b))[:, None] * np.ones(len(req.inv_p_s))[None, :]
    before, during = sliding_governs(tc, mu, record.pga_g, exact.friction_ratio, exact.overturned)
    flag = before | during
    return dataclasses.replace(
        risk_map,
        friction_mu=mu,
        sliding_may_govern=flag.tolist(),
        sliding_fraction=float(flag.mean()),
        sliding_note="cells where the block slides before it can uplift (mu < tan theta_c and PGA > mu g) "
        "or where a surviving block's rocking needs more friction than mu; the verdicts "
        "are those of pure rocking",
    )


def scene_stage(
    comp: ComponentInput, req: Request, pulse, rows=None, say=None
) -> tuple[list[model.BlockVerdict], Counts]:
    """The scene's rows: verdicts (``rows``, from scene_verdicts, when asked), margins and
    surrogate probabilities, as asked; new rows, those given are left as they were.
    say: optional callable(message) told of the margin scan's rounds."""
    scene_blocks = req.scene_blocks
    rows = [_row(s) for s in scene_blocks] if rows is None else [dataclasses.replace(r) for r in rows]
    if "margin" in req.wanted:
        found = margins(
            comp.record, _blocks_table(scene_blocks), req.solver, req.borderline, say, req.margin_scan
        )
        for row, m in zip(rows, found, strict=True):
            row.margin, row.margin_note = m.margin, m.margin_note
            row.overturning_factors, row.verdict_band = m.overturning_factors, m.verdict_band
            over = row.overturned if given(row.overturned) else overturns_at_one(row.overturning_factors)
            row.borderline, row.borderline_note = borderline(row.verdict_band, bool(over), req.borderline)
    if "surrogate" in req.wanted:
        res = predict(_blocks_table(scene_blocks), pulse, req.surrogate)
        for row, pr, dom in zip(rows, res.probability, res.in_domain, strict=True):
            row.surrogate_probability, row.surrogate_in_domain = float(pr), bool(dom)
            if row.overturned is not ABSENT:
                row.disagrees = bool((pr > 0.5) != row.overturned)
    return rows, Counts()


def equivalence_target(req: Request, exact: ExactMap | None) -> Target | None:
    """What the rocking equivalent must reproduce: the exact verdicts on the map's grid, whatever
    the outputs (a scene's few blocks do not pin a pulse down, and one record has one equivalent
    pulse: the same for its map, its scene's surrogate probabilities and ``rockassess fit``)."""
    return None if exact is None else Target.of_map(req.grid, exact.overturned)


def map_errors(
    pulse, req: Request, exact: ExactMap | None, surrogate: SurrogateMap, rocking_on_map=None
) -> model.MapErrors:
    """The map's three honest figures, each as shares of cells (fraction = missed + false_alarm):
    equivalence (exact map of the pulse against the record's), surrogate (the surrogate's map
    against the pulse's exact map) and total (the surrogate against the record's exact map)."""
    if rocking_on_map is None:  # the pulse's exact map (cheap: a pulse, not a record)
        blocks = req.grid
        rocking_on_map = np.asarray(
            simulate(blocks, pulse, req.solver, **req.solver_options).overturned, bool
        ).reshape(len(req.h_over_b), len(req.inv_p_s))
    said = np.asarray(surrogate.probability) > 0.5

    def shares(a, b) -> model.Shares:  # the weight the search minimises is not a share of cells
        return dataclasses.replace(as_record(model.Shares, errors(a, b)), weighted=ABSENT)

    return model.MapErrors(
        pulse=pulse.name,
        surrogate=shares(said, rocking_on_map),
        equivalence=None if exact is None else shares(rocking_on_map, exact.overturned),
        total=None if exact is None else shares(said, exact.overturned),
    )


def refine_stage(
    comp: ComponentInput, req: Request, surrogate: SurrogateMap
) -> tuple[tuple[model.Refined | None, SurrogateMap], Counts]:
    """Settle the record-surrogate map's least sure cells and its mistakes' neighbours by exact
    simulation (``refine.refine``): the refinement's record (None when no cell is to be refined)
    and a new surrogate map whose settled cells hold the exact 1 or 0; ``surrogate`` is left
    as it was given."""
    from .refine import default_budget, default_ceiling, refine

    prob = np.asarray(surrogate.probability, float)
    budget = default_budget(prob.size) if req.refine_cells is None else min(req.refine_cells, prob.size)
    if budget <= 0:
        return (None, surrogate), Counts()
    blocks = req.grid
    done = refine(
        comp.record,
        blocks,
        prob,
        budget,
        req.solver,
        comp.simulate_options(req),
        ceiling=max(budget, default_ceiling(prob.size)),
    )
    settled = dataclasses.replace(
        surrogate,
        probability=np.where(done.settled, done.overturned.astype(float), prob),
        settled=done.settled,
    )
    refined = model.Refined(
        cells=done.cells,
        budget=done.budget,
        changed=done.changed,
        rounds=done.rounds,
        time_s=done.time_s,
        method="exact simulation of the least sure cells, then of the neighbours of each cell the "
        "surrogate had wrong, within the budget (rockassess.assess.refine)",
    )
    return (refined, settled), Counts()


def fast_spot_check(
    comp: ComponentInput, req: Request, surrogate: SurrogateMap
) -> tuple[model.SpotCheck, Counts]:
    """The fast map's error, measured by the exact solver on a seeded sample of its cells
    (``spotcheck.spot_check``); cells settled by the refinement are exact already."""
    from .spotcheck import spot_check

    blocks = req.grid
    said = np.asarray(surrogate.probability) > 0.5
    options = comp.simulate_options(req)
    found = spot_check(comp.record, blocks, said, req.solver, options, settled=surrogate.settled)
    return as_record(model.SpotCheck, found), Counts()


def spectra_stage(comp: ComponentInput, req: Request, pulse) -> tuple[model.RockingSpectra, Counts]:
    """Paper Fig. 6: theta_max/theta_c and minimum overturning PGA against T_p, record vs pulse
    (``equivalent.rocking_spectra``, cached by content)."""
    return as_record(model.RockingSpectra, rocking_spectra(comp.record, pulse)), Counts()


def vertical_stage(
    comp: ComponentInput, req: Request, exact: ExactMap | None, say
) -> tuple[model.VerticalCarried, Counts]:
    """What the component's vertical changes: the exact map without it (one more map), the
    overturned shares with and without it and the cells whose verdict it changes."""
    vertical = comp.vertical
    assert vertical is not None, "vertical_stage is for a component that carries its vertical"
    entry = model.VerticalCarried(
        component=vertical.component,
        pga_g=float(vertical.pga_g),
        carried_in=[
            o
            for o in ("exact-map", "blocks", "orientation")
            if o in req.wanted or (o == "orientation" and req.orientations)
        ],
        not_in="the fitted pulse, the surrogate and the spectra",
        sign="positive upwards: an upward ground acceleration adds to gravity",
    )
    if exact is None:
        return entry, Counts()
    say(f"{comp.name}: exact map without the vertical")
    alone, done = exact_map_stage(ComponentInput(comp.record), req)
    with_v, without = np.asarray(exact.overturned, bool), np.asarray(alone.overturned, bool)
    entry.overturned_fraction = float(with_v.mean())
    entry.overturned_fraction_horizontal_only = float(without.mean())
    entry.cells_overturned_only_with_vertical = int(np.sum(with_v & ~without))
    entry.cells_overturned_only_without_vertical = int(np.sum(without & ~with_v))
    return entry, done


def orientation_stage(motion, req: Request, vertical, say):
    """The exact map at ``req.orientations`` azimuths over 0-180 degrees (the acceleration along
    each, from the pair of horizontals; ``vertical`` the station's, with --vertical): per angle
    the verdicts, the envelope (overturned at any angle), the share of angles that overturn
    each cell and the governing azimuth (the largest overturned share of the map); the scene
    blocks' verdicts at every angle, or at their own ``azimuth_deg``. Returns the report's
    OrientationScan, the governing orientation's component and the work done."""
    azimuths = [180.0 * k / req.orientations for k in range(req.orientations)]
    maps_at, counts = [], Counts()
    for az in azimuths:
        say(f"{motion.name}: exact map at azimuth {az:g} deg")
        exact, done = exact_map_stage(ComponentInput(motion.along(az), vertical), req)
        maps_at.append(np.asarray(exact.overturned, bool))
        counts += done
    stack = np.stack(maps_at)  # azimuths x h/b x 1/p
    envelope = np.asarray(stack.any(axis=0))
    shares = stack.reshape(len(azimuths), -1).mean(axis=1)
    governing = azimuths[int(np.argmax(shares))]
    out = model.OrientationScan(
        station=motion.name,
        azimuths_deg=azimuths,
        h_over_b=[float(x) for x in req.h_over_b],
        inv_p_s=[float(x) for x in req.inv_p_s],
        overturned=stack.tolist(),
        envelope_overturned=envelope.tolist(),
        overturned_share=stack.mean(axis=0).tolist(),
        share_of_map_by_azimuth=shares.tolist(),
        governing_azimuth_deg=governing,
        envelope_fraction=float(envelope.mean()),
        components_azimuth_deg=list(motion.azimuths_deg()),
        azimuths_assumed=motion.assumed_azimuths,
        note=(
            "the horizontals' azimuths are not known: the first is taken as 0 and the second as 90 degrees"
            if motion.assumed_azimuths
            else "azimuths from the record's metadata"
        ),
    )
    if req.scene is not None and "blocks" in req.wanted:
        options = ComponentInput(motion.along(0.0), vertical).simulate_options(req)
        out.blocks = []
        for sb in req.scene.blocks:
            own = sb.azimuth_deg
            angles = [own] if own is not None else azimuths
            one = Blocks.of([sb.block])
            res = [bool(simulate(one, motion.along(a), req.solver, **options).overturned[0]) for a in angles]
            out.blocks.append(
                model.OrientationBlock(
                    name=sb.name,
                    azimuths_deg=angles,
                    overturned=res,
                    overturned_at_any=any(res),
                    own_azimuth=own is not None,
                )
            )
    return out, ComponentInput(motion.along(governing), vertical), counts


def nothing_lifts(comp: ComponentInput, req: Request) -> str | None:
    """Why no requested block can leave rest (the record's PGA is below every one's uplift
    acceleration), or None: then fitting, maps and spectra would only confirm it."""
    tc = []
    if req.scene is not None and needs(req.wanted, "needs_scene"):
        tc.append(_blocks_table(req.scene.blocks).theta_c)
    if any(o in req.wanted for o in ("exact-map", "surrogate-map", "spectra")):
        tc.append(req.grid.theta_c)
    if "spectra" in req.wanted:
        tc.append(agreement_blocks().theta_c)
    if not tc:
        return None
    lowest = float(np.min(get_solver(req.solver).uplift_acceleration(np.concatenate(tc))))
    if comp.vertical is not None:  # a downward vertical lowers the uplift acceleration
        lowest *= 1.0 + min(0.0, float(np.min(comp.vertical.acc_g)))
    if comp.record.pga_g >= lowest:
        return None
    return (
        f"nothing can rock: the PGA {comp.record.pga_g:.3g} g is below the lowest uplift acceleration "
        f"of the requested blocks ({lowest:.3g} g), so no block leaves rest; fitting, maps "
        f"and spectra were skipped"
    )


__all__ = [
    "equivalence_target",
    "exact_map_stage",
    "fast_spot_check",
    "history_stage",
    "uncertainty_stage",
    "fit_stage",
    "map_errors",
    "map_sliding",
    "nothing_lifts",
    "orientation_stage",
    "pair_pulse_likeness",
    "record_map_stage",
    "refine_stage",
    "scene_stage",
    "scene_verdicts",
    "spectra_stage",
    "surrogate_map_stage",
    "vertical_stage",
]
