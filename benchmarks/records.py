"""Real records against a block grid: exact at its settings and linear against exact at its strictest.

Reads the PEER records of ../shared/records/ (skipped with a note where absent); writes
benchmarks/results/records.{json,md}.
"""

from __future__ import annotations

import json
import os
import platform
import time
from pathlib import Path

import numpy as np

import rockassess as ra
from rockassess.dynamics import maps

from .baseline_ivp import RecordAsPulse, simulate_ivp

OUT = Path(__file__).resolve().parent / "results"
SHARED = Path(os.environ.get("ROCKASSESS_SHARED", Path(__file__).resolve().parents[2] / "shared"))
SETTINGS = [
    ("exact", {"rtol": 1e-6, "atol": 1e-8}),
    ("exact", {}),
    ("exact", {"series_cycles": False}),
    ("linear", {}),
]
#: The reference: exact at its strictest, every rocking cycle by steps (no series cycles).
REFERENCE = {"rtol": 1e-13, "atol": 1e-15, "series_cycles": False}


def records_benchmark() -> list[str]:
    files = sorted((SHARED / "records").glob("*.AT2"))
    if not files:
        return ["# Real records", "", f"skipped: {SHARED / 'records'} is absent"]
    blocks = maps.grid_blocks(np.linspace(3, 12, 8), np.linspace(0.2, 1.0, 8))
    rows = []
    for path in files:
        rec = ra.read_record(path)[0]
        ref = ra.simulate(blocks, rec, **REFERENCE)
        for solver, opts in SETTINGS:
            ra.simulate(maps.grid_blocks([5.0], [0.5]), rec, solver, **opts)
            t0 = time.perf_counter()
            res = ra.simulate(blocks, rec, solver, **opts)
            secs = time.perf_counter() - t0
            both = ~res.overturned & ~ref.overturned
            errs = np.abs(res.theta_max_ratio[both] - ref.theta_max_ratio[both])
            err = float(np.max(errs, initial=0.0))
            rows.append(
                {
                    "record": path.name,
                    "solver": solver,
                    "settings": opts or "defaults",
                    "seconds": secs,
                    "misclassified": float(np.mean(res.overturned != ref.overturned)),
                    "theta_max_ratio_max_error": err,
                    "theta_max_ratio_median_error": float(np.median(errs)) if errs.size else 0.0,
                    "overturned_share": float(ref.overturned.mean()),
                }
            )
    cross = _cross_check(files[0])
    OUT.mkdir(exist_ok=True)
    meta = {
        "machine": platform.machine(),
        "python": platform.python_version(),
        "rockassess": ra.__version__,
        "date": time.strftime("%Y-%m-%d"),
    }
    (OUT / "records.json").write_text(
        json.dumps(
            {"blocks": len(blocks), "rows": rows, "meta": meta, "reference_cross_check": cross}, indent=2
        )
    )
    lines = [
        "# Real records against a block grid",
        "",
        f"{len(blocks)} blocks (h/b 3-12 x 1/p 0.2-1.0 s, Housner r) per record; reference: exact at rtol "
        "1e-13 with every rocking cycle by steps (`series_cycles=False`). Errors in theta_max/theta_c of "
        "blocks that survive in both.",
        "",
        "| record | solver | settings | s for the grid | misclassified | median error | max error |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['record']} | {r['solver']} | {r['settings']} | {r['seconds']:.3f} | "
            f"{r['misclassified']:.3f} | {r['theta_max_ratio_median_error']:.1e} | "
            f"{r['theta_max_ratio_max_error']:.2e} |"
        )
    lines += [
        "",
        f"Reference cross-check on {cross['record']} ({cross['blocks']} blocks, h/b 4 and 8 x 1/p 0.3"
        f" and 0.8 s) against solve_ivp DOP853 at rtol 1e-12 on the linearly interpolated samples:"
        f" verdicts agree: {cross['verdicts_agree']}; max error in theta_max/theta_c of survivors"
        f" {cross['theta_max_ratio_max_error']:.1e}.",
    ]
    (OUT / "records.md").write_text("\n".join(lines) + "\n")
    return lines


def _cross_check(path) -> dict:
    """The records' reference (exact at rtol 1e-13) against the independent solve_ivp baseline."""
    rec = ra.read_record(path)[0]
    blocks = maps.grid_blocks(np.array([4.0, 8.0]), np.array([0.3, 0.8]))
    ref = ra.simulate(blocks, rec, **REFERENCE)
    source = RecordAsPulse(rec)
    ivp = [
        simulate_ivp(blocks.theta_c[i], blocks.p[i], blocks.r[i], source, rtol=1e-12, atol=1e-14)
        for i in range(len(blocks))
    ]
    survivors = [
        abs(tmr - ref.theta_max_ratio[i])
        for i, (ov, _imp, tmr) in enumerate(ivp)
        if not ov and not ref.overturned[i]
    ]
    return {
        "record": path.name,
        "blocks": len(blocks),
        "verdicts_agree": all(ov == bool(ref.overturned[i]) for i, (ov, _i, _t) in enumerate(ivp)),
        "theta_max_ratio_max_error": float(max(survivors, default=0.0)),
    }
