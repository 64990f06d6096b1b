"""Annual rates of limit states from fragility and hazard, by OpenQuake's discretisation of
lambda_LS = integral of P(LS | IM = x) |d lambda_IM(x)| (``classical_damage`` in
openquake/risklib/scientific.py), and by the continuous integral beside it.

OpenQuake's sum: the hazard's probabilities of exceedance in its investigation time t become
annual rates of exceedance, -ln(1 - poe) / t; each level i gets the rate of occurrence of the
band around it, (lambda_{i-1} - lambda_{i+1}) / 2 (the end levels repeated beyond the ends); the
limit state's annual rate is the sum over levels of those rates times P(LS | x_i); over T years
its probability is 1 - exp(-rate T), and the damage states' probabilities are the differences
of consecutive limit states' (no_damage = 1 - the first). Exceedances above the last level and
the half band below the first are not counted.

The continuous integral: lambda_IM interpolated linearly in log-log between the levels and
extended as the power laws of the end segments, integrated by parts, int lambda dP, on a fine
grid: exact for a power-law hazard, so it shows the sum's discretisation error."""

from __future__ import annotations

import math

import numpy as np

from ..report.risk_model import BlockRisk, LimitStateRate
from .fragilities import FragilityFunction
from .hazard import HazardCurve

#: Points of the continuous integral's grid, from 1/20 of the lowest level to 20 times the highest.
INTEGRAL_POINTS = 4000
#: A limit state whose rate beyond the hazard's levels (the integral's tail) is more than this
#: share of its rate is flagged: the levels do not cover the fragility.
TAIL_SHARE = 0.01


def openquake_bands(annual_rates: np.ndarray) -> np.ndarray:
    """OpenQuake's annual rates of occurrence of each level's band: pairwise differences of the
    pairwise means of the rates of exceedance, the end values repeated."""
    a = np.asarray(annual_rates, float)
    padded = np.concatenate([a[:1], a, a[-1:]])
    means = 0.5 * (padded[:-1] + padded[1:])
    return means[:-1] - means[1:]


def damage_states(limit_states: tuple[str, ...], poes: np.ndarray) -> dict[str, float]:
    """The damage states' probabilities from the limit states' (nested) probabilities over the
    span: no_damage, then each limit state up to the next, as OpenQuake reports them."""
    p = np.concatenate([[1.0], np.asarray(poes, float), [0.0]])
    diffs = p[:-1] - p[1:]
    return dict(zip(("no_damage", *limit_states), map(float, diffs), strict=True))


def integral_rates(ff: FragilityFunction, curve: HazardCurve) -> np.ndarray:
    """The continuous integral int lambda dP per limit state (see the module docstring)."""
    x, lam = curve.levels, curve.annual_rates
    grid = np.geomspace(x[0] / 20.0, x[-1] * 20.0, INTEGRAL_POINTS)
    with np.errstate(divide="ignore"):
        lx, ll = np.log(x), np.log(lam)
    inside = np.interp(np.log(grid), lx, ll)
    slope_lo = (ll[1] - ll[0]) / (lx[1] - lx[0]) if np.isfinite(ll[:2]).all() else 0.0
    slope_hi = (ll[-1] - ll[-2]) / (lx[-1] - lx[-2]) if np.isfinite(ll[-2:]).all() else -np.inf
    lg = np.log(grid)
    log_rate = np.where(lg < lx[0], ll[0] + slope_lo * (lg - lx[0]), inside)
    with np.errstate(invalid="ignore"):
        log_rate = np.where(lg > lx[-1], ll[-1] + slope_hi * (lg - lx[-1]), log_rate)
    rate = np.exp(np.nan_to_num(log_rate, nan=-np.inf, neginf=-np.inf))
    p = ff.poes(grid)
    mid = 0.5 * (rate[:-1] + rate[1:])
    return p[:, 0] * rate[0] + (np.diff(p, axis=1) * mid).sum(axis=1)


def on_levels(ff: FragilityFunction, curve: HazardCurve, steps: int, discretization: int):
    """The levels and annual rates of exceedance the sum runs over: the hazard's own (OpenQuake's
    default), or with ``steps`` > 1 the fragility's levels (``interpolation_levels``) within the
    hazard's range, its probabilities of exceedance interpolated linearly onto them."""
    if steps <= 1:
        return curve.levels, curve.annual_rates
    grid = np.clip(ff.interpolation_levels(steps, discretization), curve.levels[0], curve.levels[-1])
    if curve.poes is None or curve.investigation_time is None:
        return grid, np.interp(grid, curve.levels, curve.annual_rates)
    poes = np.interp(grid, curve.levels, curve.poes)
    return grid, -np.log1p(-np.minimum(poes, np.nextafter(1.0, 0.0))) / curve.investigation_time


def block_risk(
    ff: FragilityFunction, curve: HazardCurve, years: float, steps: int = 1, discretization: int = 20
) -> BlockRisk:
    """One fragility function's risk at one site over ``years`` (see the module docstring);
    ``steps`` and ``discretization``: OpenQuake's steps_per_interval and
    continuous_fragility_discretization (``on_levels``)."""
    levels, annual = on_levels(ff, curve, steps, discretization)
    bands = openquake_bands(annual)
    p = ff.poes(levels)  # limit states x levels
    rates = p @ bands
    exact = integral_rates(ff, curve)
    out, flags = [], []
    for name, r, row, ri in zip(ff.limit_states, rates, p, exact, strict=True):
        share = (row * bands / r).tolist() if r > 0 else [0.0] * len(bands)
        out.append(
            LimitStateRate(
                name=name,
                annual_rate=float(r),
                return_period_years=1.0 / r if r > 0 else None,
                probability_in_years=float(-math.expm1(-r * years)),
                annual_rate_integral=float(ri),
                contributions=share,
            )
        )
        tail = row[-1] * annual[-1]
        if r > 0 and tail > TAIL_SHARE * r:
            flags.append(
                f"{name}: the hazard's levels stop at {levels[-1]:g} where P = {row[-1]:.2f}: "
                f"the exceedances beyond (about {tail:.3g}/yr, {tail / r:.0%} of the rate) are not "
                "counted (OpenQuake's sum does the same)"
            )
        if row[0] > 0.05:
            flags.append(
                f"{name}: P = {row[0]:.2f} already at the lowest hazard level {levels[0]:g}: "
                "the fragility starts below the hazard curve"
            )
    poes_years = [s.probability_in_years for s in out]
    states = damage_states(ff.limit_states, np.array(poes_years))
    crossed = [name for name, p_ds in states.items() if p_ds < -1e-12]
    if crossed:
        flags.append(
            f"the limit states cross: damage state(s) {', '.join(crossed)} come out below zero "
            "(a deeper limit state more probable than the one before it; OpenQuake reports the same)"
        )
    return BlockRisk(
        taxonomy=ff.taxonomy,
        name=ff.name,
        limit_states=out,
        damage_states=states,
        summary=in_words(ff.name, out[-1], years),
        flags=flags,
    )


def in_words(name: str, state: LimitStateRate, years: float) -> str:
    """'pier overturns on average once in 1,900 years; 2.6 % in 50 years'."""
    what = "overturns" if state.name == "overturn" else f"reaches {state.name}"
    if state.return_period_years is None:
        return f"{name} {what} at none of the hazard's levels: a rate of 0"
    return (
        f"{name} {what} on average once in {_years(state.return_period_years)} years; "
        f"{100 * state.probability_in_years:.3g} % in {years:g} years"
    )


def _years(t: float) -> str:
    """A return period rounded to 2 significant figures, with thousands separators."""
    if t >= 100:
        return f"{float(f'{t:.2g}'):,.0f}"
    return f"{t:.2g}"


__all__ = ["block_risk", "on_levels", "damage_states", "in_words", "integral_rates", "openquake_bands"]
