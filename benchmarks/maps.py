"""Risk maps and skipping, measured: a default 60 x 60 exact map of a 30 s record, and the
planner against the full computation on a scene whose blocks mostly cannot uplift.

Writes benchmarks/results/maps.{json,md}.
"""

from __future__ import annotations

import json
import platform
import time
from pathlib import Path

import numpy as np

import rockassess as ra
import rockassess.equivalent.fitting
from rockassess.dynamics import maps

OUT = Path(__file__).resolve().parent / "results"
RECORD = Path(__file__).resolve().parents[1] / "records" / "synthetic_ricker.mseed"


SHARED = Path(__file__).resolve().parents[2] / "shared"


def _weak_record() -> dict | None:
    """The default evaluate on a record too weak to lift any map block (K-NET AICH04, 0.006 g)."""
    from rockassess.assess import pipeline as assess

    files = sorted((SHARED / "records" / "knet").glob("AICH04*.[EN][WS]2"))
    if not files:
        return None
    t0 = time.perf_counter()
    recs = ra.read_record(files)
    report = assess.evaluate(recs)
    seconds = time.perf_counter() - t0
    return {
        "record": files[0].stem,
        "components": [r.component for r in recs],
        "pga_g": max(r.pga_g for r in recs),
        "evaluate_s": seconds,
        "reason": report["components"][0].get("nothing_lifts", "it lifts blocks"),
    }


def map_benchmark() -> list[str]:
    rec = ra.read_record(RECORD, component="E")[0]
    hb, ip = maps.grid_axes()
    maps.exact_map(rec, hb[:2], ip[:2], cache=False)  # JIT warm-up
    t0 = time.perf_counter()
    m = maps.exact_map(rec, hb, ip, cache=False)
    map_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    blocks = maps.grid_blocks(hb, ip)
    full = ra.simulate(blocks, rec)
    full_s = time.perf_counter() - t0
    same_map = bool(np.array_equal(full.overturned.reshape(m["overturned"].shape), m["overturned"]))
    # a stocky inventory: 90 % of 2000 blocks cannot be lifted by this record
    rng = np.random.default_rng(3)
    tc = np.where(rng.random(2000) < 0.9, rng.uniform(0.35, 0.7, 2000), rng.uniform(0.05, 0.3, 2000))
    stock = ra.Blocks(tc, rng.uniform(1, 10, 2000), ra.housner_r(tc))
    t0 = time.perf_counter()
    lifts = np.tan(stock.theta_c) < rec.pga_g
    sub = ra.simulate(ra.Blocks(stock.theta_c[lifts], stock.p[lifts], stock.r[lifts]), rec)
    plan_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    every = ra.simulate(stock, rec)
    every_s = time.perf_counter() - t0
    same_scene = bool(
        np.array_equal(every.overturned[lifts], sub.overturned) and not every.overturned[~lifts].any()
    )
    t0 = time.perf_counter()
    fit = ra.fit_pulse(rec, cache=False)
    fit_s = time.perf_counter() - t0
    pulse = ra.equivalent.fitting.fitted_pulse(fit.fits[0])
    maps.surrogate_map(pulse, hb, ip)
    t0 = time.perf_counter()
    maps.surrogate_map(pulse, hb, ip)
    sur_s = time.perf_counter() - t0
    weak = _weak_record()
    data = {
        "weak_record": weak,
        "record": str(RECORD.name),
        "record_duration_s": rec.duration_s,
        "grid": [len(hb), len(ip)],
        "exact_map_s": map_s,
        "blocks_integrated": m["integrated"],
        "blocks_skipped_no_uplift": m["no_uplift"],
        "exact_map_without_skipping_s": full_s,
        "same_map": same_map,
        "scene_blocks": 2000,
        "scene_skipped": int((~lifts).sum()),
        "planner_s": plan_s,
        "full_s": every_s,
        "same_scene_answers": same_scene,
        "fit_s": fit_s,
        "surrogate_map_s": sur_s,
        "date": time.strftime("%Y-%m-%d"),
        "machine": platform.machine(),
        "python": platform.python_version(),
        "rockassess": ra.__version__,
    }
    OUT.mkdir(exist_ok=True)
    (OUT / "maps.json").write_text(json.dumps(data, indent=2))
    lines = [
        "# Risk maps and skipping",
        "",
        f"- Default {len(hb)} x {len(ip)} exact map of `{RECORD.name}` "
        f"({rec.duration_s:.0f} s, E component): "
        f"**{map_s:.2f} s** ({m['integrated']} blocks integrated, {m['no_uplift']} below uplift answered "
        f"without integration); all blocks integrated: {full_s:.2f} s; same map: {same_map}.",
        f"- Surrogate map of the fitted pulse (rocknet, {len(hb) * len(ip)} cells): {1e3 * sur_s:.1f} ms; "
        f"the fit itself: {fit_s:.2f} s.",
        f"- Scene of 2000 blocks, {int((~lifts).sum())} of them too stocky to uplift: planner {plan_s:.2f} s "
        f"against {every_s:.2f} s for the full computation ({every_s / plan_s:.1f}x); "
        f"same answers: {same_scene}.",
        *(
            [
                f"- Weak K-NET record {weak['record']} ({' + '.join(weak['components'])}, PGA "
                f"{weak['pga_g']:.4f} g): the default `evaluate` takes **{weak['evaluate_s']:.2f} s**, read "
                f"included; {weak['reason']}."
            ]
            if weak
            else []
        ),
        "",
        "Regenerate: `python -m benchmarks`.",
    ]
    (OUT / "maps.md").write_text("\n".join(lines) + "\n")
    return lines
