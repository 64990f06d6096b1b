"""evaluate: maps agree with direct simulation, skipping changes no answer, reports and exit codes."""

import json
import xml.etree.ElementTree as ET
from pathlib import Path

import jsonschema
import numpy as np
import pytest

import rockassess as ra
from rockassess.assess import pipeline as assess
from rockassess.assess.scenes import load_scene
from rockassess.cli import main
from rockassess.dynamics import maps
from rockassess.io.synthetic import synthetic_motion, write_mseed_with_response
from rockassess.report import writers as reports

REPO = Path(__file__).resolve().parents[2]
HB = np.array([1.5, 3.0, 5.0, 8.0, 12.0])
IP = np.array([0.15, 0.3, 0.6, 0.9])


@pytest.fixture(scope="module")
def record():
    pulse = ra.pulse("ricker", 0.3, 0.8, t0=3.0)
    acc = synthetic_motion(pulse, 12.0, 0.01, 0.1, seed=4)
    return ra.Record(acc_g=acc, dt=0.01, component="E", station="T", source="synthetic")


@pytest.fixture(scope="module")
def mseed(tmp_path_factory, record):
    folder = tmp_path_factory.mktemp("rec")
    write_mseed_with_response(folder / "site", {"E": record.acc_g, "N": 0.4 * record.acc_g}, 0.01)
    return folder / "site.mseed"


def test_exact_map_agrees_cell_by_cell_with_simulate(record):
    got = maps.exact_map(record, HB, IP, cache=False)
    for i, hb in enumerate(HB):
        for j, ip in enumerate(IP):
            tc = np.arctan(1 / hb)
            res = ra.simulate(ra.Blocks([tc], [1 / ip], [ra.housner_r(tc)]), record)
            assert got["overturned"][i, j] == res.overturned[0]
            assert got["theta_max_ratio"][i, j] == pytest.approx(res.theta_max_ratio[0], abs=1e-12)
    stocky = int(np.sum(1 / HB >= record.pga_g)) * IP.size  # blocks the record cannot lift
    assert stocky >= 4 and got["no_uplift"] == stocky and got["integrated"] == HB.size * IP.size - stocky


def test_skipping_gives_the_full_answer_and_the_cache_returns_it(record, tmp_path, monkeypatch):
    monkeypatch.setenv("ROCKASSESS_CACHE", str(tmp_path))
    blocks = maps.grid_blocks(HB, IP)
    full = ra.simulate(blocks, record)  # every block integrated, none skipped
    skipped = maps.exact_map(record, HB, IP)
    assert not skipped["cached"] and skipped["no_uplift"] > 0
    np.testing.assert_array_equal(skipped["overturned"].ravel(), full.overturned)
    np.testing.assert_allclose(skipped["theta_max_ratio"].ravel(), full.theta_max_ratio, atol=1e-12)
    again = maps.exact_map(record, HB, IP)
    assert again["cached"]
    np.testing.assert_array_equal(again["overturned"], skipped["overturned"])


def test_boundary_curve_and_islands():
    over = np.array([[False, False], [True, False], [False, True], [True, True]])
    hb = np.array([1.0, 2.0, 3.0, 4.0])
    curve = maps.boundary_curve(hb, [0.1, 0.2], over)
    assert curve == [2.0, 3.0]
    assert maps.islands(hb, curve, over) == 1  # h/b = 3 survives above the edge at 1/p = 0.1


def test_plan_computes_only_what_is_asked():
    assert assess.plan(["blocks"]) == ("blocks",)
    assert "exact-map" not in assess.plan(assess.DEFAULT_OUTPUTS, fast=True)
    # --fast answers the map from the record surrogate (it was the pulse
    # surrogate's map on the fitted pulse)
    assert assess.plan(["exact-map"], fast=True) == ("record-map",)
    assert assess.plan(assess.DEFAULT_OUTPUTS, fast=True) == ("record-map",)
    assert assess.plan(["blocks", "margin"], fast=True) == ("blocks", "margin")


def _scene(tmp_path, text):
    path = tmp_path / "scene.toml"
    path.write_text(text)
    return path


SCENE = """outputs = ["blocks", "margin", "surrogate"]
[[block]]
name = "transformer"
alpha_c = 0.25
p = 2.14
r = 0.8
[[block]]
name = "stocky"
b = 0.5
h = 0.6
[[block]]
name = "pier"
b = 0.15
h = 1.5
"""


def test_scene_blocks_margins_and_governing_component(mseed, tmp_path):
    scene = load_scene(_scene(tmp_path, SCENE))
    recs = ra.read_record(mseed)
    report = assess.evaluate(recs, scene=scene, surrogate="paper-mlp")
    east = report["components"][0]
    assert [b["name"] for b in east["blocks"]] == ["transformer", "stocky", "pier"]
    stocky = east["blocks"][1]
    assert not stocky["uplifts"] and not stocky["overturned"] and stocky["theta_max_ratio"] == 0.0
    assert report["skipped"]["no_uplift_blocks"] >= 2 and "exact-map" in report["skipped"]["not_computed"]
    for row in east["blocks"]:  # the margin is a band edge: just above overturns, just below does not
        if row["margin"] is None:
            continue
        block = ra.Block(b=row["b_m"], h=row["h_m"], r=row["r"])
        assert ra.simulate(block, recs[0], amplitude_scale=row["margin"] * 1.002).overturned
        assert not ra.simulate(block, recs[0], amplitude_scale=row["margin"] * 0.998).overturned
    assert report["governing"]["component"] == "SYN01.E"  # the N component is 0.4 times as strong


@pytest.mark.parametrize(
    "text, needle",
    [
        ("[[block]]\nname = 'a'\nb = 0.2\n", "give either b and h"),
        ("[[block]]\nb = -1\nh = 1\n", "half-width b (m) must be"),
        ("[[block]]\nb = 0.2\nh = 1\nalpha_c = 0.2\n", "not a mix"),
        ("[[block]]\nb = 'wide'\nh = 1\n", "b must be a number"),
        ("[[block]]\nb = 0.2\nh = 1\nr = 1.5\n", "restitution"),
        ("[[block]]\nb = 0.2\nh = 1\ncolour = 'red'\n", "unknown key(s) colour"),
        ("[[block]]\nname = 'x'\nb = 0.2\nh = 1\n[[block]]\nname = 'x'\nb = 0.2\nh = 1\n", "used twice"),
        ("outputs = ['everything']\n[[block]]\nb = 0.2\nh = 1\n", "unknown output(s) everything"),
        ("outputs = ['blocks']\n", "at least one [[block]]"),
        ("[[block]\nb = 0.2\n", "not valid TOML"),
        ("wind = 3\n[[block]]\nb = 0.2\nh = 1\n", "unknown top-level key(s) wind"),
    ],
)
def test_scene_errors_name_the_file_and_the_field(tmp_path, text, needle, capsys, mseed):
    path = _scene(tmp_path, text)
    with pytest.raises(SystemExit) as exit_info:
        main(["evaluate", str(mseed), "--scene", str(path), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err.strip()
    assert exit_info.value.code == 2 and len(err.splitlines()) == 1 and "Traceback" not in err
    assert str(path) in err and needle in err, err
    assert not (tmp_path / "out").exists()  # nothing half-written


def test_report_folder_schema_markdown_junit_and_step_summary(mseed, tmp_path, monkeypatch, capsys):
    summary = tmp_path / "summary.md"
    monkeypatch.setenv("GITHUB_STEP_SUMMARY", str(summary))
    out = tmp_path / "report"
    with pytest.raises(SystemExit) as exit_info:
        main(["evaluate", str(mseed), "--out", str(out), "--grid-size", "6", "--json"])
    assert exit_info.value.code == 0
    printed = json.loads(capsys.readouterr().out)  # --json: the report alone on stdout
    data = json.loads((out / "report.json").read_text())
    assert printed["components"][0]["map"] == data["components"][0]["map"]
    jsonschema.validate(data, reports.schema())
    east = data["components"][0]["map"]
    assert len(east["exact_overturned"]) == len(east["h_over_b"]) == 6
    assert len(east["exact_overturned"][0]) == len(east["inv_p_s"]) == 6
    assert 0 <= east["agreement"] <= 1 and len(east["boundary_h_over_b"]) == 6
    md = (out / "report.md").read_text()
    assert "Risk map 6 x 6" in md and "![map_SYN01.E.png](map_SYN01.E.png)" in md
    for png in ("map_SYN01.E.png", "fit_SYN01.E.png", "spectra_SYN01.E.png"):
        assert (out / png).read_bytes()[:4] == b"\x89PNG"
    # junit agrees with the exit code (replacing "an overturning map
    # is a failure"): without --fail-on no case fails; each case carries its verdicts
    suite = ET.parse(out / "junit.xml").getroot()
    assert suite.get("tests") == "2" and suite.get("failures") == "0"
    for case, c in zip(suite.iter("testcase"), data["components"], strict=True):
        props = {p.get("name"): p.get("value") for p in case.iter("property")}
        share = c["map"]["overturned_fraction"]
        assert float(props["exact_overturned_share"]) == pytest.approx(share, abs=1e-3)
        assert case.find("failure") is None and "exact_overturned_share" in case.find("system-out").text
    assert summary.read_text().startswith("# rockassess report")
    # with --fail-on map-share met, exactly the maps that trip it fail, in words
    share = max(c["map"]["overturned_fraction"] for c in data["components"])
    with pytest.raises(SystemExit) as exit_info:
        main(
            [
                "evaluate",
                str(mseed),
                "--out",
                str(out),
                "--grid-size",
                "6",
                "--no-plots",
                "--fail-on",
                f"map-share:{share / 2:.4f}",
            ]
        )
    assert exit_info.value.code == 1
    suite = ET.parse(out / "junit.xml").getroot()
    tripped = [c for c in data["components"] if c["map"]["overturned_fraction"] > share / 2]
    assert int(suite.get("failures")) == len(tripped) > 0
    for f in suite.iter("failure"):
        assert "of the map overturns (more than" in f.get("message") and "mode -" not in f.get("message")


def test_exit_codes_fail_on_and_bad_input(mseed, tmp_path, capsys):
    scene = _scene(tmp_path, SCENE.replace('"blocks", "margin", "surrogate"', '"blocks"'))
    # probability>X on a scene whose outputs give no surrogate probability cannot trip: refused (2)
    for condition, code in (("overturn", 1), ("probability>0.5", 2)):
        with pytest.raises(SystemExit) as exit_info:
            main(
                [
                    "evaluate",
                    str(mseed),
                    "--scene",
                    str(scene),
                    "--out",
                    str(tmp_path / condition),
                    "--fail-on",
                    condition,
                    "--no-plots",
                ]
            )
        assert exit_info.value.code == code, condition
    data = json.loads((tmp_path / "overturn" / "report.json").read_text())
    assert data["fail_on"] == {"condition": "overturn", "met": True}
    capsys.readouterr()
    for argv, needle in (
        (["--fail-on", "maybe"], "--fail-on must be"),
        (["--grid-size", "1"], "--grid-size"),
        (["--surrogate", "nope"], "no surrogate plugin named 'nope'"),
        (["--out", str(mseed)], "is not a folder"),
    ):
        with pytest.raises(SystemExit) as exit_info:
            main(["evaluate", str(mseed), "--out", str(tmp_path / "bad"), *argv])
        err = capsys.readouterr().err
        assert exit_info.value.code == 2 and needle in err and "Traceback" not in err
    assert not (tmp_path / "bad").exists()


def test_fast_skips_the_exact_map(mseed, tmp_path):
    recs = ra.read_record(mseed, component="E")
    report = assess.evaluate(recs, fast=True, surrogate="paper-mlp", h_over_b=HB, inv_p_s=IP)
    m = report["components"][0]["map"]
    assert m["exact_overturned"] is None and m["surrogate_probability"] is not None
    assert "exact-map" in report["skipped"]["not_computed"]
    assert report["skipped"]["integrated_blocks"] == 0


def test_the_bundled_example_evaluates(tmp_path):
    """The README's main command, on a small grid: the whole report folder and the summary."""
    with pytest.raises(SystemExit) as exit_info:
        main(
            [
                "evaluate",
                str(REPO / "records" / "synthetic_ricker.mseed"),
                "--out",
                str(tmp_path / "r"),
                "--grid-size",
                "8",
            ]
        )
    assert exit_info.value.code == 0
    names = {p.name for p in (tmp_path / "r").iterdir()}
    assert {"report.json", "report.md", "junit.xml", "map_SYN01.E.png", "map_SYN01.N.png"} <= names
    data = json.loads((tmp_path / "r" / "report.json").read_text())
    assert data["components"][0]["fit"]["best"] == "ricker"
    assert data["components"][0]["map"]["surrogate_probability"] is not None


def test_one_r_on_a_scene_keeps_every_block_s_other_fields():
    from rockassess.assess.request import make_request
    from rockassess.assess.scenes import Scene, SceneBlock

    block = SceneBlock("tomb", ra.Block(b=0.09, h=0.56), azimuth_deg=30.0, friction=0.6, taxonomy="tomb-A")
    req = make_request(scene=Scene("s", [block], ("blocks",)), r=0.8)
    (kept,) = req.scene.blocks
    assert (kept.name, kept.azimuth_deg, kept.friction, kept.taxonomy) == ("tomb", 30.0, 0.6, "tomb-A")
    assert kept.block.r == 0.8 and block.block.r != 0.8  # on a copy
