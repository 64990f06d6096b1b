"""The one entry function for rocking simulations, and the contract solver plugins follow."""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from .. import registry
from ..constants import API_VERSION
from ..errors import PluginOutputError, RockassessError, UnsupportedCaseError
from ..model.block import Block, Blocks
from ..model.excitation import Forcing, Vertical, vertical_of
from ..model.pulses import Pulse
from ..model.results import Result, mode_label, squeeze

STATUS_MESSAGES = {0: "ok", 1: "maximum number of steps reached", 2: "step size underflow"}
#: Static uplift acceleration (g) of a block at rest for each declared uplift model.
UPLIFT_MODELS = {"tan(theta_c)": np.tan, "theta_c": lambda theta_c: np.asarray(theta_c, dtype=float)}


@dataclass(frozen=True)
class Capabilities:
    """What a solver can answer, declared so that the core never guesses from a name
    (as OpenQuake's ground-motion models declare what they require).

    excitations: kinds it integrates: "pulse" (an analytic pulse), "record", "forcing".
    time_history: theta/omega at t_eval. vertical: vertical ground acceleration.
    uplift: its static uplift model, a key of UPLIFT_MODELS (the acceleration, in g, that
    lifts a block at rest). reason: one line for what it declines, shown when it must.
    """

    excitations: tuple[str, ...] = ("pulse", "record", "forcing")
    time_history: bool = True
    vertical: bool = False
    uplift: str = "tan(theta_c)"
    reason: str = ""


class Solver:
    """Base class of solver plugins.

    The contract:

    1. Class attributes ``name``, ``api_version`` and ``options`` (option name -> default).
    2. ``solve(blocks, excitation, scale, t_eval, **options)`` receives a ``Blocks`` batch
       (theta_c rad, p rad/s, r), the excitation object (it has ``forcing()``), an array of
       amplitude factors, one per block, and optional output times (s).
       ``capabilities`` declares what it answers (see Capabilities); ``simulate`` refuses the
       rest with the declared reason before calling it. A solver whose capabilities say
       ``vertical`` also takes ``vertical=`` (an ``excitation.Vertical``: the vertical ground
       acceleration in g, positive upwards); it is passed only when the caller gives one.
    3. It returns a dict of arrays, one entry per block: ``overturned`` (bool), ``mode``
       (int: -1 none, 0 no impact, n impacts before overturning), ``impacts``,
       ``theta_max_ratio``, ``t_uplift`` and ``t_overturn`` (s, NaN where none), ``status``
       (0 ok; non-zero codes listed in ``STATUS_MESSAGES``) and, with t_eval, ``theta`` and
       ``omega`` of shape (blocks, times). Optional: ``t_quiet`` (s, NaN where none: the time
       from which the block rests for good before the ground stops, so integration ended
       early) and ``steps``; any other per-block output passes through to the Result.
       ``at_rest`` (output name -> value) declares what each output is for a block that never
       leaves rest: ``simulate`` answers such blocks without calling ``solve``. An output it
       does not name is NaN there ("not computed"), never a plausible 0.
    4. Blocks start at rest; the solver owns the loop over blocks and may parallelise it.
    """

    name: ClassVar[str] = ""
    api_version: ClassVar[int] = API_VERSION
    options: ClassVar[dict] = {}
    capabilities: ClassVar[Capabilities] = Capabilities()
    at_rest: ClassVar[dict] = {}
    compile_estimate_s: ClassVar[float | None] = None
    """About how long the first call's compilation takes (s, on a 2-core machine; None: it
    compiles nothing), for the note a command gives before it."""

    def compiled(self) -> bool:
        """False when the first call will compile the solver (a JIT kernel not yet cached), so
        that a command can say so before it seems to hang."""
        return True

    def compile(self) -> None:
        """Compile ahead of the first call, on every core where the solver can (the first call
        compiles whatever is left); nothing by default."""

    def uplift_acceleration(self, theta_c):
        """Ground acceleration (g) that lifts a block at rest in this solver's declared model."""
        return UPLIFT_MODELS[self.capabilities.uplift](theta_c)

    def solve(self, blocks: Blocks, excitation, scale: np.ndarray, t_eval, **options) -> dict:
        """Integrate every block under ``scale`` times the excitation (g): per block the outputs
        the kernel declares (overturned, mode, theta_max_ratio, t_uplift, ...), and the time
        histories at ``t_eval`` (s) where asked. ``simulate`` calls it; a plugin implements it."""
        raise NotImplementedError  # pragma: no cover - abstract


def get_solver(solver) -> Solver:
    """A solver instance from a registered name, a Solver subclass or an instance."""
    solver = registry.instance("solver", solver)
    if not callable(getattr(solver, "solve", None)):
        raise RockassessError(f"{solver!r} is not a solver (it has no solve method)")
    return solver


def excitation_kind(excitation) -> str:
    """'pulse', 'record' or 'forcing': what the capabilities are checked against."""
    if isinstance(excitation, Forcing):
        return "forcing"
    return "pulse" if isinstance(excitation, Pulse) else "record"


def check_capabilities(solver_obj: Solver, excitation, t_eval, vertical=None) -> None:
    """Refuse, with the solver's declared reason, what it does not answer."""
    caps = getattr(solver_obj, "capabilities", Capabilities())
    kind = excitation_kind(excitation)
    why = f" ({caps.reason})" if caps.reason else ""
    if kind not in caps.excitations:
        raise UnsupportedCaseError(f"solver {solver_obj.name!r} does not integrate a {kind}{why}")
    if t_eval is not None and not caps.time_history:
        raise UnsupportedCaseError(
            f"solver {solver_obj.name!r} gives verdicts, not time histories (t_eval){why}"
        )
    if vertical is not None and not caps.vertical:
        raise UnsupportedCaseError(
            f"solver {solver_obj.name!r} does not take a vertical ground acceleration{why}"
        )


def forcing_of(excitation, nodes_per_period: int = 256, degree: int = 3) -> Forcing:
    """The piecewise-polynomial forcing of a pulse (``nodes_per_period`` segments of ``degree``
    per period), of a record (linear between samples) or a Forcing as it is.

    Parameters
    ----------
    excitation : Pulse, Record or Forcing
        The ground motion, accelerations in g.
    nodes_per_period : int
        A pulse's segments per period.
    degree : int
        A pulse's polynomial degree per segment.

    Returns
    -------
    Forcing
        The ground acceleration (g) as piecewise polynomials in time (s).
    """
    if isinstance(excitation, Forcing):
        return excitation
    if isinstance(excitation, Pulse):
        return excitation.forcing(nodes_per_period=int(nodes_per_period), degree=int(degree))
    make = getattr(excitation, "forcing", None)
    if not callable(make):
        raise RockassessError(
            f"cannot use {type(excitation).__name__} as an excitation: "
            "expected a pulse, a record or a Forcing"
        )
    return make()


def simulate(
    block, excitation, solver="exact", *, amplitude_scale=1.0, t_eval=None, vertical=None, **options
) -> Result:
    """Rocking response of one block or a batch of blocks to one excitation, from rest.

    Parameters
    ----------
    block : Block, sequence of Block, or Blocks
        The block or the batch.
    excitation : Pulse, Record or Forcing
        A pulse (``rockassess.pulse``), a record, or a Forcing (accelerations in g).
    solver : str or Solver
        A registered solver name ("exact", "linear", "closed-form") or a Solver.
    amplitude_scale : float or array
        Factor(s) on the excitation amplitude, broadcast over the blocks.
    t_eval : array, optional
        Sorted times (s) at which to return theta (rad) and omega (rad/s).
    vertical : float, Record, Forcing or array, optional
        The vertical ground acceleration in g, positive upwards (it adds to gravity): a
        constant, a record component, a Forcing, or an array on the excitation's time base (a
        record's samples). amplitude_scale scales the horizontal only. None: no vertical, the
        results are exactly those of the horizontal alone.
    **options
        Accuracy settings of the solver (see its ``options``); unknown ones warn.

    Returns
    -------
    Result
        overturned, mode, impacts, theta_max_ratio, t_uplift (s), t_overturn (s), success,
        message, and the solver's other outputs (scalars for a single Block, arrays for a batch).
    """
    single = isinstance(block, Block)
    blocks = Blocks.of(block)
    solver_obj = get_solver(solver)
    # a fresh writable array: a read-only one would compile the kernels a second time
    scale = np.array(np.broadcast_to(np.asarray(amplitude_scale, dtype=float), (len(blocks),)))
    if not np.all(np.isfinite(scale)):
        raise RockassessError("amplitude_scale must be finite")
    if t_eval is not None:
        t_eval = np.ascontiguousarray(np.asarray(t_eval, dtype=float).ravel())
        if t_eval.size and not (np.all(np.isfinite(t_eval)) and np.all(np.diff(t_eval) >= 0)):
            raise RockassessError("t_eval must hold finite times (s) in increasing order")
    ignored = set(options) - set(solver_obj.options)
    if ignored:
        warnings.warn(
            f"solver {solver_obj.name!r} ignores option(s) {', '.join(sorted(ignored))}; "
            f"its options: {', '.join(solver_obj.options) or 'none'}",
            stacklevel=2,
        )
        options = {k: v for k, v in options.items() if k not in ignored}
    vert = vertical_of(vertical, excitation)
    check_capabilities(solver_obj, excitation, t_eval, vert)
    if vert is not None:
        options = {**options, "vertical": vert}
    lifts = lifting(solver_obj, blocks, excitation, scale, vert)
    if lifts.all():
        raw = checked_solver_output(
            solver_obj.solve(blocks, excitation, scale, t_eval, **options), solver_obj.name, len(blocks)
        )
    else:  # blocks the excitation cannot lift rest throughout: only the others are integrated
        idx = np.flatnonzero(lifts)
        raw = _at_rest(len(blocks), t_eval, solver_obj.at_rest)
        if idx.size:
            sub = checked_solver_output(
                solver_obj.solve(blocks.take(idx), excitation, scale[idx], t_eval, **options),
                solver_obj.name,
                idx.size,
            )
            for key, value in sub.items():
                value = np.asarray(value)
                if key == "t" or value.ndim == 0 or value.shape[0] != idx.size:
                    raw[key] = value
                    continue
                full = raw.get(key)
                if full is None or full.shape[1:] != value.shape[1:]:  # undeclared at rest: NaN
                    rest = solver_obj.at_rest.get(key, np.nan)
                    full = np.full(
                        (len(blocks),) + value.shape[1:],
                        rest,
                        dtype=np.result_type(value.dtype, np.min_scalar_type(rest)),
                    )
                full = full.astype(np.result_type(full, value))
                full[idx] = value
                raw[key] = full
            for key in set(raw) - set(sub) - _REQUIRED:  # optional outputs this solver does not give
                raw.pop(key)
    return _result(raw, solver_obj.name, single)


def lifting(
    solver_obj: Solver, blocks: Blocks, excitation, scale, vertical: Vertical | None = None
) -> np.ndarray:
    """Which blocks the excitation can lift from rest in the solver's declared uplift model:
    the one place where 'cannot lift, no integration' is decided. A record's peak is its PGA
    (exact: straight lines between samples); other excitations are all integrated. A downward
    vertical acceleration lowers the uplift acceleration by the factor 1 + a_v (its lowest)."""
    peak_g = getattr(excitation, "pga_g", None)
    if peak_g is None:
        return np.ones(len(blocks), bool)
    relief = 1.0 if vertical is None else 1.0 + min(0.0, vertical.lowest_g())
    return relief * solver_obj.uplift_acceleration(blocks.theta_c) < np.abs(scale) * peak_g


_REQUIRED = {"overturned", "mode", "impacts", "theta_max_ratio", "t_uplift", "t_overturn", "status"}


def checked_solver_output(raw, solver_name: str, m: int) -> dict:
    """A solver's output held to its contract before anything reads it: every required output,
    one value per block, verdicts that are booleans, no negative or NaN theta_max/theta_c for a
    block it says survives (unless it gives none at all, as closed-form criteria do). A violation
    is a PluginOutputError naming the solver (exit 3), never "survives"."""

    def bad(why: str):
        return PluginOutputError(f"solver plugin {solver_name!r} broke its contract: {why}")

    if not isinstance(raw, dict):
        raise bad(f"solve returned {type(raw).__name__}, not a dict of outputs")
    missing = sorted(_REQUIRED - set(raw))
    if missing:
        raise bad(f"no {', '.join(missing)} among its outputs")
    for key in _REQUIRED:
        value = np.asarray(raw[key])
        if value.ndim < 1 or value.shape[0] != m:
            raise bad(f"{key} has shape {value.shape} for {m} block(s)")
    over = np.asarray(raw["overturned"])
    if over.dtype != bool and not (np.issubdtype(over.dtype, np.integer) and np.isin(over, (0, 1)).all()):
        raise bad(f"overturned is {over.dtype}, not booleans")
    over = over.astype(bool)
    ratio = np.asarray(raw["theta_max_ratio"], dtype=float)
    kept = ratio[~over]
    given = kept.size and not np.isnan(ratio).all()
    if given and (np.isnan(kept).any() or (kept < 0).any()):
        raise bad("theta_max/theta_c is NaN or negative for a block it says survives")
    return raw


def _at_rest(m: int, t_eval, declared: dict) -> dict:
    """The outputs of blocks that never leave rest: the contract's (its optional steps and
    t_quiet included), then those the solver declares (``Solver.at_rest``)."""
    out = {
        "overturned": np.zeros(m, bool),
        "mode": np.full(m, -1),
        "impacts": np.zeros(m, int),
        "theta_max_ratio": np.zeros(m),
        "t_uplift": np.full(m, np.nan),
        "t_overturn": np.full(m, np.nan),
        "status": np.zeros(m, int),
        "steps": np.zeros(m, int),
        "t_quiet": np.zeros(m),
    }
    out.update({key: np.full(m, value) for key, value in declared.items() if key not in out})
    if t_eval is not None:
        out.update(theta=np.zeros((m, t_eval.size)), omega=np.zeros((m, t_eval.size)), t=t_eval)
    return out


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
    out.message = (
        "ok"
        if failed.size == 0
        else f"{failed.size} of {status.size} block(s) failed: "
        + "; ".join(sorted({STATUS_MESSAGES.get(int(s), f"status {s}") for s in status[failed]}))
    )
    for key, value in raw.items():  # every other output of the solver passes through
        out.setdefault(key, value)
    if single:
        squeeze(out, keep=("t",))
        out.success = bool(out.success)
    return out
