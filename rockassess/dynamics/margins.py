"""Margins: the smallest factor on a record's amplitude that overturns each block, and every range
of factors that does (overturning is not monotonic in amplitude), from a scan of factors with 1
among them (ScanPlan: coarse from the uplift to MAX_MARGIN, fine below the first factor that
overturns and around 1x), then every change of verdict bisected. All the blocks' simulations of a
round are one batch; identical blocks are scanned once and blocks that cannot lift below
MAX_MARGIN not at all; inventories take the adaptive plan (benchmarks/inventory.py)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..model.block import Blocks
from .simulate import get_solver, simulate

#: Margins are searched up to this factor on the record's amplitude.
MAX_MARGIN = 20.0
#: Factors on the record a fine step apart (0.5 %: near the threshold the bands are narrow and
#: nested, and a finer scan always finds a slightly lower first one).
MARGIN_FINE_STEP = 1.005
#: Each change of verdict is bisected until its two factors are this close (relative): the
#: margin and the changes within BORDERLINE_SCAN of 1x (the verdict band's edges) to
#: MARGIN_PRECISION; other band edges, further from the record's amplitude, to the plan's
#: band_precision.
MARGIN_PRECISION = 1e-5
#: Around the record itself (1x): the changes of verdict located to MARGIN_PRECISION.
BORDERLINE_SCAN = 0.15
#: The default tolerance of a borderline verdict: it flips within 5 % of the record's amplitude.
BORDERLINE_TOLERANCE = 0.05
#: Scenes of more distinct blocks than this that lift below MAX_MARGIN are scanned by the
#: "adaptive" plan (about a quarter of the "fine" plan's simulations), smaller ones by "fine".
FINE_SCAN_BLOCKS = 200
#: Two scan factors of a block closer than this (relative) count as one.
_SAME_FACTOR = 1e-3


@dataclass(frozen=True)
class ScanPlan:
    """How a margin scan samples the factors of one block: ``coarse`` factors geometric from
    its uplift to MAX_MARGIN with 1x; below the first that overturns, MARGIN_FINE_STEP steps
    from the uplift (``fine_span`` None; at most 400 of them, stretched beyond) or over
    ``fine_span`` below it, then steps each ``grade`` times the last (at most ``widest``) down
    to the uplift, walked down below any lower one that overturns; around 1x, fine steps over
    1 -/+ ``near`` (None: the borderline tolerance); the margin and the changes near 1x bisected
    to ``margin_precision``, other band edges to ``band_precision``."""

    name: str
    coarse: int
    fine_span: float | None
    grade: float
    widest: float
    near: float | None
    band_precision: float
    margin_precision: float = MARGIN_PRECISION


#: The thorough scan: 64 coarse factors, 0.5 % steps from the uplift to the first overturning
#: factor and over 0.87-1.15x. The margin is the first overturning factor of that scan, to
#: 1e-5: a 10x finer scan finds the first within 2 % below it (the slender pier under Duzce
#: 270: 0.364 against 0.357; tests/io/test_inputs.py). About 300 simulations a block.
FINE = ScanPlan("fine", 64, None, 1.0, 1.0, BORDERLINE_SCAN, 1e-4)
#: The inventories' scan: 16 coarse factors, 0.5 % steps over the 4 % below the first
#: overturning factor (walked down below any lower one that overturns), steps doubling to 10 %
#: below that down to the uplift, 0.5 % steps within the borderline tolerance of 1x, the margin
#: and the edges near 1x to 1e-4, band edges far from 1x to 3 %. About 75 simulations a block
#: against the fine plan's 300; the
#: margin is a factor that overturns, within 2 % of the fine plan's for 98 % of blocks
#: (benchmarks/inventory.py compares the two on the same blocks).
ADAPTIVE = ScanPlan("adaptive", 16, 1.04, 2.0, 1.10, None, 3e-2, 1e-4)
PLANS = {plan.name: plan for plan in (FINE, ADAPTIVE)}


@dataclass(frozen=True)
class Margin:
    """One block's margin scan: the smallest overturning factor on the record (None: none up to
    MAX_MARGIN), it in words, every band of factors that overturns it, and the band [low, high]
    in which its verdict at 1x holds (``verdict_band``)."""

    margin: float | None
    margin_note: str
    overturning_factors: list
    verdict_band: list


@dataclass(frozen=True)
class MarginScan:
    """The margins of a batch of blocks, the plan that scanned them and what they cost:
    simulations in all, distinct blocks that lift below MAX_MARGIN, the scan's batches."""

    margins: list[Margin]
    plan: str
    simulations: int
    scanned_blocks: int
    rounds: int


def margins(
    record,
    blocks: Blocks,
    solver: str,
    tolerance: float = BORDERLINE_TOLERANCE,
    progress=None,
    plan: str = "auto",
) -> list[Margin]:
    """Smallest factor on the record's amplitude that overturns each block, and every range of
    factors that overturns it (``overturning_factors``), from the adaptive margin scan (module
    docstring): 1x is scanned, so a block that overturns under the record itself has a margin
    of at most 1, and every factor within ``tolerance`` of 1x, 0.5 % apart.
    progress: optional callable(message) told of each round. plan: "fine", "adaptive" or "auto"
    (fine up to FINE_SCAN_BLOCKS distinct blocks that lift, adaptive beyond)."""
    return margin_scan(record, blocks, solver, tolerance, progress, plan).margins


def margin_scan(
    record,
    blocks: Blocks,
    solver: str,
    tolerance: float = BORDERLINE_TOLERANCE,
    progress=None,
    plan: str = "auto",
) -> MarginScan:
    """``margins`` with its cost (MarginScan)."""
    key = np.column_stack([blocks.theta_c, blocks.p, blocks.r])
    distinct, inverse = np.unique(key, axis=0, return_inverse=True)
    same = Blocks(distinct[:, 0], distinct[:, 1], distinct[:, 2])
    uplift = get_solver(solver).uplift_acceleration(same.theta_c) / record.pga_g  # factor that lifts
    lifts = np.flatnonzero(uplift * 1.0001 < MAX_MARGIN)
    if plan == "auto":
        plan = "fine" if len(lifts) <= FINE_SCAN_BLOCKS else "adaptive"
    if plan not in PLANS:
        raise ValueError(f"margin scan plan {plan!r}: choose one of auto, {', '.join(PLANS)}")
    scan = _Scan(record, same.take(lifts), solver, np.asarray(uplift[lifts]) * 1.0001, progress)
    scan.run(PLANS[plan], tolerance)
    bands: list[list[list[float]]] = [[] for _ in range(len(same))]
    for i, mine in zip(lifts, scan.bands(), strict=True):
        bands[i] = mine
    found = [_margin(u, b) for u, b in zip(uplift, bands, strict=True)]
    return MarginScan([found[i] for i in inverse.ravel()], plan, scan.simulations, len(lifts), scan.rounds)


def _margin(uplift: float, bands) -> Margin:
    """A block's Margin from its overturning bands."""
    if bands:
        f = bands[0][0]
        note = f"overturns first at {f:.3g} x the record"
        if len(bands) > 1:
            note += (
                "; overturning is not monotonic in amplitude: it overturns at "
                + ", ".join(_band_text(b) for b in bands)
                + " and survives between"
            )
        return Margin(float(f), note, bands, verdict_band(bands))
    note = (
        f"does not uplift below {MAX_MARGIN:g} x the record"
        if uplift * 1.0001 >= MAX_MARGIN
        else f"uplifts from {uplift:.3g} x but does not overturn up to {MAX_MARGIN:g} x the record"
    )
    return Margin(None, note, [], verdict_band([]))


class _Scan:
    """One adaptive scan, its verdicts held flat and sorted by (block, factor): memory linear in
    blocks. ``start``: each block's lowest factor (just above its uplift)."""

    def __init__(self, record, blocks: Blocks, solver: str, start: np.ndarray, progress=None):
        self.record, self.blocks, self.solver, self.start = record, blocks, solver, start
        self.say = progress or (lambda _msg: None)
        self.rows = np.empty(0, np.int64)
        self.factors = np.empty(0)
        self.over = np.empty(0, bool)
        self.keys = np.empty(0)
        self.simulations, self.rounds = 0, 0

    @staticmethod
    def _key(rows, factors):
        """Sortable by block, then factor; a factor's neighbours differ by their log ratio."""
        return rows * 200.0 + np.log(factors)

    def _simulate(self, rows, factors) -> np.ndarray:
        self.simulations += rows.size
        self.rounds += 1
        res = simulate(self.blocks.take(rows), self.record, self.solver, amplitude_scale=factors)
        return np.asarray(res.overturned, bool)

    def add(self, rows, factors) -> None:
        """Simulate the (block, factor) pairs not scanned yet (nor within _SAME_FACTOR of one)."""
        factors = np.clip(factors, self.start[rows], MAX_MARGIN)
        keys = self._key(rows, factors)
        order = np.argsort(keys, kind="stable")
        rows, factors, keys = rows[order], factors[order], keys[order]
        keep = np.ones(keys.size, bool)
        keep[1:] = np.diff(keys) > _SAME_FACTOR
        if self.keys.size and keys.size:
            pos = np.searchsorted(self.keys, keys)
            near = np.minimum(
                np.abs(keys - self.keys[np.maximum(pos - 1, 0)]),
                np.abs(self.keys[np.minimum(pos, self.keys.size - 1)] - keys),
            )
            keep &= near > _SAME_FACTOR
        rows, factors, keys = rows[keep], factors[keep], keys[keep]
        if not rows.size:
            return
        over = self._simulate(rows, factors)
        order = np.argsort(np.concatenate([self.keys, keys]), kind="stable")
        self.rows = np.concatenate([self.rows, rows])[order]
        self.factors = np.concatenate([self.factors, factors])[order]
        self.over = np.concatenate([self.over, over])[order]
        self.keys = np.concatenate([self.keys, keys])[order]

    def first(self) -> np.ndarray:
        """Each block's least scanned factor that overturns it (inf: none)."""
        out = np.full(len(self.start), np.inf)
        idx = np.flatnonzero(self.over)
        rows, at = np.unique(self.rows[idx], return_index=True)
        out[rows] = self.factors[idx[at]]
        return out

    def run(self, plan: ScanPlan, tolerance: float) -> None:
        """The scan's rounds (ScanPlan): coarse with 1x and the factors near it, then below each
        block's first overturning factor (walked down until no lower one turns up), then the
        bisections."""
        m = len(self.start)
        if not m:
            return
        self.say(f"margins of {m:,} distinct block(s) ({plan.name} scan): coarse")
        coarse = np.geomspace(self.start, np.full(m, MAX_MARGIN), plan.coarse - 1).T
        span = tolerance if plan.near is None else plan.near
        n_near = math.ceil(2 * math.log1p(span) / math.log(MARGIN_FINE_STEP)) + 1 if span > 0 else 1
        near = np.geomspace(1.0 / (1.0 + span), 1.0 + span, n_near) if span > 0 else np.ones(1)
        near = np.union1d(near, [1.0])
        rows = np.repeat(np.arange(m), coarse.shape[1] + near.size)
        facs = np.column_stack([coarse, np.broadcast_to(near, (m, near.size))]).ravel()
        ok = facs >= self.start[rows]  # below the uplift nothing moves
        self.add(rows[ok], facs[ok])
        first = self.first()
        if plan.fine_span is None:  # fine steps from the uplift to the first overturning factor
            has = np.flatnonzero(np.isfinite(first))
            counts = np.ceil(
                np.log(np.maximum(first[has] / self.start[has], 1.0)) / math.log(MARGIN_FINE_STEP)
            )
            counts = np.minimum(400, counts.astype(np.int64) + 1)
            rows = np.repeat(has, counts)
            unit = np.arange(rows.size) - np.repeat(np.cumsum(counts) - counts, counts)  # 0 .. n-1
            frac = unit / np.maximum(np.repeat(counts, counts) - 1, 1)
            facs = self.start[rows] * (first[rows] / self.start[rows]) ** frac
            self.say(f"margins: 0.5 % steps below the first overturning factor of {has.size:,} block(s)")
            self.add(rows, facs)
        else:
            self._walk_down(plan)
        self._bisect(plan)

    def _walk_down(self, plan: ScanPlan) -> None:
        """Fine steps over plan.fine_span below each block's first overturning factor, graded
        below to its uplift once, again below any lower one that overturns until none does."""
        m = len(self.start)
        step = math.log(MARGIN_FINE_STEP)
        span = plan.fine_span or MAX_MARGIN  # the walk has a span
        fine = step * np.arange(1, math.ceil(math.log(span) / step - 1e-9) + 1)
        steps = np.minimum(step * plan.grade ** np.arange(1, 400), math.log(plan.widest))
        graded = fine[-1] + np.cumsum(steps)
        graded = graded[graded < math.log(MAX_MARGIN) + 12.0]
        scanned_at = np.full(m, np.inf)  # the least first factor below which the scan was made
        for _ in range(64):
            first = self.first()
            moved = first < scanned_at
            if not moved.any():
                break
            self.say(f"margins: below the first overturning factor of {int(moved.sum()):,} block(s)")
            new = moved & np.isinf(scanned_at)  # the graded scan once, below the coarse first
            offsets = [(np.flatnonzero(moved), fine), (np.flatnonzero(new), graded)]
            rows = np.concatenate([np.repeat(i, d.size) for i, d in offsets])
            facs = np.concatenate([(first[i][:, None] / np.exp(d)[None, :]).ravel() for i, d in offsets])
            scanned_at[moved] = first[moved]
            ok = facs >= self.start[rows]
            self.add(rows[ok], facs[ok])

    def _bisect(self, plan: ScanPlan) -> None:
        """Locate every change of verdict between neighbouring scan factors by bisection, all
        blocks' changes in one batch a step: the margin and those near 1x to the plan's
        margin_precision, the others to its band_precision."""
        same_block = self.rows[1:] == self.rows[:-1]
        at = np.flatnonzero(same_block & (self.over[1:] != self.over[:-1]))
        self.changes = at
        lo, hi = self.factors[at].copy(), self.factors[at + 1].copy()
        rising = self.over[at + 1]  # survives below, overturns above: a band starts
        rows = self.rows[at]
        first_rise = np.zeros(at.size, bool)
        if at.size:
            r_rise = np.flatnonzero(rising)
            _, i = np.unique(rows[r_rise], return_index=True)
            first_rise[r_rise[i]] = True
        near = (lo <= 1.0 + BORDERLINE_SCAN) & (hi >= 1.0 / (1.0 + BORDERLINE_SCAN))
        precision = np.where(first_rise | near, plan.margin_precision, plan.band_precision)
        self.say(f"margins: bisecting {at.size:,} change(s) of verdict")
        while True:
            act = np.flatnonzero(hi > lo * (1.0 + precision))
            if not act.size:
                break
            mid = np.sqrt(lo[act] * hi[act])
            o = self._simulate(rows[act], mid)
            same_as_lo = o != rising[act]  # the verdict at mid is the lower neighbour's
            lo[act] = np.where(same_as_lo, mid, lo[act])
            hi[act] = np.where(same_as_lo, hi[act], mid)
        self.edges = np.where(rising, hi, lo)  # each change's edge on its band's own side

    def bands(self) -> list[list[list[float]]]:
        """Per block, the ranges [from, to] of factors that overturn it: a band that holds the
        lowest scan factor starts there, one that reaches MAX_MARGIN ends there."""
        if not len(self.start):
            return []
        bounds = np.searchsorted(self.rows, np.arange(len(self.start) + 1))
        change_rows = self.rows[self.changes]
        change_bounds = np.searchsorted(change_rows, np.arange(len(self.start) + 1))
        out = []
        for i in range(len(self.start)):
            a, b = bounds[i], bounds[i + 1]
            mine, begin = [], float(self.factors[a]) if self.over[a] else None
            for e in self.edges[change_bounds[i] : change_bounds[i + 1]]:
                if begin is None:
                    begin = float(e)
                else:
                    mine.append([begin, float(e)])
                    begin = None
            if begin is not None:
                mine.append([begin, float(self.factors[b - 1])])
            out.append(mine)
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
    "ADAPTIVE",
    "BORDERLINE_TOLERANCE",
    "FINE",
    "FINE_SCAN_BLOCKS",
    "MARGIN_PRECISION",
    "MAX_MARGIN",
    "Margin",
    "borderline",
    "MarginScan",
    "PLANS",
    "ScanPlan",
    "margin_scan",
    "margins",
    "overturns_at_one",
    "verdict_band",
]
