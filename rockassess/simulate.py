"""The one entry function for rocking simulations, and the contract solver plugins follow."""

from __future__ import annotations

import warnings
from typing import ClassVar

import numpy as np

from . import registry
from .block import Block, Blocks
from .constants import API_VERSION
from .errors import RockassessError
from .excitation import Forcing, Pulse
from .results import Result, mode_label

STATUS_MESSAGES = {0: "ok", 1: "maximum number of steps reached", 2: "step size underflow"}


class Solver:
    """Base class of solver plugins.

    The contract:
    1. Class attributes ``name``, ``api_version`` and ``options`` (option name -> default).
    2. ``solve(blocks, excitation, scale, t_eval, **options)`` receives a ``Blocks`` batch
       (theta_c rad, p rad/s, r), the excitation object (it has ``forcing()``), an array of
       amplitude factors, one per block, and optional output times (s).
    3. It returns a dict of arrays, one entry per block: ``overturned`` (bool), ``mode``
       (int: -1 none, 0 no impact, n impacts before overturning), ``impacts``,
       ``theta_max_ratio``, ``t_uplift`` and ``t_overturn`` (s, NaN where none), ``status``
       (0 ok; non-zero codes listed in ``STATUS_MESSAGES``) and, with t_eval, ``theta`` and
       ``omega`` of shape (blocks, times). Optional: ``t_quiet`` (s, NaN where none: the time
       from which the block rests for good before the ground stops, so integration ended
       early) and ``steps``.
    4. Blocks start at rest; the solver owns the loop over blocks and may parallelise it.
    """

    name: ClassVar[str] = ""
    api_version: ClassVar[int] = API_VERSION
    options: ClassVar[dict] = {}

    @staticmethod
    def uplift_acceleration(theta_c):
        """Ground acceleration (g) that lifts a block at rest in this solver's model: tan(theta_c)."""
        return np.tan(theta_c)

    def solve(self, blocks: Blocks, excitation, scale: np.ndarray, t_eval, **options) -> dict:
        raise NotImplementedError  # pragma: no cover - abstract


def get_solver(solver) -> Solver:
    """A solver instance from a registered name, a Solver subclass or an instance."""
    if isinstance(solver, str):
        solver = registry.load("solver", solver)
    if isinstance(solver, type):
        solver = solver()
    if not callable(getattr(solver, "solve", None)):
        raise RockassessError(f"{solver!r} is not a solver (it has no solve method)")
    return solver


def forcing_of(excitation, nodes_per_period: int = 256, degree: int = 3) -> Forcing:
    """The piecewise-polynomial forcing of a pulse (``nodes_per_period`` segments of ``degree``
    per period), of a record (linear between samples) or a Forcing as it is."""
    if isinstance(excitation, Forcing):
        return excitation
    if isinstance(excitation, Pulse):
        return excitation.forcing(nodes_per_period=int(nodes_per_period), degree=int(degree))
    make = getattr(excitation, "forcing", None)
    if not callable(make):
        raise RockassessError(f"cannot use {type(excitation).__name__} as an excitation: "
                              "expected a pulse, a record or a Forcing")
    return make()


def simulate(block, excitation, solver="exact", *, amplitude_scale=1.0, t_eval=None,
             **options) -> Result:
    """Rocking response of one block or a batch of blocks to one excitation, from rest.

    block: a Block, a sequence of Blocks, or a Blocks batch.
    excitation: a pulse (``rockassess.pulse``), a record, or a Forcing (accelerations in g).
    solver: a registered solver name ("exact", "linear", "closed-form") or a Solver.
    amplitude_scale: factor(s) on the excitation amplitude, broadcast over the blocks.
    t_eval: times (s) at which to return theta (rad) and omega (rad/s), sorted.
    options: accuracy settings of the solver (see its ``options``); unknown ones warn.

    Returns a Result with overturned, mode, impacts, theta_max_ratio, t_uplift,
    t_overturn, success, message (scalars for a single Block, arrays for a batch).
    """
    single = isinstance(block, Block)
    blocks = Blocks.of(block)
    solver_obj = get_solver(solver)
    scale = np.ascontiguousarray(np.broadcast_to(
        np.asarray(amplitude_scale, dtype=float), (len(blocks),)))
    if not np.all(np.isfinite(scale)):
        raise RockassessError("amplitude_scale must be finite")
    if t_eval is not None:
        t_eval = np.ascontiguousarray(np.asarray(t_eval, dtype=float).ravel())
        if t_eval.size and not (np.all(np.isfinite(t_eval)) and np.all(np.diff(t_eval) >= 0)):
            raise RockassessError("t_eval must hold finite times (s) in increasing order")
    ignored = set(options) - set(solver_obj.options)
    if ignored:
        warnings.warn(f"solver {solver_obj.name!r} ignores option(s) {', '.join(sorted(ignored))}; "
                      f"its options: {', '.join(solver_obj.options) or 'none'}", stacklevel=2)
        options = {k: v for k, v in options.items() if k not in ignored}
    raw = solver_obj.solve(blocks, excitation, scale, t_eval, **options)
    return _result(raw, solver_obj.name, single)


def _result(raw: dict, solver_name: str, single: bool) -> Result:
    status = np.asarray(raw["status"], dtype=int)
    out = Result(
        overturned=np.asarray(raw["overturned"], dtype=bool),
        mode=np.array([mode_label(m) for m in raw["mode"]], dtype=object),
        mode_code=np.asarray(raw["mode"], dtype=int),
        impacts=np.asarray(raw["impacts"], dtype=int),
        theta_max_ratio=np.asarray(raw["theta_max_ratio"], dtype=float),
        t_uplift=np.asarray(raw["t_uplift"], dtype=float),
        t_overturn=np.asarray(raw["t_overturn"], dtype=float),
        status=status,
        success=status == 0,
        solver=solver_name,
    )
    failed = np.flatnonzero(status != 0)
    out.message = ("ok" if failed.size == 0 else
                   f"{failed.size} of {status.size} block(s) failed: "
                   + "; ".join(sorted({STATUS_MESSAGES.get(int(s), f"status {s}")
                                       for s in status[failed]})))
    for key in ("theta", "omega", "t", "t_quiet", "steps"):  # optional outputs of a solver
        if key in raw:
            out[key] = raw[key]
    if single:
        for key, value in list(out.items()):
            if isinstance(value, np.ndarray) and key not in ("t",) and value.ndim >= 1 \
                    and value.shape[0] == 1:
                first = value[0]
                out[key] = first.item() if isinstance(first, np.generic) else first
        out.success = bool(out.success)
    return out
