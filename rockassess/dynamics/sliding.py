"""The sliding rule, written once for maps and scenes: where a block on a base of friction
coefficient mu slides before it can uplift, or needs more friction than mu to rock as it does.
The verdicts stay those of pure rocking; this says where that assumption fails."""

from __future__ import annotations

import numpy as np


def sliding_governs(theta_c, mu, pga_g: float, friction_ratio, overturned):
    """The sliding rule, written once for maps and scenes: where a block of critical angle
    theta_c (rad) on a base of friction coefficient mu (one, or one per block) slides before it
    can uplift (mu < tan theta_c and the ground exceeds mu g: PGA > mu), and where a block that
    survives needs more friction than mu to rock as it does (the solver's friction_ratio; an
    overturning block's ratio grows without bound as it falls). Returns (before, during),
    boolean arrays; the verdicts stay those of pure rocking."""
    before = (mu < np.tan(np.asarray(theta_c, float))) & (pga_g > mu)
    ratio = np.asarray(friction_ratio, float)
    during = np.isfinite(ratio) & (ratio > mu) & ~np.asarray(overturned, bool)
    return before, during


def sliding_check(record, block, mu: float, friction_ratio: float, overturned: bool = False) -> dict:
    """Where the rocking-only assumption fails for a scene block on a base of friction
    coefficient mu (``sliding_governs``), with when and why. The verdicts stay those of pure
    rocking."""
    before, during = sliding_governs(block.theta_c, mu, record.pga_g, friction_ratio, overturned)
    out = {
        "mu": mu,
        "required_mu": None if not np.isfinite(friction_ratio) else float(friction_ratio),
        "may_govern": bool(before or during),
        "reason": None,
        "t_s": None,
    }
    if before:
        first = int(np.flatnonzero(np.abs(record.acc_g) > mu)[0])
        out.update(
            t_s=float(first * record.dt),
            reason=f"slides before it can uplift: mu {mu:g} < tan(theta_c) {np.tan(block.theta_c):.3g} "
            f"and the ground exceeds mu g from {first * record.dt:.2f} s",
        )
    elif during:
        out["reason"] = f"rocking needs a friction coefficient of {friction_ratio:.3g} > mu {mu:g}"
    return out


__all__ = ["sliding_check", "sliding_governs"]
