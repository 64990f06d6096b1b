"""The worst horizontal orientation, measured: on the shared two-component records, how much the
envelope of exact maps over 12 azimuths adds to the worse recorded component's overturned share.

Writes benchmarks/results/orientation.{json,md}. Reads ../shared/records (skipped where absent).
"""

from __future__ import annotations

import json
import os
import time
from pathlib import Path

import numpy as np

import rockassess as ra
from rockassess.assess import pipeline as assess

OUT = Path(__file__).resolve().parent / "results"
ROOT = Path(__file__).resolve().parents[1]
SHARED = Path(os.environ.get("ROCKASSESS_SHARED", ROOT.parent / "shared"))
PAIRS = {
    "Duzce (Kocaeli 1999)": "RSN1158_KOCAELI_DZC*.AT2",
    "El Centro #4 (Imperial Valley 1979)": "RSN179_IMPVALL_H-E04*.AT2",
    "Rinaldi (Northridge 1994)": "RSN1063_NORTHR_RRS*.AT2",
}
N_AZIMUTHS, GRID = 12, 30


def orientation_benchmark() -> list[str]:
    if not (SHARED / "records").is_dir():
        return ["# Orientation", "", f"skipped: {SHARED / 'records'} is absent"]
    hb, ip = np.linspace(2, 12, GRID), np.linspace(0.1, 1.0, GRID)
    rows = []
    for label, pattern in PAIRS.items():
        files = sorted((SHARED / "records").glob(pattern))
        (motion,) = ra.read_motion(files)
        t0 = time.perf_counter()
        report = assess.evaluate(
            [motion], outputs=["exact-map"], h_over_b=hb, inv_p_s=ip, orientations=N_AZIMUTHS, stamp=False
        )
        seconds = time.perf_counter() - t0
        o = report["orientation"]
        recorded = {
            c["component"]: c["map"]["overturned_fraction"]
            for c in report["components"]
            if not c.get("governing_orientation")
        }
        worse = max(recorded.values())
        rows.append(
            {
                "record": label,
                "components": recorded,
                "worse_component": worse,
                "envelope": o["envelope_fraction"],
                "added_points": 100 * (o["envelope_fraction"] - worse),
                "governing_azimuth_deg": o["governing_azimuth_deg"],
                "governing_share": max(o["share_of_map_by_azimuth"]),
                "seconds": seconds,
            }
        )
    OUT.mkdir(exist_ok=True)
    (OUT / "orientation.json").write_text(
        json.dumps({"azimuths": N_AZIMUTHS, "grid": GRID, "rows": rows}, indent=2)
    )
    lines = [
        "# Orientation",
        "",
        f"Exact {GRID} x {GRID} maps (h/b 2-12, 1/p 0.1-1 s) at {N_AZIMUTHS} azimuths over 0-180 degrees, "
        "from each station's pair of horizontals: the share of the map that overturns.",
        "",
        "| record | components | worse component | envelope | added (points) | governing azimuth (its share) "
        "| seconds |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        comps = ", ".join(f"{k}: {v:.1%}" for k, v in r["components"].items())
        lines.append(
            f"| {r['record']} | {comps} | {r['worse_component']:.1%} | {r['envelope']:.1%} | "
            f"{r['added_points']:+.1f} | {r['governing_azimuth_deg']:g} deg ({r['governing_share']:.1%}) | "
            f"{r['seconds']:.1f} |"
        )
    lines += [
        "",
        "The envelope is what a block of unknown orientation risks; the recorded components see only "
        "two of its directions.",
        "",
        "Regenerate: `python -m benchmarks`.",
    ]
    (OUT / "orientation.md").write_text("\n".join(lines) + "\n")
    return lines
