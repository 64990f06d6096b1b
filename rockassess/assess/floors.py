"""A building's assessment: each ground component becomes one component per floor its blocks stand
on (the floor's absolute acceleration, rockassess.building), each assessed with the scene's blocks
on that floor; the report names the floor and flags blocks whose verdict differs from the
ground's."""

from __future__ import annotations

import dataclasses

import numpy as np

from ..building import FloorMotion, floor_info, floor_motion
from ..dynamics.simulate import simulate
from ..model import report as model
from ..model.block import Blocks
from .request import ComponentInput, Request


def floor_groups(req: Request) -> list[tuple[int | None, float | None, list[int] | None]]:
    """(floor, height ratio, the scene blocks' indices) for each distinct place the blocks stand:
    a block's own floor or height ratio, else the request's --floor / --height-ratio, else the
    ground (floor 0). Without a scene, the request's floor alone (indices None)."""
    b = req.building
    assert b is not None
    default = (req.floor, req.height_ratio) if (req.floor, req.height_ratio) != (None, None) else (0, None)
    if req.scene is None:
        return [(*default, None)]
    places: dict[float, tuple[int | None, float | None, list[int]]] = {}
    for i, s in enumerate(req.scene.blocks):
        floor, z = (s.floor, s.height_ratio) if (s.floor, s.height_ratio) != (None, None) else default
        key = round(b.height_ratio(floor, z), 12)
        places.setdefault(key, (floor, z, []))[2].append(i)
    return [places[k] for k in sorted(places)]


def floor_components(
    comps: list[ComponentInput], req: Request
) -> list[tuple[ComponentInput, Request, FloorMotion]]:
    """Each ground component on each floor its blocks stand on: the floor's component (its
    record the floor motion, its vertical the ground's), the request with that floor's blocks."""
    out = []
    assert req.building is not None
    for comp in comps:
        for floor, z, idx in floor_groups(req):
            fm = floor_motion(comp.record, req.building, floor, z)
            sub = req
            if req.scene is not None and idx is not None:
                blocks = [req.scene.blocks[i] for i in idx]
                sub = dataclasses.replace(req, scene=dataclasses.replace(req.scene, blocks=blocks))
            out.append((ComponentInput(fm.record, comp.vertical), sub, fm))
    return out


def mark_floor(entry: model.Component, comp: ComponentInput, fm: FloorMotion, req: Request) -> None:
    """The component's floor record, and each scene block's verdict on the ground beside its own:
    ``ground_overturned`` and ``differs_from_ground`` (above the ground only)."""
    entry.floor = floor_info(fm)
    if not entry.blocks or fm.height_ratio == 0.0:
        return
    blocks = Blocks.of([s.block for s in req.scene_blocks])
    on_ground = ComponentInput(fm.ground, comp.vertical)
    ground = simulate(blocks, fm.ground, req.solver, **on_ground.simulate_options(req))
    for row, over in zip(entry.blocks, np.asarray(ground.overturned, bool), strict=True):
        row.ground_overturned = bool(over)
        if isinstance(row.overturned, bool):
            row.differs_from_ground = row.overturned != bool(over)


__all__ = ["floor_components", "floor_groups", "mark_floor"]
