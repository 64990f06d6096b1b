"""Scenes: the real objects a user cares about, in a TOML file.

    outputs = ["blocks", "margin"]          # what to compute (see OUTPUTS)
    records = ["site/record.mseed"]         # optional; paths relative to the scene file
    r = 0.8                                 # optional: one restitution for every block

    [[block]]
    name = "transformer T1"
    b = 0.32                                # half-width (m) and half-height (m) ...
    h = 1.29
    [[block]]
    name = "cabinet"
    width = 0.6                             # ... or the full width and height (m) ...
    height = 1.8
    [[block]]
    name = "tomb"
    alpha_c = 0.16                          # ... or alpha_c = b/h (uplift at alpha_c g) and p (rad/s)
    p = 3.38
    r = 0.85                                # optional per block

A scene may stand its blocks in a building: a ``[building]`` table (``model = "shear"`` or
``"flexural-shear"``, ``storeys``, ``period_s``, ``damping``, ``alpha0``, ``modes``; see
rockassess.building.Building) and each block's ``floor = K`` (0 ground .. storeys roof) or
``height_ratio`` (z/H); a block without either stands on the ground.

Lengths are metres unless the scene says otherwise: ``units = "mm"`` (or "cm") at its top, or
a key's suffix (``width_mm = 200``). Without a stated unit, a block outside 5 mm to 30 m is
refused as the probable millimetres it is. Each mistake is reported with the file, the block and
the field.
"""

from __future__ import annotations

import math
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from ..building import Building
from ..errors import RockassessError
from ..files import nesting_refused, read_text
from ..model.block import Block
from .outputs import DEFAULT_SCENE_OUTPUTS, OUTPUTS  # what a scene may ask for, defined once
from .uncertainty import BOUNDS, Spread, parse_spread

MAX_BLOCKS = 100_000  # the most blocks a scene may hold
#: The length units a scene may state (``units = "mm"`` at its top, or a key's suffix such as
#: ``width_mm``): how many of them make a metre (a division, so 200 mm is exactly 0.2 m).
LENGTH_UNITS = {"m": 1, "cm": 100, "mm": 1000}
_LENGTH_KEYS = ("b", "h", "width", "height")
#: A free-standing object's plausible full width and height (m) when no unit is stated: outside,
#: the sizes are refused as the probable millimetres or centimetres they are.
PLAUSIBLE_SIZE_M = (0.005, 30.0)
_BLOCK_KEYS = {
    "name",
    "floor",
    "height_ratio",
    "b",
    "h",
    "width",
    "height",
    "alpha_c",
    "p",
    "r",
    "azimuth_deg",
    "friction",
    "taxonomy",
    *(f"{k}_{u}" for k in _LENGTH_KEYS for u in LENGTH_UNITS),
}
#: The three ways to give a block's geometry: half-dimensions (the paper's), full dimensions (m),
#: or the paper's alpha_c = b/h (uplift at alpha_c g) and p (rad/s).
_FORMS = {
    "b and h (half-width, half-height, m)": ("b", "h"),
    "width and height (full, m)": ("width", "height"),
    "alpha_c = b/h (uplift at alpha_c g) and p (rad/s)": ("alpha_c", "p"),
}


@dataclass
class SceneBlock:
    """One named object of a scene; ``azimuth_deg`` is its rocking direction where known
    (degrees clockwise from north), for an orientation scan; ``taxonomy`` the id its fragility
    function carries in an OpenQuake model and exposure (default: from the name)."""

    name: str
    block: Block
    azimuth_deg: float | None = None
    friction: float | None = None
    taxonomy: str | None = None
    spreads: dict[str, Spread] = field(default_factory=dict)
    """Parameters known only within a range or as a distribution (``uncertainty``), in metres;
    ``block`` (and ``friction``) hold their central values."""
    floor: int | None = None
    """The floor it stands on (0 ground .. the building's storeys), in the scene's building."""
    height_ratio: float | None = None
    """Or its height ratio z/H in the building (0 ground, 1 roof)."""


@dataclass
class Scene:
    """Blocks, optional records and the wanted outputs of one scene file."""

    path: str
    blocks: list[SceneBlock]
    outputs: tuple[str, ...] = DEFAULT_SCENE_OUTPUTS
    records: list[str] = field(default_factory=list)
    building: Building | None = None
    """The building its blocks stand in ([building]), where one is given."""


def _number(path, where: str, key: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise RockassessError(f"{path}: {where}: {key} must be a number, got {value!r}")
    return float(value)


def load_scene(path) -> Scene:
    """Parse and validate a scene file; raise RockassessError naming the file and the field."""
    path = Path(path)
    data = _read_toml(path)
    _check_top_level(path, data)
    outputs = _outputs(path, data)
    records = _records(path, data)
    scene_r = None if data.get("r") is None else _number(path, "r", "r", data["r"])
    blocks = _blocks(path, data, scene_r, data.get("units"))
    building = None
    if "building" in data:
        if not isinstance(data["building"], dict):
            raise RockassessError(f"{path}: building must be a [building] table")
        building = Building.of(data["building"], where=f"{path}: [building]")
        for b in blocks:
            if b.floor is not None or b.height_ratio is not None:
                try:
                    building.height_ratio(b.floor, b.height_ratio)
                except RockassessError as exc:
                    raise RockassessError(f"{path}: block {b.name!r}: {exc}") from None
    elif any(b.floor is not None or b.height_ratio is not None for b in blocks):
        raise RockassessError(f"{path}: blocks name a floor but the scene has no [building] table")
    return Scene(path=str(path), blocks=blocks, outputs=outputs, records=records, building=building)


def _read_toml(path: Path) -> dict:
    text = read_text(path, "scene")  # regular files only, within the scene's size bound
    try:
        with nesting_refused(path, "scene"):
            return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise RockassessError(f"{path}: not valid TOML ({exc})") from None


def _check_top_level(path: Path, data: dict) -> None:
    unknown = set(data) - {"block", "outputs", "records", "r", "units", "building"}
    if unknown:
        raise RockassessError(
            f"{path}: unknown top-level key(s) {', '.join(sorted(unknown))}; "
            "a scene has [[block]] tables and optional outputs, records, r, units, [building]"
        )
    if "units" in data and data["units"] not in LENGTH_UNITS:
        raise RockassessError(
            f"{path}: units must be one of {', '.join(LENGTH_UNITS)} (the lengths' unit), "
            f"got {data['units']!r}"
        )


def _outputs(path: Path, data: dict) -> tuple[str, ...]:
    outputs = data.get("outputs", list(DEFAULT_SCENE_OUTPUTS))
    if not isinstance(outputs, list) or not all(isinstance(o, str) for o in outputs):
        raise RockassessError(f"{path}: outputs must be a list of names from {', '.join(OUTPUTS)}")
    bad = [o for o in outputs if o not in OUTPUTS]
    if bad:
        raise RockassessError(f"{path}: unknown output(s) {', '.join(bad)}; choose from {', '.join(OUTPUTS)}")
    return tuple(dict.fromkeys(outputs))


def _records(path: Path, data: dict) -> list[str]:
    records = data.get("records", [])
    if not isinstance(records, list) or not all(isinstance(x, str) for x in records):
        raise RockassessError(f"{path}: records must be a list of file paths")
    return [str(path.parent / x) if not Path(x).is_absolute() else x for x in records]


def _blocks(path: Path, data: dict, scene_r, units: str | None) -> list[SceneBlock]:
    raw_blocks = data.get("block", [])
    if not isinstance(raw_blocks, list) or not raw_blocks:
        raise RockassessError(f"{path}: a scene needs at least one [[block]] table")
    if len(raw_blocks) > MAX_BLOCKS:
        raise RockassessError(
            f"{path}: {len(raw_blocks):,} blocks exceed the limit of {MAX_BLOCKS:,} per scene"
        )
    blocks, names = [], set()
    for i, entry in enumerate(raw_blocks, start=1):
        block = _block(path, i, entry, scene_r, units)
        if block.name in names:
            raise RockassessError(f"{path}: block {i} ({block.name!r}): the name is used twice")
        names.add(block.name)
        blocks.append(block)
    return blocks


def _in_metres(path: Path, where: str, entry: dict, units: str | None) -> tuple[dict, bool]:
    """The block's table with its lengths in metres (a suffixed key such as width_mm, or the
    scene's ``units``), and whether a unit was stated for them."""
    out = {
        k: v for k, v in entry.items() if not any(k == f"{n}_{u}" for n in _LENGTH_KEYS for u in LENGTH_UNITS)
    }
    stated = units is not None
    for name in _LENGTH_KEYS:
        forms = [(f"{name}_{u}", u) for u in LENGTH_UNITS if f"{name}_{u}" in entry]
        if forms and name in entry or len(forms) > 1:
            given = ", ".join([name] * (name in entry) + [k for k, _ in forms])
            raise RockassessError(f"{path}: {where}: {given} give the same length twice; keep one")
        if forms:
            key, unit = forms[0]
            out[name] = _number(path, where, key, entry[key]) / LENGTH_UNITS[unit]
            stated = True
        elif name in entry and units is not None:
            out[name] = _number(path, where, name, entry[name]) / LENGTH_UNITS[units]
    return out, stated


def _check_plausible(path: Path, where: str, block: Block) -> None:
    """Without a stated unit, a block whose full width or height lies outside PLAUSIBLE_SIZE_M is
    refused, saying what was probably meant: 200 and 1000 are a tombstone in millimetres, not a
    1 km one."""
    lo, hi = PLAUSIBLE_SIZE_M
    width, height = 2 * block.b, 2 * block.h
    if lo <= width <= hi and lo <= height <= hi:
        return
    guess = (
        "millimetres" if max(width, height) > hi * 10 else "centimetres" if max(width, height) > hi else None
    )
    meant = (
        f'; if these are {guess}, state units = "{"mm" if guess == "millimetres" else "cm"}" at the top '
        f"of the scene (or suffix the keys: width_{'mm' if guess == 'millimetres' else 'cm'} = ...)"
        if guess
        else '; state the unit (units = "mm" at the top of the scene, or width_mm = ...) if it is not metres'
    )
    raise RockassessError(
        f"{path}: {where}: {width:g} m wide x {height:g} m tall is not a free-standing object "
        f"({lo * 1000:g} mm to {hi:g} m) in metres, the unit taken when none is stated{meant}"
    )


def _block(path: Path, i: int, entry, scene_r, units: str | None = None) -> SceneBlock:
    """One [[block]] table: a name, b and h (half), width and height (full) in metres (or the
    scene's ``units``, or suffixed: width_mm), or alpha_c (g) and p (rad/s), optional r."""
    where = f"block {i}"
    if not isinstance(entry, dict):
        raise RockassessError(f"{path}: {where} must be a [[block]] table")
    name = entry.get("name", f"block {i}")
    if not isinstance(name, str) or not name.strip():
        raise RockassessError(f"{path}: {where}: name must be a non-empty string")
    where = f"block {i} ({name!r})"
    extra = set(entry) - _BLOCK_KEYS
    if extra:
        raise RockassessError(
            f"{path}: {where}: unknown key(s) {', '.join(sorted(extra))}; "
            "give b and h (half, m), width and height (full, m) or alpha_c = b/h "
            "and p (rad/s), and optional r"
        )
    entry, spreads = _spreads(path, where, entry, units)
    entry, stated = _in_metres(path, where, entry, units)
    r = entry.get("r", scene_r)
    r = None if r is None else _number(path, where, "r", r)
    given = [form for form, keys in _FORMS.items() if set(keys) & set(entry)]
    try:
        if len(given) != 1 or not set(_FORMS[given[0]]) <= set(entry):
            raise RockassessError("give either " + ", ".join(_FORMS) + ", not a mix")
        x, y = (_number(path, where, k, entry[k]) for k in _FORMS[given[0]])
        if given[0].startswith("alpha_c"):
            block = Block.from_alpha_p(alpha_c=x, p=y, r=r)
        elif given[0].startswith("width"):
            block = Block(b=x / 2, h=y / 2, r=r)
        else:
            block = Block(b=x, h=y, r=r)
        if not stated and not given[0].startswith("alpha_c"):
            _check_plausible(path, where, block)
    except RockassessError as exc:
        if str(exc).startswith(str(path)):
            raise
        raise RockassessError(f"{path}: {where}: {exc}") from None
    azimuth = entry.get("azimuth_deg")
    azimuth = None if azimuth is None else _number(path, where, "azimuth_deg", azimuth) % 360.0
    mu = entry.get("friction")
    mu = None if mu is None else _number(path, where, "friction", mu)
    if mu is not None and not mu > 0:
        raise RockassessError(f"{path}: {where}: friction must be a positive coefficient, got {mu!r}")
    taxonomy = entry.get("taxonomy")
    if taxonomy is not None and not (isinstance(taxonomy, str) and re.fullmatch(r"[!$-&(-~]+", taxonomy)):
        raise RockassessError(
            f"{path}: {where}: taxonomy must be printable ASCII without spaces, quotes "
            f"or '#' (OpenQuake's rule), got {taxonomy!r}"
        )
    floor = entry.get("floor")
    if floor is not None and (isinstance(floor, bool) or not isinstance(floor, int) or floor < 0):
        raise RockassessError(
            f"{path}: {where}: floor must be a whole number, 0 (ground) or above, got {floor!r}"
        )
    z = entry.get("height_ratio")
    z = None if z is None else _number(path, where, "height_ratio", z)
    if floor is not None and z is not None:
        raise RockassessError(f"{path}: {where}: give floor or height_ratio, not both")
    return SceneBlock(
        name=name,
        block=block,
        azimuth_deg=azimuth,
        friction=mu,
        taxonomy=taxonomy,
        spreads=spreads,
        floor=floor,
        height_ratio=z,
    )


def _spreads(path: Path, where: str, entry: dict, units: str | None) -> tuple[dict, dict]:
    """The block's table with each spread ({min, max} or {mean, sd}) replaced by its central
    value in the key's own unit, and the spreads by parameter, lengths in metres."""
    out, spreads = dict(entry), {}
    for key, value in entry.items():
        if not isinstance(value, dict):
            continue
        name, _, unit = key.partition("_")
        if name not in BOUNDS or (unit and unit not in LENGTH_UNITS):
            raise RockassessError(
                f"{path}: {where}: {key} must be a number (only {', '.join(BOUNDS)} may be a range "
                "{min, max} or a distribution {mean, sd})"
            )
        length = name in _LENGTH_KEYS
        scale = LENGTH_UNITS[unit] if unit else (LENGTH_UNITS[units] if units and length else 1)
        spread = parse_spread(path, where, key, name, value, scale)
        spreads[name] = spread
        out[key] = spread.central * scale
    return out, spreads


__all__ = [
    "DEFAULT_SCENE_OUTPUTS",
    "LENGTH_UNITS",
    "OUTPUTS",
    "PLAUSIBLE_SIZE_M",
    "Scene",
    "SceneBlock",
    "load_scene",
]
