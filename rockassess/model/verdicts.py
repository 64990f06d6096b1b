"""The scene block's records of report.json (``model.report`` holds the rest): a block's verdict,
margin and band, its verdict under uncertainty, sliding and the surrogate's answer."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from .fields import doc, gloss


@dataclass(kw_only=True)
class Sliding:
    """With a block's friction: whether sliding may govern (the verdicts stay pure rocking's)."""

    mu: float = doc("the block's friction coefficient")
    required_mu: float | None = doc("the friction the rocking needs (its friction_ratio)")
    may_govern: bool = doc("slides before it can uplift, or rocking needs more friction than mu")
    reason: str | None = doc("why, in words")
    t_s: float | None = doc("when the ground first exceeds mu g (s)")


@dataclass(kw_only=True)
class ParameterEffect:
    """One uncertain parameter of a block: its spread and how P(overturn) moves with it."""

    parameter: str = doc("the parameter (r, b, h, width, height, friction; lengths in m)")
    spread: str = doc("its range or distribution, in words")
    p_below_median: float | None = doc("P(overturn) among the draws below its median")
    p_above_median: float | None = doc("P(overturn) among the draws above its median")


@dataclass(kw_only=True)
class Uncertainty:
    """A scene block's verdict under its uncertain parameters: P(overturn) from seeded exact
    simulations of blocks drawn from them (not a surrogate)."""

    probability: float = doc("P(overturn): the share of the drawn blocks that overturn (0-1)")
    low: float = doc("lower end of its 95 % Wilson score interval (0-1)")
    high: float = doc("upper end of its 95 % Wilson score interval (0-1)")
    confidence: float = doc("confidence of the interval (0.95)")
    samples: int = doc("blocks drawn and simulated exactly")
    seed: int = doc("seed of the draws (from the block's name: a rerun draws the same blocks)")
    verdict: Literal["overturns", "survives", "uncertain"] = doc(
        "overturns (P above 0.95), survives (P below 0.05) or uncertain (the verdict depends on what "
        "is not known)"
    )
    moves_most: str | None = doc("the parameter whose lower and upper halves differ most in P(overturn)")
    parameters: list[ParameterEffect] = doc("each uncertain parameter, the one that moves P most first")
    sliding_probability: float = doc(
        "with a friction: the share of the draws where sliding may govern", optional=True
    )
    note: str = doc("the verdict under uncertainty in words")


@dataclass(kw_only=True)
class BlockVerdict:
    """A scene block under the record: its geometry, verdict, margin and the surrogate's answer."""

    name: str = doc("the block's name in the scene")
    b_m: float = doc("half-width b (m)")
    h_m: float = doc("half-height h (m)")
    width_m: float = gloss("size_m", prefix="(the width) ")
    height_m: float = gloss("size_m", prefix="(the height) ")
    theta_c_rad: float = doc("critical angle theta_c = atan(b/h) (rad)")
    alpha_c_g: float = doc("uplift acceleration tan(theta_c) (g)")
    R_m: float = doc("half-diagonal R (m)")
    p_rad_s: float = doc("frequency parameter p = sqrt(3 g / 4 R) (rad/s)")
    r: float = doc("coefficient of restitution (Housner's or the scene's)")
    uplifts: bool = doc("the record lifts the block", optional=True)
    overturned: bool = gloss("overturned", optional=True)
    mode: int | str = gloss("mode", optional=True)
    impacts: int = doc("impacts while it rocks", optional=True)
    theta_max_ratio: float | None = gloss("theta_max_ratio", optional=True)
    friction_ratio: float | None = gloss("friction_ratio", optional=True)
    sliding: Sliding = doc("with the block's friction: whether sliding may govern", optional=True)
    margin: float | None = gloss("margin", optional=True)
    margin_note: str = doc(
        "the margin in words, with the overturning factors when they are not one run", optional=True
    )
    overturning_factors: list[list[float]] = gloss("overturning_factors", optional=True)
    verdict_band: list[float | None] = doc(
        "[low, high]: the factors on the record's amplitude between which the verdict at 1x holds "
        "(the nearest that flip it, from the margin scan; null: nothing flips it down to zero or up "
        "to 20x)",
        optional=True,
    )
    borderline: bool = doc(
        "the verdict flips within the borderline tolerance of 1x (inputs.borderline): not a verdict to sign",
        optional=True,
    )
    borderline_note: str = doc(
        "the verdict and its band in words ('survives, but overturns at 0.997x: borderline')", optional=True
    )
    uncertainty: Uncertainty = doc(
        "where the scene gives ranges or distributions for the block's r, size or friction: P(overturn) "
        "with its 95 % interval and what moves it",
        optional=True,
    )
    surrogate_probability: float = gloss("surrogate_probability", optional=True)
    surrogate_in_domain: bool = gloss("in_domain", optional=True)
    disagrees: bool = gloss("disagrees", optional=True)
    ground_overturned: bool = doc(
        "with a building, above the ground: whether the block overturns on the ground instead", optional=True
    )
    differs_from_ground: bool = doc(
        "with a building, above the ground: its verdict on its floor differs from the ground's", optional=True
    )
    fail_on_tripped: str = doc("present where this block trips --fail-on: why, in words", optional=True)


__all__ = ["BlockVerdict", "ParameterEffect", "Sliding", "Uncertainty"]
