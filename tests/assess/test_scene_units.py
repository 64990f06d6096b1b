"""Lengths in a scene carry their unit: a scene in millimetres without a stated unit is refused
naming the block and what was meant (it once became a 1 km tombstone that "survives"), and the
same scene with units = "mm" or suffixed keys gives exactly the metre verdicts."""

from pathlib import Path

import pytest

import rockassess as ra
from rockassess.assess import pipeline as assess
from rockassess.assess.scenes import load_scene
from rockassess.errors import RockassessError

REPO = Path(ra.__file__).resolve().parents[1]
BLOCKS = [("tomb", 200, 1000), ("cabinet", 600, 1800), ("vase", 120, 400)]


def _scene(tmp_path, name: str, head: str, key: str, scale: float) -> Path:
    lines = [head, 'outputs = ["blocks", "margin"]']
    for block, w, h in BLOCKS:
        lines += ["[[block]]", f'name = "{block}"', f"{key.format('width')} = {w * scale:g}"]
        lines += [f"{key.format('height')} = {h * scale:g}"]
    path = tmp_path / f"{name}.toml"
    path.write_text("\n".join(lines) + "\n")
    return path


def test_millimetres_without_a_unit_are_refused_naming_the_block(tmp_path):
    path = _scene(tmp_path, "mm", "", "{}", 1.0)
    with pytest.raises(RockassessError) as refused:
        load_scene(path)
    said = str(refused.value)
    assert said.startswith(str(path)) and "block 1 ('tomb')" in said
    assert "200 m wide x 1000 m tall" in said and 'units = "mm"' in said


@pytest.mark.filterwarnings("ignore::rockassess.io.records.DroppedComponentWarning")
def test_stated_millimetres_and_centimetres_give_exactly_the_metre_verdicts(tmp_path):
    metres = load_scene(_scene(tmp_path, "m", "", "{}", 0.001))
    stated = [
        load_scene(_scene(tmp_path, "mm", 'units = "mm"', "{}", 1.0)),
        load_scene(_scene(tmp_path, "cm", 'units = "cm"', "{}", 0.1)),
        load_scene(_scene(tmp_path, "suffix", "", "{}_mm", 1.0)),
    ]
    for scene in stated:
        assert [(s.block.b, s.block.h) for s in scene.blocks] == [
            (s.block.b, s.block.h) for s in metres.blocks
        ]
    rec = ra.read_record(REPO / "records" / "synthetic_ricker.mseed", component="E")[0]
    want = assess.evaluate([rec], scene=metres, stamp=False)["components"][0]["blocks"]
    got = assess.evaluate([rec], scene=stated[0], stamp=False)["components"][0]["blocks"]
    assert got == want


def test_a_length_given_twice_or_an_unknown_unit_is_refused(tmp_path):
    twice = tmp_path / "twice.toml"
    twice.write_text("[[block]]\nname = 'x'\nwidth = 0.2\nwidth_mm = 200\nheight = 1.0\n")
    with pytest.raises(RockassessError, match="width, width_mm give the same length twice"):
        load_scene(twice)
    unknown = tmp_path / "unknown.toml"
    unknown.write_text("units = 'inch'\n[[block]]\nname = 'x'\nwidth = 8\nheight = 40\n")
    with pytest.raises(RockassessError, match="units must be one of m, cm, mm"):
        load_scene(unknown)
