"""Risk maps (paper Fig. 12): overturning over slenderness h/b and size 1/p for one excitation.

Rows follow h/b, columns 1/p (s); p = sqrt(3 g / 4 R), theta_c = atan(b/h). Unless r is
given, each block takes Housner's r (Eq. 4) for its own theta_c.
"""

from __future__ import annotations

import io
from dataclasses import dataclass, fields

import numpy as np

from .. import cache as caches
from ..errors import RockassessError
from ..model.block import Blocks, grid_blocks  # grid_blocks: the map's blocks, re-exported
from ..model.report import RiskMap
from ..surrogate.contract import predict
from .simulate import simulate

#: Default grid: slenderness 2-12 (theta_c 0.08-0.46 rad) and size 1/p 0.1-1.0 s (R 0.07-7.4 m).
DEFAULT_H_OVER_B = (2.0, 12.0)
DEFAULT_INV_P_S = (0.1, 1.0)
DEFAULT_SIZE = 60
#: The most cells a map may have (a 500 x 500 grid): checked before any work.
MAX_CELLS = 250_000
#: The most block-samples (cells x record samples) an exact map may integrate: about 2-4 minutes
#: on a 2-core machine (10-20 ns a step), checked before any work.
MAX_BLOCK_SAMPLES = 20_000_000_000


def check_map_work(name: str, npts: int, cells: int) -> None:
    """Refuse, before any work, an exact map whose cost (cells x samples) exceeds MAX_BLOCK_SAMPLES:
    time is linear in both, and a record sampled a hundred times finer than it needs would run
    for hours without saying so."""
    work = int(npts) * int(cells)
    if work > MAX_BLOCK_SAMPLES:
        raise RockassessError(
            f"{name}: an exact map of {cells:,} cells over {npts:,} samples integrates {work:.2g} "
            f"block-samples, more than the {MAX_BLOCK_SAMPLES:.0e} bound (minutes of work at most): "
            "give a smaller --grid-size, use --fast, or resample the record coarser"
        )


def grid_axes(h_over_b=None, inv_p_s=None, n: int = DEFAULT_SIZE):
    """The map's axes: given arrays, or n evenly spaced values over the default ranges."""
    hb = np.linspace(*DEFAULT_H_OVER_B, n) if h_over_b is None else np.asarray(h_over_b, float)
    ip = np.linspace(*DEFAULT_INV_P_S, n) if inv_p_s is None else np.asarray(inv_p_s, float)
    if hb.ndim != 1 or ip.ndim != 1 or hb.size < 1 or ip.size < 1:
        raise RockassessError("map axes must be non-empty 1-d lists of h/b and 1/p values")
    if not (np.all(hb > 0) and np.all(ip > 0) and np.all(np.isfinite(hb)) and np.all(np.isfinite(ip))):
        raise RockassessError("map axes: h/b and 1/p (s) must be positive numbers")
    if hb.size * ip.size > MAX_CELLS:
        raise RockassessError(
            f"a map of {hb.size} x {ip.size} = {hb.size * ip.size:,} cells exceeds the limit of "
            f"{MAX_CELLS:,}; use coarser axes"
        )
    return hb, ip


_MAP_COUNTS = ("integrated", "no_uplift", "stopped_at_overturn", "stopped_at_rest")


def _vertical_key(vertical) -> tuple:
    """What identifies a vertical acceleration in a cache key: none, a constant or samples."""
    if vertical is None:
        return ("no vertical",)
    if hasattr(vertical, "acc_g"):
        return ("record", vertical.acc_g.tobytes(), vertical.dt)
    return ("given", repr(vertical) if np.ndim(vertical) == 0 else np.asarray(vertical, float).tobytes())


def _map_key(record, blocks: Blocks, solver: str, options: dict, vertical=None) -> str:
    extra = () if vertical is None else (_vertical_key(vertical),)  # keys without one unchanged
    return caches.make_key(
        "exact-map",
        record.acc_g,
        record.dt,
        *extra,
        np.ascontiguousarray(blocks.theta_c),
        np.ascontiguousarray(blocks.p),
        np.ascontiguousarray(blocks.r),
        solver,
        sorted(options.items()),
        plugins=[("solver", solver)],
    )


@dataclass
class ExactMap:
    """The solver's verdicts over a grid (rows h/b, columns 1/p) and the work they took: blocks
    integrated, never lifted (not integrated), stopped at overturning and at a final rest; cached:
    read back from the cache. Read by attribute, or by key as the dict it once was."""

    overturned: np.ndarray
    theta_max_ratio: np.ndarray
    friction_ratio: np.ndarray
    integrated: int
    no_uplift: int
    stopped_at_overturn: int
    stopped_at_rest: int
    cached: bool = False

    def __getitem__(self, key: str):
        return getattr(self, key)

    def arrays(self) -> dict:
        """What the cache keeps: every field but ``cached``."""
        return {f.name: getattr(self, f.name) for f in fields(self) if f.name != "cached"}


def _decode_map(shape):
    def decode(payload: bytes) -> ExactMap:
        with np.load(io.BytesIO(payload), allow_pickle=False) as data:
            out = ExactMap(
                overturned=data["overturned"],
                theta_max_ratio=data["theta_max_ratio"],
                friction_ratio=data["friction_ratio"],
                **{k: int(data[k]) for k in _MAP_COUNTS},
                cached=True,
            )
        if (
            out.overturned.shape != shape
            or out.overturned.dtype != bool
            or out.theta_max_ratio.shape != shape
        ):
            raise ValueError("map of the wrong shape")
        return out

    return decode


def exact_map(
    record,
    h_over_b,
    inv_p_s,
    r=None,
    solver: str = "exact",
    cache: bool = True,
    vertical=None,
    **options,
) -> ExactMap:
    """The solver's verdicts over the grid (with the vertical acceleration where one is given,
    see ``simulate``).

    A block whose uplift acceleration exceeds the record's PGA never leaves rest: the solver
    finds no uplift and does not integrate it (counted in ``no_uplift``). Results are cached
    by content.
    Returns overturned and theta_max_ratio (rows h/b, columns 1/p) and the counts, including
    the integrations that ended early at overturning or at a final rest.
    """
    blocks = grid_blocks(h_over_b, inv_p_s, r)
    shape = (len(h_over_b), len(inv_p_s))
    key = _map_key(record, blocks, solver, options, vertical)
    return caches.cached(
        "maps",
        key,
        "npz",
        lambda: _exact_map(record, blocks, shape, solver, vertical, options),
        lambda out: caches.npz_bytes(**out.arrays()),
        _decode_map(shape),
        use=cache,
    )


def _exact_map(record, blocks, shape, solver, vertical, options) -> ExactMap:
    res = simulate(blocks, record, solver, vertical=vertical, **options)
    if not np.all(res.success):
        raise RockassessError(f"solver {solver!r} failed on the map: {res.message}")
    overturned = np.asarray(res.overturned, bool)
    theta = np.asarray(res.theta_max_ratio, float)
    lifted = np.isfinite(np.asarray(res.t_uplift, float))  # the solver knows which blocks never lift
    quiet = int(np.sum(np.isfinite(res.get("t_quiet", np.full(len(blocks), np.nan))) & lifted))
    friction = np.asarray(res.get("friction_ratio", np.full(len(blocks), np.nan)), float)
    return ExactMap(
        overturned=overturned.reshape(shape),
        theta_max_ratio=theta.reshape(shape),
        friction_ratio=friction.reshape(shape),
        integrated=int(lifted.sum()),
        no_uplift=int(len(blocks) - lifted.sum()),
        stopped_at_overturn=int(overturned.sum()),
        stopped_at_rest=quiet,
    )


@dataclass
class SurrogateMap:
    """A surrogate's answer over a grid (rows h/b, columns 1/p): P(overturn), whether each cell
    lies in its training ranges, its name; for a record surrogate, why the record lies outside
    its domain and its validated error; ``settled``: the cells an exact refinement settled (their
    probability is then the exact 1 or 0), None where none was made. Read by attribute, or by
    key as the dict it once was."""

    probability: np.ndarray
    in_domain: np.ndarray
    surrogate: str
    record_outside: list | None = None
    validated_error: float | None = None
    settled: np.ndarray | None = None

    def __getitem__(self, key: str):
        return getattr(self, key)


def surrogate_map(pulse, h_over_b, inv_p_s, r=None, surrogate: str = "rocknet") -> SurrogateMap:
    """Surrogate probability of overturning over the grid under an idealised pulse."""
    blocks = grid_blocks(h_over_b, inv_p_s, r)
    res = predict(blocks, pulse, surrogate)
    shape = (len(h_over_b), len(inv_p_s))
    return SurrogateMap(
        np.asarray(res.probability).reshape(shape), np.asarray(res.in_domain).reshape(shape), res.surrogate
    )


def record_surrogate_map(record, h_over_b, inv_p_s, r=None, surrogate: str = "recordnet") -> SurrogateMap:
    """Record-surrogate probability of overturning over the grid, from the record itself."""
    from ..surrogate.contract import get_surrogate, predict_record

    blocks = grid_blocks(h_over_b, inv_p_s, r)
    res = predict_record(blocks, record, surrogate)
    shape = (len(h_over_b), len(inv_p_s))
    card = get_surrogate(surrogate, "record").card()
    return SurrogateMap(
        probability=np.asarray(res.probability).reshape(shape),
        in_domain=np.asarray(res.in_domain).reshape(shape),
        surrogate=res.surrogate,
        record_outside=list(res.record_outside),
        validated_error=(card.get("metrics") or {}).get("shared_records_median_cell_error"),
    )


def boundary_curve(h_over_b, inv_p_s, overturned) -> list:
    """For each 1/p, the least slenderness h/b that overturns (None where none does).

    Above it lie the overturned blocks, save the 'safe islands' the paper describes;
    the islands are the cells that disagree with the curve (``islands``).
    """
    curve = []
    for j in range(len(inv_p_s)):
        col = np.asarray(overturned)[:, j]
        curve.append(float(h_over_b[int(np.argmax(col))]) if col.any() else None)
    return curve


def islands(h_over_b, curve, overturned) -> int:
    """Cells above the boundary that survive: the paper's safe islands."""
    count = 0
    for j, edge in enumerate(curve):
        if edge is not None:
            count += int(np.sum(~np.asarray(overturned)[np.asarray(h_over_b) >= edge, j]))
    return count


def map_payload(h_over_b, inv_p_s, exact: ExactMap | None, surrogate: SurrogateMap | None) -> RiskMap:
    """The report's map (a ``model.report.RiskMap`` of plain lists; rows follow h_over_b,
    columns inv_p_s) from the exact verdicts and the surrogate's answer, either may be None."""
    out = RiskMap(
        h_over_b=[float(x) for x in h_over_b],
        inv_p_s=[float(x) for x in inv_p_s],
        exact_overturned=None,
        surrogate_probability=None,
        agreement=None,
    )
    if exact is not None:
        overturned = np.asarray(exact.overturned)
        out.exact_theta_max_ratio = np.round(exact.theta_max_ratio, 4).tolist()
        out.exact_overturned = overturned.tolist()
        out.boundary_h_over_b = boundary_curve(h_over_b, inv_p_s, overturned)
        out.safe_islands = islands(h_over_b, out.boundary_h_over_b, overturned)
        out.overturned_fraction = float(np.mean(overturned))
    if surrogate is not None:
        prob, inside = np.asarray(surrogate.probability), np.asarray(surrogate.in_domain, bool)
        out.surrogate_probability = np.round(prob, 6).tolist()
        out.surrogate_in_domain = inside.tolist()
        out.surrogate_in_domain_fraction = float(np.mean(inside))
        out.surrogate_boundary_h_over_b = boundary_curve(  # from the cells the model may answer
            h_over_b, inv_p_s, (prob > 0.5) & inside
        )
        out.surrogate = surrogate.surrogate
        if (
            surrogate.record_outside is not None
        ):  # a record surrogate: what it was validated to, where it is out
            out.surrogate_record_outside = list(surrogate.record_outside)
            out.surrogate_validated_error = surrogate.validated_error
    if exact is not None and surrogate is not None:
        same = (np.asarray(surrogate.probability) > 0.5) == np.asarray(exact.overturned)
        out.agreement = float(np.mean(same))  # over every cell, the model's ranges or not
        inside = np.asarray(surrogate.in_domain, bool)
        out.agreement_in_domain = float(np.mean(same[inside])) if inside.any() else None
    return out


__all__ = [
    "ExactMap",
    "SurrogateMap",
    "MAX_BLOCK_SAMPLES",
    "check_map_work",
    "DEFAULT_H_OVER_B",
    "DEFAULT_INV_P_S",
    "DEFAULT_SIZE",
    "boundary_curve",
    "exact_map",
    "grid_axes",
    "grid_blocks",
    "islands",
    "map_payload",
    "record_surrogate_map",
    "surrogate_map",
]
