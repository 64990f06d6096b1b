"""The risk of a fragility model at the sites of a hazard file: ``rockassess risk``'s work, and
``fragility --hazard``'s on the analysis it has just made."""

from __future__ import annotations

import datetime
import math
from pathlib import Path

from .._version import __version__
from ..constants import SCHEMA_VERSION
from ..errors import RockassessError
from ..model.report import Tool
from ..report.risk_model import Risk, RiskInputs, SiteRisk
from .fragilities import FragilityFunction, from_fragility_json, read_fragility
from .hazard import read_hazard
from .rates import block_risk


def risk(
    fragility,
    hazard,
    years: float = 50.0,
    *,
    steps_per_interval: int = 1,
    discretization: int = 20,
    stamp: bool = True,
) -> Risk:
    """Each fragility function's risk at each site of the hazard file over ``years``.
    fragility: a path (fragility.json or NRML) or a fragility analysis's result (a dict);
    hazard: a path. The IMs must match (PGA with PGA, SA(T) with SA(T) at the same period).
    steps_per_interval, discretization: OpenQuake's parameters of the same names (1: the sum
    over the hazard's own levels)."""
    if steps_per_interval < 1 or discretization < 2:
        raise RockassessError("--steps-per-interval must be 1 or more, --discretization 2 or more")
    if not (isinstance(years, int | float) and math.isfinite(years) and years > 0):
        raise RockassessError(f"--years must be a positive number of years, got {years!r}")
    if isinstance(fragility, dict):
        functions, source = from_fragility_json(fragility, "the fragility analysis"), "(this analysis)"
    else:
        functions, source = read_fragility(fragility), str(fragility)
    curves = read_hazard(hazard)
    _check_ims(functions, curves, source, str(hazard))
    sites = [
        SiteRisk(
            site=c.site,
            lon=c.lon,
            lat=c.lat,
            levels=[float(x) for x in c.levels],
            annual_rates=[float(x) for x in c.annual_rates],
            blocks=[block_risk(f, c, float(years), steps_per_interval, discretization) for f in functions],
        )
        for c in curves
    ]
    return Risk(
        schema_version=SCHEMA_VERSION,
        tool=Tool(name="rockassess", version=__version__),
        created=datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds") if stamp else None,
        inputs=RiskInputs(
            fragility=source,
            hazard=str(Path(hazard)),
            imt=curves[0].imt,
            investigation_time_years=curves[0].investigation_time,
            years=float(years),
        ),
        sites=sites,
        flags=[flag for c in curves for flag in c.flags],
    )


def _check_ims(functions: list[FragilityFunction], curves, fragility: str, hazard: str) -> None:
    """One IM throughout: the hazard's curves share it, and every fragility function takes it."""
    imts = {c.imt for c in curves}
    if len(imts) > 1:
        raise RockassessError(
            f"{hazard}: its curves are of several IMs ({', '.join(sorted(imts))}): give one"
        )
    (imt,) = imts
    other = sorted({f.imt for f in functions if f.imt != imt})
    if other:
        raise RockassessError(
            f"{fragility}: its fragility is against {', '.join(other)} but the hazard {hazard} is of {imt}: "
            "the IMs must match (and their units: PGA and SA in g, PGV in cm/s)"
        )


__all__ = ["risk"]
