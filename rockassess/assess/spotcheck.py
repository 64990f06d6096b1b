"""Exact spot checks of fast answers: every surrogate map on a record comes with its error,
measured by exact simulation of a random, seeded sample of its cells.

The share of wrong cells is estimated from the sample, with a Wilson score interval at 95 %
(binomial, the sample drawn without replacement: the interval is slightly conservative),
split into missed overturns (the surrogate says safe, the record overturns the block) and
false alarms. 100 cells of a 60 x 60 map cost under 3 % of the exact map's time.
"""

from __future__ import annotations

import math
import time
import zlib

import numpy as np

from ..dynamics.simulate import simulate
from ..model.block import Blocks

#: Cells of the map simulated exactly on every fast answer (all of them on a smaller map).
SPOT_CHECK_CELLS = 100
#: The sample's seed (with the record's samples: the same record and map give the same cells).
SPOT_CHECK_SEED = 20261221
#: Above this estimated share of wrong cells the terminal says, in one line, not to trust the map.
SPOT_CHECK_THRESHOLD = 0.10
CONFIDENCE = 0.95
_Z = 1.959963984540054  # the standard normal quantile of 0.975


def wilson(k: int, n: int, z: float = _Z) -> tuple[float, float]:
    """The Wilson score interval of a binomial share k/n (the usual one for small counts and
    shares near 0 or 1, where the normal approximation fails)."""
    if n == 0:
        return 0.0, 1.0
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return (0.0 if k == 0 else max(0.0, centre - half)), (1.0 if k == n else min(1.0, centre + half))


def share(k: int, n: int) -> dict:
    """A share of the sample: its estimate and its 95 % interval."""
    lo, hi = wilson(k, n)
    return {"estimate": k / n if n else None, "low": lo, "high": hi, "count": int(k)}


def sample_cells(
    record, n_cells: int, cells: int = SPOT_CHECK_CELLS, seed: int = SPOT_CHECK_SEED
) -> np.ndarray:
    """Indices of the cells a spot check simulates: a seeded draw without replacement."""
    rng = np.random.default_rng([seed, zlib.crc32(np.ascontiguousarray(record.acc_g).tobytes())])
    return np.sort(rng.choice(n_cells, size=min(cells, n_cells), replace=False))


def spot_check(
    record,
    blocks: Blocks,
    said: np.ndarray,
    solver: str = "exact",
    options: dict | None = None,
    cells: int = SPOT_CHECK_CELLS,
    seed: int = SPOT_CHECK_SEED,
    settled=None,
) -> dict:
    """Exact verdicts on a sample of ``blocks`` (the map's cells, flattened) against the fast
    verdicts ``said`` (True: overturns): the estimated share of wrong cells, missed overturns
    and false alarms, each with its 95 % interval, and whether it exceeds the threshold. Cells
    ``settled`` already by exact simulation (``refine``) are right as they are: the sample
    still draws from the whole map, so the estimate is the delivered map's, and only its
    unsettled cells are simulated."""
    said = np.asarray(said, bool).ravel()
    known = np.zeros(said.size, bool) if settled is None else np.asarray(settled, bool).ravel()
    idx = sample_cells(record, said.size, cells, seed)
    exact = said[idx].copy()
    run = idx[~known[idx]]
    t0 = time.perf_counter()
    if run.size:
        exact[~known[idx]] = np.asarray(
            simulate(blocks.take(run), record, solver, **(options or {})).overturned, bool
        )
    elapsed = time.perf_counter() - t0
    fast = said[idx]
    n = idx.size
    missed, false_alarm = int(np.sum(~fast & exact)), int(np.sum(fast & ~exact))
    error = share(missed + false_alarm, n)
    return {
        "cells": int(n),
        "of_cells": int(said.size),
        "seed": int(seed),
        "solver": solver,
        "confidence": CONFIDENCE,
        "error": error,
        "missed": share(missed, n),
        "false_alarm": share(false_alarm, n),
        "threshold": SPOT_CHECK_THRESHOLD,
        "exceeds_threshold": bool(error["estimate"] is not None and error["estimate"] > SPOT_CHECK_THRESHOLD),
        "settled_in_sample": int(n - run.size),
        "time_s": elapsed,
        "method": f"exact simulation of {n} of {said.size} cells drawn at random (seed {seed}; "
        f"{n - run.size} of them settled exactly before); Wilson score interval at 95 %",
    }


__all__ = [
    "CONFIDENCE",
    "SPOT_CHECK_CELLS",
    "SPOT_CHECK_SEED",
    "SPOT_CHECK_THRESHOLD",
    "sample_cells",
    "share",
    "spot_check",
    "wilson",
]
