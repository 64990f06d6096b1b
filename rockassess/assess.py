"""evaluate: plan what a request needs, compute only that, and assemble the report data.

The planner's skips (each counted in ``report["skipped"]``):
- outputs that were not asked for are not computed (no exact map for a surrogate-only
  request, no spectra unless asked, no fit unless something uses the fitted pulse);
- blocks whose uplift acceleration exceeds the record's PGA never leave rest: they are
  answered without integration;
- integration stops at overturning, and once a block rests and the rest of the record cannot
  lift it again (the solver reports ``t_quiet``; both stops are counted);
- fits and exact maps are cached by content, so a repeated run reads them back.
"""

from __future__ import annotations

import dataclasses
import datetime
import math

import numpy as np

from . import maps
from ._version import __version__
from .block import Block, Blocks
from .constants import G
from .errors import RockassessError
from .fitting import (AGREEMENT_PERIODS_S, AGREEMENT_THETA_C, agreement_blocks, fit_pulse,
                      fitted_pulse, min_overturning_factor, pulse_min_amplitude_g)
from .scenes import SceneBlock
from .simulate import get_solver, simulate
from .surrogates import get_surrogate, predict

SCHEMA_VERSION = 1
DEFAULT_OUTPUTS = ("exact-map", "surrogate-map", "spectra")
#: Margins are searched up to this factor on the record's amplitude.
MAX_MARGIN = 20.0


def plan(outputs, fast: bool = False) -> tuple[str, ...]:
    """The outputs to compute: --fast drops the exact map (the surrogate answers alone)."""
    wanted = tuple(outputs)
    if fast:
        wanted = tuple(o for o in wanted if o != "exact-map")
        if "surrogate-map" not in wanted and not any(o in wanted for o in ("blocks", "margin")):
            wanted += ("surrogate-map",)
    return wanted


def _blocks_table(scene_blocks) -> Blocks:
    return Blocks.of([s.block for s in scene_blocks])


def _scene_verdicts(record, scene_blocks, solver: str, counts: dict) -> list[dict]:
    """Verdict, mode and theta_max/theta_c per scene block; non-lifting blocks not integrated."""
    blocks = _blocks_table(scene_blocks)
    lifts = get_solver(solver).uplift_acceleration(blocks.theta_c) < record.pga_g
    rows = [{"name": s.name, **s.block.as_dict(), "uplifts": bool(up), "overturned": False,
             "mode": "none", "impacts": 0, "theta_max_ratio": 0.0} for s, up in zip(scene_blocks, lifts)]
    idx = np.flatnonzero(lifts)
    counts["no_uplift_blocks"] += int(len(blocks) - idx.size)
    counts["integrated_blocks"] += int(idx.size)
    if idx.size:
        res = simulate(Blocks(blocks.theta_c[idx], blocks.p[idx], blocks.r[idx]), record, solver)
        counts["stopped_at_overturn"] += int(np.sum(res.overturned))
        counts["stopped_at_rest"] += int(np.sum(np.isfinite(res.get("t_quiet", np.full(idx.size, np.nan)))))
        for k, i in enumerate(idx):
            rows[i].update(overturned=bool(res.overturned[k]), mode=res.mode[k],
                           impacts=int(res.impacts[k]), theta_max_ratio=float(res.theta_max_ratio[k]))
    return rows


def _margins(record, scene_blocks, solver: str) -> list[dict]:
    """Smallest factor on the record's amplitude that overturns each block (scan of bands, then bisection)."""
    blocks = _blocks_table(scene_blocks)
    uplift = get_solver(solver).uplift_acceleration(blocks.theta_c) / record.pga_g  # factor that lifts
    out = []
    start = np.minimum(uplift * 1.0001, MAX_MARGIN)
    grid = np.geomspace(start, np.full_like(start, MAX_MARGIN), 40).T
    factor, _ = min_overturning_factor(record, blocks, grid, bisect=12)
    for f, u in zip(factor, uplift):
        if math.isfinite(f):
            out.append({"margin": float(f), "margin_note": "overturns at this factor on the record"})
        else:
            note = (f"does not uplift below {MAX_MARGIN:g} x the record" if u >= MAX_MARGIN else
                    f"uplifts from {u:.3g} x but does not overturn up to {MAX_MARGIN:g} x the record")
            out.append({"margin": None, "margin_note": note})
    return out


def _spectra(record, pulse) -> dict:
    """Paper Fig. 6: theta_max/theta_c and minimum overturning PGA against T_p, record vs pulse."""
    blocks = agreement_blocks()
    rec_res = simulate(blocks, record, "exact")
    spec = {"theta_c": AGREEMENT_THETA_C, "periods_s": list(AGREEMENT_PERIODS_S),
            "record_theta_max_ratio": np.asarray(rec_res.theta_max_ratio).tolist(),
            "record_overturned": np.asarray(rec_res.overturned).tolist()}
    scales = np.tile(np.geomspace(0.25, 4.0, 13), (len(blocks), 1))
    factor, _ = min_overturning_factor(record, blocks, scales)
    spec["record_min_overturning_pga_g"] = [None if not math.isfinite(x) else float(x * record.pga_g)
                                            for x in factor]
    if pulse is not None:
        p_res = simulate(blocks, pulse, "exact")
        spec["pulse_theta_max_ratio"] = np.asarray(p_res.theta_max_ratio).tolist()
        spec["pulse_overturned"] = np.asarray(p_res.overturned).tolist()
        a_min = pulse_min_amplitude_g(pulse.name, pulse.shape, pulse.frequency_hz, blocks)[:, 0]
        spec["pulse_min_overturning_pga_g"] = [None if not math.isfinite(x) else float(x) for x in a_min]
    return spec


def evaluate(records, scene=None, outputs=None, *, fast: bool = False, solver: str = "exact",
             surrogate: str = "rocknet", r: float | None = None, h_over_b=None, inv_p_s=None,
             progress=None, stamp: bool = True) -> dict:
    """Assess records (already read, one Record per horizontal component) and return the report data.

    scene: a Scene (blocks and outputs) or None for the default map and spectra.
    progress: optional callable(message) called before each long step.
    stamp: record the creation time (off for results that must compare equal across runs).
    The equivalent pulse is fitted among the pulses the surrogate answers when one is used.
    The returned dict is the report (JSON-ready) plus ``_artefacts`` (records, pulses, maps)
    for the plots; reports.write() turns it into files.
    """
    if not records:
        raise RockassessError("no record components to evaluate")
    wanted = plan(outputs or (scene.outputs if scene else DEFAULT_OUTPUTS), fast)
    if scene is None and any(o in wanted for o in ("blocks", "margin", "surrogate")):
        raise RockassessError("outputs blocks, margin and surrogate need a scene (--scene FILE)")
    get_solver(solver)
    if any(o in wanted for o in ("surrogate", "surrogate-map")):
        get_surrogate(surrogate)
    need_fit = any(o in wanted for o in ("surrogate", "surrogate-map", "spectra"))
    hb, ip = maps.grid_axes(h_over_b, inv_p_s)
    if scene is not None and r is not None:  # one r for every block (--r), on a copy of the scene
        scene = dataclasses.replace(scene, blocks=[SceneBlock(s.name, Block(b=s.block.b, h=s.block.h, r=r))
                                                   for s in scene.blocks])
    counts = {"no_uplift_blocks": 0, "integrated_blocks": 0, "stopped_at_overturn": 0,
              "stopped_at_rest": 0, "cached_fits": 0, "cached_maps": 0,
              "not_computed": [o for o in ("exact-map", "surrogate-map", "spectra", "blocks", "margin",
                                           "surrogate") if o not in wanted]}
    say = progress or (lambda _msg: None)
    components, artefacts = [], []
    for rec in records:
        entry = {"record": rec.describe(), "component": rec.component, "name": rec.name,
                 "fit": None, "map": None, "blocks": None, "spectra": None}
        art = {"record": rec, "pulse": None, "exact": None, "surrogate": None}
        pulse = None
        if need_fit:
            say(f"{rec.name}: fitting the equivalent pulse")
            needs_model = any(o in wanted for o in ("surrogate", "surrogate-map"))
            fit = fit_pulse(rec, get_surrogate(surrogate).pulses if needs_model else None)
            counts["cached_fits"] += int(fit.cached)
            best = next(f for f in fit.fits if f["pulse"] == fit.best)
            pulse = fitted_pulse(best)
            entry["fit"] = {"best": fit.best, "pulse": {k: best[k] for k in ("pulse", "amplitude_g",
                            "frequency_hz", "t0_s", "polarity", "shape", "method")},
                            "quality": best["quality"], "pulse_likeness": fit.pulse_likeness,
                            "trust": fit.trust,
                            "alternatives": [{k: f[k] for k in ("pulse", "amplitude_g", "frequency_hz")}
                                             | {"verdict_agreement": f["quality"]["rocking"]["verdict_agreement"]}
                                             for f in fit.fits[1:]]}
            art["pulse"], art["fit"] = pulse, fit
        exact = sur = None
        if "exact-map" in wanted:
            say(f"{rec.name}: exact map {len(hb)} x {len(ip)}")
            exact = maps.exact_map(rec, hb, ip, r=r, solver=solver)
            counts["no_uplift_blocks"] += exact["no_uplift"]
            counts["integrated_blocks"] += exact["integrated"] if not exact["cached"] else 0
            counts["cached_maps"] += int(exact["cached"])
            if not exact["cached"]:
                counts["stopped_at_overturn"] += exact["stopped_at_overturn"]
                counts["stopped_at_rest"] += exact["stopped_at_rest"]
        if "surrogate-map" in wanted:
            say(f"{rec.name}: surrogate map")
            sur = maps.surrogate_map(pulse, hb, ip, r=r, surrogate=surrogate)
        if exact is not None or sur is not None:
            entry["map"] = maps.map_payload(hb, ip, exact, sur)
        art["exact"], art["surrogate"] = exact, sur
        if scene is not None and any(o in wanted for o in ("blocks", "margin", "surrogate")):
            say(f"{rec.name}: {len(scene.blocks)} scene block(s)")
            rows = (_scene_verdicts(rec, scene.blocks, solver, counts) if "blocks" in wanted else
                    [{"name": s.name, **s.block.as_dict()} for s in scene.blocks])
            if "margin" in wanted:
                for row, m in zip(rows, _margins(rec, scene.blocks, solver)):
                    row.update(m)
            if "surrogate" in wanted:
                res = predict(_blocks_table(scene.blocks), pulse, surrogate)
                for row, pr, dom in zip(rows, res.probability, res.in_domain):
                    row.update(surrogate_probability=float(pr), surrogate_in_domain=bool(dom))
            entry["blocks"] = rows
        if "spectra" in wanted:
            say(f"{rec.name}: spectra")
            entry["spectra"] = _spectra(rec, pulse)
        components.append(entry)
        artefacts.append(art)
    report = {
        "schema_version": SCHEMA_VERSION,
        "tool": {"name": "rockassess", "version": __version__},
        "created": (datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")
                    if stamp else None),
        "inputs": {"records": sorted({c["record"]["source"] for c in components}),
                   "scene": scene.path if scene else None, "outputs": list(wanted), "solver": solver,
                   "surrogate": surrogate if any(o in wanted for o in ("surrogate", "surrogate-map")) else None,
                   "r": r if r is not None else "Housner (Eq. 4) per block", "g_m_s2": G},
        "components": components,
        "governing": governing(components),
        "skipped": counts,
    }
    report["summary"] = summary(report)
    report["_artefacts"] = artefacts
    return report


def governing(components: list[dict]) -> dict:
    """The component that governs: smallest margin, else most overturned blocks or map cells."""
    def key(c):
        if c["blocks"]:
            margins = [b.get("margin") for b in c["blocks"] if b.get("margin") is not None]
            over = sum(bool(b.get("overturned")) for b in c["blocks"])
            return (over, -min(margins) if margins else -math.inf), "scene blocks overturned, then smallest margin"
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
    """Headline numbers that a CI gate reads: any overturn, the highest surrogate probability."""
    overturned, probs = [], []
    for c in report["components"]:
        for b in c["blocks"] or []:
            if "overturned" in b:
                overturned.append(bool(b["overturned"]))
            if "surrogate_probability" in b:
                probs.append(b["surrogate_probability"])
        if not c["blocks"] and c["map"]:
            if c["map"]["exact_overturned"] is not None:
                overturned.append(bool(np.any(c["map"]["exact_overturned"])))
            if c["map"]["surrogate_probability"] is not None:
                probs.append(float(np.max(c["map"]["surrogate_probability"])))
    return {"any_overturned": any(overturned) if overturned else None,
            "max_surrogate_probability": max(probs) if probs else None,
            "components": len(report["components"])}


def fail_condition(text: str | None):
    """Parse --fail-on: 'overturn' or 'probability>X'; returns a predicate on the summary."""
    if text is None:
        return None
    t = text.strip().replace(" ", "")
    if t == "overturn":
        return ("overturn", lambda s: bool(s["any_overturned"]))
    if t.startswith("probability>"):
        try:
            x = float(t.split(">", 1)[1])
        except ValueError:
            x = float("nan")
        if not (0 <= x <= 1):
            raise RockassessError(f"--fail-on probability>X needs X in [0, 1], got {text!r}")
        return (t, lambda s: s["max_surrogate_probability"] is not None
                and s["max_surrogate_probability"] > x)
    raise RockassessError(f"--fail-on must be 'overturn' or 'probability>X', got {text!r}")


__all__ = ["DEFAULT_OUTPUTS", "SCHEMA_VERSION", "evaluate", "fail_condition", "governing", "plan",
           "summary"]
