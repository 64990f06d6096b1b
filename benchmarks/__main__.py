"""`python -m benchmarks`: every benchmark in one run; writes benchmarks/README.md and results/.

Work-precision of the rocking solvers against solve_ivp and fixed-step RK4 baselines
(results/work_precision.{json,md,png}), surrogates against exact (benchmarks/surrogates.py) and
risk maps and skipping (benchmarks/maps.py). The benchmark set: every pulse,
w/p in {1, 2.5, 4}, amplitudes 1.5/3/5 (in g tan theta_c), theta_c in {0.1, 0.25},
r in {0.7, 0.9}. Reference: the exact solver at its strictest (rtol 1e-13, 4096 nodes
per period), cross-checked against solve_ivp DOP853 at rtol 1e-12.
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


def cases():
    for name, ratio, amp, tc, r in itertools.product(
            ["sine", "cosine", "ricker", "tricker", "rect"], [1.0, 2.5, 4.0], [1.5, 3.0, 5.0],
            [0.1, 0.25], [0.7, 0.9]):
        p = 2.0
        yield name, tc, p, r, ra.pulse(name, amp * math.tan(tc), ratio * p / (2 * math.pi))


def run_exact(case_list, **opts):
    """One `simulate` call per case, as a user simulating one block at a time; (results, seconds)."""
    out = []
    t0 = time.perf_counter()
    for name, tc, p, r, pul in case_list:
        res = ra.simulate(ra.Blocks([tc], [p], [r]), pul, **opts)
        out.append((bool(res.overturned[0]), float(res.theta_max_ratio[0])))
    return out, time.perf_counter() - t0


def run_ivp(case_list, **opts):
    out = []
    t0 = time.perf_counter()
    for name, tc, p, r, pul in case_list:
        ov, _imp, tmr = simulate_ivp(tc, p, r, pul, **opts)
        out.append((ov, tmr))
    return out, time.perf_counter() - t0


def run_rk4(case_list, n_steps):
    out = []
    t0 = time.perf_counter()
    for name, tc, p, r, pul in case_list:
        out.append(tuple(simulate_rk4(tc, p, r, pul, n_steps)))
    return out, time.perf_counter() - t0


def run_similarity_batch(case_list, **opts):
    """All cases of one pulse shape in ONE call, by similarity (reference pulse, scaled p and amplitude)."""
    out = [None] * len(case_list)
    t0 = time.perf_counter()
    for name in dict.fromkeys(c[0] for c in case_list):
        idx = [i for i, c in enumerate(case_list) if c[0] == name]
        ref = ra.pulse(name, 1.0, 1.0)
        tc = np.array([case_list[i][1] for i in idx])
        ratio = np.array([case_list[i][4].omega / case_list[i][2] for i in idx])
        amp = np.array([case_list[i][4].amplitude_g for i in idx])
        res = ra.simulate(ra.Blocks(tc, ref.omega / ratio, [case_list[i][3] for i in idx]), ref,
                          amplitude_scale=amp, **opts)
        for k, i in enumerate(idx):
            out[i] = (bool(res.overturned[k]), float(res.theta_max_ratio[k]))
    return out, time.perf_counter() - t0


def errors(results, ref):
    mis = np.mean([a[0] != b[0] for a, b in zip(results, ref)])
    both = [(a[1], b[1]) for a, b in zip(results, ref) if not a[0] and not b[0]]
    err = max((abs(x - y) for x, y in both), default=0.0)
    return float(mis), float(err)


def work_precision() -> list[str]:
    case_list = list(cases())
    n = len(case_list)
    print(f"{n} cases; warming up the JIT ...", file=sys.stderr)
    run_exact(case_list[:5])
    ref, _ = run_exact(case_list, rtol=1e-13, atol=1e-15, nodes_per_period=4096)
    rows = []
    configs = [("exact", dict(nodes_per_period=npp, rtol=rt, atol=at), "exact")
               for npp, rt, at in [(64, 1e-6, 1e-8), (128, 1e-8, 1e-10), (256, 1e-10, 1e-14),
                                   (512, 1e-11, 1e-14), (1024, 1e-12, 1e-14)]]
    configs += [("linear", dict(nodes_per_period=512), "linear")]
    for label, opts, solver in configs:
        res, secs = run_exact(case_list, solver=solver, **opts)
        mis, err = errors(res, ref)
        rows.append({"solver": label, "settings": opts, "seconds": secs, "ms_per_case": 1e3 * secs / n,
                     "misclassified": mis, "theta_max_ratio_max_error": err,
                     "default": label == "exact" and opts["nodes_per_period"] == 256})
    ivp_rows = []
    for method, rt in [("DOP853", 1e-10), ("DOP853", 1e-8), ("RK45", 1e-8), ("DOP853", 1e-12)]:
        res, secs = run_ivp(case_list, method=method, rtol=rt, atol=rt * 1e-2)
        mis, err = errors(res, ref)
        ivp_rows.append({"solver": f"solve_ivp {method}", "settings": {"rtol": rt, "atol": rt * 1e-2},
                         "seconds": secs, "ms_per_case": 1e3 * secs / n, "misclassified": mis,
                         "theta_max_ratio_max_error": err, "default": False})
    rows += ivp_rows
    for n_steps in (1000, 4000):
        res, secs = run_rk4(case_list, n_steps)
        mis, err = errors(res, ref)
        rows.append({"solver": "fixed-step RK4", "settings": {"steps_per_pulse": n_steps}, "seconds": secs,
                     "ms_per_case": 1e3 * secs / n, "misclassified": mis,
                     "theta_max_ratio_max_error": err, "default": False})
    for opts in ({}, dict(nodes_per_period=512, rtol=1e-11, atol=1e-14)):
        run_similarity_batch(case_list[:10], **opts)
        res, secs = run_similarity_batch(case_list, **opts)
        mis, err = errors(res, ref)
        rows.append({"solver": "exact, one call per pulse shape", "settings": opts or "defaults",
                     "seconds": secs, "ms_per_case": 1e3 * secs / n, "misclassified": mis,
                     "theta_max_ratio_max_error": err, "default": False})
    base = next(r for r in ivp_rows if r["solver"] == "solve_ivp DOP853" and r["settings"]["rtol"] == 1e-10)
    for row in rows:
        row["speedup_vs_dop853_1e-10"] = base["seconds"] / row["seconds"]
    # batched: blocks sharing one pulse shape and frequency go in one call (what maps and spectra do)
    def run_batched(**opts):
        t0 = time.perf_counter()
        groups = {}
        for case in case_list:
            groups.setdefault((case[0], case[4].frequency_hz), []).append(case)
        for sub in groups.values():
            pul = sub[0][4]
            scale = np.array([c[4].amplitude_g for c in sub]) / pul.amplitude_g
            ra.simulate(ra.Blocks([c[1] for c in sub], [c[2] for c in sub], [c[3] for c in sub]),
                        pul, amplitude_scale=scale, **opts)
        return time.perf_counter() - t0

    batch_secs = run_batched()
    batch_equal_secs = run_batched(nodes_per_period=512, rtol=1e-11, atol=1e-14)
    cross = errors(run_ivp(case_list, method="DOP853", rtol=1e-12, atol=1e-14)[0], ref)
    meta = {"cases": n, "machine": platform.machine(), "processor": platform.processor(),
            "python": platform.python_version(), "numpy": np.__version__,
            "rockassess": ra.__version__, "date": time.strftime("%Y-%m-%d"),
            "batched_default_seconds": batch_secs,
            "batched_speedup_vs_dop853_1e-10": base["seconds"] / batch_secs,
            "batched_512_nodes_seconds": batch_equal_secs,
            "batched_512_nodes_speedup_vs_dop853_1e-10": base["seconds"] / batch_equal_secs,
            "reference_cross_check_vs_dop853_1e-12": {"misclassified": cross[0],
                                                       "theta_max_ratio_max_error": cross[1]}}
    OUT.mkdir(exist_ok=True)
    (OUT / "work_precision.json").write_text(json.dumps({"meta": meta, "rows": rows}, indent=2))
    lines = ["# Work-precision: exact solver against solve_ivp and fixed-step RK4 baselines", "",
             f"{n} cases (5 pulses x w/p 1, 2.5, 4 x amplitude 1.5, 3, 5 g tan(theta_c) x theta_c 0.1, 0.25"
             f" x r 0.7, 0.9). Reference: exact at rtol 1e-13, 4096 nodes/period. Errors on survivors'"
             f" theta_max/theta_c; misclassified = verdict differs from the reference.", "",
             "| solver | settings | ms/case | misclassified | max error theta_max/theta_c | speed-up vs DOP853 1e-10 |",
             "|---|---|---|---|---|---|"]
    for row in rows:
        mark = " (default)" if row["default"] else ""
        lines.append(f"| {row['solver']}{mark} | {row['settings']} | {row['ms_per_case']:.3f} | "
                     f"{row['misclassified']:.3f} | {row['theta_max_ratio_max_error']:.2e} | "
                     f"{row['speedup_vs_dop853_1e-10']:.0f}x |")
    default_err = next(r for r in rows if r["default"])["theta_max_ratio_max_error"]
    fine_err = next(r for r in rows if r["solver"] == "exact" and r["settings"]["nodes_per_period"] == 512
                    )["theta_max_ratio_max_error"]
    lines += ["", "Batched (blocks sharing a pulse in one call, as maps and spectra run):",
              f"- default settings (error {default_err:.1e}): {batch_secs:.3f} s for the whole set,"
              f" {meta['batched_speedup_vs_dop853_1e-10']:.0f}x faster than DOP853 rtol 1e-10;",
              f"- 512 nodes/period, rtol 1e-11 (error {fine_err:.1e}, DOP853 rtol 1e-10: "
              f"{base['theta_max_ratio_max_error']:.1e}): {batch_equal_secs:.3f} s, "
              f"{meta['batched_512_nodes_speedup_vs_dop853_1e-10']:.0f}x faster.",
              f"Reference cross-check against DOP853 rtol 1e-12: misclassified {cross[0]:.3f}, max"
              f" error {cross[1]:.2e}.", "",
              f"Machine: {meta['machine']}, Python {meta['python']}, numpy {meta['numpy']}, {meta['date']}.",
              "Regenerate: `python -m benchmarks`.", "", "![work-precision](work_precision.png)"]
    (OUT / "work_precision.md").write_text("\n".join(lines) + "\n")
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
    order = np.argsort(xs)
    front, best = [], math.inf
    for i in order:
        if es[i] < best:
            best = es[i]
            front.append(i)
    ax.loglog([xs[i] for i in front], [es[i] for i in front], "k--", lw=0.8, label="Pareto front")
    ax.set_xlabel("run time per case (ms)")
    ax.set_ylabel("max error in theta_max/theta_c")
    ax.legend(fontsize=6)
    ax.grid(alpha=0.3, which="both")
    fig.savefig(OUT / "work_precision.png", dpi=120, bbox_inches="tight")
    return lines


def main() -> int:
    from .maps import map_benchmark
    from .records import records_benchmark
    from .surrogates import surrogate_benchmark

    t0 = time.perf_counter()
    sections = [work_precision(), records_benchmark(), surrogate_benchmark(), map_benchmark()]
    seconds = time.perf_counter() - t0
    readme = ["# Benchmarks", "",
              "Made by `python -m benchmarks` (from the repository root) in one run on this machine "
              f"({platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}); "
              f"the whole run took {seconds:.0f} s on {time.strftime('%Y-%m-%d')}. Each section's files are in "
              "[results/](results/): `work_precision.{json,md,png}`, `records.{json,md}`, `surrogates.{json,md}`, `maps.{json,md}`.",
              ""]
    for lines in sections:
        readme += [line.replace("(work_precision.png)", "(results/work_precision.png)") for line in lines
                   if not line.startswith("Regenerate")] + [""]
    (Path(__file__).resolve().parent / "README.md").write_text("\n".join(readme))
    print("\n".join(readme))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
