"""Fragility over record sets: the probability that each block overturns (or rocks past a given
theta_max/theta_c) against an intensity measure.

Multiple-stripe analysis (Baker 2015, Earthquake Spectra 31(1)): every record is scaled so
that its intensity measure equals each level, and every block is simulated at every level
with the exact solver (``method="ida"`` scales each record by the levels as factors instead).
A lognormal fragility P(LS | IM = x) = Phi(ln(x / median) / beta) is fitted by maximum
likelihood on the binomial outcomes per level, with a seeded bootstrap over records for a 90 %
band. Overturning is not monotonic in amplitude, so every level is simulated; only blocks a
level cannot lift are answered without integration (``simulate`` does that).

The work is (record x level-chunk x block-chunk) tasks, run in this process, on a local
process pool or on Dask; each finished task is cached by content, so an interrupted run
resumes where it stopped.
"""

from __future__ import annotations

import collections
import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from ..building import Building, floor_motion
from ..errors import RockassessError
from ..model.block import Blocks
from ..model.curves import probability  # re-exported: the fitted curves are the analysis's answer
from ..run import interrupts
from .fit import bootstrap_band, fit_cases, fit_flags, fit_lognormal, ordered_limit_states
from .measures import DEFAULT_THRESHOLDS, IMS, IntensityMeasure, limit_state_names, outcome, taxonomy_id
from .tasks import execute, run_task  # run_task re-exported: one task, run anywhere

#: A task: up to LEVELS_PER_TASK levels x BLOCKS_PER_TASK blocks of one record.
LEVELS_PER_TASK = 5
BLOCKS_PER_TASK = 400
MAX_CELLS = 40_000_000  # records x levels x blocks: the bound on one analysis


@dataclass(frozen=True)
class Places:
    """Where a fragility's blocks stand in a building: ``ranges`` of blocks (from, to, floor,
    height ratio) on one floor each, and the record whose IM is the x axis (``im_on``: "ground",
    the way the field reports it, or "floor")."""

    building: Building
    ranges: tuple[tuple[int, int, int | None, float | None], ...]
    im_on: str = "ground"


def plan_tasks(
    records,
    blocks: Blocks,
    im: IntensityMeasure,
    levels,
    method: str,
    solver: str,
    places: Places | None = None,
):
    """The (record x level-chunk x block-chunk) tasks, with each case's scale factor, and the
    records that cannot be scaled (index -> why). With ``places``, each block chunk is simulated
    under its floor's motion (the building is linear: the scaled ground's floor motion is the
    floor motion scaled), its scale set by the ground's IM or the floor's."""
    levels = np.asarray(levels, float)
    tasks, failed = [], {}
    ranges = places.ranges if places is not None else ((0, len(blocks), None, None),)
    for ri, rec in enumerate(records):
        planned = []
        for g0, g1, floor, z in ranges:
            excitation = rec
            if places is not None:
                excitation = floor_motion(
                    rec, places.building, floor, None if floor is not None else z
                ).record
            measured = excitation if places is not None and places.im_on == "floor" else rec
            base = im.of(measured, blocks.take(np.arange(g0, g1)))  # the record's own IM per block
            if method == "msa" and not np.all(np.isfinite(base) & (base > 0)):
                failed[ri] = f"its {im.label} is {base.min():g}: it cannot be scaled to a level"
                break
            for l0 in range(0, levels.size, LEVELS_PER_TASK):
                lv = levels[l0 : l0 + LEVELS_PER_TASK]
                for b0 in range(g0, g1, BLOCKS_PER_TASK):
                    b1 = min(b0 + BLOCKS_PER_TASK, g1)
                    mine = base[b0 - g0 : b1 - g0]
                    scales = (
                        lv[:, None] / mine[None, :]
                        if method == "msa"
                        else np.repeat(lv[:, None], mine.size, 1)
                    )
                    planned.append(
                        {
                            "record": excitation,
                            "record_index": ri,
                            "levels": (l0, l0 + lv.size),
                            "blocks": (b0, b1),
                            "theta_c": blocks.theta_c[b0:b1],
                            "p": blocks.p[b0:b1],
                            "r": blocks.r[b0:b1],
                            "scales": scales,
                            "solver": solver,
                        }
                    )
        if ri not in failed:
            tasks += planned
    return tasks, failed


def analyse(
    records,
    blocks: Blocks,
    names: list[str],
    im: IntensityMeasure,
    levels,
    *,
    method: str = "msa",
    thresholds=DEFAULT_THRESHOLDS,
    solver: str = "exact",
    executor: str = "serial",
    workers: int = 2,
    scheduler=None,
    progress=None,
    keep_points: bool = True,
    bootstrap: bool = True,
    places: Places | None = None,
) -> dict:
    """The fragility analysis (see the module docstring): per block and limit state the fitted
    median (IM unit) and beta, the bootstrap band, the empirical share per level and the flags;
    the points (record, level, scale, outcomes) when ``keep_points``; tasks computed and cached.
    ``bootstrap=False`` leaves the bands out (a map's thousands of cells)."""
    levels = np.asarray(levels, float)
    if levels.size < 2 or not np.all(np.isfinite(levels) & (levels > 0)) or np.any(np.diff(levels) <= 0):
        raise RockassessError("--levels must hold at least two increasing positive values")
    if method not in ("msa", "ida"):
        raise RockassessError(f"--method must be msa or ida, got {method!r}")
    cells = len(records) * levels.size * len(blocks)
    if cells > MAX_CELLS:
        raise RockassessError(
            f"{len(records)} records x {levels.size} levels x {len(blocks)} blocks = "
            f"{cells:,} simulations exceeds the limit of {MAX_CELLS:,}; use fewer"
        )
    tasks, failed = plan_tasks(records, blocks, im, levels, method, solver, places)
    over = np.zeros((len(records), levels.size, len(blocks)), bool)
    theta = np.zeros_like(over, dtype=float)
    counts = {"tasks": len(tasks), "computed": 0, "cached": 0}
    done = progress or (lambda total=None: None)
    done(total=len(tasks))  # tells the bar how many tasks there are
    left = collections.Counter(task["record_index"] for task in tasks)  # tasks still to finish

    question = Question(records, blocks, names, im, levels, method, tuple(thresholds))

    def assemble(ok: list[int]) -> dict:
        return _assemble(
            question,
            over[ok],
            theta[ok],
            [records[i] for i in ok],
            failed=failed,
            counts=counts,
            keep_points=keep_points,
            bootstrap=bootstrap,
        )

    try:
        for i, out, cached, error in execute(tasks, executor, workers, scheduler, done):
            task = tasks[i]
            left[task["record_index"]] -= 1
            if error is not None:
                failed[task["record_index"]] = error
                continue
            counts["cached" if cached else "computed"] += 1
            l0, l1 = task["levels"]
            b0, b1 = task["blocks"]
            over[task["record_index"], l0:l1, b0:b1] = out["overturned"]
            theta[task["record_index"], l0:l1, b0:b1] = out["theta_max_ratio"]
    except (KeyboardInterrupt, interrupts.Terminated) as exc:  # the records finished, marked partial
        unfinished = {i for i, n in left.items() if n > 0 and i not in failed}
        ok = [i for i in range(len(records)) if i not in failed and i not in unfinished]
        partial = assemble(ok) if ok else None
        interrupts.keep_partial(exc, partial)
        if partial is not None:
            partial["partial"] = {
                "stopped_by": "SIGTERM" if isinstance(exc, interrupts.Terminated) else "SIGINT",
                "finished": len(ok),
                "of": len(records),
                "not_finished": [f"{records[i].source} ({records[i].component})" for i in sorted(unfinished)],
            }
        raise
    ok = [i for i in range(len(records)) if i not in failed]
    if not ok:
        raise RockassessError(
            "every record failed: " + "; ".join(f"{records[i].source}: {e}" for i, e in failed.items())
        )
    return assemble(ok)


@dataclass(frozen=True)
class Question:
    """What a fragility analysis asks: of these blocks (named), under this record set scaled to
    these IM levels (MSA) or by these factors (IDA), which limit states are reached."""

    records: list
    blocks: Blocks
    names: list[str]
    im: IntensityMeasure
    levels: np.ndarray
    method: str
    thresholds: tuple


def _assemble(
    question: Question,
    over: np.ndarray,
    theta: np.ndarray,
    records: list,
    *,
    failed: dict | None = None,
    counts: dict | None = None,
    keep_points: bool = True,
    bootstrap: bool = True,
) -> dict:
    """The analysis's result from the outcomes (records x levels x blocks) of ``records``, the
    records that finished: per block and limit state the fit, its band, shares and flags."""
    q = question
    all_records, blocks, names, im, levels, method, thresholds = (
        q.records,
        q.blocks,
        q.names,
        q.im,
        q.levels,
        q.method,
        q.thresholds,
    )
    failed, counts = failed or {}, counts or {}
    results = []
    m = len(records)
    for b, name in enumerate(names):
        states, data = [], []
        for ls in limit_state_names(thresholds):
            hits = outcome(over[:, :, b], theta[:, :, b], ls)  # records x levels
            z = hits.sum(axis=0)
            x = levels if method == "msa" else None
            if x is None:  # IDA: the levels are factors; the IM is each record's own, scaled
                base = np.array([im.of(r, blocks.take([b]))[0] for r in records])
                x_cases = base[:, None] * levels[None, :]
                median, beta = fit_cases(x_cases, hits)
                data.append((x_cases.ravel(), np.ones(x_cases.size), hits.ravel().astype(float)))
            else:
                median, beta = fit_lognormal(levels, np.full(levels.size, m), z)
                data.append((levels, np.full(levels.size, float(m)), z.astype(float)))
            fractions = (z / m).tolist()
            fitted = bootstrap and method == "msa" and math.isfinite(median)
            band = bootstrap_band(levels, hits) if fitted else None
            states.append(
                {
                    "name": ls,
                    "median": median if math.isfinite(median) else None,
                    "beta": beta if math.isfinite(beta) else None,
                    "band": band,
                    "empirical": [
                        {"level": float(lv), "fraction": f, "records": m}
                        for lv, f in zip(levels, fractions, strict=True)
                    ],
                    "flags": fit_flags(levels, fractions, m, median, beta),
                }
            )
        ordered_limit_states(states, data, m)
        results.append(
            {
                "name": name,
                "theta_c_rad": float(blocks.theta_c[b]),
                "p_rad_s": float(blocks.p[b]),
                "r": float(blocks.r[b]),
                "limit_states": states,
            }
        )
    points = None
    if keep_points:
        points = []
        for ri, rec in enumerate(records):
            base = im.of(rec, blocks)
            for li, lv in enumerate(levels):
                for b, name in enumerate(names):
                    scale = lv / base[b] if method == "msa" else lv
                    points.append(
                        {
                            "record": rec.source,
                            "component": rec.component,
                            "block": name,
                            "level": float(lv if method == "msa" else lv * base[b]),
                            "scale": float(scale),
                            "overturned": bool(over[ri, li, b]),
                            "theta_max_ratio": float(theta[ri, li, b]),
                        }
                    )
    return {
        "im": im.label,
        "im_unit": im.unit,
        "method": method,
        "levels": levels.tolist(),
        "records": [r.source + (f" ({r.component})" if r.component else "") for r in records],
        "failed": [{"record": all_records[i].source, "error": e} for i, e in failed.items()],
        "blocks": results,
        "points": points,
        "tasks": counts,
    }


def analyse_surrogate(
    records,
    blocks: Blocks,
    names: list[str],
    im: IntensityMeasure,
    levels,
    *,
    surrogate: str,
    method: str = "msa",
    solver: str = "exact",
    exact_share: float = 0.2,
    keep_points: bool = True,
    refine_share: float | None = None,
    bootstrap: bool = True,
    **options,
) -> dict:
    """The same analysis through the surrogate (overturning only): a record surrogate answers each
    record itself (encoded once, every level from it), a pulse surrogate each record's equivalent
    pulse; the ``refine_share`` of the (record, level, block) cases the surrogate is least sure of
    are settled by exact simulation (default ``refine.REFINE_SHARE``, 1/9: the cases near
    P = 1/2 are the ones that place the median); then checked against the exact answer on a
    subsample: the first ``exact_share`` of the records (at least one), whose medians and betas
    are compared."""
    from ..assess.refine import REFINE_SHARE
    from ..equivalent.fitting import fit_pulse, fitted_pulse
    from ..surrogate.contract import get_surrogate, predict, predict_record

    levels = np.asarray(levels, float)
    model = get_surrogate(surrogate)
    prob = np.zeros((len(records), levels.size, len(blocks)))
    scales = np.zeros(prob.shape)
    pulses = []
    for ri, rec in enumerate(records):
        base = im.of(rec, blocks)
        scales[ri] = (
            levels[:, None] / base[None, :] if method == "msa" else np.repeat(levels[:, None], len(blocks), 1)
        )
        if "record" in getattr(model, "excitations", ("pulse",)):  # the record: one encoding, every level
            encoding = model.encode(rec.acc_g, rec.dt)  # type: ignore[attr-defined]  # a record surrogate's
            for li in range(levels.size):
                prob[ri, li] = predict_record(
                    blocks, rec, model, amplitude_scale=scales[ri, li], encoding=encoding
                ).probability
            continue
        fit = fit_pulse(rec, model.pulses)
        pulse = fitted_pulse(next(f for f in fit.fits if f["pulse"] == fit.best))
        pulses.append(
            {
                "record": rec.source,
                "pulse": pulse.name,
                "amplitude_g": pulse.amplitude_g,
                "frequency_hz": pulse.frequency_hz,
            }
        )
        for li in range(levels.size):
            prob[ri, li] = predict(blocks, pulse, model, amplitude_scale=scales[ri, li]).probability
    over = prob > 0.5
    refined = _refine_cases(
        records, blocks, prob, scales, over, REFINE_SHARE if refine_share is None else refine_share, solver
    )
    question = Question(list(records), blocks, names, im, np.asarray(levels, float), method, ())
    result = _assemble(
        question,
        over,
        np.zeros(over.shape),
        list(records),
        counts={"tasks": 0, "computed": 0, "cached": 0},
        keep_points=keep_points,
        bootstrap=bootstrap,
    )
    n_exact = max(1, int(math.ceil(exact_share * len(records))))
    sub = list(records[:n_exact])
    if n_exact <= 2 and options.get("executor") != "dask":  # a pool's start would cost more than the work
        options = {**options, "executor": "serial"}
    # the comparison needs the medians and betas alone: no bootstrap bands
    exact = analyse(
        sub,
        blocks,
        names,
        im,
        levels,
        method=method,
        thresholds=(),
        solver=solver,
        keep_points=False,
        bootstrap=False,
        **options,
    )
    head = over[:n_exact]
    sur_sub = _assemble(
        dataclasses.replace(question, records=sub),
        head,
        np.zeros(head.shape),
        sub,
        keep_points=False,
        bootstrap=False,
    )
    diffs = []
    for e, s_ in zip(exact["blocks"], sur_sub["blocks"], strict=True):
        ee, ss = e["limit_states"][-1], s_["limit_states"][-1]
        diffs.append(
            {
                "block": e["name"],
                "exact_median": ee["median"],
                "surrogate_median": ss["median"],
                "exact_beta": ee["beta"],
                "surrogate_beta": ss["beta"],
                "median_ratio": (ss["median"] / ee["median"]) if ee["median"] and ss["median"] else None,
            }
        )
    result["surrogate"] = {
        "name": model.name,
        "pulses": pulses,
        "refined": refined,
        "limit_states": ["overturn"],
        "exact_subsample": {
            "records": [r.source for r in sub],
            "share": exact_share,
            "rule": "the first ceil(share x records) records, at least one",
            "comparison": diffs,
        },
    }
    return result


def _refine_cases(
    records, blocks: Blocks, prob: np.ndarray, scales: np.ndarray, over: np.ndarray, share: float, solver: str
) -> dict:
    """Settle the ``share`` of the (record, level, block) cases whose surrogate probability is
    nearest 1/2 by exact simulation, in ``over``; one batch per record."""
    from ..dynamics.simulate import simulate

    n = int(round(share * prob.size))
    cases = np.argsort(np.abs(prob.ravel() - 0.5), kind="stable")[:n]
    ri, li, bi = np.unravel_index(cases, prob.shape)
    changed = 0
    for r in np.unique(ri):
        mine = ri == r
        b = bi[mine]
        batch = Blocks(blocks.theta_c[b], blocks.p[b], blocks.r[b])
        res = simulate(batch, records[r], solver, amplitude_scale=scales[r, li[mine], b])
        exact = np.asarray(res.overturned, bool)
        changed += int(np.sum(exact != over[r, li[mine], b]))
        over[r, li[mine], b] = exact
    return {
        "cases": int(n),
        "of": int(prob.size),
        "changed": changed,
        "rule": "the cases whose surrogate probability is nearest 1/2, settled by exact simulation",
    }


def run(
    records,
    *,
    scene=None,
    grid_size=None,
    im: str = "pga",
    levels,
    method: str = "msa",
    thresholds=DEFAULT_THRESHOLDS,
    surrogate: str | None = None,
    solver: str = "exact",
    im_on: str = "ground",
    **run_options,
) -> dict:
    """The whole analysis as ``rockassess fragility`` runs it: the blocks of a scene file or of a
    grid_size x grid_size map, exact or through a surrogate, documented with its inputs. A
    scene's blocks in a building are simulated under their floors' motions (grouped by floor),
    against the ground's IM or, with ``im_on="floor"``, the floor's."""
    import datetime

    from .._version import __version__
    from ..assess.scenes import load_scene
    from ..dynamics import maps
    from ..io.checks import check_ground_motion

    if (scene is None) == (grid_size is None):
        raise RockassessError("give the blocks as --scene FILE or ask for --map (one of them)")
    places = None
    records = [check_ground_motion(r) for r in records]
    measure = IntensityMeasure.parse(im)
    grid = None
    if grid_size is not None:
        hb, ip = maps.grid_axes(n=grid_size)
        blocks, grid = maps.grid_blocks(hb, ip), {"h_over_b": hb.tolist(), "inv_p_s": ip.tolist()}
        names = [f"h/b {h:.2f}, 1/p {q:.3f} s" for h in hb for q in ip]
        taxonomies = {name: taxonomy_id(name) for name in names}
    else:
        scn = load_scene(scene)
        places, scene_blocks = _places(scn, im_on, surrogate)
        blocks, names = Blocks.of([s.block for s in scene_blocks]), [s.name for s in scene_blocks]
        taxonomies = {s.name: s.taxonomy or taxonomy_id(s.name) for s in scene_blocks}
        stands = {s.name: (s.floor, s.height_ratio) for s in scene_blocks}
    if grid is not None and im_on != "ground":
        raise RockassessError("--im-on floor needs a scene with a [building]")
    common = {"method": method, "solver": solver, "keep_points": grid is None, **run_options}
    if grid is None and places is not None:
        common["places"] = places

    def documented(result: dict) -> dict:
        for block in result.get("blocks", []):
            block["taxonomy"] = taxonomies[block["name"]]
            if places is not None:
                floor, z = stands[block["name"]]
                block["floor"] = floor if floor is not None or z is not None else 0
                block["height_ratio"] = places.building.height_ratio(block["floor"] if z is None else None, z)
        return {
            "tool": {"name": "rockassess", "version": __version__},
            "created": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
            "inputs": {
                "records": sorted({r.source for r in records}),
                "scene": scene,
                "solver": solver,
                "surrogate": surrogate,
                **({"building": places.building.describe(), "im_on": places.im_on} if places else {}),
            },
            **result,
            "map": grid,
        }

    try:
        if surrogate:
            result = analyse_surrogate(
                records, blocks, names, measure, levels, surrogate=surrogate, bootstrap=grid is None, **common
            )
        else:
            result = analyse(
                records,
                blocks,
                names,
                measure,
                levels,
                thresholds=thresholds,
                bootstrap=grid is None,
                **common,
            )
    except (KeyboardInterrupt, interrupts.Terminated) as exc:
        # the records finished so far; a surrogate run stopped in its exact subsample has none
        finished = None if surrogate else getattr(exc, "partial", None)
        interrupts.keep_partial(exc, documented(finished) if finished else None)
        raise
    return documented(result)


def _places(scn, im_on: str, surrogate: str | None):
    """A building scene's Places and its blocks grouped by floor (stably: the scene's order within
    a floor); (None, the blocks) without a building."""
    if im_on not in ("ground", "floor"):
        raise RockassessError(f"--im-on must be ground or floor, got {im_on!r}")
    if scn.building is None:
        if im_on == "floor":
            raise RockassessError(f"{scn.path}: --im-on floor needs the scene's [building]")
        return None, scn.blocks
    if surrogate:
        raise RockassessError("--surrogate answers blocks on the ground: not with a scene's [building]")

    def height(s) -> float:
        return (
            0.0
            if s.floor is None and s.height_ratio is None
            else scn.building.height_ratio(s.floor, s.height_ratio)
        )

    blocks = sorted(scn.blocks, key=height)
    ranges, start = [], 0
    for i in range(1, len(blocks) + 1):
        if i == len(blocks) or height(blocks[i]) != height(blocks[start]):
            s = blocks[start]
            floor = s.floor if s.floor is not None or s.height_ratio is not None else 0
            ranges.append((start, i, floor, s.height_ratio))
            start = i
    return Places(scn.building, tuple(ranges), im_on), blocks


__all__ = [
    "IMS",
    "IntensityMeasure",
    "analyse",
    "bootstrap_band",
    "fit_flags",
    "fit_lognormal",
    "limit_state_names",
    "outcome",
    "Places",
    "plan_tasks",
    "probability",
    "run_task",
    "taxonomy_id",
]
