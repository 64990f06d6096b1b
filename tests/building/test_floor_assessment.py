"""Blocks in buildings: a block on the roof of a 5-storey, T1 = 0.6 s, 5 %-damped shear building is
judged under the roof's motion (its verdict is simulate's under the floor record that `rockassess
floor` writes) and differs from the same block on the ground where it should; scenes name their
building and floors; evaluate maps a whole grid on one floor; the reports say it."""

import json
from pathlib import Path

import jsonschema
import numpy as np
import pytest
from typer.testing import CliRunner

import rockassess as ra
from rockassess.assess import pipeline as assess
from rockassess.assess.scenes import load_scene
from rockassess.building import Building, floor_motion
from rockassess.cli import app
from rockassess.report.writers import schema

EXAMPLE = Path(__file__).resolve().parents[2] / "records" / "synthetic_ricker.mseed"
runner = CliRunner()
BUILDING = Building("shear", storeys=5, period_s=0.6, damping=0.05)


@pytest.fixture(scope="module")
def rec():
    return ra.read_record(EXAMPLE, component="E")[0]


def _roof_only_block(rec):
    """A block found by exact simulation that survives the ground and overturns on the roof."""
    roof = floor_motion(rec, BUILDING, floor=5).record
    for size in np.geomspace(0.4, 3.0, 25):
        block = ra.Block(b=0.2 * size, h=size)
        if not ra.simulate(block, rec).overturned and ra.simulate(block, roof).overturned:
            return block
    raise AssertionError("no block survives the ground and overturns on the roof")


def test_a_roof_block_is_judged_under_the_roof_motion_that_floor_writes(rec, tmp_path, monkeypatch):
    block = _roof_only_block(rec)
    monkeypatch.chdir(tmp_path)
    res = runner.invoke(
        app,
        ["floor", str(EXAMPLE), "--component", "E", "--storeys", "5", "--period", "0.6", "--floor", "5"]
        + ["--out", "roof.csv", "--json"],
    )
    assert res.exit_code == 0, res.stderr
    data = json.loads(res.stdout)
    jsonschema.validate(data, schema("floor"))
    info = data["components"][0]["floor"]
    assert info["amplification"] == pytest.approx(info["pfa_g"] / info["pga_g"])
    assert info["hf_asce7"] == pytest.approx(1 + 1 / 0.6 + 1 - (0.4 / 0.6) ** 2)
    said = runner.invoke(
        app, ["floor", str(EXAMPLE), "--component", "E", "--storeys", "5", "--period", "0.6", "--floor", "5"]
    )
    assert said.exit_code == 0 and "on floor 5 (z/H 1) of a 5-storey shear building" in said.stdout
    assert "ASCE 7-22 Hf 3.22" in " ".join(said.stdout.split())
    written = ra.read_record(tmp_path / "roof.csv")[0]
    direct = floor_motion(rec, BUILDING, floor=5).record
    assert written.dt == pytest.approx(rec.dt) and np.max(np.abs(written.acc_g - direct.acc_g)) < 1e-8
    on_written = bool(ra.simulate(block, written).overturned)
    lines = ["[building]", 'model = "shear"', "storeys = 5", "period_s = 0.6", "damping = 0.05"]
    for name, floor in (("roof", 5), ("ground", 0)):
        lines += ["[[block]]", f'name = "{name}"', f"b = {block.b!r}", f"h = {block.h!r}", f"floor = {floor}"]
    Path("s.toml").write_text("\n".join(lines) + "\n")
    report = assess.evaluate([rec], scene=load_scene("s.toml"), stamp=False).report
    by_floor = {c.floor.floor: c for c in report.components}
    assert sorted(by_floor) == [0, 5]
    roof = by_floor[5].blocks[0]
    assert roof.name == "roof" and roof.overturned is True and roof.overturned == on_written
    assert roof.ground_overturned is False and roof.differs_from_ground is True
    assert by_floor[0].blocks[0].overturned is False and by_floor[5].floor.governing_mode == 1
    assert by_floor[5].name.endswith("floor 5")


def test_evaluate_maps_a_grid_on_one_floor_and_says_so(rec, tmp_path):
    out = tmp_path / "o"
    res = runner.invoke(
        app,
        ["evaluate", str(EXAMPLE), "--component", "E", "--building", "shear,storeys=5,period=0.6"]
        + ["--floor", "5", "--grid-size", "6", "--no-plots", "--out", str(out)],
    )
    assert res.exit_code == 0, res.stderr
    data = json.loads((out / "report.json").read_text())
    c = data["components"][0]
    assert c["floor"]["floor"] == 5 and c["floor"]["building"]["storeys"] == 5
    assert c["record"]["npts"] > rec.npts  # the floor rings down after the record
    ground = runner.invoke(
        app,
        [
            "evaluate",
            str(EXAMPLE),
            "--component",
            "E",
            "--grid-size",
            "6",
            "--no-plots",
            "--out",
            str(tmp_path / "g"),
        ],
    )
    assert ground.exit_code == 0
    g = json.loads((tmp_path / "g" / "report.json").read_text())["components"][0]
    assert c["map"]["overturned_fraction"] > g["map"]["overturned_fraction"]
    assert "floor" not in g
    md = (out / "report.md").read_text()
    assert "On floor 5 (z/H 1) of a 5-storey shear building (T1 0.6 s, damping 0.05)" in md
    assert "ASCE 7-22 Hf 3.22" in md and "on floor 5 (z/H 1)" in res.stdout


def test_scenes_name_their_building_and_refuse_what_does_not_stand(tmp_path):
    def scene(text):
        path = tmp_path / "s.toml"
        path.write_text(text)
        return path

    ok = load_scene(
        scene(
            '[building]\nmodel = "flexural-shear"\nstoreys = 10\nperiod_s = 1.2\nalpha0 = 4\n'
            '[[block]]\nname = "vase"\nwidth = 0.3\nheight = 0.9\nheight_ratio = 0.8\n'
            '[[block]]\nname = "rack"\nwidth = 0.6\nheight = 2.0\nfloor = 3\n'
        )
    )
    assert ok.building == Building("flexural-shear", 10, 1.2, 0.05, 4.0)
    assert [(b.floor, b.height_ratio) for b in ok.blocks] == [(None, 0.8), (3, None)]
    block = '[[block]]\nname = "x"\nb = 0.1\nh = 0.5\n'
    bad = {
        '[building]\nmodel = "shear"\nstoreys = 3\nperiod_s = 0.4\n' + block + "floor = 4\n": (
            "floors are 0 \\(ground\\) to 3"
        ),
        block + "floor = 2\n": "no \\[building\\] table",
        '[building]\nmodel = "shear"\nstorys = 3\n' + block: "unknown key\\(s\\) storys",
        '[building]\nmodel = "tower"\nstoreys = 3\n' + block: "model must be one of",
    }
    for text, message in bad.items():
        with pytest.raises(ra.RockassessError, match=message):
            load_scene(scene(text))
    res = runner.invoke(
        app,
        ["evaluate", str(EXAMPLE), "--building", "shear,storeys=5,period=0.6", "--out", str(tmp_path / "x")],
    )
    assert res.exit_code == 2 and "needs the floor its blocks stand on" in res.stderr
    res = runner.invoke(app, ["evaluate", str(EXAMPLE), "--floor", "2", "--out", str(tmp_path / "x")])
    assert res.exit_code == 2 and "give --building" in res.stderr


def test_fragility_stands_scene_blocks_on_their_floors(tmp_path, shared_dir):
    from rockassess.fragility import analysis

    records = [
        r
        for name in ("RSN1158_KOCAELI_DZC180.AT2", "RSN6_IMPVALL_I-ELC180.AT2")
        for r in ra.read_record(shared_dir / "records" / name)
    ]
    path = tmp_path / "s.toml"
    lines = ["[building]", 'model = "shear"', "storeys = 5", "period_s = 0.6"]
    for name, floor in (("roof", "floor = 5"), ("lobby", "")):
        lines += ["[[block]]", f'name = "{name}"', "b = 0.15", "h = 0.75", floor]
    path.write_text("\n".join(lines) + "\n")
    levels = [0.1, 0.2, 0.3, 0.45, 0.6]
    common = {"scene": str(path), "levels": levels, "thresholds": (), "executor": "serial"}
    on_ground = analysis.run(records, **common)
    on_floor = analysis.run(records, im_on="floor", **common)
    from rockassess.assess import gates
    from rockassess.report import fragility as fragility_report

    fragility_report.write(
        {**on_ground, "fail_on": gates.fragility_decide(on_ground, None)}, tmp_path / "f", plots=False
    )
    jsonschema.validate(json.loads((tmp_path / "f" / "fragility.json").read_text()), schema("fragility"))

    def share(result, name):  # the empirical P(overturn) per level
        block = next(b for b in result["blocks"] if b["name"] == name)
        state = next(ls for ls in block["limit_states"] if ls["name"] == "overturn")
        return np.array([e["fraction"] for e in state["empirical"]])

    roof, lobby = share(on_ground, "roof"), share(on_ground, "lobby")
    assert np.all(roof >= lobby) and roof.sum() > lobby.sum()  # the roof amplifies the ground
    assert np.all(share(on_floor, "lobby") == lobby) and share(on_floor, "roof").sum() < roof.sum()
    assert on_ground["inputs"]["building"]["storeys"] == 5 and on_floor["inputs"]["im_on"] == "floor"
    stood = {b["name"]: (b["floor"], b["height_ratio"]) for b in on_ground["blocks"]}
    assert stood == {"roof": (5, 1.0), "lobby": (0, 0.0)}


def test_campaign_takes_a_building_scene(tmp_path, shared_dir):
    scene = tmp_path / "s.toml"
    scene.write_text(
        'outputs = ["blocks"]\n[building]\nmodel = "shear"\nstoreys = 5\nperiod_s = 0.6\n'
        '[[block]]\nname = "roof vase"\nb = 0.15\nh = 0.75\nfloor = 5\n'
        '[[block]]\nname = "lobby vase"\nb = 0.15\nh = 0.75\n'
    )
    record = shared_dir / "records" / "RSN6_IMPVALL_I-ELC180.AT2"
    res = runner.invoke(
        app,
        [
            "campaign",
            str(record),
            "--scene",
            str(scene),
            "--out",
            str(tmp_path / "c"),
            "--workers",
            "1",
            "--json",
        ],
    )
    assert res.exit_code in (0, 1), res.stderr
    data = json.loads(res.stdout)
    (row,) = data["records"]
    report = row["report"]
    assert [c["name"].rsplit(" ", 1)[-1] for c in report["components"]] == ["0", "5"]  # floor 0, floor 5
    roof = next(c for c in report["components"] if c["floor"]["floor"] == 5)
    assert roof["blocks"][0]["name"] == "roof vase" and roof["floor"]["amplification"] > 1
