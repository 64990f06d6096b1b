"""The stages of evaluate, each a function of plain inputs returning its part of the report and the
work it did (``Counts``): the exact map, the fits and the rocking equivalent, the surrogate maps,
their refinement and spot check, the scene's verdicts and margins, sliding, the vertical, the
orientation scan, the rocking spectra."""

from __future__ import annotations

import dataclasses

import numpy as np

from ..dynamics import maps
from ..dynamics.margins import margins
from ..dynamics.simulate import get_solver, simulate
from ..dynamics.sliding import sliding_check, sliding_governs
from ..equivalent.equivalence import PULSE_FIELDS, Target, errors, net_velocity_note, rocking_equivalent
from ..equivalent.fitting import (
    agreement_blocks,
    fit_pulse,
    fitted_pulse,
)
from ..equivalent.rocking_spectra import rocking_spectra
from ..model.block import Blocks
from ..surrogate.contract import get_surrogate, predict
from .outputs import needs
from .request import Counts, Request


def pair_pulse_likeness(motions) -> dict:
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
        pair = cached_pulse_indicator([a, b])
        alpha, beta = motion.azimuths_deg()
        turn = 1.0 if (beta - alpha) % 360.0 == 90.0 else -1.0  # from the first toward the second
        pair["azimuth_deg"] = float((alpha + turn * pair["orientation_deg"]) % 180.0)
        pair["azimuths_assumed"] = bool(motion.assumed_azimuths)
        found[a.name] = found[b.name] = pair
    return found


def fit_stage(rec, req: Request, target=None):
    """The two equivalent pulses: the kinematic one (the waveform fit, among the types the
    surrogate answers when one is used) and, where the record's exact verdicts exist
    (``target``: the map's cells or the scene's blocks), the rocking one (``equivalence``),
    which then stands for the record. Returns the report entry, the pulse, the fit, the
    rocking verdicts on the target (or None) and the work done."""
    names = get_surrogate(req.surrogate).pulses if needs(req.wanted, "needs_surrogate") else None
    fit = fit_pulse(rec, names, rocking=False)
    best = fit.fits[0]
    kinematic = {k: best[k] for k in PULSE_FIELDS}
    rocking, verdicts, cached = None, None, int(fit.cached)
    if target is not None and rec.pga_g > 0:
        found = rocking_equivalent(rec, target, fit.fits, surrogate=req.surrogate, **req.solver_options)
        rocking, verdicts, cached = found.fields, found.verdicts, cached + int(found.cached)
    used = rocking or kinematic
    entry = {
        "best": used["pulse"],
        "pulse": {k: used[k] for k in PULSE_FIELDS},
        "rocking": rocking,
        "kinematic": kinematic,
        "stands_for_record": "rocking" if rocking else "kinematic",
        "rocking_note": None
        if rocking
        else (
            "--fast computes no exact map to match a rocking equivalent to: the kinematic pulse "
            "stands for the record"
            if req.fast
            else "the record has no acceleration to match a rocking equivalent to: the kinematic pulse "
            "stands for the record"
        ),
        "quality": best["quality"],
        "pulse_likeness": fit.pulse_likeness,
        "trust": fit.trust,
        "alternatives": [{k: f[k] for k in ("pulse", "amplitude_g", "frequency_hz")} for f in fit.fits[1:]],
    }
    pulse = fitted_pulse(used)
    if rocking:
        note = net_velocity_note(rec, pulse)
        if note:
            entry["motion_note"] = note
    return entry, pulse, fit, verdicts, Counts(cached_fits=cached)


def exact_map_stage(rec, req: Request):
    """The exact verdicts over the grid (cached by content) and the work they took."""
    exact = maps.exact_map(
        rec, req.h_over_b, req.inv_p_s, r=req.r, solver=req.solver, **req.simulate_options()
    )
    if exact["cached"]:
        return exact, Counts(no_uplift_blocks=exact["no_uplift"], cached_maps=1)
    return exact, Counts(
        no_uplift_blocks=exact["no_uplift"],
        integrated_blocks=exact["integrated"],
        stopped_at_overturn=exact["stopped_at_overturn"],
        stopped_at_rest=exact["stopped_at_rest"],
    )


def surrogate_map_stage(pulse, req: Request):
    return maps.surrogate_map(pulse, req.h_over_b, req.inv_p_s, r=req.r, surrogate=req.surrogate)


def _blocks_table(scene_blocks) -> Blocks:
    return Blocks.of([s.block for s in scene_blocks])


def scene_verdicts(record, scene_blocks, solver: str, options=None):
    """Verdict, mode and theta_max/theta_c per scene block, and the work it took."""
    res = simulate(_blocks_table(scene_blocks), record, solver, **(options or {}))
    lifted = np.isfinite(res.t_uplift)
    rows = [
        {
            "name": s.name,
            **s.block.as_dict(),
            "uplifts": bool(up),
            "overturned": bool(over),
            "mode": mode,
            "impacts": int(imp),
            "theta_max_ratio": float(tmr),
        }
        for s, up, over, mode, imp, tmr in zip(
            scene_blocks, lifted, res.overturned, res.mode, res.impacts, res.theta_max_ratio, strict=True
        )
    ]
    ratios = np.asarray(res.get("friction_ratio", np.full(lifted.size, np.nan)), float)
    for row, sb, ratio in zip(rows, scene_blocks, ratios, strict=True):
        row["friction_ratio"] = float(ratio) if np.isfinite(ratio) else None
        if sb.friction is not None:
            row["sliding"] = sliding_check(record, sb.block, sb.friction, ratio, row["overturned"])
    quiet = np.isfinite(res.get("t_quiet", np.full(lifted.size, np.nan))) & lifted
    return rows, Counts(
        no_uplift_blocks=int(np.sum(~lifted)),
        integrated_blocks=int(np.sum(lifted)),
        stopped_at_overturn=int(np.sum(res.overturned)),
        stopped_at_rest=int(np.sum(quiet)),
    )


def map_sliding(record, req: Request, exact: dict) -> dict:
    """Per map cell, whether sliding may govern for friction ``req.friction`` (``sliding_governs``)."""
    mu = req.friction
    tc = np.arctan(1.0 / np.asarray(req.h_over_b))[:, None] * np.ones(len(req.inv_p_s))[None, :]
    before, during = sliding_governs(tc, mu, record.pga_g, exact["friction_ratio"], exact["overturned"])
    flag = before | during
    return {
        "friction_mu": mu,
        "sliding_may_govern": flag.tolist(),
        "sliding_fraction": float(flag.mean()),
        "sliding_note": "cells where the block slides before it can uplift (mu < tan theta_c and PGA > mu g) "
        "or where a surviving block's rocking needs more friction than mu; the verdicts "
        "are those of pure rocking",
    }


def scene_stage(rec, pulse, req: Request, rows=None):
    """The scene's rows: verdicts (``rows``, from scene_verdicts, when asked), margins and
    surrogate probabilities, as asked."""
    scene_blocks, counts = req.scene.blocks, Counts()
    if rows is None:
        rows = [{"name": s.name, **s.block.as_dict()} for s in scene_blocks]
    if "margin" in req.wanted:
        for row, m in zip(rows, margins(rec, _blocks_table(scene_blocks), req.solver), strict=True):
            row.update(m)
    if "surrogate" in req.wanted:
        res = predict(_blocks_table(scene_blocks), pulse, req.surrogate)
        for row, pr, dom in zip(rows, res.probability, res.in_domain, strict=True):
            row.update(surrogate_probability=float(pr), surrogate_in_domain=bool(dom))
            if "overturned" in row:
                row["disagrees"] = bool((pr > 0.5) != row["overturned"])
    return rows, counts


def equivalence_target(req: Request, exact: dict | None) -> Target | None:
    """What the rocking equivalent must reproduce: the exact verdicts on the map's grid, whatever
    the outputs (a scene's few blocks do not pin a pulse down, and one record has one equivalent
    pulse: the same for its map, its scene's surrogate probabilities and ``rockassess fit``)."""
    return None if exact is None else Target.of_map(req.grid, exact["overturned"])


def map_errors(pulse, req: Request, exact: dict | None, surrogate: dict, rocking_on_map=None) -> dict:
    """The map's three honest figures, each as shares of cells (fraction = missed + false_alarm):
    equivalence (exact map of the pulse against the record's), surrogate (the surrogate's map
    against the pulse's exact map) and total (the surrogate against the record's exact map)."""
    if rocking_on_map is None:  # the pulse's exact map (cheap: a pulse, not a record)
        blocks = req.grid
        rocking_on_map = np.asarray(
            simulate(blocks, pulse, req.solver, **req.solver_options).overturned, bool
        ).reshape(len(req.h_over_b), len(req.inv_p_s))
    said = np.asarray(surrogate["probability"]) > 0.5
    out = {"pulse": pulse.name, "surrogate": errors(said, rocking_on_map), "equivalence": None, "total": None}
    if exact is not None:
        out["equivalence"] = errors(rocking_on_map, exact["overturned"])
        out["total"] = errors(said, exact["overturned"])
    for part in ("surrogate", "equivalence", "total"):
        if out[part] is not None:
            out[part].pop("weighted")
    return out


def refine_stage(record, req: Request, surrogate: dict) -> tuple[dict | None, dict]:
    """Settle the record-surrogate map's least sure cells and its mistakes' neighbours by exact
    simulation (``refine.refine``): the refinement's record (None when no cell is to be refined)
    and a new surrogate map whose settled cells hold the exact 1 or 0; ``surrogate`` is left
    as it was given."""
    from .refine import default_budget, default_ceiling, refine

    prob = np.asarray(surrogate["probability"], float)
    budget = default_budget(prob.size) if req.refine_cells is None else min(req.refine_cells, prob.size)
    if budget <= 0:
        return None, surrogate
    blocks = req.grid
    done = refine(
        record,
        blocks,
        prob,
        budget,
        req.solver,
        req.simulate_options(),
        ceiling=max(budget, default_ceiling(prob.size)),
    )
    settled = {
        **surrogate,
        "probability": np.where(done["settled"], done["overturned"].astype(float), prob),
        "settled": done["settled"],
    }
    record_of = {k: done[k] for k in ("cells", "budget", "changed", "rounds", "time_s")} | {
        "method": "exact simulation of the least sure cells, then of the neighbours of each cell the "
        "surrogate had wrong, within the budget (rockassess.assess.refine)"
    }
    return record_of, settled


def fast_spot_check(record, req: Request, surrogate: dict) -> dict:
    """The fast map's error, measured by the exact solver on a seeded sample of its cells
    (``spotcheck.spot_check``); cells settled by the refinement are exact already."""
    from .spotcheck import spot_check

    blocks = req.grid
    said = np.asarray(surrogate["probability"]) > 0.5
    return spot_check(
        record, blocks, said, req.solver, req.simulate_options(), settled=surrogate.get("settled")
    )


def spectra_stage(record, pulse) -> dict:
    """Paper Fig. 6: theta_max/theta_c and minimum overturning PGA against T_p, record vs pulse
    (``equivalent.rocking_spectra``, cached by content)."""
    return rocking_spectra(record, pulse)


def vertical_stage(rec, req: Request, exact: dict | None, say):
    """What the vertical component changes: the exact map without it (one more map), the
    overturned shares with and without it and the cells whose verdict it changes."""
    v = req.vertical
    entry = {
        "component": v.component,
        "pga_g": v.pga_g,
        "carried_in": [o for o in ("exact-map", "blocks") if o in req.wanted]
        + (["orientation"] if req.orientations else []),
        "not_in": "the fitted pulse, the surrogate and the spectra",
        "sign": "positive upwards: an upward ground acceleration adds to gravity",
    }
    if exact is None:
        return entry, Counts()
    say(f"{rec.name}: exact map without the vertical")
    alone, done = exact_map_stage(rec, dataclasses.replace(req, vertical=None))
    with_v, without = np.asarray(exact["overturned"], bool), np.asarray(alone["overturned"], bool)
    entry.update(
        overturned_fraction=float(with_v.mean()),
        overturned_fraction_horizontal_only=float(without.mean()),
        cells_overturned_only_with_vertical=int(np.sum(with_v & ~without)),
        cells_overturned_only_without_vertical=int(np.sum(without & ~with_v)),
    )
    return entry, done


def orientation_stage(motion, req: Request, say):
    """The exact map at ``req.orientations`` azimuths over 0-180 degrees (the acceleration along
    each, from the pair of horizontals): per angle the verdicts, the envelope (overturned at any
    angle), the share of angles that overturn each cell and the governing azimuth (the largest
    overturned share of the map); the scene blocks' verdicts at every angle, or at their own
    ``azimuth_deg``. Returns the report's ``orientation`` object, the governing orientation's
    record and the work done."""
    azimuths = [180.0 * k / req.orientations for k in range(req.orientations)]
    maps_at, counts = [], Counts()
    for az in azimuths:
        say(f"{motion.name}: exact map at azimuth {az:g} deg")
        exact, done = exact_map_stage(motion.along(az), req)
        maps_at.append(np.asarray(exact["overturned"], bool))
        counts += done
    stack = np.stack(maps_at)  # azimuths x h/b x 1/p
    shares = stack.reshape(len(azimuths), -1).mean(axis=1)
    governing = azimuths[int(np.argmax(shares))]
    out = {
        "station": motion.name,
        "azimuths_deg": azimuths,
        "h_over_b": [float(x) for x in req.h_over_b],
        "inv_p_s": [float(x) for x in req.inv_p_s],
        "overturned": stack.tolist(),
        "envelope_overturned": stack.any(axis=0).tolist(),
        "overturned_share": stack.mean(axis=0).tolist(),
        "share_of_map_by_azimuth": shares.tolist(),
        "governing_azimuth_deg": governing,
        "envelope_fraction": float(stack.any(axis=0).mean()),
        "components_azimuth_deg": motion.azimuths_deg(),
        "azimuths_assumed": motion.assumed_azimuths,
        "note": (
            "the horizontals' azimuths are not known: the first is taken as 0 and the second as 90 degrees"
            if motion.assumed_azimuths
            else "azimuths from the record's metadata"
        ),
    }
    if req.scene is not None and "blocks" in req.wanted:
        out["blocks"] = []
        for sb in req.scene.blocks:
            own = sb.azimuth_deg
            angles = [own] if own is not None else azimuths
            res = [
                bool(
                    simulate(
                        Blocks.of([sb.block]), motion.along(a), req.solver, **req.simulate_options()
                    ).overturned[0]
                )
                for a in angles
            ]
            out["blocks"].append(
                {
                    "name": sb.name,
                    "azimuths_deg": angles,
                    "overturned": res,
                    "overturned_at_any": any(res),
                    "own_azimuth": own is not None,
                }
            )
    return out, motion.along(governing), counts


def nothing_lifts(rec, req: Request) -> str | None:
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
    if req.vertical is not None:  # a downward vertical lowers the uplift acceleration
        lowest *= 1.0 + min(0.0, float(np.min(req.vertical.acc_g)))
    if rec.pga_g >= lowest:
        return None
    return (
        f"nothing can rock: the PGA {rec.pga_g:.3g} g is below the lowest uplift acceleration "
        f"of the requested blocks ({lowest:.3g} g), so no block leaves rest; fitting, maps "
        f"and spectra were skipped"
    )


__all__ = [
    "equivalence_target",
    "exact_map_stage",
    "fast_spot_check",
    "fit_stage",
    "map_errors",
    "map_sliding",
    "nothing_lifts",
    "orientation_stage",
    "pair_pulse_likeness",
    "refine_stage",
    "scene_stage",
    "scene_verdicts",
    "spectra_stage",
    "surrogate_map_stage",
    "vertical_stage",
]
