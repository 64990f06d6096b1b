"""What evaluate is asked for: the Request (checked before any work), the work done and skipped
(``Counts``), the Assessment (the report data and its artefacts), and which components of the
given records are assessed."""

from __future__ import annotations

import dataclasses
import functools
from dataclasses import dataclass, field

import numpy as np

from ..dynamics import maps
from ..dynamics.simulate import get_solver
from ..errors import RockassessError
from ..io.records import Motion
from ..model.block import Block, Blocks
from ..surrogate.contract import get_surrogate
from .outputs import DEFAULT_OUTPUTS, needs, plan


@dataclass
class Counts:
    """Work done and skipped, added up over stages (``report["skipped"]``)."""

    no_uplift_blocks: int = 0
    integrated_blocks: int = 0
    stopped_at_overturn: int = 0
    stopped_at_rest: int = 0
    cached_fits: int = 0
    cached_maps: int = 0

    def __add__(self, other: Counts) -> Counts:
        return Counts(
            *(a + b for a, b in zip(dataclasses.astuple(self), dataclasses.astuple(other), strict=True))
        )


@dataclass(frozen=True, kw_only=True)
class Request:
    """What was asked: the outputs to compute and how."""

    wanted: tuple[str, ...]
    scene: object = None
    solver: str = "exact"
    surrogate: str = "rocknet"
    r: float | None = None
    h_over_b: np.ndarray = field(default_factory=lambda: maps.grid_axes()[0])
    inv_p_s: np.ndarray = field(default_factory=lambda: maps.grid_axes()[1])
    solver_options: dict = field(default_factory=dict)
    orientations: int = 0
    friction: float | None = None
    with_vertical: bool = False
    """Carry each component's vertical (``vertical``) in the exact map and scene verdicts."""
    vertical: object = None
    """The vertical Record of the component being assessed (set per component)."""
    record_surrogate: str = "recordnet"
    """The record surrogate that answers --fast (the record-map)."""
    refine_cells: int | None = None
    """Cells of a record-surrogate map settled by exact simulation (``refine``): None for the
    default share of the map, 0 for none."""
    fast: bool = False
    """--fast: no exact map is computed (the kinematic pulse stands where a pulse is needed)."""

    @functools.cached_property
    def grid(self) -> Blocks:
        """The map's blocks, row-major (rows h/b, columns 1/p), at the request's r: built once."""
        return maps.grid_blocks(self.h_over_b, self.inv_p_s, self.r)

    def simulate_options(self) -> dict:
        """Keyword arguments of ``simulate`` for the exact answers: the solver's options and
        the vertical acceleration where one is carried."""
        return {**self.solver_options, **({"vertical": self.vertical} if self.vertical is not None else {})}


class Assessment(dict):
    """What ``evaluate`` returns: the report data (plain JSON-ready values) plus ``artefacts``: per
    component the record, pulse, fit, maps and figure traces (Python objects, never written as
    data). The one class named Report is the typed report.json (``model.report``)."""

    artefacts: list

    def __init__(self, data: dict, artefacts: list):
        super().__init__(data)
        self.artefacts = artefacts


# -- stages ---------------------------------------------------------------------------------


def components_to_assess(items, with_vertical: bool = False) -> list:
    """The components a request assesses: Records as given, a Motion's horizontals (its
    vertical is named as left out, unless ``with_vertical`` carries it)."""
    from ..io.reading import name_left_out, only_verticals
    from ..io.records import shown_name

    out, verticals = [], []
    for item in items:
        out.extend(item.horizontals if isinstance(item, Motion) else [item])
        if isinstance(item, Motion) and item.vertical is not None:
            verticals.append(item.vertical)
    if not out and verticals:
        raise only_verticals(shown_name(verticals[0].source), verticals)
    for v in [] if with_vertical else verticals:
        name_left_out(v)
    return out


def vertical_for(items, records) -> list:
    """Each component's vertical Record (from its Motion), for ``--vertical``; an error names
    a component that has none."""
    from ..io.records import shown_name, upward

    of = {
        id(h): upward(m.vertical)
        for m in items
        if isinstance(m, Motion) and m.vertical is not None
        for h in m.horizontals
    }
    out = [of.get(id(rec)) for rec in records]
    missing = [rec for rec, v in zip(records, out, strict=True) if v is None]
    if missing:
        raise RockassessError(
            f"{shown_name(missing[0].source)}: --vertical needs the station's vertical component, and "
            f"{missing[0].name} has none (read the vertical file with the horizontals)"
        )
    return out


#: The most azimuths an orientation scan may take (one exact map each).
MAX_ORIENTATIONS = 36


def check_orientations(n: int, motions) -> int:
    """0 (off), or N azimuths for one station's pair of horizontals."""
    n = int(n or 0)
    if n == 0:
        return 0
    if not 2 <= n <= MAX_ORIENTATIONS:
        raise RockassessError(
            f"--orientations takes 2 to {MAX_ORIENTATIONS} azimuths (one exact map each), got {n}"
        )
    pairs = [m for m in motions if len(m.horizontals) == 2]
    if len(motions) != 1 or not pairs:
        raise RockassessError(
            "--orientations needs one station's two horizontal components (one file "
            "with both, or two files of one station)"
        )
    return n


def make_request(
    *,
    scene=None,
    outputs=None,
    fast: bool = False,
    solver: str = "exact",
    surrogate: str = "rocknet",
    r: float | None = None,
    h_over_b=None,
    inv_p_s=None,
    solver_options: dict | None = None,
    record_surrogate: str = "recordnet",
    refine_cells: int | None = None,
    orientations: int = 0,
    motions=(),
    friction: float | None = None,
    with_vertical: bool = False,
) -> Request:
    """The one validated Request, built and checked in one place before any work: outputs,
    plugins, grid, refinement, orientations (``motions``: the Motions given, for a pair),
    friction; one r applied to the scene (on a copy)."""
    wanted = plan(outputs or (scene.outputs if scene else DEFAULT_OUTPUTS), fast)
    if scene is None and needs(wanted, "needs_scene"):
        raise RockassessError("outputs blocks, margin and surrogate need a scene (--scene FILE)")
    get_solver(solver)
    if needs(wanted, "needs_surrogate"):
        get_surrogate(surrogate, "pulse")
    if needs(wanted, "needs_record_surrogate"):
        get_surrogate(record_surrogate, "record")
    hb, ip = maps.grid_axes(h_over_b, inv_p_s)
    if scene is not None and r is not None:  # one r for every block (--r), on a copy of the scene
        scene = dataclasses.replace(
            scene,
            blocks=[dataclasses.replace(s, block=Block(b=s.block.b, h=s.block.h, r=r)) for s in scene.blocks],
        )
    if refine_cells is not None and refine_cells < 0:
        raise RockassessError(f"--refine must be 0 or more cells, got {refine_cells}")
    if friction is not None and not (np.isfinite(friction) and friction > 0):
        raise RockassessError(f"--friction must be a positive coefficient, got {friction!r}")
    return Request(
        wanted=wanted,
        scene=scene,
        solver=solver,
        surrogate=surrogate,
        r=r,
        h_over_b=hb,
        inv_p_s=ip,
        solver_options=dict(solver_options or {}),
        orientations=check_orientations(orientations, list(motions)),
        friction=friction,
        with_vertical=bool(with_vertical),
        record_surrogate=record_surrogate,
        refine_cells=refine_cells,
        fast=bool(fast),
    )


__all__ = [
    "MAX_ORIENTATIONS",
    "Assessment",
    "Counts",
    "Request",
    "check_orientations",
    "components_to_assess",
    "make_request",
    "vertical_for",
]
