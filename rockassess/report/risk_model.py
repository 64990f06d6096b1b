"""The model of risk.json (``rockassess risk``, and ``fragility --hazard``): per site and block,
each limit state's annual rate by OpenQuake's discretisation with the continuous integral beside
it, the probabilities over a span of years, the damage states and where the rate comes from."""

from __future__ import annotations

from dataclasses import dataclass

from ..model.fields import doc, non_finite_field, schema_version_field
from ..model.report import Tool


@dataclass(kw_only=True)
class RiskInputs:
    """What was asked."""

    fragility: str = doc("the fragility model: a fragility.json, or OpenQuake NRML")
    hazard: str = doc("the hazard curves: OpenQuake CSV or NRML, or a plain CSV of level and annual rate")
    imt: str = doc("the intensity measure, as OpenQuake names it (PGA, SA(T) in g; PGV in cm/s; PGD in cm)")
    investigation_time_years: float | None = doc("the hazard's investigation time (null: annual rates given)")
    years: float = doc("--years: the span the probabilities are over (OpenQuake's risk_investigation_time)")


@dataclass(kw_only=True)
class LimitStateRate:
    """One limit state at one site."""

    name: str = doc("the limit state")
    annual_rate: float = doc(
        "its annual rate (1/yr), by OpenQuake's classical_damage sum over the hazard's levels"
    )
    return_period_years: float | None = doc("1 / annual_rate (null where the rate is 0)")
    probability_in_years: float = doc("1 - exp(-annual_rate years): the probability over --years")
    annual_rate_integral: float = doc(
        "the continuous integral of P |d lambda| (hazard log-log interpolated, power laws beyond its ends)"
    )
    contributions: list[float] = doc(
        "each hazard level's share of annual_rate (the disaggregation; sums to 1)"
    )


@dataclass(kw_only=True)
class BlockRisk:
    """One block (or taxonomy) at one site."""

    taxonomy: str = doc("its fragility function's id (the block's taxonomy)")
    name: str = doc("the block's name")
    limit_states: list[LimitStateRate] = doc("in order of increasing damage")
    damage_states: dict[str, float] = doc(
        "probabilities over --years of no_damage and of each state up to the next limit state (OpenQuake's)"
    )
    summary: str = doc("the deepest limit state in words")
    flags: list[str] = doc("where the hazard does not cover the fragility")


@dataclass(kw_only=True)
class SiteRisk:
    """One site's hazard and its blocks' risk."""

    site: str = doc("the site: 'lon lat', or its row")
    lon: float | None = doc("longitude (deg)")
    lat: float | None = doc("latitude (deg)")
    levels: list[float] = doc("the hazard's IM levels (IMT's unit)")
    annual_rates: list[float] = doc("their annual rates of exceedance (1/yr)")
    blocks: list[BlockRisk] = doc("each block's risk")


@dataclass(kw_only=True)
class Risk:
    """risk.json written by `rockassess risk`: annual rates of each block's limit states at each site."""

    schema_version: int = schema_version_field()
    tool: Tool = doc("the tool that wrote it")
    created: str | None = doc("when (ISO 8601, UTC)")
    inputs: RiskInputs = doc("what was asked")
    sites: list[SiteRisk] = doc("each site", minItems=1)
    flags: list[str] = doc("notes on the inputs (a poe of 1 taken as OpenQuake does, ...)")
    non_finite: dict[str, str] = non_finite_field()


__all__ = ["BlockRisk", "LimitStateRate", "Risk", "RiskInputs", "SiteRisk"]
