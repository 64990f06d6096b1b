"""Inventories: a scene of many blocks under one record, its verdicts alone against its
verdicts with margins (the margin scan, borderline bands included), in one run; and on the
first blocks, the inventories' adaptive scan against the fine one (what it gives up).
Writes benchmarks/results/inventory.{json,md}. `python -m benchmarks.inventory [--blocks N]`
runs it alone (default 10,000 blocks, the issue's target: with margins in 2 minutes).

The blocks are drawn once, seeded: slenderness h/b 2-10 and half-diagonal R 0.3-3 m, Housner's
r, under the bundled example's E component (30 s at 100 Hz, PGA 0.30 g): all distinct, all
lifting below 20x, the costliest kind of inventory (identical blocks are scanned once).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time
import tracemalloc
from pathlib import Path

import numpy as np

import rockassess as ra
from rockassess.dynamics.margins import borderline, margin_scan, overturns_at_one

ROOT = Path(__file__).resolve().parents[1]
OUT = Path(__file__).resolve().parent / "results"
TARGET_BLOCKS, TARGET_S = 10_000, 120.0
#: Blocks on which the adaptive scan is compared with the fine one.
COMPARED = 500


def inventory(n: int, seed: int = 1) -> ra.Blocks:
    """n seeded blocks: h/b uniform 2-10, R uniform 0.3-3 m."""
    rng = np.random.default_rng(seed)
    hb, size = rng.uniform(2.0, 10.0, n), rng.uniform(0.3, 3.0, n)
    b = size / np.sqrt(1.0 + hb**2)
    return ra.Blocks.of([ra.Block(b=float(x), h=float(x * s)) for x, s in zip(b, hb, strict=True)])


def _flags(found) -> np.ndarray:
    return np.array([borderline(m.verdict_band, overturns_at_one(m.overturning_factors))[0] for m in found])


def run(n: int) -> dict:
    rec = ra.read_record(ROOT / "records" / "synthetic_ricker.mseed", component="E")[0]
    blocks = inventory(n)
    ra.simulate(blocks.take(np.arange(2)), rec)  # the kernel compiled or loaded before timing
    t0 = time.perf_counter()
    verdicts = ra.simulate(blocks, rec)
    t_verdicts = time.perf_counter() - t0
    tracemalloc.start()
    t0 = time.perf_counter()
    scan = margin_scan(rec, blocks, "exact")
    t_margins = time.perf_counter() - t0
    peak_mb = tracemalloc.get_traced_memory()[1] / 1e6
    tracemalloc.stop()
    k = min(COMPARED, n)
    sub = blocks.take(np.arange(k))
    t0 = time.perf_counter()
    fine = margin_scan(rec, sub, "exact", plan="fine")
    t_fine = time.perf_counter() - t0
    adaptive = margin_scan(rec, sub, "exact", plan="adaptive")
    a = np.array([np.nan if m.margin is None else m.margin for m in adaptive.margins])
    f = np.array([np.nan if m.margin is None else m.margin for m in fine.margins])
    off = np.abs(np.log(a / f))
    return {
        "blocks": n,
        "record": "records/synthetic_ricker.mseed (E)",
        "overturned_share": float(np.mean(verdicts.overturned)),
        "verdicts_s": t_verdicts,
        "margins_s": t_margins,
        "margins_s_per_block": t_margins / n,
        "margin_plan": scan.plan,
        "simulations_per_block": scan.simulations / max(scan.scanned_blocks, 1),
        "scan_batches": scan.rounds,
        "python_memory_peak_mb": peak_mb,
        "blocks_with_a_margin": int(sum(m.margin is not None for m in scan.margins)),
        "borderline_blocks": int(_flags(scan.margins).sum()),
        "compared_blocks": k,
        "fine_s_per_block": t_fine / k,
        "fine_simulations_per_block": fine.simulations / max(fine.scanned_blocks, 1),
        "adaptive_simulations_per_block": adaptive.simulations / max(adaptive.scanned_blocks, 1),
        "margins_within_2pct_of_fine": float(np.mean(off[np.isfinite(off)] <= 0.02)),
        "margin_largest_difference": float(np.nanmax(np.exp(off)) - 1.0),
        "same_margin_presence": float(np.mean(np.isnan(a) == np.isnan(f))),
        "borderline_agreement": float(np.mean(_flags(adaptive.margins) == _flags(fine.margins))),
        "target": f"{TARGET_BLOCKS:,} blocks with margins in {TARGET_S:g} s",
        "machine": f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}",
        "date": time.strftime("%Y-%m-%d"),
    }


def write(data: dict) -> None:
    OUT.mkdir(exist_ok=True)
    (OUT / "inventory.json").write_text(json.dumps(data, indent=1) + "\n")
    n = data["blocks"]
    met = n >= TARGET_BLOCKS and data["margins_s"] <= TARGET_S
    lines = [
        "# Inventories: verdicts alone against verdicts with margins",
        "",
        f"{n:,} seeded blocks (h/b 2-10, R 0.3-3 m, Housner r, all distinct) under {data['record']}.",
        "",
        "| run | seconds | per block (ms) |",
        "|---|---|---|",
        f"| verdicts alone | {data['verdicts_s']:.2f} | {1000 * data['verdicts_s'] / n:.3f} |",
        f"| verdicts with margins ({data['margin_plan']} scan: {data['simulations_per_block']:.0f} "
        f"simulations a block in {data['scan_batches']} batches) | {data['margins_s']:.1f} | "
        f"{1000 * data['margins_s_per_block']:.2f} |",
        "",
        f"- Target: {data['target']}: **{'met' if met else 'not met'}** ({data['margins_s']:.0f} s; "
        f"margins cost {data['margins_s'] / data['verdicts_s']:.0f}x the verdicts alone). The scan's "
        f"Python memory peaked at {data['python_memory_peak_mb']:.0f} MB (linear in blocks).",
        f"- The adaptive scan against the fine one (scenes of up to 200 distinct blocks) on the first "
        f"{data['compared_blocks']} blocks: {data['adaptive_simulations_per_block']:.0f} against "
        f"{data['fine_simulations_per_block']:.0f} simulations a block; margins within 2 % of the "
        f"fine scan's for {100 * data['margins_within_2pct_of_fine']:.1f} % of blocks (largest "
        f"difference {100 * data['margin_largest_difference']:.0f} %: nested bands near the threshold), "
        f"the same borderline flag for {100 * data['borderline_agreement']:.1f} %.",
        f"- Machine: {data['machine']}, {data['date']}.",
        "",
    ]
    (OUT / "inventory.md").write_text("\n".join(lines))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--blocks", type=int, default=TARGET_BLOCKS)
    write(run(parser.parse_args().blocks))
    print((OUT / "inventory.md").read_text())


if __name__ == "__main__":
    main()
