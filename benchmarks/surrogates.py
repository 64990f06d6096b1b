"""Surrogates: error against exact and throughput per batch size, both models, one run.

Writes benchmarks/results/surrogates.{json,md}. Error is the misclassified share of a fixed
uniform test set in rocknet's documented ranges (and of the paper's domain for both models).
"""

from __future__ import annotations

import json
import platform
import time
from pathlib import Path

import numpy as np

from rockassess.surrogate.contract import get_surrogate
from rockassess.training.datasets import label_exact, sample_uniform
from rockassess.training.modelcards import compare_on_paper_domain

OUT = Path(__file__).resolve().parent / "results"
PULSES = ("sine", "cosine", "ricker", "tricker", "rect")


def _throughput(fn, n: int, repeats: int = 3) -> float:
    fn(min(n, 1000))
    best = min(_timed(fn, n) for _ in range(repeats))
    return n / best


def _timed(fn, n):
    t0 = time.perf_counter()
    fn(n)
    return time.perf_counter() - t0


def _machine() -> dict:
    import onnxruntime

    return {
        "machine": platform.machine(),
        "processor": platform.processor(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "onnxruntime": onnxruntime.__version__,
    }


def surrogate_benchmark(n_test: int = 5000, seed: int = 4242) -> list[str]:
    rocknet, paper = get_surrogate("rocknet"), get_surrogate("paper-mlp")
    rows = []
    big = sample_uniform(1_000_000, seed)
    phys = (
        big.amplification * np.tan(big.theta_c),
        np.full(len(big), 2 * np.pi),
        big.theta_c,
        2 * np.pi / big.omega_ratio,
        np.full(len(big), 0.8),
    )
    for pulse in PULSES:
        test = label_exact(pulse, sample_uniform(n_test, seed + 1))
        t0 = time.perf_counter()
        label_exact(pulse, sample_uniform(n_test, seed + 1))
        exact_rate = n_test / (time.perf_counter() - t0)
        wrong = np.mean((rocknet.predict_features(pulse, test.features()) > 0.5) != test.overturned)
        cmp = compare_on_paper_domain(pulse, n_test, seed + 2)
        rates = {}
        for size in (1_000, 100_000, 1_000_000):
            rates[size] = _throughput(
                lambda k, pulse=pulse, phys=phys: rocknet.predict_arrays(pulse, *(a[:k] for a in phys)), size
            )
        paper_rate = _throughput(
            lambda k, pulse=pulse, phys=phys: paper.predict_arrays(pulse, *(a[:k] for a in phys)), 1_000_000
        )
        rows.append(
            {
                "pulse": pulse,
                "rocknet_misclassified": float(wrong),
                "paper_domain": cmp,
                "rocknet_cases_per_s": rates,
                "paper_mlp_cases_per_s_1e6": paper_rate,
                "exact_cases_per_s": exact_rate,
            }
        )
    OUT.mkdir(exist_ok=True)
    (OUT / "surrogates.json").write_text(
        json.dumps(
            {
                "rows": rows,
                "n_test": n_test,
                "seed": seed,
                "date": time.strftime("%Y-%m-%d"),
                "machine": _machine(),
            },
            indent=2,
        )
    )
    lines = [
        "# Surrogates against exact",
        "",
        f"Misclassified share on {n_test} uniform cases in rocknet's ranges (seed {seed + 1}); paper domain: "
        f"{n_test} cases uniform in the paper's input ranges, r = 0.8, "
        "scored where both models are in range. "
        "Throughput: rocknet.predict_arrays (physical units in, probabilities out) on 2 cores.",
        "",
        "| pulse | rocknet wrong | paper domain: rocknet wrong | paper-mlp wrong "
        "| rocknet cases/s (1e3 / 1e5 / 1e6 batch) | paper-mlp cases/s | exact cases/s (batched) |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        c, rt = r["paper_domain"], r["rocknet_cases_per_s"]
        lines.append(
            f"| {r['pulse']} | {r['rocknet_misclassified']:.2%} | {1 - c['rocknet_accuracy_shared']:.2%} | "
            f"{1 - c['paper_mlp_accuracy_shared']:.2%} | "
            f"{rt[1000]:.2e} / {rt[100000]:.2e} / {rt[1000000]:.2e} | "
            f"{r['paper_mlp_cases_per_s_1e6']:.2e} | {r['exact_cases_per_s']:.2e} |"
        )
    lines += ["", "Regenerate: `python -m benchmarks`."]
    (OUT / "surrogates.md").write_text("\n".join(lines) + "\n")
    return lines
