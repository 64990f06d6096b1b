"""Fragility curves as small callables (as OpenQuake risklib's ``FragilityFunctionContinuous``):
a fitted lognormal, a step where the data jump from none to all, or the observed shares where
no curve fits. Each maps IM values (the IM's unit) to P(limit state | IM)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class LognormalCurve:
    """P = Phi(ln(x / median) / beta): median in the IM's unit, beta the log-standard deviation;
    beta 0 is a step at the median."""

    median: float
    beta: float

    def __call__(self, x):
        """The probability at the IM values ``x`` (an array, or a float for a float)."""
        from scipy.special import ndtr

        arr = np.asarray(x, float)
        if self.beta == 0:
            out = (arr >= self.median).astype(float)
        else:
            with np.errstate(divide="ignore"):
                out = ndtr(np.log(arr / self.median) / self.beta)
        return float(out) if np.ndim(x) == 0 else out


@dataclass(frozen=True)
class EmpiricalCurve:
    """The observed shares: at x, the share at the highest level at or below x (0 below them)."""

    levels: tuple[float, ...]
    fractions: tuple[float, ...]

    def __call__(self, x):
        """The probability at the IM values ``x`` (an array, or a float for a float)."""
        arr = np.asarray(x, float)
        idx = np.searchsorted(np.asarray(self.levels, float), arr, side="right") - 1
        shares = np.asarray(self.fractions, float)
        out = np.where(idx >= 0, shares[np.clip(idx, 0, None)], 0.0) if shares.size else np.zeros_like(arr)
        return float(out) if np.ndim(x) == 0 else out


def fragility_curve(median, beta, levels=(), fractions=()) -> LognormalCurve | EmpiricalCurve:
    """The limit state's curve: the lognormal where one was fitted (median given), else the
    observed shares at ``levels``."""
    if median is not None and beta is not None and math.isfinite(median) and math.isfinite(beta):
        return LognormalCurve(float(median), float(beta))
    pairs = sorted(zip(levels, fractions, strict=True))
    return EmpiricalCurve(tuple(float(lv) for lv, _ in pairs), tuple(float(f) for _, f in pairs))


def state_curve(state: dict) -> LognormalCurve | EmpiricalCurve:
    """The curve of one limit state of an analysis's result (median, beta, empirical shares)."""
    emp = state.get("empirical") or []
    return fragility_curve(
        state.get("median"), state.get("beta"), [e["level"] for e in emp], [e["fraction"] for e in emp]
    )


def probability(state: dict, level: float) -> float:
    """The fitted P(limit state | IM = level) of a result's limit state, or the observed share
    where there is no fit."""
    return state_curve(state)(float(level))


__all__ = ["EmpiricalCurve", "LognormalCurve", "fragility_curve", "probability", "state_curve"]
