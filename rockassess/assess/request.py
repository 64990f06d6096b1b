"""What evaluate is asked for: the Request (checked before any work), the work done and skipped
(``Counts``), the Assessment (the report data and its artefacts), and which components of the
given records are assessed."""

from __future__ import annotations

import dataclasses
import functools
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from ..building import Building, FloorMotion
from ..dynamics import maps
from ..dynamics.maps import ExactMap, SurrogateMap
from ..dynamics.margins import BORDERLINE_TOLERANCE, FINE_SCAN_BLOCKS, PLANS
from ..dynamics.simulate import get_solver
from ..errors import RockassessError
from ..io.records import Motion, Record
from ..model.block import Block, Blocks
from ..model.codec import encode
from ..model.report import Component, Report
from ..surrogate.contract import get_surrogate
from .gates import Condition, check_gate, evaluate_condition
from .outputs import DEFAULT_OUTPUTS, needs, plan
from .scenes import Scene


@dataclass
class Counts:
    """Work done and skipped, added up over stages (the report's ``skipped``)."""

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
    scene: Scene | None = None
    solver: str = "exact"
    surrogate: str = "rocknet"
    r: float | None = None
    h_over_b: np.ndarray = field(default_factory=lambda: maps.grid_axes()[0])
    inv_p_s: np.ndarray = field(default_factory=lambda: maps.grid_axes()[1])
    solver_options: dict = field(default_factory=dict)
    orientations: int = 0
    friction: float | None = None
    with_vertical: bool = False
    """Carry each component's vertical (``ComponentInput.vertical``) in the exact map and scene verdicts."""
    record_surrogate: str = "recordnet"
    """The record surrogate that answers --fast (the record-map)."""
    refine_cells: int | None = None
    """Cells of a record-surrogate map settled by exact simulation (``refine``): None for the
    default share of the map, 0 for none."""
    fast: bool = False
    """--fast: no exact map is computed (the kinematic pulse stands where a pulse is needed)."""
    condition: Condition | None = None
    """The parsed --fail-on (``gates.Condition``), judged on the report and recorded in it; None: none."""
    stamp: bool = True
    """Record the creation time (off for results that must compare equal across runs)."""
    borderline: float = BORDERLINE_TOLERANCE
    """A scene block's verdict that flips within this share of the record's amplitude is borderline."""
    histories: bool = False
    """--histories: each scene block's response history (``dynamics.histories``), for the files."""
    samples: int | None = None
    """--samples: draws per uncertain scene block (None: rounds until the interval decides)."""
    building: Building | None = None
    """The building the blocks (or the map's block) stand in: --building, else the scene's."""
    floor: int | None = None
    """--floor: the floor of ``building`` for the map and for scene blocks that name none."""
    height_ratio: float | None = None
    """--height-ratio: or its height ratio z/H."""
    margin_scan: Literal["fine", "adaptive"] = "fine"
    """--margin-scan: the margin scan's plan, "fine" or "adaptive" (``dynamics.margins``); "auto"
    settles on fine up to FINE_SCAN_BLOCKS distinct scene blocks, adaptive beyond."""

    @property
    def scene_blocks(self) -> list:
        """The scene's blocks (SceneBlock each); none without a scene."""
        return self.scene.blocks if self.scene is not None else []

    @functools.cached_property
    def grid(self) -> Blocks:
        """The map's blocks, row-major (rows h/b, columns 1/p), at the request's r: built once."""
        return maps.grid_blocks(self.h_over_b, self.inv_p_s, self.r)


@dataclass(frozen=True)
class ComponentInput:
    """One component to assess: its record and, with --vertical, its station's vertical (a Record,
    positive upwards): what changes from one component to the next, passed to each stage."""

    record: Record
    vertical: Record | None = None

    @property
    def name(self) -> str:
        return self.record.name

    def simulate_options(self, req: Request) -> dict:
        """Keyword arguments of ``simulate`` for the exact answers: the solver's options and
        the vertical acceleration where one is carried."""
        return {**req.solver_options, **({"vertical": self.vertical} if self.vertical is not None else {})}


@dataclass
class Artefacts:
    """What a component's figures draw, beside its report entry: Python objects, never written as
    data (the record, the equivalent pulse, the fit, the exact and surrogate maps' arrays, the fit
    figure's traces)."""

    record: Record
    pulse: object = None
    fit: object = None
    exact: ExactMap | None = None
    surrogate: SurrogateMap | None = None
    fit_traces: object = None
    histories: list = field(default_factory=list)
    """With --histories: (scene block name, ``History``) per scene block."""
    floor: FloorMotion | None = None
    """With a building: the floor's motion and the ground's, for the floor figure."""


@dataclass
class ComponentResult:
    """One component assessed: its report entry, its artefacts and the work done."""

    entry: Component
    artefacts: Artefacts
    counts: Counts


class Assessment(dict):
    """What ``evaluate`` returns: the typed report (``report``, a ``model.report.Report``) and
    ``artefacts`` (one ``Artefacts`` per component). Read as a dict it is report.json's data as
    evaluate returned it, encoded once and read-only (the writers read the typed report)."""

    report: Report
    artefacts: list[Artefacts]

    def __init__(self, report: Report, artefacts: list[Artefacts]):
        super().__init__(encode(report))
        self.report = report
        self.artefacts = artefacts

    def _read_only(self, *args, **kwargs):
        raise TypeError("an Assessment's data is read-only: change its typed .report, which the writers read")

    __setitem__ = __delitem__ = update = pop = popitem = clear = setdefault = _read_only  # type: ignore[assignment]


# -- stages ---------------------------------------------------------------------------------


def components_to_assess(items, with_vertical: bool = False) -> list:
    """The components a request assesses: Records as given, a Motion's horizontals (its
    vertical is named as left out, unless ``with_vertical`` carries it)."""
    from ..io.reading import name_left_out, only_verticals
    from ..io.records import shown_name

    out: list[Record] = []
    verticals: list[Record] = []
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
    vertical: bool = False,
    fail_on: str | None = None,
    stamp: bool = True,
    borderline: float | None = None,
    histories: bool = False,
    samples: int | None = None,
    margin_scan: str = "auto",
    building: Building | None = None,
    floor: int | None = None,
    height_ratio: float | None = None,
) -> Request:
    """The one validated Request, built and checked in one place before any work: outputs,
    plugins, grid, refinement, orientations (``motions``: the Motions given, for a pair),
    friction, the --fail-on condition (one this run can judge); one r applied to the scene (on
    a copy). ``vertical`` carries each station's vertical in the exact answers."""
    condition = evaluate_condition(fail_on, scene is not None)
    wanted = plan(outputs or (scene.outputs if scene else DEFAULT_OUTPUTS), fast)
    if histories and (scene is None or "blocks" not in wanted):
        raise RockassessError(
            "--histories draws the scene blocks' responses: give --scene FILE (with blocks)"
        )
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
            blocks=[
                dataclasses.replace(
                    s,
                    block=Block(b=s.block.b, h=s.block.h, r=r),
                    spreads={k: v for k, v in s.spreads.items() if k != "r"},  # --r settles r
                )
                for s in scene.blocks
            ],
        )
    if refine_cells is not None and refine_cells < 0:
        raise RockassessError(f"--refine must be 0 or more cells, got {refine_cells}")
    if borderline is not None and not (np.isfinite(borderline) and 0 < borderline < 1):
        raise RockassessError(f"--borderline must be a share of the amplitude in (0, 1), got {borderline!r}")
    if margin_scan not in ("auto", *PLANS):
        raise RockassessError(f"--margin-scan must be auto, {' or '.join(PLANS)}, got {margin_scan!r}")
    if margin_scan == "auto":
        distinct = {(s.block.theta_c, s.block.p, s.block.r) for s in scene.blocks} if scene else set()
        margin_scan = "fine" if len(distinct) <= FINE_SCAN_BLOCKS else "adaptive"
    scan_plan: Literal["fine", "adaptive"] = "adaptive" if margin_scan == "adaptive" else "fine"
    if samples is not None and not 1 <= samples <= 100_000:
        raise RockassessError(f"--samples must be 1 to 100,000 draws per block, got {samples}")
    if friction is not None and not (np.isfinite(friction) and friction > 0):
        raise RockassessError(f"--friction must be a positive coefficient, got {friction!r}")
    checked_orientations = check_orientations(orientations, list(motions))
    building = building if building is not None else (scene.building if scene is not None else None)
    if building is None and (floor is not None or height_ratio is not None):
        raise RockassessError("--floor and --height-ratio stand the blocks in a building: give --building")
    if building is not None:
        if floor is not None or height_ratio is not None:
            building.height_ratio(floor, height_ratio)  # checked: one of them, in the building
        elif scene is None or all(s.floor is None and s.height_ratio is None for s in scene.blocks):
            raise RockassessError(
                "a building needs the floor its blocks stand on: --floor K (0 ground .. roof), "
                "--height-ratio Z, or floor = K in the scene's blocks"
            )
        if checked_orientations:
            raise RockassessError("--orientations scans the ground's horizontals: not with a building")
    check_gate(condition, wanted)
    return Request(
        wanted=wanted,
        scene=scene,
        solver=solver,
        surrogate=surrogate,
        r=r,
        h_over_b=hb,
        inv_p_s=ip,
        solver_options=dict(solver_options or {}),
        orientations=checked_orientations,
        friction=friction,
        with_vertical=bool(vertical),
        record_surrogate=record_surrogate,
        refine_cells=refine_cells,
        fast=bool(fast),
        condition=condition,
        stamp=bool(stamp),
        borderline=BORDERLINE_TOLERANCE if borderline is None else float(borderline),
        histories=bool(histories),
        samples=samples,
        margin_scan=scan_plan,
        building=building,
        floor=floor,
        height_ratio=height_ratio,
    )


__all__ = [
    "MAX_ORIENTATIONS",
    "Artefacts",
    "Assessment",
    "ComponentInput",
    "ComponentResult",
    "Counts",
    "Request",
    "check_orientations",
    "components_to_assess",
    "make_request",
    "vertical_for",
]
