"""Response histories: one block's rotation theta(t) under a record (or a pulse), sampled on the
record's own time step, with its events (uplift, impacts, overturning, rest), run until the block
overturns or comes to rest, the free rocking after the shaking ends included.

The solver integrates exactly between samples; the history only samples its answer. The verdict,
theta_max/theta_c, the uplift and overturning times are the solver's own (``simulate``); the
history holds them exactly as samples (the event times are put into the time grid), and its
impacts are the zero crossings of theta between samples (within the sampling).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..model.block import Block, Blocks
from ..model.results import Result
from .simulate import simulate

#: After the shaking, the history runs in chunks of FREE_ROCKING_CHUNK_S until the block rests or
#: overturns, at most FREE_ROCKING_MAX_S (a block still rocking then is said to be so).
FREE_ROCKING_CHUNK_S = 10.0
FREE_ROCKING_MAX_S = 120.0
#: theta (rad) and omega (rad/s) below these, from a sample to the end: the block rests.
REST_THETA_RAD = 1e-9
REST_OMEGA_RAD_S = 1e-9


@dataclass
class Event:
    """A moment of the response: 'uplift', 'impact', 'overturn' or 'rest', at ``t_s`` (s)."""

    kind: str
    t_s: float


@dataclass
class History:
    """One block's response history: times (s), theta (rad), omega (rad/s), theta/theta_c, the
    ground acceleration (g, zero after the shaking), its events, how it ended and the solver's
    result (whose verdict, theta_max_ratio and event times it holds)."""

    t_s: np.ndarray
    theta_rad: np.ndarray
    omega_rad_s: np.ndarray
    theta_ratio: np.ndarray
    ground_g: np.ndarray
    events: list[Event] = field(default_factory=list)
    ends: str = "rest"
    shaking_ends_s: float = 0.0
    result: Result | None = None

    @property
    def peak_ratio(self) -> float:
        """The largest |theta|/theta_c of the history's samples."""
        return float(np.max(np.abs(self.theta_ratio))) if self.theta_ratio.size else 0.0


def _ground(excitation, t: np.ndarray, end_s: float) -> np.ndarray:
    """The ground acceleration (g) at the times t: the record's samples (linear between them, as
    the solver reads it) or the pulse's, zero after the shaking."""
    if hasattr(excitation, "acc_g"):
        acc = np.interp(t, excitation.time_s, np.asarray(excitation.acc_g, float), right=0.0)
    else:
        acc = np.asarray(excitation.acceleration(t), float)
    return np.where(t <= end_s + 1e-12, acc, 0.0)


def _end_of_shaking(excitation) -> float:
    if hasattr(excitation, "duration_s") and hasattr(excitation, "acc_g"):
        return float(excitation.duration_s)
    return float(getattr(excitation, "t0_s", 0.0) or 0.0) + float(excitation.duration_s)


def _rest_index(theta: np.ndarray, omega: np.ndarray) -> int | None:
    """The first sample from which the block stays at rest to the end, or None."""
    moving = (np.abs(theta) > REST_THETA_RAD) | (np.abs(omega) > REST_OMEGA_RAD_S)
    if moving[-1]:
        return None
    last = np.nonzero(moving)[0]
    return int(last[-1] + 1) if last.size else 0


def response_history(block: Block, excitation, solver: str = "exact", dt_s: float | None = None, **options):
    """The response history of ``block`` under ``excitation`` (a Record in g, or a Pulse),
    sampled every ``dt_s`` (default: the record's step, or 1/200 of the pulse's period), from 0
    until it overturns or rests after the shaking (free rocking at most FREE_ROCKING_MAX_S).
    ``History.ends`` says how: 'overturned', 'rest', 'never lifts' or 'still rocking'."""
    one = Blocks.of([block])
    end = _end_of_shaking(excitation)
    dt = float(dt_s or getattr(excitation, "dt", None) or 1.0 / (200.0 * excitation.frequency_hz))
    first = simulate(one, excitation, solver, **options)  # the verdict and its event times
    t_over = float(first.t_overturn[0])
    t_up = float(first.t_uplift[0])
    horizon, ends = end + FREE_ROCKING_CHUNK_S, "still rocking"
    if np.isfinite(t_over):  # it overturns, perhaps in the free rocking: the history reaches it
        horizon = max(horizon, t_over)
    if not np.isfinite(t_up):  # it never lifts: at rest through the shaking, nothing to integrate
        t = np.arange(0.0, end + dt / 2, dt)
        theta, omega, ends = np.zeros(t.size), np.zeros(t.size), "never lifts"
    while ends != "never lifts":
        grid = np.arange(0.0, horizon + dt / 2, dt)
        if np.isfinite(t_over):  # up to the overturning, which ends it
            grid = grid[grid < t_over]
        exact = [x for x in (t_up, t_over) if np.isfinite(x) and x <= horizon]
        t = np.unique(np.concatenate([grid, exact]))
        res = simulate(one, excitation, solver, t_eval=t, **options)
        theta, omega = np.asarray(res.theta, float).ravel(), np.asarray(res.omega, float).ravel()
        if np.isfinite(t_over):
            ends = "overturned"
            break
        if _rest_index(theta, omega) is not None:  # at rest past the shaking
            ends = "rest"
            break
        if horizon >= end + FREE_ROCKING_MAX_S:
            break
        horizon = min(horizon + FREE_ROCKING_CHUNK_S, end + FREE_ROCKING_MAX_S)
    theta_c = float(block.theta_c)
    events = [Event("uplift", t_up)] if np.isfinite(t_up) else []
    cross = np.nonzero(np.sign(theta[1:]) * np.sign(theta[:-1]) < 0)[0]
    for i in cross:  # linear between the samples on either side of the zero crossing
        events.append(Event("impact", float(t[i] - theta[i] * (t[i + 1] - t[i]) / (theta[i + 1] - theta[i]))))
    if ends == "overturned":
        events.append(Event("overturn", t_over))
    if ends == "rest":
        rest = _rest_index(theta, omega) or 0
        quiet = float(first.t_quiet[0]) if "t_quiet" in first else np.nan
        events.append(Event("rest", quiet if np.isfinite(quiet) else float(t[rest])))
        keep = max(rest + 1, int(np.searchsorted(t, end, side="right")))  # the whole shaking shown
        t, theta, omega = t[:keep], theta[:keep], omega[:keep]
    events.sort(key=lambda e: e.t_s)
    return History(
        t_s=t,
        theta_rad=theta,
        omega_rad_s=omega,
        theta_ratio=theta / theta_c,
        ground_g=_ground(excitation, t, end),
        events=events,
        ends=ends,
        shaking_ends_s=end,
        result=first,
    )


__all__ = [
    "FREE_ROCKING_CHUNK_S",
    "FREE_ROCKING_MAX_S",
    "Event",
    "History",
    "response_history",
]
