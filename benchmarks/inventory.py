"""Inventories: a scene of many blocks under one record, its verdicts alone
against its verdicts with margins (the margin scan, borderline bands included), in one run.
Writes benchmarks/results/inventory.{json,md}. `python -m benchmarks.inventory [--blocks N]`
runs it alone (default 1,000 blocks; the issue's target is 10,000 with margins in 2 minutes).

The blocks are drawn once, seeded: slenderness h/b 2-10 and half-diagonal R 0.3-3 m, Housner's
r, under the bundled example's E component (30 s at 100 Hz, PGA 0.30 g).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time
from pathlib import Path

import numpy as np

import rockassess as ra
from rockassess.dynamics.margins import margin_grid, margins

ROOT = Path(__file__).resolve().parents[1]
OUT = Path(__file__).resolve().parent / "results"
TARGET_BLOCKS, TARGET_S = 10_000, 120.0


def inventory(n: int, seed: int = 1) -> ra.Blocks:
    """n seeded blocks: h/b uniform 2-10, R uniform 0.3-3 m."""
    rng = np.random.default_rng(seed)
    hb, size = rng.uniform(2.0, 10.0, n), rng.uniform(0.3, 3.0, n)
    b = size / np.sqrt(1.0 + hb**2)
    return ra.Blocks.of([ra.Block(b=float(x), h=float(x * s)) for x, s in zip(b, hb, strict=True)])


def run(n: int) -> dict:
    rec = ra.read_record(ROOT / "records" / "synthetic_ricker.mseed", component="E")[0]
    blocks = inventory(n)
    ra.simulate(blocks.take(np.arange(2)), rec)  # the kernel compiled or loaded before timing
    t0 = time.perf_counter()
    verdicts = ra.simulate(blocks, rec)
    t_verdicts = time.perf_counter() - t0
    grid, _ = margin_grid(rec, blocks, "exact")
    t0 = time.perf_counter()
    found = margins(rec, blocks, "exact")
    t_margins = time.perf_counter() - t0
    per_block = t_margins / n
    return {
        "blocks": n,
        "record": "records/synthetic_ricker.mseed (E)",
        "overturned_share": float(np.mean(verdicts.overturned)),
        "verdicts_s": t_verdicts,
        "margins_s": t_margins,
        "margins_s_per_block": per_block,
        "scan_factors_per_block": int(grid.shape[1]),
        "blocks_with_a_margin": int(sum(m.margin is not None for m in found)),
        "margins_s_at_10000_blocks_estimated": per_block * TARGET_BLOCKS,
        "target": f"{TARGET_BLOCKS:,} blocks with margins in {TARGET_S:g} s",
        "machine": f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}",
        "date": time.strftime("%Y-%m-%d"),
    }


def write(data: dict) -> None:
    OUT.mkdir(exist_ok=True)
    (OUT / "inventory.json").write_text(json.dumps(data, indent=1) + "\n")
    ratio = data["margins_s"] / data["verdicts_s"]
    lines = [
        "# Inventories: verdicts alone against verdicts with margins",
        "",
        f"{data['blocks']:,} seeded blocks (h/b 2-10, R 0.3-3 m, Housner r) under {data['record']}.",
        "",
        "| run | seconds | per block (ms) |",
        "|---|---|---|",
        f"| verdicts alone | {data['verdicts_s']:.2f} | {1000 * data['verdicts_s'] / data['blocks']:.2f} |",
        f"| verdicts with margins (the scan: {data['scan_factors_per_block']} factors a block, then "
        f"bisections) | {data['margins_s']:.1f} | {1000 * data['margins_s_per_block']:.1f} |",
        "",
        f"- Margins cost {ratio:.0f}x the verdicts; at this rate {TARGET_BLOCKS:,} blocks take about "
        f"{data['margins_s_at_10000_blocks_estimated']:.0f} s, against the target of {TARGET_S:g} s "
        "(not met yet).",
        f"- Machine: {data['machine']}, {data['date']}.",
        "",
    ]
    (OUT / "inventory.md").write_text("\n".join(lines))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--blocks", type=int, default=1000)
    write(run(parser.parse_args().blocks))
    print((OUT / "inventory.md").read_text())


if __name__ == "__main__":
    main()
