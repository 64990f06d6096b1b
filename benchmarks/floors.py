"""Floors: what a building's floor motion costs against the exact map it feeds, in one run.
Writes benchmarks/results/floors.{json,md}. `python -m benchmarks.floors` runs it alone.

The bundled example's E component (30 s at 100 Hz): the roof of a 5-storey shear building
(T1 0.6 s, 5 %, all 5 modes) and of a 20-storey flexural-shear one (T1 2 s, alpha0 5, the modes
to 95 % of the mass), each against the exact 60 x 60 map of that floor motion.
"""

from __future__ import annotations

import json
import os
import platform
import time
from pathlib import Path

import numpy as np

import rockassess as ra
from rockassess.building import Building, floor_motion
from rockassess.dynamics import maps

ROOT = Path(__file__).resolve().parents[1]
OUT = Path(__file__).resolve().parent / "results"
REPEATS = 5
BUILDINGS = {
    "5-storey shear, T1 0.6 s": (Building("shear", storeys=5, period_s=0.6, damping=0.05), 5),
    "20-storey flexural-shear, T1 2 s, alpha0 5": (
        Building("flexural-shear", storeys=20, period_s=2.0, damping=0.05, alpha0=5.0),
        20,
    ),
}


def _best(fn) -> float:
    times = []
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def run() -> dict:
    rec = ra.read_record(ROOT / "records" / "synthetic_ricker.mseed", component="E")[0]
    hb, ip = maps.grid_axes()
    grid = maps.grid_blocks(hb, ip)
    ra.simulate(grid.take(np.arange(2)), rec)  # compiled or loaded before timing
    rows = []
    for label, (building, floor) in BUILDINGS.items():
        fm = floor_motion(rec, building, floor)
        t_floor = _best(lambda b=building, k=floor: floor_motion(rec, b, k))
        t_map = _best(lambda m=fm.record: ra.simulate(grid, m))
        rows.append(
            {
                "building": label,
                "modes": len(fm.periods_s),
                "floor_s": t_floor,
                "exact_map_s": t_map,
                "share_of_map": t_floor / t_map,
                "pfa_over_pga": fm.amplification,
                "ring_down_s": fm.ring_down_s,
            }
        )
    return {
        "record": "records/synthetic_ricker.mseed (E)",
        "grid": f"{len(hb)} x {len(ip)}",
        "rows": rows,
        "machine": f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}",
        "date": time.strftime("%Y-%m-%d"),
    }


def write(data: dict) -> None:
    OUT.mkdir(exist_ok=True)
    (OUT / "floors.json").write_text(json.dumps(data, indent=1) + "\n")
    lines = [
        "# Floors: a floor motion's cost against the exact map it feeds",
        "",
        f"The roof of each building under {data['record']}; the exact {data['grid']} map of that "
        f"roof motion; best of {REPEATS}.",
        "",
        "| building | modes | floor motion (s) | exact map (s) | floor / map | PFA / PGA | ring-down (s) |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in data["rows"]:
        lines.append(
            f"| {r['building']} | {r['modes']} | {r['floor_s']:.3f} | {r['exact_map_s']:.2f} | "
            f"{100 * r['share_of_map']:.1f} % | {r['pfa_over_pga']:.2f} | {r['ring_down_s']:.1f} |"
        )
    lines += ["", f"- Machine: {data['machine']}, {data['date']}.", ""]
    (OUT / "floors.md").write_text("\n".join(lines))


def main() -> None:
    write(run())
    print((OUT / "floors.md").read_text())


if __name__ == "__main__":
    main()
