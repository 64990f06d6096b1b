"""Margins: the smallest factor on a record's amplitude that overturns each block, and every range
of factors that does (overturning is not monotonic in amplitude), from one scan of factors with
1 among them, refined below the first that overturns and bisected at every change of verdict."""

from __future__ import annotations

import numpy as np

from ..model.block import Blocks
from .scans import overturning_bands, verdict_grid
from .simulate import get_solver

#: Margins are searched up to this factor on the record's amplitude.
MAX_MARGIN = 20.0
#: The margin scan: MARGIN_SCAN_FACTORS factors on the record from the uplift to MAX_MARGIN, with
#: 1 among them (the record itself); below the first that overturns, factors MARGIN_FINE_STEP
#: apart (at most MARGIN_FINE_FACTORS); then each change of verdict refined by MARGIN_BISECTIONS
#: bisections (``overturning_bands``). Overturning is not monotonic in amplitude and its bands
#: can be narrow and nested near the threshold: the margin is the first overturning factor of
#: that 0.5 % scan, to 1e-5, a factor at which the block does overturn; a 10x finer scan finds
#: the first within 2 % below it (the slender pier under Duzce 270: 0.364 against 0.357).
MARGIN_SCAN_FACTORS = 64
MARGIN_FINE_STEP = 1.005
MARGIN_FINE_FACTORS = 400
MARGIN_BISECTIONS = 14


def margin_grid(record, blocks, solver: str) -> tuple[np.ndarray, np.ndarray]:
    """The margin scan's factors (blocks x k, increasing per row; see MARGIN_SCAN_FACTORS) and
    the uplift factor of each block."""
    uplift = get_solver(solver).uplift_acceleration(blocks.theta_c) / record.pga_g  # factor that lifts
    start = np.minimum(uplift * 1.0001, MAX_MARGIN)
    coarse = np.geomspace(start, np.full_like(start, MAX_MARGIN), MARGIN_SCAN_FACTORS - 1).T
    coarse = np.sort(np.column_stack([coarse, np.ones(len(start))]), axis=1)
    over = verdict_grid(record, blocks, coarse, solver)
    first = np.where(over.any(axis=1), coarse[np.arange(len(start)), np.argmax(over, axis=1)], MAX_MARGIN)
    fine = np.full((len(start), MARGIN_FINE_FACTORS), MAX_MARGIN)
    for i, (a, b) in enumerate(zip(start, first, strict=True)):
        n = int(min(MARGIN_FINE_FACTORS, np.ceil(np.log(max(b / a, 1.0)) / np.log(MARGIN_FINE_STEP)) + 1))
        fine[i, :n] = np.geomspace(a, max(a, b), n)
    return np.sort(np.column_stack([coarse, fine]), axis=1), uplift


def margins(record, blocks: Blocks, solver: str) -> list[dict]:
    """Smallest factor on the record's amplitude that overturns each block, and every range of
    factors that overturns it (``overturning_factors``), from the margin scan (``margin_grid``:
    it includes 1, so a block that overturns under the record itself has a margin of at most 1)
    with every change of verdict located by bisection."""
    grid, uplift = margin_grid(record, blocks, solver)
    out = []
    for u, bands in zip(
        uplift, overturning_bands(record, blocks, grid, MARGIN_BISECTIONS, solver), strict=True
    ):
        if bands:
            f = bands[0][0]
            note = f"overturns first at {f:.3g} x the record"
            if len(bands) > 1:
                note += (
                    "; overturning is not monotonic in amplitude: it overturns at "
                    + ", ".join(_band_text(b) for b in bands)
                    + " and survives between"
                )
            out.append({"margin": float(f), "margin_note": note, "overturning_factors": bands})
        else:
            note = (
                f"does not uplift below {MAX_MARGIN:g} x the record"
                if u >= MAX_MARGIN
                else f"uplifts from {u:.3g} x but does not overturn up to {MAX_MARGIN:g} x the record"
            )
            out.append({"margin": None, "margin_note": note, "overturning_factors": []})
    return out


def _band_text(band) -> str:
    lo, hi = band
    return f"{lo:.3g} x" if hi <= lo * 1.0001 else f"{lo:.3g}-{hi:.3g} x"


__all__ = ["MARGIN_BISECTIONS", "MAX_MARGIN", "margin_grid", "margins"]
