"""Fast maps settled by exact simulation where the surrogate is unsure, and along its mistakes.

A record surrogate's probability is well calibrated: its wrong cells lie mostly where it says
about 1/2, along the boundary between the blocks that overturn and those that survive. The
refinement simulates exactly, within a budget of cells: first the third of the budget whose
probability is nearest 1/2; then, round by round, the neighbours of every cell the surrogate had
wrong (the error front, which follows a misplaced boundary to its true place); when the front
closes, the next least sure cells, while the surrogate is unsure of them (probability between
SURE and 1 - SURE). Where the front still runs when the budget is spent (a record the surrogate
is off on), it is followed further, up to a ceiling. Cells it settled carry the exact verdict.
The spot check that follows measures the map as delivered.

On the shared records and the bundled examples (60 x 60 maps, benchmarks/results/
fast_records.md), the default budget took the record surrogate's median error from 6.9 % to
0.5 % of the cells, for 0.23 of the exact map's time (median; boundary cells are the costly
ones: they rock longest); on the one record it is far off (Rinaldi 318, 25.9 %), the front ran
on to a third of the map: 1.7 %, at 0.43.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from ..dynamics.simulate import simulate

#: Share of the map's cells the refinement simulates by default (400 of a 60 x 60 map).
REFINE_SHARE = 1.0 / 9.0
#: Past this distance from 0 or 1 the surrogate's probability counts as sure: not simulated
#: once the error front has closed.
SURE = 0.05
#: While at least this share of a round's cells were wrong when the budget runs out, the error
#: front still runs (the surrogate is off on this record): it is followed up to CEILING_SHARE.
GROW = 0.3
CEILING_SHARE = 1.0 / 3.0


def default_budget(n_cells: int) -> int:
    """Cells refined by default: REFINE_SHARE of the map, at least one."""
    return max(1, int(round(REFINE_SHARE * n_cells)))


def default_ceiling(n_cells: int) -> int:
    """The most cells a running error front may take: CEILING_SHARE of the map."""
    return max(1, int(round(CEILING_SHARE * n_cells)))


def _neighbours(cells: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """The cells beside ``cells`` (flat indices) in the map, up, down, left and right."""
    rows, cols = np.unravel_index(cells, shape)
    found = []
    for dr, dc in ((1, 0), (-1, 0), (0, 1), (0, -1)):
        r, c = rows + dr, cols + dc
        inside = (r >= 0) & (r < shape[0]) & (c >= 0) & (c < shape[1])
        found.append(np.ravel_multi_index((r[inside], c[inside]), shape))
    return np.unique(np.concatenate(found)) if found else np.empty(0, int)


def refine(
    record,
    blocks,
    probability: np.ndarray,
    budget: int,
    solver: str = "exact",
    options: dict | None = None,
    ceiling: int | None = None,
) -> Refinement:
    """Settle ``budget`` cells of a fast map (``probability``, rows h/b, columns 1/p, for the
    flattened ``blocks``) by exact simulation, more up to ``ceiling`` while the error front
    still runs (``GROW``). Returns the delivered verdicts
    (``overturned``), which cells were ``settled`` exactly, how many verdicts the simulation
    ``changed``, the ``rounds`` and the ``time_s`` it took."""
    shape = probability.shape
    p = np.asarray(probability, float).ravel()
    said = p > 0.5
    verdict, settled = said.copy(), np.zeros(p.size, bool)
    order = np.argsort(np.abs(p - 0.5), kind="stable")  # least sure first
    step = max(1, budget // 3)
    todo, changed, rounds = order[: min(budget, step)], 0, 0
    t0 = time.perf_counter()
    while todo.size:
        rounds += 1
        exact = np.asarray(simulate(blocks.take(todo), record, solver, **(options or {})).overturned, bool)
        wrong = todo[exact != said[todo]]
        verdict[todo], settled[todo] = exact, True
        changed += int(wrong.size)
        left = budget - int(settled.sum())
        if left <= 0 and ceiling is not None and wrong.size >= GROW * todo.size:
            left = ceiling - int(settled.sum())  # the front still runs: the surrogate is off here
            budget = max(budget, ceiling)
        if left <= 0:
            break
        todo = _neighbours(wrong, shape) if wrong.size else np.empty(0, int)
        todo = todo[~settled[todo]]
        if not todo.size:  # the front has closed: the next least sure cells, while unsure
            rest = order[~settled[order]]
            todo = rest[np.abs(p[rest] - 0.5) < 0.5 - SURE][:step]
        todo = todo[:left]
    return Refinement(
        overturned=verdict.reshape(shape),
        settled=settled.reshape(shape),
        cells=int(settled.sum()),
        budget=int(budget),
        changed=int(changed),
        rounds=int(rounds),
        time_s=time.perf_counter() - t0,
    )


@dataclass(frozen=True)
class Refinement:
    """A fast map's cells settled by exact simulation: the verdicts (exact where settled), which
    cells were, how many, the budget, the verdicts that changed, the rounds and the time (s)."""

    overturned: np.ndarray
    settled: np.ndarray
    cells: int
    budget: int
    changed: int
    rounds: int
    time_s: float


__all__ = [
    "CEILING_SHARE",
    "GROW",
    "REFINE_SHARE",
    "SURE",
    "Refinement",
    "default_budget",
    "default_ceiling",
    "refine",
]
