"""Verdicts under uncertainty: a scene block whose r and width are known only
as a range and a distribution gets P(overturn) from seeded exact simulations, with a 95 %
interval that an independent Monte Carlo estimate falls in, and the parameter that moves it."""

import re
from pathlib import Path

import numpy as np
import pytest

import rockassess as ra
from rockassess.assess import pipeline as assess
from rockassess.assess.scenes import Scene, load_scene
from rockassess.errors import RockassessError

REPO = Path(__file__).resolve().parents[2]
EXAMPLE = REPO / "records" / "synthetic_ricker.mseed"
SCENE = """
[[block]]
name = "tomb"
width_mm = {mean = 250, sd = 20}
height_mm = 1200
r = {min = 0.7, max = 0.95}
[[block]]
name = "pier"
width = 0.3
height = 3.0
"""


@pytest.fixture(scope="module")
def rec():
    return ra.read_record(EXAMPLE, component="E")[0]


@pytest.fixture
def scene(tmp_path) -> Scene:
    (tmp_path / "s.toml").write_text(SCENE)
    return load_scene(tmp_path / "s.toml")


def _independent(rec, n: int, seed: int) -> tuple[float, float, float]:
    """P(overturn) of the tomb by a Monte Carlo of its own: another generator, another seed."""
    rng = np.random.Generator(np.random.PCG64(seed))
    width = rng.normal(0.25, 0.02, n)
    r = 0.7 + 0.25 * rng.random(n)
    blocks = ra.Blocks.of([ra.Block(b=w / 2, h=0.6, r=x) for w, x in zip(width, r, strict=True)])
    over = np.asarray(ra.simulate(blocks, rec).overturned, bool)
    narrow = width <= np.median(width)
    return float(over.mean()), float(over[narrow].mean()), float(over[~narrow].mean())


def test_p_overturn_agrees_with_an_independent_monte_carlo(rec, scene):
    report = assess.evaluate([rec], scene=scene, stamp=False)
    tomb, pier = report.report.components[0].blocks
    u = tomb.uncertainty
    assert not hasattr(pier.uncertainty, "probability")  # a block without spreads has none
    assert 0.05 < u.probability < 0.95 and u.verdict == "uncertain" and "uncertain" in u.note
    assert u.low < u.probability < u.high and u.high - u.low <= 0.2 and u.samples >= 200
    p, narrow, wide = _independent(rec, 4000, 12345)
    assert u.low <= p <= u.high, (p, u.low, u.high)
    assert u.moves_most == "width" and narrow > wide  # a narrower tomb falls more often
    effect = next(e for e in u.parameters if e.parameter == "width")
    assert effect.p_below_median > effect.p_above_median and "0.25 m" in effect.spread
    again = assess.evaluate([rec], scene=scene, stamp=False).report.components[0].blocks[0].uncertainty
    assert (again.probability, again.seed, again.samples) == (u.probability, u.seed, u.samples)


def test_samples_is_an_option_and_bad_spreads_are_refused(rec, scene, tmp_path):
    fixed = assess.evaluate([rec], scene=scene, samples=50, stamp=False)
    assert fixed.report.components[0].blocks[0].uncertainty.samples == 50
    for text, words in (
        ("width = {min = 0.3, max = 0.2}\nheight = 1.0", "min < max"),
        ("width = {mean = 0.2}\nheight = 1.0", "{min, max} (uniform) or {mean, sd} (normal)"),
        ("width = 0.2\nheight = 1.0\nazimuth_deg = {min = 0, max = 90}", "azimuth_deg must be a number"),
        ("width = 0.2\nheight = 1.0\nr = {min = 0.5, max = 1.5}", "within [0, 1]"),
    ):
        (tmp_path / "bad.toml").write_text(f"[[block]]\nname = 'x'\n{text}\n")
        with pytest.raises(RockassessError, match=re.escape(words)):
            load_scene(tmp_path / "bad.toml")
    with pytest.raises(RockassessError, match="--samples"):
        assess.evaluate([rec], scene=scene, samples=0)
