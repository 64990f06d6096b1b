"""Amplitude scans, the physics every margin, spectrum and fit shares: each block's verdicts under
a grid of factors on an excitation (one batch), every range of factors that overturns it (the
changes of verdict located by bisection: overturning is not monotonic in amplitude), and the
least factor that overturns it."""

from __future__ import annotations

import numpy as np

from ..model.block import Blocks
from .simulate import simulate


def verdict_grid(excitation, blocks: Blocks, factors: np.ndarray, solver: str = "exact") -> np.ndarray:
    """Verdicts (blocks x k) of each block under each of its k amplitude factors, one batch."""
    m, k = factors.shape
    batch = Blocks(np.repeat(blocks.theta_c, k), np.repeat(blocks.p, k), np.repeat(blocks.r, k))
    res = simulate(batch, excitation, solver, amplitude_scale=factors.ravel())
    return np.asarray(res.overturned).reshape(m, k)


def overturning_bands(
    excitation, blocks: Blocks, grid: np.ndarray, bisect: int = 14, solver: str = "exact"
) -> list[list[list[float]]]:
    """Per block, the ranges [from, to] of factors on the excitation that overturn it.

    grid (blocks x k, increasing per row) is scanned in one batch; then every change of verdict
    between neighbouring scan factors is located by ``bisect`` geometric bisections, all the
    blocks' changes in one batch each (overturning is not monotonic in amplitude: a block can
    survive between two bands). A band edge is then known to within the scan step raised to
    1/2**bisect (1e-5 relative for 64 factors over 20x and 14 bisections). A band that reaches
    the last scan factor ends there."""
    over = verdict_grid(excitation, blocks, grid, solver)
    where = [(i, j) for i, j in zip(*np.nonzero(over[:, 1:] != over[:, :-1]), strict=True)]
    edges = {}
    if where:
        rows = np.array([i for i, _ in where])
        lo = np.array([grid[i, j] for i, j in where])
        hi = np.array([grid[i, j + 1] for i, j in where])
        starts = np.array([not over[i, j] for i, j in where])  # survive -> overturn: a band starts
        sub = blocks.take(rows)
        for _ in range(bisect):
            mid = np.sqrt(lo * hi)
            o = np.asarray(simulate(sub, excitation, solver, amplitude_scale=mid).overturned)
            same_as_lo = o != starts  # the verdict at mid is the lower neighbour's
            lo, hi = np.where(same_as_lo, mid, lo), np.where(same_as_lo, hi, mid)
        for (i, j), a, b in zip(where, lo, hi, strict=True):
            edges[(i, j)] = float(b) if over[i, j + 1] else float(a)  # the band's own side
    bands = []
    for i in range(grid.shape[0]):
        mine, start = [], float(grid[i, 0]) if over[i, 0] else None
        for j in range(grid.shape[1] - 1):
            if (i, j) in edges:
                if start is None:
                    start = edges[(i, j)]
                else:
                    mine.append([start, edges[(i, j)]])
                    start = None
        if start is not None:
            mine.append([start, float(grid[i, -1])])
        bands.append(mine)
    return bands


def min_overturning_factor(excitation, blocks: Blocks, grid: np.ndarray, bisect: int = 8):
    """Smallest factor on the excitation that overturns each block (inf if none on its grid).

    grid (blocks x k, increasing per row) is scanned in one batch for the first overturning
    factor, then refined by ``bisect`` geometric bisections against the factor before it
    (overturning is not monotonic, so the scan, not bisection, finds the band). Returns the
    factors and the scan's verdicts (blocks x k).
    """
    m = grid.shape[0]
    over = verdict_grid(excitation, blocks, grid)
    has = over.any(axis=1)
    j = np.argmax(over, axis=1)
    rows = np.arange(m)
    hi = np.where(has, grid[rows, j], np.inf)
    lo = np.where(j > 0, grid[rows, np.maximum(j - 1, 0)], 0.5 * grid[:, 0])
    idx = np.flatnonzero(has)
    if idx.size:
        sub = blocks.take(idx)
        a, b = lo[idx], hi[idx]
        for _ in range(bisect):
            mid = np.sqrt(a * b)
            o = np.asarray(simulate(sub, excitation, "exact", amplitude_scale=mid).overturned)
            b, a = np.where(o, mid, b), np.where(o, a, mid)
        hi[idx] = b
    return hi, over


__all__ = ["min_overturning_factor", "overturning_bands", "verdict_grid"]
