"""The rocking equivalent: the idealised pulse whose exact map best matches the record's.

The kinematic fit (``fitting.fit_pulse``) reads the waveform; this module finds the pulse that
stands for the record's rocking, over the blocks that matter: the map's cells (or a scene's
blocks), whose exact verdicts under the record are the target.

Error: a cell is a *missed* overturn where the pulse says safe and the record overturns it
(unconservative), a *false alarm* the other way. The search minimises
``MISSED_WEIGHT * missed + false_alarm`` (a missed overturn counts twice); reports give both
shares and their sum (``fraction``).

Domain (bounded, reported): every pulse type the surrogate answers, amplitude
``AMPLITUDE_X_PGA`` times the record's PGA, frequency ``FREQUENCY_HZ``. A result within one
refinement step of a bound is flagged in ``at_bound``.

Search, deterministic:
1. Global, with the surrogate: per type, its probability on a table over amplitude and w/p
   for each slenderness (theta_c, r) of the target (the verdict depends on w/p, not on p and f
   apart); every (amplitude, frequency) of a ``N_GLOBAL`` x ``N_GLOBAL`` grid reads its map
   from the tables and is scored against the record's verdicts.
2. Refine, exact: from the best ``N_STARTS`` candidates (one per type), a pattern search in
   log amplitude and log frequency on a subset of the cells, with exact maps (a pulse of
   frequency f on blocks p is the 1 Hz pulse on blocks p / f, so each step is one batch);
   after each step only the ``N_ACTIVE`` best starts go on.
3. Rank, exact: the ``N_RANKED`` best refined candidates and the kinematic pulse on every
   target cell; the best (an exact tie goes to the kinematic pulse) is the rocking equivalent
   and its error is that exact error, never the surrogate's. Always with the exact solver.
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass

import numpy as np

from .. import cache as caches
from ..dynamics.maps import DEFAULT_SIZE
from ..dynamics.simulate import simulate
from ..io.processing import velocity_m_s
from ..model.block import Blocks
from ..model.pulses import pulse as make_pulse
from ..surrogate.contract import get_surrogate

#: The fields that name a pulse in a report (``fit.pulse``, ``fit.rocking``, ``fit.kinematic``).
PULSE_FIELDS = ("pulse", "amplitude_g", "frequency_hz", "t0_s", "polarity", "shape", "method")
MISSED_WEIGHT = 2.0
AMPLITUDE_X_PGA = (0.2, 5.0)
FREQUENCY_HZ = (0.1, 10.0)
N_GLOBAL = 24
N_STARTS = 5
#: Refined candidates ranked on every target cell (with the best kinematic pulse).
N_RANKED = 3
#: After each step of the pattern search only the N_ACTIVE best starts go on refining.
N_ACTIVE = 3
#: A start whose cost exceeds DROP_FACTOR x the leader's (plus two missed cells) stops refining.
DROP_FACTOR = 1.25
#: Weighted errors within TIE (share of cells) of the best are a tie, told apart by kinematic rank.
TIE = 0.002
#: The pattern search halves its steps down to the global grid's spacing / MIN_STEP.
MIN_STEP = 8
#: Cells per axis of the target's subsets: the surrogate tables' rows, the exact refinement.
GLOBAL_ROWS, REFINE_CELLS = 16, 20
#: Exact refinement: tolerance of the search's maps (the final ranking uses the solver's own).
SEARCH_RTOL = 1e-7
#: Everything that shapes the search, in its cache key (the last entry: the method's revision).
_SETTINGS = (
    MISSED_WEIGHT,
    AMPLITUDE_X_PGA,
    FREQUENCY_HZ,
    N_GLOBAL,
    N_STARTS,
    N_RANKED,
    N_ACTIVE,
    DROP_FACTOR,
    TIE,
    MIN_STEP,
    GLOBAL_ROWS,
    REFINE_CELLS,
    SEARCH_RTOL,
    2,
)


def errors(predicted, truth, missed_weight: float = MISSED_WEIGHT) -> dict:
    """Verdict errors of ``predicted`` against ``truth`` (bool arrays of the same cells), as
    shares of the cells: missed overturns, false alarms, their sum and the weighted score."""
    predicted, truth = np.asarray(predicted, bool), np.asarray(truth, bool)
    n = max(truth.size, 1)
    missed = float(np.sum(truth & ~predicted)) / n
    false_alarm = float(np.sum(predicted & ~truth)) / n
    return {
        "fraction": missed + false_alarm,
        "missed": missed,
        "false_alarm": false_alarm,
        "weighted": missed_weight * missed + false_alarm,
    }


class Target:
    """The blocks the equivalent must answer for and the record's exact verdicts on them."""

    def __init__(self, blocks: Blocks, overturned, label: str, shape=None):
        self.blocks = blocks
        self.overturned = np.asarray(overturned, bool).ravel()
        self.label = label
        self.shape = shape  # (rows, columns) for a map, else None

    @classmethod
    def of_map(cls, blocks: Blocks, overturned) -> Target:
        shape = np.shape(overturned)
        return cls(blocks, overturned, f"map {shape[0]} x {shape[1]}", shape)

    def subset(self, n: int) -> np.ndarray:
        """Indices of an evenly spread subset: n x n cells of a map, n^2 blocks of a scene."""
        if self.shape is None:
            m = len(self.blocks)
            return np.unique(np.linspace(0, m - 1, min(m, n * n)).round().astype(int))
        rows = np.unique(np.linspace(0, self.shape[0] - 1, min(self.shape[0], n)).round().astype(int))
        cols = np.unique(np.linspace(0, self.shape[1] - 1, min(self.shape[1], n)).round().astype(int))
        return (rows[:, None] * self.shape[1] + cols[None, :]).ravel()

    def global_cells(self) -> np.ndarray:
        """The surrogate stage's cells: every column of GLOBAL_ROWS rows of a map (tables are
        per row), a spread of a scene's blocks."""
        if self.shape is None:
            return self.subset(GLOBAL_ROWS)
        rows = np.unique(
            np.linspace(0, self.shape[0] - 1, min(self.shape[0], GLOBAL_ROWS)).round().astype(int)
        )
        return (rows[:, None] * self.shape[1] + np.arange(self.shape[1])[None, :]).ravel()


def _cost(predicted, truth) -> np.ndarray:
    """MISSED_WEIGHT * missed + false alarms (counts) along the last axis."""
    return MISSED_WEIGHT * np.sum(truth & ~predicted, axis=-1) + np.sum(predicted & ~truth, axis=-1)


def _global(model, name: str, target: Target, amps_g: np.ndarray, freqs_hz: np.ndarray) -> np.ndarray:
    """Surrogate cost of every (amplitude, frequency) candidate on the global cells (amps x freqs)."""
    idx = target.global_cells()
    b = target.blocks.take(idx)
    keys, row = np.unique(np.column_stack([b.theta_c, b.r]), axis=0, return_inverse=True)
    row = row.ravel()
    lo = math.log(2 * math.pi * freqs_hz[0] / b.p.max())
    hi = math.log(2 * math.pi * freqs_hz[-1] / b.p.min())
    ratios = np.exp(np.linspace(lo, hi, 64))
    n_r, n_a, n_w = len(keys), amps_g.size, ratios.size
    p_ref = float(np.median(b.p))
    out = model.predict_arrays(
        name,
        np.tile(np.repeat(amps_g, n_w), n_r),
        np.tile(ratios, n_r * n_a) * p_ref,
        np.repeat(keys[:, 0], n_a * n_w),
        np.full(n_r * n_a * n_w, p_ref),
        np.repeat(keys[:, 1], n_a * n_w),
    )
    table = np.asarray(out["probability"], float).reshape(n_r, n_a, n_w) > 0.5
    log_w = np.log(2 * math.pi * freqs_hz[:, None] / b.p[None, :])  # freqs x cells
    k = np.clip(np.rint((log_w - lo) / (hi - lo) * (n_w - 1)).astype(int), 0, n_w - 1)
    predicted = table[row[None, None, :], np.arange(n_a)[:, None, None], k[None, :, :]]  # a x f x cells
    return _cost(predicted, target.overturned[idx][None, None, :])


def _exact_verdicts(name: str, shape: dict, candidates, target: Target, idx, solver, **options):
    """Exact verdicts of pulses (amplitude g, frequency Hz) of one type on the cells idx, in one
    batch: the 1 Hz pulse on blocks p / f (time similarity). Returns (candidates x cells)."""
    unit = make_pulse(name, amplitude=1.0, frequency=1.0, **shape)
    b = target.blocks.take(idx)
    amps = np.array([a for a, _ in candidates], float)
    freqs = np.array([f for _, f in candidates], float)
    m = len(idx)
    blocks = Blocks(
        np.tile(b.theta_c, len(candidates)),
        (b.p[None, :] / freqs[:, None]).ravel(),
        np.tile(b.r, len(candidates)),
    )
    res = simulate(blocks, unit, solver, amplitude_scale=np.repeat(amps, m), **options)
    return np.asarray(res.overturned, bool).reshape(len(candidates), m)


def _refine(starts, target: Target, bounds, steps, shapes, solver):
    """Pattern search in (log A, log f) from each start, all starts' trial maps batched per type.
    Returns [(cost, name, amplitude_g, frequency_hz)] and the number of exact maps made."""
    idx = target.subset(REFINE_CELLS)
    truth = target.overturned[idx]
    (la_lo, la_hi), (lf_lo, lf_hi) = bounds
    state = [
        {"name": n, "x": np.array([math.log(a), math.log(f)]), "step": np.array(steps, float), "cost": None}
        for n, a, f in starts
    ]
    maps_made = 0
    for _ in range(14):
        trials = []  # (state index, point)
        for i, s in enumerate(state):
            if s["cost"] is None:  # the starts are scored first: only the best go on
                trials.append((i, s["x"].copy()))
                continue
            if s["step"][0] < steps[0] / MIN_STEP:
                continue
            for d in ((1, 0), (-1, 0), (0, 1), (0, -1)):
                x = s["x"] + s["step"] * np.array(d)
                x = np.array([min(max(x[0], la_lo), la_hi), min(max(x[1], lf_lo), lf_hi)])
                if not np.allclose(x, s["x"]):
                    trials.append((i, x))
        if not trials:
            break
        costs = {}
        for name in sorted({state[i]["name"] for i, _ in trials}):
            mine = [(i, x) for i, x in trials if state[i]["name"] == name]
            pred = _exact_verdicts(
                name,
                shapes[name],
                [(math.exp(x[0]), math.exp(x[1])) for _, x in mine],
                target,
                idx,
                solver,
                rtol=SEARCH_RTOL,
            )
            maps_made += len(mine)
            for (i, x), c in zip(mine, _cost(pred, truth[None, :]), strict=True):
                costs.setdefault(i, []).append((float(c), x))
        for i, s in enumerate(state):
            tried = costs.get(i, [])
            if s.get("dropped"):
                continue
            if s["cost"] is None and tried:
                s["cost"] = tried[0][0]
                continue
            best = min(tried, key=lambda t: t[0], default=None)
            if best is not None and best[0] < s["cost"]:
                s["cost"], s["x"] = best
            elif s["step"][0] >= steps[0] / MIN_STEP:
                s["step"] = s["step"] / 2
        # a start far behind the leader, or behind the N_ACTIVE best, stops (it is still ranked)
        live = sorted((s["cost"], i) for i, s in enumerate(state) if not s.get("dropped"))
        leader = live[0][0]
        for rank, (cost, i) in enumerate(live):
            if rank >= N_ACTIVE or cost > DROP_FACTOR * leader + 2 * MISSED_WEIGHT:
                state[i]["dropped"] = True
                state[i]["step"] = np.zeros(2)
    return [(s["cost"], s["name"], math.exp(s["x"][0]), math.exp(s["x"][1])) for s in state], maps_made


def rocking_equivalent(
    record,
    target: Target,
    kinematic: list[dict],
    surrogate="rocknet",
    solver: str = "exact",
    cache: bool = True,
    **solver_options,
) -> Equivalent:
    """The rocking-equivalent pulse of ``record`` for ``target`` (see the module's docstring).

    kinematic: the kinematic fits (``fit_pulse(...).fits``, best first); each type's start
    time and polarity place the rocking pulse of that type (they do not change its map), and
    the best kinematic pulse is ranked too, so the result is never worse than it.
    Returns an ``Equivalent``: its report fields (pulse, amplitude_g, frequency_hz, t0_s,
    polarity, shape, its exact ``errors`` against the record on every target cell, the flags and
    the search's record), its exact verdicts on the target and whether it came from the cache.
    Cached by content (the target, the kinematic fits, the plugins), like fits and maps.
    """
    model = get_surrogate(surrogate)
    key = caches.make_key(
        "rocking-equivalent",
        record.pga_g,
        target.blocks.theta_c,
        target.blocks.p,
        target.blocks.r,
        np.packbits(target.overturned),
        json.dumps(kinematic, sort_keys=True, default=float),
        solver,
        sorted(solver_options.items()),
        _SETTINGS,
        plugins=[("surrogate", model.name), ("solver", solver)] + [("pulse", f["pulse"]) for f in kinematic],
    )

    def encode(found: Equivalent) -> bytes:
        payload = {"fields": found.fields, "verdicts": np.asarray(found.verdicts).astype(int).tolist()}
        return json.dumps(payload, default=float).encode()

    return caches.cached(
        "fits",
        key,
        "json",
        lambda: _search(record, target, kinematic, model, solver, **solver_options),
        encode,
        _decode,
        use=cache,
    )


@dataclass(frozen=True)
class Equivalent:
    """A rocking equivalent: its report fields (the pulse, its errors, the flags, the search),
    its exact verdicts on the target's cells, and whether it was read from the cache."""

    fields: dict
    verdicts: np.ndarray
    cached: bool = False


def _decode(payload: bytes) -> Equivalent:
    out = json.loads(payload)
    needed = {"pulse", "amplitude_g", "frequency_hz", "errors"}
    if not (isinstance(out, dict) and needed <= set(out.get("fields", {})) and "verdicts" in out):
        raise ValueError("not a rocking equivalent")
    return Equivalent(out["fields"], np.asarray(out["verdicts"], bool), cached=True)


@dataclass(frozen=True)
class _Candidate:
    """A pulse ranked by its exact map against the record's: its weighted error, the kinematic
    rank of its type, the pulse, where it came from ('rocking' or 'kinematic'), its errors and
    its verdicts on the map."""

    weighted: float
    order: int
    name: str
    amplitude_g: float
    frequency_hz: float
    origin: str
    errors: dict
    verdicts: np.ndarray


def _search(
    record, target: Target, kinematic: list[dict], model, solver: str, **solver_options
) -> Equivalent:
    """The search itself (see rocking_equivalent)."""
    t_start = time.perf_counter()
    kin = {f["pulse"]: f for f in kinematic}
    names = [n for n in model.pulses if n in kin]
    pga = record.pga_g
    amps = pga * np.geomspace(*AMPLITUDE_X_PGA, N_GLOBAL)
    freqs = np.geomspace(*FREQUENCY_HZ, N_GLOBAL)
    bounds = ((math.log(amps[0]), math.log(amps[-1])), (math.log(freqs[0]), math.log(freqs[-1])))
    steps = (math.log(amps[1] / amps[0]), math.log(freqs[1] / freqs[0]))
    shapes = {n: dict(kin[n].get("shape", {})) for n in names}
    best_per_type = []
    for name in names:
        cost = _global(model, name, target, amps, freqs)
        m, k = np.unravel_index(int(np.argmin(cost)), cost.shape)
        best_per_type.append((float(cost[m, k]), names.index(name), name, float(amps[m]), float(freqs[k])))
    best_per_type.sort()
    starts = [(n, a, f) for _, _, n, a, f in best_per_type[:N_STARTS]]
    refined, maps_made = _refine(starts, target, bounds, steps, shapes, solver) if starts else ([], 0)
    # rank on every cell, exactly: the refined candidates and the best kinematic pulse
    every = np.arange(len(target.blocks))
    ranked = []
    top = kinematic[0]
    pool = [(n, a, f, "rocking") for _, n, a, f in sorted(refined)[:N_RANKED]]
    pool.append((top["pulse"], top["amplitude_g"], top["frequency_hz"], "kinematic"))
    for name, a, f, origin in pool:
        shape = shapes.get(name, dict(top.get("shape", {})))
        pred = _exact_verdicts(name, shape, [(a, f)], target, every, solver, **solver_options)[0]
        err = errors(pred, target.overturned)
        order = next((i for i, k in enumerate(kinematic) if k["pulse"] == name), len(kinematic))
        ranked.append(_Candidate(err["weighted"], order, name, a, f, origin, err, pred))
    # within TIE of the best, the type that reads the waveform best (kinematic rank) wins; an exact
    # tie goes to the kinematic pulse itself: a map that tells pulses apart no better than the
    # waveform does not move the pulse off it
    lowest = min(c.weighted for c in ranked)
    ranked.sort(key=lambda c: (c.weighted > lowest + TIE, c.order, c.weighted, c.origin != "kinematic"))
    best = ranked[0]
    name, a, f, origin, err = best.name, best.amplitude_g, best.frequency_hz, best.origin, best.errors
    pred = best.verdicts
    place = kin.get(name, top)
    flags = []
    for value, (lo, hi), step, label in (
        (math.log(a), bounds[0], steps[0], "amplitude"),
        (math.log(f), bounds[1], steps[1], "frequency"),
    ):
        if value < lo - 1e-9:
            flags.append(f"{label} below the search domain (the kinematic pulse, ranked too, won)")
        elif value > hi + 1e-9:
            flags.append(f"{label} above the search domain (the kinematic pulse, ranked too, won)")
        elif value <= lo + step / 8:
            flags.append(f"{label} at the lower bound of the search")
        elif value >= hi - step / 8:
            flags.append(f"{label} at the upper bound of the search")
    pulse = make_pulse(
        name,
        amplitude=a,
        frequency=f,
        t0=place["t0_s"],
        polarity=place["polarity"],
        **shapes.get(name, dict(top.get("shape", {}))),
    )
    in_domain = None
    if name in model.pulses:
        in_domain = float(
            np.mean(
                model.predict_arrays(
                    name,
                    np.full(len(every), a),
                    np.full(len(every), pulse.omega),
                    target.blocks.theta_c,
                    target.blocks.p,
                    target.blocks.r,
                )["in_domain"]
            )
        )
    fields = {
        "pulse": name,
        "amplitude_g": float(a),
        "frequency_hz": float(f),
        "t0_s": float(place["t0_s"]),
        "polarity": int(place["polarity"]),
        "shape": shapes.get(name, dict(top.get("shape", {}))),
        "method": "rocking: exact map matched"
        if origin == "rocking"
        else "rocking: the kinematic pulse matched best",
        "errors": err,
        "cells": int(len(every)),
        "target": target.label,
        "at_bound": flags,
        "surrogate_in_domain_fraction": in_domain,
        "alternatives": [
            {
                "pulse": c.name,
                "amplitude_g": float(c.amplitude_g),
                "frequency_hz": float(c.frequency_hz),
                "origin": c.origin,
                "errors": c.errors,
            }
            for c in ranked[1:]
        ],
        "search": {
            "types": names,
            "amplitude_g": [float(amps[0]), float(amps[-1])],
            "amplitude_x_pga": list(AMPLITUDE_X_PGA),
            "frequency_hz": list(FREQUENCY_HZ),
            "missed_weight": MISSED_WEIGHT,
            "surrogate": model.name,
            "global_candidates": len(names) * N_GLOBAL * N_GLOBAL,
            "exact_maps": maps_made + len(pool),
            "seconds": time.perf_counter() - t_start,
        },
    }
    return Equivalent(fields, pred)


#: A rocking pulse whose velocity steps by more than this (m/s), and by more than twice the
#: record's own residual velocity, stands for the rocking only.
NET_VELOCITY_M_S = 0.1


def net_velocity_note(rec, pulse) -> str | None:
    """Why a rocking equivalent is no model of the motion, where its velocity does not return to
    zero but the record's does (a one-signed pulse standing for a two-sided directivity pulse)."""
    t = rec.time_s
    step_m_s = float(velocity_m_s(rec.with_(pulse.acceleration(t)))[-1])
    record_m_s = float(velocity_m_s(rec)[-1])
    if abs(step_m_s) <= max(NET_VELOCITY_M_S, 2 * abs(record_m_s)):
        return None
    return (
        f"the rocking equivalent leaves a net ground velocity of {step_m_s:+.2f} m/s that the record "
        f"does not have ({record_m_s:+.2f} m/s at its end): it is an equivalent for the rocking, not "
        "for the motion (the kinematic pulse follows the motion)"
    )


def equivalents(record, pulses=None, grid: int = DEFAULT_SIZE) -> dict:
    """The record's two equivalents as ``rockassess fit`` reports them: the kinematic pulse
    (the best waveform fit) and, for grid > 0, the rocking pulse over the record's exact map
    on a grid x grid default map (``maps.grid_axes``); None without it."""
    from ..dynamics import maps
    from .fitting import fit_pulse

    kin = fit_pulse(record, pulses, rocking=False)
    out = {"kinematic": {k: kin.fits[0][k] for k in PULSE_FIELDS}, "rocking": None}
    if grid > 0:
        hb, ip = maps.grid_axes(n=grid)
        exact = maps.exact_map(record, hb, ip)
        target = Target.of_map(maps.grid_blocks(hb, ip), exact["overturned"])
        out["rocking"] = rocking_equivalent(record, target, kin.fits).fields
    return out


def aligned_axes(n: int = 20):
    """A map's axes (h/b 2-12, 1/p from 0.1 s geometric with the search frequencies' ratio, 40
    over FREQUENCY_HZ), so that the exhaustive floor needs few distinct w/p per row."""
    q = (FREQUENCY_HZ[1] / FREQUENCY_HZ[0]) ** (1 / 39)
    return np.linspace(2.0, 12.0, n), 0.1 * q ** np.arange(n)


def grid_search_floor(
    target: Target, pga_g: float, names, shapes=None, n: int = 40, solver: str = "exact"
) -> dict:
    """The exhaustive reference: every type x n amplitudes x n frequencies over the search
    domain, each scored by its exact map on every target cell (the floor the search is
    checked against). The time similarity makes it affordable: the verdict of a pulse of
    frequency f on a block of p is that of the 1 Hz pulse on p / f, so each distinct
    (theta_c, r, w/p) is integrated once per amplitude (on a map whose 1/p axis is geometric
    with the frequencies' ratio, a few per row). Returns the best per type and overall."""
    amps = pga_g * np.geomspace(*AMPLITUDE_X_PGA, n)
    freqs = np.geomspace(*FREQUENCY_HZ, n)
    b = target.blocks
    _, row = np.unique(np.column_stack([b.theta_c, b.r]), axis=0, return_inverse=True)
    row = row.ravel()
    log_w = np.round(np.log(2 * math.pi * freqs[:, None] / b.p[None, :]), 9)  # freqs x cells
    keys = np.stack([np.broadcast_to(row, log_w.shape), log_w], axis=-1).reshape(-1, 2)
    uniq, where = np.unique(keys, axis=0, return_inverse=True)
    first_cell = np.zeros(len(uniq), int)
    first_cell[where.ravel()] = np.tile(np.arange(b.theta_c.size), freqs.size)
    tc, r = b.theta_c[first_cell], b.r[first_cell]
    p_unit = 2 * math.pi / np.exp(uniq[:, 1])  # blocks for the 1 Hz pulse
    best, per_type = None, {}
    for name in names:
        unit = make_pulse(name, amplitude=1.0, frequency=1.0, **(shapes or {}).get(name, {}))
        res = simulate(
            Blocks(np.tile(tc, n), np.tile(p_unit, n), np.tile(r, n)),
            unit,
            solver,
            amplitude_scale=np.repeat(amps, len(uniq)),
        )
        table = np.asarray(res.overturned, bool).reshape(n, len(uniq))
        predicted = table[:, where.reshape(freqs.size, -1)]  # amps x freqs x cells
        cost = _cost(predicted, target.overturned[None, None, :])
        m, k = np.unravel_index(int(np.argmin(cost)), cost.shape)
        err = errors(predicted[m, k], target.overturned)
        per_type[name] = {"amplitude_g": float(amps[m]), "frequency_hz": float(freqs[k]), "errors": err}
        if best is None or err["weighted"] < best["errors"]["weighted"]:
            best = {"pulse": name, **per_type[name]}
    return {"best": best, "per_type": per_type, "n": n, "simulations": int(n * len(uniq) * len(names))}


__all__ = [
    "net_velocity_note",
    "AMPLITUDE_X_PGA",
    "FREQUENCY_HZ",
    "MISSED_WEIGHT",
    "PULSE_FIELDS",
    "Target",
    "equivalents",
    "errors",
    "grid_search_floor",
    "rocking_equivalent",
]
