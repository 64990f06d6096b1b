"""Margins: the smallest factor on a record's amplitude that overturns each block, and every range
of factors that does (overturning is not monotonic in amplitude), from one scan of factors with
1 among them, refined below the first that overturns and bisected at every change of verdict."""

from __future__ import annotations

from dataclasses import dataclass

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
#: Around the record itself (1x), factors MARGIN_FINE_STEP apart over 1 -/+ BORDERLINE_SCAN, so
#: that a change of verdict near 1x is found even where it lies between two coarse factors (a
#: survival in a gap from 0.997x to 1.005x).
BORDERLINE_SCAN = 0.15
#: The default tolerance of a borderline verdict: it flips within 5 % of the record's amplitude.
BORDERLINE_TOLERANCE = 0.05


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
    n_near = int(np.ceil(2 * np.log1p(BORDERLINE_SCAN) / np.log(MARGIN_FINE_STEP))) + 1
    near = np.geomspace(1.0 / (1.0 + BORDERLINE_SCAN), 1.0 + BORDERLINE_SCAN, n_near)
    near = np.broadcast_to(np.clip(near, start[:, None], MAX_MARGIN), (len(start), n_near))
    return np.sort(np.column_stack([coarse, fine, near]), axis=1), uplift


@dataclass(frozen=True)
class Margin:
    """One block's margin scan: the smallest overturning factor on the record (None: none up to
    MAX_MARGIN), it in words, every band of factors that overturns it, and the band [low, high]
    in which its verdict at 1x holds (``verdict_band``)."""

    margin: float | None
    margin_note: str
    overturning_factors: list
    verdict_band: list


def margins(record, blocks: Blocks, solver: str) -> list[Margin]:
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
            out.append(Margin(float(f), note, bands, verdict_band(bands)))
        else:
            note = (
                f"does not uplift below {MAX_MARGIN:g} x the record"
                if u >= MAX_MARGIN
                else f"uplifts from {u:.3g} x but does not overturn up to {MAX_MARGIN:g} x the record"
            )
            out.append(Margin(None, note, [], verdict_band([])))
    return out


def overturns_at_one(bands) -> bool:
    """Whether the record itself (1x) lies in one of the overturning bands."""
    return any(lo <= 1.0 <= hi * (1.0 + 1e-9) for lo, hi in bands)


def verdict_band(bands) -> list[float | None]:
    """The factors [low, high] on the record's amplitude between which its verdict at 1x holds,
    from the overturning bands: for a survivor the nearest overturning factors below and above
    1, for a block that overturns the band of factors that holds 1; None where nothing flips it
    (down to zero, or up to MAX_MARGIN)."""
    if overturns_at_one(bands):
        lo, hi = next((lo, hi) for lo, hi in bands if lo <= 1.0 <= hi * (1.0 + 1e-9))
        return [float(lo), None if hi >= MAX_MARGIN * (1 - 1e-9) else float(hi)]
    below = [hi for lo, hi in bands if hi < 1.0]
    above = [lo for lo, hi in bands if lo > 1.0]
    return [max(below) if below else None, min(above) if above else None]


def borderline(band, overturned: bool, tolerance: float = BORDERLINE_TOLERANCE) -> tuple[bool, str]:
    """Whether a verdict flips within ``tolerance`` (a share of the record's amplitude) of 1x,
    and its words: "survives, but overturns at 0.997x: borderline", or the band it holds in."""
    low, high = band
    near = [f for f in (low, high) if f is not None and abs(np.log(f)) <= np.log1p(tolerance) + 1e-12]
    if overturned:
        if near:
            f = min(near, key=lambda f: abs(np.log(f)))
            side = "just below" if f <= 1.0 else "just above"
            return True, f"overturns, but survives {side} {f:.4g}x: borderline"
        span = f"from {low:.3g}x" if low is not None else "from the lowest factor"
        return False, f"overturns {span} to " + (f"{high:.3g}x" if high is not None else f"{MAX_MARGIN:g}x")
    if near:
        f = min(near, key=lambda f: abs(np.log(f)))
        return True, f"survives, but overturns at {f:.4g}x: borderline"
    lower = f"{low:.3g}x" if low is not None else "zero"
    upper = f"{high:.3g}x" if high is not None else f"{MAX_MARGIN:g}x"
    return False, f"survives from {lower} to {upper}"


def _band_text(band) -> str:
    lo, hi = band
    return f"{lo:.3g} x" if hi <= lo * 1.0001 else f"{lo:.3g}-{hi:.3g} x"


__all__ = [
    "BORDERLINE_TOLERANCE",
    "MARGIN_BISECTIONS",
    "MAX_MARGIN",
    "Margin",
    "borderline",
    "margin_grid",
    "margins",
    "overturns_at_one",
    "verdict_band",
]
