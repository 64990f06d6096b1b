"""Fitted fragility curves as an OpenQuake fragility model (NRML 0.5), for regional risk.

One fragility function per block, its id the block's taxonomy (the scene's ``taxonomy`` or its
name with spaces as '_'), the limit states in order of increasing damage. OpenQuake's
conventions, read from its own reader (``openquake.risklib``):

- a ``continuous`` ``logncdf`` function takes the *mean* and *standard deviation of the IML*,
  not of ln IML: for our median theta and log-standard deviation beta, mean = theta exp(beta^2/2)
  and stddev = mean sqrt(exp(beta^2) - 1);
- it holds the probability constant outside [minIML, maxIML]: the range of the levels run, where
  the curve was fitted;
- a block with a limit state that has no fit (never reached) or a step (beta 0) is written as a
  ``discrete`` function: our probability at every level run, which OpenQuake interpolates
  linearly between them (an IDA, whose levels are scale factors, has no IM levels for it: its
  export needs a fitted curve for every limit state, over the IMs its records reached);
- IMTs as OpenQuake names them, in its units: PGA and SA(T) in g, PGV in cm/s, PGD in cm.
  The dimensionless pga-star and pgv-star have no OpenQuake IMT: each block's curve is written
  in physical units instead (PGA = pga-star g tan(theta_c); PGV = pgv-star g tan(theta_c) / p),
  which moves the median and keeps beta.

tests/fragility/test_openquake.py reads the file with OpenQuake's NRML and fragility readers and checks
that its probabilities of exceedance at every level equal ours to 1e-6.
"""

from __future__ import annotations

import math
from xml.sax.saxutils import escape, quoteattr

from ..errors import RockassessError
from ..model.codec import as_model
from ..model.measures import MEASURES
from ..report.fragility import typed
from ..report.fragility_model import Fragility, FragilityBlock

NAMESPACE = "http://openquake.org/xmlns/nrml/0.5"


def limit_state_id(name: str) -> str:
    """Our limit state as an OpenQuake name (letters, digits, '_', '-', ':'): 'theta>0.1' ->
    'theta_gt_0p1', 'overturn' stays."""
    return name.replace(">", "_gt_").replace(".", "p")


def imt(data: Fragility | dict) -> str:
    """The OpenQuake IMT of the analysis: PGA, PGV, PGD or SA(T) (its measure's declaration)."""
    key, _, period = typed(data).im.partition(":")
    return MEASURES[key].imt_of(float(period) if period else None)


def block_factor(data: Fragility | dict, block: FragilityBlock | dict) -> float:
    """What turns this block's IM values into OpenQuake's IMT in its unit."""
    m = MEASURES[typed(data).im.split(":")[0]]
    block = as_model(FragilityBlock, block)
    physical = m.to_physical(block.theta_c_rad, block.p_rad_s) if m.to_physical else 1.0
    return m.openquake_factor * physical


def lognormal_moments(median: float, beta: float) -> tuple[float, float]:
    """(mean, standard deviation) of the IML for a lognormal of median and log-std beta."""
    mean = median * math.exp(beta * beta / 2)
    return mean, mean * math.sqrt(math.expm1(beta * beta))


def _number(x: float) -> str:
    return repr(float(x))


def _function(data: Fragility, block: FragilityBlock) -> list[str]:
    k = block_factor(data, block)
    levels = [k * x for x in _iml_levels(data, block)]
    states = block.limit_states
    head = f"  <fragilityFunction id={quoteattr(block.taxonomy)}"
    fitted = all(s.median is not None and s.beta and s.beta > 0 for s in states)
    if not fitted and data.method == "ida":
        raise RockassessError(
            f"block {block.name!r}: a limit state has no lognormal fit, and an IDA's "
            "levels are scale factors, not IMs: export an MSA analysis (--method msa)"
        )
    if fitted:
        lines = [
            f'{head} format="continuous" shape="logncdf">',
            f'   <imls imt="{imt(data)}" minIML="{levels[0]:.12g}" maxIML="{levels[-1]:.12g}"/>',
        ]
        for s in states:
            assert s.median is not None and s.beta is not None  # fitted: every state has both
            mean, stddev = lognormal_moments(k * s.median, s.beta)
            ls = limit_state_id(s.name)
            lines.append(f'   <params ls="{ls}" mean="{_number(mean)}" stddev="{_number(stddev)}"/>')
    else:
        lines = [
            f'{head} format="discrete">',
            f'   <imls imt="{imt(data)}">{" ".join(f"{x:.12g}" for x in levels)}</imls>',
        ]
        for s in states:
            poes = " ".join(_number(s.probability(x)) for x in data.levels)
            lines.append(f'   <poes ls="{limit_state_id(s.name)}">{poes}</poes>')
    return [*lines, "  </fragilityFunction>"]


def _iml_levels(data: Fragility, block: FragilityBlock) -> list[float]:
    """The IM levels the curve rests on, in our unit: MSA's levels; for an IDA, the least and the
    largest IM its records reached (its points)."""
    if data.method != "ida":
        return list(data.levels)
    reached = [p.level for p in data.points or [] if p.block == block.name]
    if not reached:
        raise RockassessError("an IDA without its points (a --map analysis) gives no IM range to export")
    return [min(reached), max(reached)]


def check_taxonomies(taxonomies: list[str]) -> None:
    """One fragility function per taxonomy: refuse a taxonomy given to two blocks."""
    twice = sorted({t for t in taxonomies if taxonomies.count(t) > 1})
    if twice:
        raise RockassessError(
            f"taxonomy {twice[0]!r} is given to two blocks: OpenQuake needs one function "
            "per taxonomy (set 'taxonomy' in the scene)"
        )


def fragility_model(data: Fragility | dict) -> str:
    """fragility.json's curves as NRML 0.5 text."""
    data = typed(data)
    blocks = data.blocks
    if not blocks:
        raise RockassessError("no block to export to OpenQuake")
    if len(data.levels) < 2:
        raise RockassessError("an OpenQuake fragility function needs at least two levels")
    check_taxonomies([b.taxonomy for b in blocks])
    states = " ".join(limit_state_id(s.name) for s in blocks[0].limit_states)
    description = (
        f"rockassess fragility of free-standing rigid blocks: {data.method.upper()} over "
        f"{len(data.records)} record(s), IM {data.im}, levels "
        f"{data.levels[0]:g}-{data.levels[-1]:g} {data.im_unit}"
    )
    lines = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f'<nrml xmlns="{NAMESPACE}">',
        ' <fragilityModel id="rockassess-fragility" assetCategory="buildings" lossCategory="structural">',
        f"  <description>{escape(description)}</description>",
        f"  <limitStates>{states}</limitStates>",
    ]
    for block in blocks:
        lines += _function(data, block)
    return "\n".join([*lines, " </fragilityModel>", "</nrml>"]) + "\n"


__all__ = [
    "NAMESPACE",
    "block_factor",
    "check_taxonomies",
    "fragility_model",
    "imt",
    "limit_state_id",
    "lognormal_moments",
]
