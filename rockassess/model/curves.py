"""Lognormal fragility curves, as the fragility analysis fits them: the probability that a
limit state is reached at an intensity-measure level (IM in the analysis's unit), from its
fitted median and beta, a step where beta is 0, or the observed share where nothing fits.
"""

from __future__ import annotations

import math


def probability(state: dict, level: float) -> float | None:
    """The fitted P(limit state | IM = level), or the empirical share where there is no fit."""
    from scipy.stats import norm

    if state["median"] is not None and state["beta"] == 0:  # a step
        return 1.0 if level >= state["median"] else 0.0
    if state["median"] is not None:
        return float(norm.cdf(math.log(level / state["median"]) / state["beta"]))
    emp = state["empirical"]
    below = [e["fraction"] for e in emp if e["level"] <= level]
    return below[-1] if below else 0.0


def curve(x, state):
    """The fitted curve at x; a step where beta is 0."""
    import numpy as np
    from scipy.stats import norm

    x = np.asarray(x, float)
    if state["beta"] == 0:
        return (x >= state["median"]).astype(float)
    return norm.cdf(np.log(x / state["median"]) / state["beta"])


__all__ = ["curve", "probability"]
