"""The main job, measured end to end: the exact record map against a floor (one RK4 step per
sample, no event location, on the same blocks), each stage of `evaluate` on the example record
with a cold and a warm cache, the exact map's time against record length, and the command line
as a user runs it (start-up, the first run with compilation, later runs).

Writes benchmarks/results/evaluate.{json,md}.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from numba import njit, prange

import rockassess as ra
from rockassess.assess import pipeline as assess
from rockassess.dynamics import maps
from rockassess.report import writers as reports

from .baseline_rk4 import _rk4

OUT = Path(__file__).resolve().parent / "results"
SHARED = Path(os.environ.get("ROCKASSESS_SHARED", Path(__file__).resolve().parents[2] / "shared"))
RECORD = Path(__file__).resolve().parents[1] / "records" / "synthetic_ricker.mseed"


@njit(parallel=True, cache=True)
def floor_pass(tc, p, acc, dt):
    """One RK4 step of Eq. (2) per sample interval for every block, no events: the cost of
    touching every sample once (theta_max/theta_c returned so the work cannot be skipped)."""
    out = np.zeros(tc.size)
    for i in prange(tc.size):
        th, om, peak, p2 = 0.0, 0.0, 0.0, p[i] * p[i]
        for k in range(acc.size - 1):
            a0, a1 = acc[k], acc[k + 1]
            side = 1.0 if th > 0.0 else (-1.0 if th < 0.0 else (-1.0 if a0 > 0.0 else 1.0))
            if th == 0.0 and om == 0.0 and abs(a0) <= math.tan(tc[i]):
                continue
            th, om = _rk4(th, om, dt, a0, 0.5 * (a0 + a1), a1, side, tc[i], p2)
            peak = max(peak, abs(th))
        out[i] = peak / tc[i]
    return out


def _stages(rec_path, cache_dir) -> dict:
    """Seconds per stage of the default evaluate (read, fit, exact map, surrogate map, spectra,
    report files with plots), from the progress messages' timestamps."""
    os.environ["ROCKASSESS_CACHE"] = str(cache_dir)
    marks = []
    t0 = time.perf_counter()
    recs = ra.read_record(rec_path)
    marks.append(("read", time.perf_counter()))
    report = assess.evaluate(
        recs, progress=lambda msg: marks.append((msg.split(": ", 1)[-1], time.perf_counter()))
    )
    marks.append(("done", time.perf_counter()))
    with tempfile.TemporaryDirectory() as tmp:
        reports.write(report, Path(tmp) / "r", plots=True)
    t_write = time.perf_counter()
    out, last = {"read": marks[0][1] - t0}, marks[0][1]
    for (name, t_start), (_, t_end) in zip(marks[1:-1], marks[2:], strict=True):
        key = name.split(" ")[0] + (" map" if "map" in name else "")
        out[key] = out.get(key, 0.0) + (t_end - t_start)
        last = t_end
    out["report files and plots"] = t_write - last
    out["total"] = t_write - t0
    return out


def _against_floor(rec, repeats=3) -> dict:
    """The exact 60 x 60 map of one record and the floor pass on the same (lifting) blocks, each
    the best of `repeats` runs in this process."""
    hb, ip = maps.grid_axes()
    blocks = maps.grid_blocks(hb, ip)
    lifts = np.tan(blocks.theta_c) < rec.pga_g
    tc, p = blocks.theta_c[lifts], blocks.p[lifts]
    floor_pass(tc[:2], p[:2], rec.acc_g, rec.dt)  # JIT warm-up
    maps.exact_map(rec, hb[:2], ip[:2], cache=False)
    floor_s = exact_s = math.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        floor_pass(tc, p, rec.acc_g, rec.dt)
        floor_s = min(floor_s, time.perf_counter() - t0)
        t0 = time.perf_counter()
        maps.exact_map(rec, hb, ip, cache=False)
        exact_s = min(exact_s, time.perf_counter() - t0)
    return {
        "blocks": int(lifts.sum()),
        "samples": rec.npts,
        "floor_s": floor_s,
        "exact_map_s": exact_s,
        "ratio": exact_s / floor_s,
    }


def _command() -> list[str]:
    """The installed console script beside this interpreter (no version-manager shim in the
    timing), else the one on PATH."""
    beside = Path(sys.executable).with_name("rockassess")
    return [str(beside if beside.exists() else shutil.which("rockassess"))]


def _wall(argv, env=None, repeats=1) -> float:
    """Best wall-clock seconds of a command over `repeats` runs (output discarded)."""
    best = math.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        subprocess.run(argv, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
        best = min(best, time.perf_counter() - t0)
    return best


ONE_CORE = "import rockassess as ra; ra.simulate(ra.Block(0.5, 2.0), ra.pulse('ricker', 1.0, 1.0))"


def _command_line() -> dict:
    """Start-up commands (best of 3) and `evaluate` on the example from the command line: the
    first run (a fresh numba cache: compilation included), a cold result cache (compiled), a
    warm one."""
    ra_cmd = _command()
    out = {
        "import rockassess": _wall([sys.executable, "-c", "import rockassess"], repeats=3),
        "rockassess --help": _wall([*ra_cmd, "--help"], repeats=3),
        "rockassess --version": _wall([*ra_cmd, "--version"], repeats=3),
        "rockassess plugins": _wall([*ra_cmd, "plugins"], repeats=3),
    }
    with tempfile.TemporaryDirectory() as tmp:
        env = {
            **os.environ,
            "NUMBA_CACHE_DIR": str(Path(tmp) / "numba"),
            "ROCKASSESS_CACHE": str(Path(tmp) / "first"),
        }
        job = [*ra_cmd, "evaluate", str(RECORD), "--out", str(Path(tmp) / "report")]
        first = []
        for i in range(2):  # this machine's speed wanders: the best of two fresh starts
            env["NUMBA_CACHE_DIR"] = str(Path(tmp) / f"numba{i}")
            env["ROCKASSESS_CACHE"] = str(Path(tmp) / f"first{i}")
            first.append(_wall(job, env))
        out["evaluate, first run (compiles)"] = min(first)
        cold, alone = [], []
        for i in range(3):  # figures drawn beside the work (report/drawing.py), interleaved with
            # the baseline: every figure drawn by the writer, in the same process
            env["ROCKASSESS_CACHE"] = str(Path(tmp) / f"alone{i}")
            alone.append(_wall(job, {**env, "ROCKASSESS_DRAW_BESIDE": "0"}))
            env["ROCKASSESS_CACHE"] = str(Path(tmp) / f"cold{i}")
            cold.append(_wall(job, env))
        out["evaluate, cold result cache"] = min(cold)
        out["evaluate, cold result cache, figures drawn in the same process"] = min(alone)
        out["evaluate, warm cache"] = _wall(job, env, repeats=3)
        vertical = []  # the first --vertical after plain runs: one kernel serves both
        for i in range(3):
            env["ROCKASSESS_CACHE"] = str(Path(tmp) / f"vertical{i}")
            vertical.append(_wall([*job, "--vertical"], env))
        out["evaluate --vertical, cold result cache (compiled plain)"] = min(vertical)
        started = _wall([*ra_cmd, "--version"], env, repeats=3)
        compiles: dict[str, list[float]] = {}
        for i in range(2):  # each kernel's compile from a fresh numba cache, interleaved with the
            # baseline (the library's first call, which compiles on one core), the best of two
            for name, argv in (
                ("exact", [*ra_cmd, "compile", "exact"]),
                ("one core", [sys.executable, "-c", ONE_CORE]),
                ("linear", [*ra_cmd, "compile", "linear"]),
            ):
                env["NUMBA_CACHE_DIR"] = str(Path(tmp) / f"numba-{name}-{i}")
                compiles.setdefault(name, []).append(_wall(argv, env))
        for solver in ("exact", "linear"):
            out[f"rockassess compile {solver} (fresh numba cache)"] = min(compiles[solver])
            out[f"  of which compiling {solver}"] = min(compiles[solver]) - started
        out["exact compiled on one core (the library's first simulate, fresh numba cache)"] = min(
            compiles["one core"]
        )
    return out


def evaluate_benchmark() -> list[str]:
    rec = ra.read_record(RECORD, component="E")[0]
    example = _against_floor(rec)
    floor_s, exact_s, lifting = example["floor_s"], example["exact_map_s"], example["blocks"]
    shared = sorted((SHARED / "records").glob("*.AT2")) + sorted(
        (SHARED / "records" / "knet").glob("*.[EN][WS]*")
    )
    per_record, still = (
        [dict(_against_floor(ra.read_record(RECORD, component="N")[0]), record=f"{RECORD.name} (N)")],
        [],
    )
    for path in shared:
        other = ra.read_record(path)[0]
        if np.tan(maps.grid_blocks(*maps.grid_axes()).theta_c).min() < other.pga_g:  # something lifts
            per_record.append(dict(_against_floor(other), record=path.name))
        else:
            still.append(path.name)
    saved = os.environ.get("ROCKASSESS_CACHE")
    with tempfile.TemporaryDirectory() as cache:
        cold = _stages(RECORD, cache)
        warm = _stages(RECORD, cache)
    if saved is None:
        os.environ.pop("ROCKASSESS_CACHE", None)
    else:
        os.environ["ROCKASSESS_CACHE"] = saved
    command_line = _command_line()
    lengths = []
    small = maps.grid_blocks(np.linspace(2, 12, 30), np.linspace(0.1, 1.0, 30))
    for amplitude in (1.0, 0.5):  # at half the amplitude few blocks overturn: they rock to the end
        for repeat in (1, 2, 4, 8):
            longer = rec.with_(acc_g=np.tile(amplitude * rec.acc_g, repeat))
            t0 = time.perf_counter()
            res = ra.simulate(small, longer)
            secs = time.perf_counter() - t0
            lengths.append(
                {
                    "amplitude_scale": amplitude,
                    "duration_s": longer.duration_s,
                    "seconds": secs,
                    "steps": int(res.steps.sum()),
                    "overturned": float(res.overturned.mean()),
                }
            )
    data = {
        "floor_s": floor_s,
        "exact_map_s": exact_s,
        "ratio": exact_s / floor_s,
        "blocks": lifting,
        "samples": rec.npts,
        "stages_cold": cold,
        "stages_warm": warm,
        "length": lengths,
        "shared_records": per_record,
        "command_line": command_line,
    }
    OUT.mkdir(exist_ok=True)
    (OUT / "evaluate.json").write_text(json.dumps(data, indent=2))
    lines = [
        "# Evaluate end to end",
        "",
        f"- Exact 60 x 60 map of `{RECORD.name}` (E, {lifting} blocks that lift, {rec.npts} "
        f"samples): {exact_s:.2f} s against {floor_s:.2f} s for the floor (one RK4 step per sample, no "
        f"event location, same blocks): **{exact_s / floor_s:.1f}x** the floor.",
        "",
        "| stage | cold cache (s) | warm cache (s) |",
        "|---|---|---|",
    ]
    for key in cold:
        lines.append(f"| {key} | {cold[key]:.2f} | {warm.get(key, float('nan')):.2f} |")
    if per_record:
        lines += [
            "",
            "The same on the example's N component and the shared records where a block of the map lifts "
            "(best of 3 each, this process):",
            "",
            "| record | blocks that lift | samples | exact map (s) | floor (s) | ratio |",
            "|---|---|---|---|---|---|",
        ]
        lines += [
            f"| {r['record']} | {r['blocks']} | {r['samples']} | {r['exact_map_s']:.2f} | "
            f"{r['floor_s']:.3f} | {r['ratio']:.1f}x |"
            for r in per_record
        ]
    if still:
        lines += ["", f"No block of the map lifts under {', '.join(still)} (nothing to integrate)."]
    lines += [
        "",
        "From the command line (this machine; the console script itself, no version-manager shim):",
        "",
        "| command | seconds |",
        "|---|---|",
    ]
    lines += [f"| `{name}` | {secs:.2f} |" for name, secs in command_line.items()]
    lines += [
        "",
        "Exact 30 x 30 map against record length (the example tiled; at half its amplitude few blocks "
        "overturn, so they rock to the end and the work grows with the length; the cost per step stays "
        "the same):",
        "",
        "| amplitude x | duration (s) | seconds | steps | ns per step | overturned |",
        "|---|---|---|---|---|---|",
    ]
    lines += [
        f"| {r['amplitude_scale']:g} | {r['duration_s']:.0f} | {r['seconds']:.3f} | {r['steps']} | "
        f"{1e9 * r['seconds'] / r['steps']:.0f} | {r['overturned']:.0%} |"
        for r in lengths
    ]
    lines += ["", "Regenerate: `python -m benchmarks`."]
    (OUT / "evaluate.md").write_text("\n".join(lines) + "\n")
    return lines
