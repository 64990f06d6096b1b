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

Each mistake is reported with the file, the block and the field.
"""

from __future__ import annotations

import math
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import RockassessError
from ..files import nesting_refused, read_text
from ..model.block import Block
from .outputs import DEFAULT_SCENE_OUTPUTS, OUTPUTS  # what a scene may ask for, defined once

MAX_BLOCKS = 100_000  # the most blocks a scene may hold
_BLOCK_KEYS = {
    "name",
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


@dataclass
class Scene:
    """Blocks, optional records and the wanted outputs of one scene file."""

    path: str
    blocks: list[SceneBlock]
    outputs: tuple[str, ...] = DEFAULT_SCENE_OUTPUTS
    records: list[str] = field(default_factory=list)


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
    blocks = _blocks(path, data, scene_r)
    return Scene(path=str(path), blocks=blocks, outputs=outputs, records=records)


def _read_toml(path: Path) -> dict:
    text = read_text(path, "scene")  # regular files only, within the scene's size bound
    try:
        with nesting_refused(path, "scene"):
            return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise RockassessError(f"{path}: not valid TOML ({exc})") from None


def _check_top_level(path: Path, data: dict) -> None:
    unknown = set(data) - {"block", "outputs", "records", "r"}
    if unknown:
        raise RockassessError(
            f"{path}: unknown top-level key(s) {', '.join(sorted(unknown))}; "
            "a scene has [[block]] tables and optional outputs, records, r"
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


def _blocks(path: Path, data: dict, scene_r) -> list[SceneBlock]:
    raw_blocks = data.get("block", [])
    if not isinstance(raw_blocks, list) or not raw_blocks:
        raise RockassessError(f"{path}: a scene needs at least one [[block]] table")
    if len(raw_blocks) > MAX_BLOCKS:
        raise RockassessError(
            f"{path}: {len(raw_blocks):,} blocks exceed the limit of {MAX_BLOCKS:,} per scene"
        )
    blocks, names = [], set()
    for i, entry in enumerate(raw_blocks, start=1):
        block = _block(path, i, entry, scene_r)
        if block.name in names:
            raise RockassessError(f"{path}: block {i} ({block.name!r}): the name is used twice")
        names.add(block.name)
        blocks.append(block)
    return blocks


def _block(path: Path, i: int, entry, scene_r) -> SceneBlock:
    """One [[block]] table: a name, b and h (half, m), width and height (full, m) or alpha_c (g)
    and p (rad/s), optional r."""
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
    return SceneBlock(name=name, block=block, azimuth_deg=azimuth, friction=mu, taxonomy=taxonomy)


__all__ = ["DEFAULT_SCENE_OUTPUTS", "OUTPUTS", "Scene", "SceneBlock", "load_scene"]
