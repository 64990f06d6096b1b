"""Labelled cases for surrogates: sampling in the governing variables, exact labels by similarity.

By dimensional similarity the response to a pulse shape depends only on
(a_p / (g tan theta_c), w/p, theta_c, r). So any set of cases is labelled with ONE batch
call of the exact solver: a reference pulse of 1 Hz and 1 g, each case's block given
p = w_ref / (w/p) and the amplitude factor a_p/g. The solver parallelises over the batch.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..dynamics.simulate import simulate
from ..model.block import Blocks
from ..model.pulses import pulse as make_pulse

REF_FREQUENCY_HZ = 1.0
#: The pulse surrogate's documented input ranges (dimensionless amplitude a_p / (g tan theta_c),
#: w/p, theta_c rad, r): where rocknet is trained and tested (``rocknet.RANGES``).
RANGES = {"amplification": (1.0, 8.0), "omega_ratio": (0.5, 8.0), "theta_c": (0.05, 0.5), "r": (0.45, 1.0)}


@dataclass
class Cases:
    """Cases in the governing variables; ``overturned`` and ``theta_max_ratio`` once labelled."""

    amplification: np.ndarray
    omega_ratio: np.ndarray
    theta_c: np.ndarray
    r: np.ndarray
    overturned: np.ndarray | None = None
    theta_max_ratio: np.ndarray | None = None

    def __len__(self) -> int:
        return int(self.amplification.size)

    def features(self) -> np.ndarray:
        """(n, 4) network inputs: amplification, w/p, theta_c, r."""
        return np.column_stack([self.amplification, self.omega_ratio, self.theta_c, self.r])

    def subset(self, idx) -> Cases:
        def pick(a):
            return None if a is None else a[idx]

        return Cases(
            *(
                pick(getattr(self, f))
                for f in ("amplification", "omega_ratio", "theta_c", "r", "overturned", "theta_max_ratio")
            )
        )

    @classmethod
    def concat(cls, parts) -> Cases:
        fields = ("amplification", "omega_ratio", "theta_c", "r", "overturned", "theta_max_ratio")
        return cls(
            *(
                None if getattr(parts[0], f) is None else np.concatenate([getattr(p, f) for p in parts])
                for f in fields
            )
        )


def sample_uniform(n: int, seed: int, ranges: dict | None = None) -> Cases:
    """n cases drawn uniformly from the ranges (default: rocknet's input ranges, the held-out
    test distribution)."""
    ranges = RANGES if ranges is None else ranges
    rng = np.random.default_rng(seed)
    draw = {k: rng.uniform(lo, hi, n) for k, (lo, hi) in ranges.items()}
    return Cases(draw["amplification"], draw["omega_ratio"], draw["theta_c"], draw["r"])


def label_exact(pulse_name: str, cases: Cases, shape: dict | None = None, **options) -> Cases:
    """Exact verdicts and theta_max/theta_c for every case, in one similarity batch."""
    ref = make_pulse(pulse_name, amplitude=1.0, frequency=REF_FREQUENCY_HZ, **(shape or {}))
    p = ref.omega / cases.omega_ratio
    blocks = Blocks(cases.theta_c, p, cases.r)
    scale = cases.amplification * np.tan(cases.theta_c)
    res = simulate(blocks, ref, "exact", amplitude_scale=scale, **options)
    cases.overturned = np.asarray(res.overturned, dtype=bool)
    cases.theta_max_ratio = np.asarray(res.theta_max_ratio, dtype=float)
    return cases


def edge_refined(
    pulse_name: str,
    n: int,
    seed: int,
    ranges: dict | None = None,
    edge_fraction: float = 0.5,
    shape: dict | None = None,
) -> Cases:
    """Labelled cases with extra density at the overturning boundary (where errors live).

    A first uniform draw is labelled; for ``edge_fraction`` of the budget, neighbours of
    random cases are drawn at small offsets in amplification and w/p, and the pairs whose
    verdicts differ are kept, both of them (so both sides of each edge are in the data).
    """
    ranges = RANGES if ranges is None else ranges
    n_uniform = max(int(round(n * (1 - edge_fraction))), 2)
    base = label_exact(pulse_name, sample_uniform(n_uniform, seed, ranges), shape)
    parts, rng = [base], np.random.default_rng(seed + 1)
    budget = n - n_uniform
    while budget > 0:
        idx = rng.integers(0, len(base), max(8 * budget, 4000))  # few neighbours flip: draw many
        near = base.subset(idx)
        span_a = ranges["amplification"][1] - ranges["amplification"][0]
        span_w = ranges["omega_ratio"][1] - ranges["omega_ratio"][0]
        step = rng.choice([0.003, 0.01, 0.03], size=idx.size)
        near.amplification = np.clip(
            near.amplification + rng.normal(0, 1, idx.size) * step * span_a, *ranges["amplification"]
        )
        near.omega_ratio = np.clip(
            near.omega_ratio + rng.normal(0, 1, idx.size) * step * span_w, *ranges["omega_ratio"]
        )
        before = near.overturned
        near = label_exact(pulse_name, near, shape)
        take = np.flatnonzero(near.overturned != before)[: max(budget // 2, 1)]
        if take.size == 0:
            continue
        parts += [near.subset(take), base.subset(idx[take])]
        budget -= 2 * take.size
    out = Cases.concat(parts)
    return out.subset(np.arange(min(n, len(out))))


def near_edge(pulse_name: str, cases: Cases, rel_step: float = 0.02, shape: dict | None = None) -> np.ndarray:
    """Cases whose verdict changes within +-rel_step in amplitude (they sit near a band edge)."""
    flips = np.zeros(len(cases), bool)
    for factor in (1 - rel_step, 1 + rel_step):
        moved = Cases(cases.amplification * factor, cases.omega_ratio, cases.theta_c, cases.r)
        label_exact(pulse_name, moved, shape)
        flips |= moved.overturned != cases.overturned
    return flips


__all__ = ["RANGES", "Cases", "edge_refined", "label_exact", "near_edge", "sample_uniform"]
