"""`python -m benchmarks`: every benchmark in one run; writes benchmarks/README.md and results/.

Work-precision of the rocking solvers against solve_ivp and fixed-step RK4 baselines
(results/work_precision.{json,md,png}), surrogates against exact (benchmarks/surrogates.py) and
risk maps and skipping (benchmarks/maps.py). The benchmark set: every pulse,
w/p in {1, 2.5, 4}, amplitudes 1.5/3/5 (in g tan theta_c), theta_c in {0.1, 0.25},
r in {0.7, 0.9}. Reference: the exact solver at its strictest (rtol 1e-13, 64 nodes
per period of degree 9), cross-checked against solve_ivp DOP853 at rtol 1e-12.
Every timing is the best of REPEATS runs (baselines included), the millisecond-long batched
ones of BATCH_REPEATS, so that they too reach the noise floor.
"""

from __future__ import annotations

import itertools
import json
import math
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

import rockassess as ra

from .baseline_ivp import simulate_ivp
from .baseline_rk4 import simulate_rk4

OUT = Path(__file__).resolve().parent / "results"
REPEATS = 5  # runs of each timing; the millisecond-long batched ones get BATCH_REPEATS
BATCH_REPEATS = 25
REFERENCE = dict(rtol=1e-13, atol=1e-15, nodes_per_period=64)


def cases():
    for name, ratio, amp, tc, r in itertools.product(
        ["sine", "cosine", "ricker", "tricker", "rect"],
        [1.0, 2.5, 4.0],
        [1.5, 3.0, 5.0],
        [0.1, 0.25],
        [0.7, 0.9],
    ):
        p = 2.0
        yield name, tc, p, r, ra.pulse(name, amp * math.tan(tc), ratio * p / (2 * math.pi))


def best_of(run, *args, repeats=REPEATS, **kwargs):
    """The (result, seconds) of the fastest of `repeats` calls of run(*args, **kwargs)."""
    return min((run(*args, **kwargs) for _ in range(repeats)), key=lambda x: x[1])


def run_exact(case_list, **opts):
    """One `simulate` call per case on a fresh copy of its pulse (so its forcing is built too),
    as a user simulating one block at a time; (results, seconds)."""
    out = []
    t0 = time.perf_counter()
    for _name, tc, p, r, pul in case_list:
        res = ra.simulate(ra.Blocks([tc], [p], [r]), pul.with_(), **opts)
        out.append((bool(res.overturned[0]), float(res.theta_max_ratio[0])))
    return out, time.perf_counter() - t0


def run_ivp(case_list, **opts):
    out = []
    t0 = time.perf_counter()
    for _name, tc, p, r, pul in case_list:
        ov, _imp, tmr = simulate_ivp(tc, p, r, pul, **opts)
        out.append((ov, tmr))
    return out, time.perf_counter() - t0


def run_rk4(case_list, n_steps):
    out = []
    t0 = time.perf_counter()
    for _name, tc, p, r, pul in case_list:
        out.append(tuple(simulate_rk4(tc, p, r, pul, n_steps)))
    return out, time.perf_counter() - t0


def similarity_groups(case_list):
    """Per pulse shape: case indices and the blocks and amplitude factors that make every case
    of that shape the response to ONE reference pulse (1 g, 1 Hz), by similarity (same theta_c,
    r, w/p and amplitude): (name, indices, Blocks, amplitude factors)."""
    groups = []
    for name in dict.fromkeys(c[0] for c in case_list):
        idx = [i for i, c in enumerate(case_list) if c[0] == name]
        omega_ref = 2 * math.pi
        ratio = np.array([case_list[i][4].omega / case_list[i][2] for i in idx])
        blocks = ra.Blocks([case_list[i][1] for i in idx], omega_ref / ratio, [case_list[i][3] for i in idx])
        groups.append((name, idx, blocks, np.array([case_list[i][4].amplitude_g for i in idx])))
    return groups


def run_similarity_batch(groups, n, **opts):
    """All cases of one pulse shape in ONE call; the reference pulses (and their forcings) are
    made inside the timing, the results are unpacked after it."""
    t0 = time.perf_counter()
    results = [
        ra.simulate(blocks, ra.pulse(name, 1.0, 1.0), amplitude_scale=amp, **opts)
        for name, idx, blocks, amp in groups
    ]
    secs = time.perf_counter() - t0
    out = [None] * n
    for (_name, idx, _blocks, _amp), res in zip(groups, results, strict=True):
        for k, i in enumerate(idx):
            out[i] = (bool(res.overturned[k]), float(res.theta_max_ratio[k]))
    return out, secs


def errors(results, ref):
    mis = np.mean([a[0] != b[0] for a, b in zip(results, ref, strict=True)])
    both = [(a[1], b[1]) for a, b in zip(results, ref, strict=True) if not a[0] and not b[0]]
    err = max((abs(x - y) for x, y in both), default=0.0)
    return float(mis), float(err)


def _row(solver, settings, result, secs, n, ref, default=False):
    mis, err = errors(result, ref)
    return {
        "solver": solver,
        "settings": settings,
        "seconds": secs,
        "ms_per_case": 1e3 * secs / n,
        "misclassified": mis,
        "theta_max_ratio_max_error": err,
        "default": default,
    }


def work_precision() -> list[str]:
    case_list = list(cases())
    n = len(case_list)
    print(f"{n} cases; warming up the JIT ...", file=sys.stderr)
    run_exact(case_list[:5])
    ref, _ = run_exact(case_list, **REFERENCE)
    rows = []
    exact_configs = [
        dict(rtol=1e-6, atol=1e-8),
        dict(rtol=1e-8, atol=1e-10),
        {},
        dict(rtol=1e-12, atol=1e-14),
        dict(nodes_per_period=256, degree=3),
    ]
    for opts in exact_configs:
        res, secs = best_of(run_exact, case_list, **opts)
        rows.append(_row("exact", opts or "defaults", res, secs, n, ref, default=not opts))
    res, secs = best_of(run_exact, case_list, solver="linear", nodes_per_period=512)
    rows.append(_row("linear", {"nodes_per_period": 512}, res, secs, n, ref))
    ivp_rows = []
    for method, rt in [("DOP853", 1e-10), ("DOP853", 1e-8), ("RK45", 1e-8), ("DOP853", 1e-12)]:
        res, secs = best_of(run_ivp, case_list, method=method, rtol=rt, atol=rt * 1e-2)
        ivp_rows.append(_row(f"solve_ivp {method}", {"rtol": rt, "atol": rt * 1e-2}, res, secs, n, ref))
    rows += ivp_rows
    for n_steps in (1000, 4000):
        res, secs = best_of(run_rk4, case_list, n_steps)
        rows.append(_row("fixed-step RK4", {"steps_per_pulse": n_steps}, res, secs, n, ref))
    groups = similarity_groups(case_list)
    for opts in ({}, dict(rtol=1e-8, atol=1e-10)):
        run_similarity_batch(groups, n, **opts)
        res, secs = best_of(run_similarity_batch, groups, n, repeats=BATCH_REPEATS, **opts)
        rows.append(_row("exact, one call per pulse shape", opts or "defaults", res, secs, n, ref))
    base = ivp_rows[0]  # DOP853 at rtol 1e-10
    for row in rows:
        row["speedup_vs_dop853_1e-10"] = base["seconds"] / row["seconds"]

    # batched: blocks sharing one pulse (shape and frequency) go in one call, as maps and spectra run
    def run_batched(**opts):
        t0 = time.perf_counter()
        groups = {}
        for case in case_list:
            groups.setdefault((case[0], case[4].frequency_hz), []).append(case)
        for sub in groups.values():
            pul = sub[0][4].with_()
            scale = np.array([c[4].amplitude_g for c in sub]) / pul.amplitude_g
            ra.simulate(
                ra.Blocks([c[1] for c in sub], [c[2] for c in sub], [c[3] for c in sub]),
                pul,
                amplitude_scale=scale,
                **opts,
            )
        return None, time.perf_counter() - t0

    batch_secs = best_of(run_batched, repeats=BATCH_REPEATS)[1]
    cross = errors(run_ivp(case_list, method="DOP853", rtol=1e-12, atol=1e-14)[0], ref)
    shape_row = next(
        r for r in rows if r["solver"].startswith("exact, one call") and r["settings"] == "defaults"
    )
    meta = {
        "cases": n,
        "machine": platform.machine(),
        "processor": platform.processor(),
        "cores": os.cpu_count(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "rockassess": ra.__version__,
        "date": time.strftime("%Y-%m-%d"),
        "repeats": REPEATS,
        "batch_repeats": BATCH_REPEATS,
        "reference": REFERENCE,
        "batched_by_pulse_seconds": batch_secs,
        "batched_by_pulse_speedup_vs_dop853_1e-10": base["seconds"] / batch_secs,
        "reference_cross_check_vs_dop853_1e-12": {
            "misclassified": cross[0],
            "theta_max_ratio_max_error": cross[1],
        },
    }
    OUT.mkdir(exist_ok=True)
    (OUT / "work_precision.json").write_text(json.dumps({"meta": meta, "rows": rows}, indent=2))
    default = next(r for r in rows if r["default"])
    lines = [
        "# Work-precision: exact solver against solve_ivp and fixed-step RK4 baselines",
        "",
        f"{n} cases (5 pulses x w/p 1, 2.5, 4 x amplitude 1.5, 3, 5 g tan(theta_c) x theta_c 0.1, 0.25"
        f" x r 0.7, 0.9). Reference: exact at rtol 1e-13, 64 nodes/period of degree 9. Errors on"
        f" survivors' theta_max/theta_c; misclassified = verdict differs from the reference. Times"
        f" are the best of {REPEATS} runs, baselines included; batched (millisecond) ones the best of"
        f" {BATCH_REPEATS}.",
        "",
        "| solver | settings | ms/case | misclassified | max error theta_max/theta_c "
        "| speed-up vs DOP853 1e-10 |",
        "|---|---|---|---|---|---|",
    ]
    for row in rows:
        mark = " (default)" if row["default"] else ""
        lines.append(
            f"| {row['solver']}{mark} | {row['settings']} | {row['ms_per_case']:.4f} | "
            f"{row['misclassified']:.3f} | {row['theta_max_ratio_max_error']:.2e} | "
            f"{row['speedup_vs_dop853_1e-10']:.0f}x |"
        )
    lines += [
        "",
        f"- Default settings, one call per pulse shape (36 blocks each, by similarity): "
        f"{1e3 * shape_row['seconds']:.2f} ms for the whole set, "
        f"**{shape_row['speedup_vs_dop853_1e-10']:.0f}x** "
        f"faster than solve_ivp DOP853 at rtol 1e-10, at error {shape_row['theta_max_ratio_max_error']:.1e}"
        f" against its {base['theta_max_ratio_max_error']:.1e}.",
        f"- One call per pulse (shape and frequency, 15 calls): {1e3 * batch_secs:.2f} ms, "
        f"{meta['batched_by_pulse_speedup_vs_dop853_1e-10']:.0f}x.",
        f"- One call per case, the pulse's forcing built in each: {default['ms_per_case']:.3f} ms/case, "
        f"{default['speedup_vs_dop853_1e-10']:.0f}x: Python's per-call overhead (about 0.1 ms) dominates.",
        f"- Reference cross-check against DOP853 rtol 1e-12: misclassified {cross[0]:.3f}, max"
        f" error {cross[1]:.2e}.",
        "",
        f"Machine: {meta['machine']}, {meta['cores']} cores, Python {meta['python']}, numpy {meta['numpy']}, "
        f"{meta['date']}.",
        "Regenerate: `python -m benchmarks`.",
        "",
        "![work-precision](work_precision.png)",
    ]
    (OUT / "work_precision.md").write_text("\n".join(lines) + "\n")
    _plot(rows)
    return lines


def _plot(rows):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    for row in rows:
        err = max(row["theta_max_ratio_max_error"], 1e-16)
        style = {"exact": "o", "linear": "s", "fixed-step RK4": "v"}.get(row["solver"], "^")
        if row["solver"].startswith("exact,"):
            style = "D"
        ax.loglog(row["ms_per_case"], err, style, label=f"{row['solver']} {row['settings']}"[:60])
    xs = [r["ms_per_case"] for r in rows]
    es = [max(r["theta_max_ratio_max_error"], 1e-16) for r in rows]
    front, best = [], math.inf
    for i in np.argsort(xs):
        if es[i] < best:
            best = es[i]
            front.append(i)
    ax.loglog([xs[i] for i in front], [es[i] for i in front], "k--", lw=0.8, label="Pareto front")
    ax.set_xlabel("run time per case (ms)")
    ax.set_ylabel("max error in theta_max/theta_c")
    ax.legend(fontsize=6)
    ax.grid(alpha=0.3, which="both")
    fig.savefig(OUT / "work_precision.png", dpi=120, bbox_inches="tight")
    plt.close(fig)


def main() -> int:
    from .equivalence import equivalence_benchmark
    from .evaluate_stages import evaluate_benchmark
    from .fragility import fragility_benchmark
    from .maps import map_benchmark
    from .orientation import orientation_benchmark
    from .records import records_benchmark
    from .surrogates import surrogate_benchmark
    from .vertical import vertical_benchmark

    t0 = time.perf_counter()
    sections = [
        work_precision(),
        records_benchmark(),
        surrogate_benchmark(),
        map_benchmark(),
        fragility_benchmark(),
        orientation_benchmark(),
        vertical_benchmark(),
        equivalence_benchmark(),
        evaluate_benchmark(),
    ]
    seconds = time.perf_counter() - t0
    readme = [
        "# Benchmarks",
        "",
        "Made by `python -m benchmarks` (from the repository root) in one run on this machine "
        f"({platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}); "
        f"the whole run took {seconds:.0f} s on {time.strftime('%Y-%m-%d')}. Each section's files are in "
        "[results/](results/): `work_precision.{json,md,png}`, `records.{json,md}`, "
        "`surrogates.{json,md}`, `maps.{json,md}`, `fragility.{json,md,png}`, `orientation.{json,md}`, "
        "`vertical.{json,md}`, `equivalence.{json,md}`, `evaluate.{json,md}`.",
        "",
    ]
    for lines in sections:
        readme += [
            line.replace("(work_precision.png)", "(results/work_precision.png)").replace(
                "(fragility.png)", "(results/fragility.png)"
            )
            for line in lines
            if not line.startswith("Regenerate")
        ] + [""]
    (Path(__file__).resolve().parent / "README.md").write_text("\n".join(readme))
    print("\n".join(readme))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
