"""Fragility over a record set, measured: 10 records x 20 PGA levels x the example scene, exact
on the local process pool and on a 2-worker Dask LocalCluster, and through the surrogate;
the surrogate's medians and betas against the exact ones.

Writes benchmarks/results/fragility.{json,md,png}. Reads ../shared/records (skipped where absent).
"""

from __future__ import annotations

import json
import os
import platform
import shutil
import time
from pathlib import Path

import numpy as np

import rockassess as ra
from rockassess import cache as caches
from rockassess.assess.scenes import load_scene
from rockassess.fragility import analysis as frag

OUT = Path(__file__).resolve().parent / "results"
ROOT = Path(__file__).resolve().parents[1]
SHARED = Path(os.environ.get("ROCKASSESS_SHARED", ROOT.parent / "shared"))
LEVELS = np.round(np.arange(0.05, 1.0001, 0.05), 4)


def record_set() -> list:
    """The shared PEER records and the bundled examples' horizontals: the first 10 components."""
    recs = [r for f in sorted((SHARED / "records").glob("*.AT2")) for r in ra.read_record(f)]
    for name in ("synthetic_ricker", "synthetic_sine"):
        recs += [r for m in ra.read_motion(ROOT / "records" / f"{name}.mseed") for r in m.horizontals]
    return recs[:10]


def fragility_benchmark() -> list[str]:
    if not (SHARED / "records").is_dir():
        return ["# Fragility", "", f"skipped: {SHARED / 'records'} is absent"]
    recs = record_set()
    scene = load_scene(ROOT / "records" / "scene_example.toml")
    blocks, names = ra.Blocks.of([s.block for s in scene.blocks]), [s.name for s in scene.blocks]
    im = frag.IntensityMeasure.parse("pga")
    times = {}
    results = {}
    with caches.bypass():  # every run computes every task
        for executor in ("local", "dask"):
            t0 = time.perf_counter()
            results[executor] = frag.analyse(recs, blocks, names, im, LEVELS, executor=executor, workers=2)
            times[executor] = time.perf_counter() - t0
        t0 = time.perf_counter()
        results["surrogate"] = frag.analyse_surrogate(
            recs, blocks, names, im, LEVELS, surrogate="rocknet", executor="local", workers=2
        )
        times["surrogate"] = time.perf_counter() - t0
    same = results["local"]["blocks"] == results["dask"]["blocks"]
    rows = []
    for e, s in zip(results["local"]["blocks"], results["surrogate"]["blocks"], strict=True):
        ee, ss = e["limit_states"][-1], s["limit_states"][-1]
        rows.append(
            {
                "block": e["name"],
                "exact_median_g": ee["median"],
                "surrogate_median_g": ss["median"],
                "exact_beta": ee["beta"],
                "surrogate_beta": ss["beta"],
            }
        )
    data = {
        "records": [r.source.rsplit("/", 1)[-1] + f" {r.component}" for r in recs],
        "levels_g": LEVELS.tolist(),
        "blocks": names,
        "seconds": times,
        "local_equals_dask": same,
        "overturn": rows,
        "tasks": results["local"]["tasks"]["tasks"],
        "date": time.strftime("%Y-%m-%d"),
        "machine": platform.machine(),
        "python": platform.python_version(),
        "rockassess": ra.__version__,
    }
    OUT.mkdir(exist_ok=True)
    (OUT / "fragility.json").write_text(json.dumps(data, indent=2))
    _plot(results["local"], OUT / "fragility.png")

    def num(x):
        return "-" if x is None else f"{x:.3g}"

    lines = [
        "# Fragility",
        "",
        f"{len(recs)} records (the shared PEER records and the bundled examples' horizontals) x "
        f"{LEVELS.size} PGA levels ({LEVELS[0]:g}-{LEVELS[-1]:g} g) x the {len(names)} blocks of "
        f"`records/scene_example.toml`: {len(recs) * LEVELS.size * len(names)} exact simulations in "
        f"{data['tasks']} tasks, no cache.",
        "",
        "| run | seconds |",
        "|---|---|",
        f"| exact, local process pool (2 workers) | {times['local']:.1f} |",
        f"| exact, Dask LocalCluster (2 workers, start-up included) | {times['dask']:.1f} |",
        f"| surrogate (rocknet on each record's equivalent pulse; fits and the exact subsample "
        f"included) | {times['surrogate']:.1f} |",
        "",
        f"Local and Dask give identical curves: {same}.",
        "",
        "Overturning: exact against surrogate (median in g, beta):",
        "",
        "| block | exact median | surrogate median | exact beta | surrogate beta |",
        "|---|---|---|---|---|",
    ]
    lines += [
        f"| {r['block']} | {num(r['exact_median_g'])} | {num(r['surrogate_median_g'])} | "
        f"{num(r['exact_beta'])} | {num(r['surrogate_beta'])} |"
        for r in rows
    ]
    lines += ["", "![fragility](fragility.png)", "", "Regenerate: `python -m benchmarks`."]
    (OUT / "fragility.md").write_text("\n".join(lines) + "\n")
    return lines


def _plot(result: dict, path: Path) -> None:
    import tempfile

    from rockassess.report import fragility as fragility_report
    from rockassess.report.writers import plain

    whole = {  # what fragility.json holds around the analysis (the figure's model needs it)
        "tool": {"name": "rockassess", "version": ra.__version__},
        "created": None,
        "inputs": {
            "records": result["records"],
            "scene": "records/scene_example.toml",
            "solver": "exact",
            "surrogate": None,
        },
        **result,
        "map": None,
        "fail_on": None,
    }
    with tempfile.TemporaryDirectory() as tmp:
        made = fragility_report.plot(plain(whole), Path(tmp))
        shutil.copy(Path(tmp) / made[-1], path)  # the overview
