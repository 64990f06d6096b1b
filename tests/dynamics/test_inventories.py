"""Inventories: the margin scan batched over many blocks scans identical blocks once, spends no
simulation on a block that cannot lift below the largest factor, and its adaptive plan (past 200
distinct blocks) gives margins at which the block does overturn, close to the fine plan's."""

from pathlib import Path

import numpy as np
import pytest

import rockassess as ra
from rockassess.assess.request import make_request
from rockassess.assess.scenes import Scene, SceneBlock
from rockassess.dynamics.margins import FINE_SCAN_BLOCKS, MAX_MARGIN, margin_scan

EXAMPLE = Path(__file__).resolve().parents[2] / "records" / "synthetic_ricker.mseed"


@pytest.fixture(scope="module")
def rec():
    return ra.read_record(EXAMPLE, component="E")[0]


def _blocks(n: int, seed: int = 3) -> ra.Blocks:
    rng = np.random.default_rng(seed)
    hb, size = rng.uniform(2.5, 8.0, n), rng.uniform(0.3, 2.5, n)
    b = size / np.sqrt(1.0 + hb**2)
    return ra.Blocks.of([ra.Block(b=float(x), h=float(x * s)) for x, s in zip(b, hb, strict=True)])


def test_identical_blocks_are_scanned_once_and_share_their_margin(rec):
    a, b = ra.Block(b=0.2, h=1.0), ra.Block(b=0.3, h=1.2)
    many = margin_scan(rec, ra.Blocks.of([a, b, a, a]), "exact")
    alone = margin_scan(rec, ra.Blocks.of([a]), "exact")
    assert many.scanned_blocks == 2
    assert many.margins[0] == many.margins[2] == many.margins[3] == alone.margins[0]
    assert many.margins[0].margin is not None and many.margins[1] != many.margins[0]


def test_a_block_that_cannot_lift_costs_no_simulation(rec):
    squat = ra.Block(b=1.0, h=0.1)  # uplift at g tan(alpha) ~ 10 g: beyond 20x the record's PGA
    found = margin_scan(rec, ra.Blocks.of([squat, squat]), "exact")
    assert found.simulations == 0 and found.scanned_blocks == 0
    m = found.margins[0]
    assert m.margin is None and m.overturning_factors == [] and m.verdict_band == [None, None]
    assert m.margin_note == f"does not uplift below {MAX_MARGIN:g} x the record"


def test_the_adaptive_scan_finds_overturning_margins_close_to_the_fine_ones(rec):
    blocks = _blocks(16)
    fine = margin_scan(rec, blocks, "exact", plan="fine")
    adaptive = margin_scan(rec, blocks, "exact", plan="adaptive")
    assert adaptive.simulations < 0.5 * fine.simulations
    got = [m.margin for m in adaptive.margins]
    assert [m is None for m in got] == [m.margin is None for m in fine.margins]
    idx = [i for i, m in enumerate(got) if m is not None]
    at = np.asarray(ra.simulate(blocks.take(idx), rec, amplitude_scale=[got[i] for i in idx]).overturned)
    assert at.all()  # each margin is a factor at which its block overturns
    ratio = np.array([got[i] / fine.margins[i].margin for i in idx])
    assert np.mean(np.abs(np.log(ratio)) <= 0.02) >= 0.8 and np.all(np.abs(np.log(ratio)) <= 0.25), ratio
    for m in adaptive.margins:  # the record itself is scanned: its verdict is the band's
        one = ra.simulate(blocks.take([adaptive.margins.index(m)]), rec).overturned[0]
        assert bool(one) == any(lo <= 1.0 <= hi for lo, hi in m.overturning_factors)


def test_auto_takes_the_adaptive_scan_past_the_fine_scans_block_count():
    def scene(n):
        sizes = np.linspace(0.3, 2.0, n)
        return Scene("s", [SceneBlock(f"b{i}", ra.Block(b=0.2 * s, h=s)) for i, s in enumerate(sizes)])

    assert make_request(scene=scene(3), outputs=["blocks", "margin"]).margin_scan == "fine"
    big = scene(FINE_SCAN_BLOCKS + 1)
    assert make_request(scene=big, outputs=["blocks", "margin"]).margin_scan == "adaptive"
    assert make_request(scene=big, outputs=["blocks", "margin"], margin_scan="fine").margin_scan == "fine"
    with pytest.raises(ra.RockassessError, match="--margin-scan must be auto, fine or adaptive"):
        make_request(scene=big, outputs=["blocks", "margin"], margin_scan="coarse")
