"""Reading the report right: definitions, names first, plain Markdown, honest --fail-on, labels
that hold, a fast answer when nothing can rock, readers that say what they drop, schemas."""

import json
import re
from pathlib import Path

import jsonschema
import numpy as np
import pytest
from typer.testing import CliRunner

import rockassess as ra
from rockassess.assess import pipeline as assess
from rockassess.assess.scenes import Scene, SceneBlock
from rockassess.cli import app, main
from rockassess.equivalent.traces import labelled_pulses
from rockassess.model.glossary import DEFINITIONS
from rockassess.report import writers as reports

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "records" / "synthetic_ricker.mseed"
runner = CliRunner()

TOMB = """outputs = ["blocks", "margin", "surrogate"]
[[block]]
name = "cabinet"
b = 0.3
h = 0.9
[[block]]
name = "tombstone"
b = 0.1
h = 0.5
[[block]]
name = "statue"
b = 0.2
h = 1.0
"""


def _evaluate(argv, capsys=None):
    with pytest.raises(SystemExit) as exit_info:
        main(["evaluate", *argv])
    return exit_info.value.code


def test_the_duzce_270_tombstone_margin_is_explained(shared_dir, tmp_path, capsys):
    rec = shared_dir / "records" / "RSN1158_KOCAELI_DZC270.AT2"
    scene = tmp_path / "scene.toml"
    scene.write_text(TOMB)
    out = tmp_path / "rep"
    assert _evaluate([str(rec), "--scene", str(scene), "--out", str(out), "--no-plots"]) == 0
    data = json.loads((out / "report.json").read_text())
    tomb = next(b for b in data["components"][0]["blocks"] if b["name"] == "tombstone")
    assert not tomb["overturned"] and tomb["margin"] == pytest.approx(0.721, abs=0.005)
    bands = tomb["overturning_factors"]
    assert bands[0][0] == pytest.approx(tomb["margin"]) and len(bands) >= 2  # not monotonic
    assert "not monotonic" in tomb["margin_note"]
    md = (out / "report.md").read_text()
    # the margin scan's resolution (1 x and a 0.5 % scan below the first band)
    # moved the margin from 0.721 to 0.719: the text says the value the report holds
    assert f"tombstone survives the record (1 x) although its margin is {tomb['margin']:.3g} < 1" in md
    assert "## How to read this report" in md and f"- margin: {DEFINITIONS['margin']}" in md


def test_terminal_names_what_overturns_with_full_sizes(tmp_path, capsys):
    scene = tmp_path / "scene.toml"
    scene.write_text(TOMB)
    assert _evaluate([str(EXAMPLE), "--scene", str(scene), "--out", str(tmp_path / "r"), "--no-plots"]) == 0
    err = capsys.readouterr().out  # the summary is human output: stdout
    data = json.loads((tmp_path / "r" / "report.json").read_text())
    for c in data["components"]:
        for b in c["blocks"]:
            size = f"{b['width_m']:.3g} m wide x {b['height_m']:.3g} m tall"
            line = f"{c['name']}: {b['name']} ({size}) OVERTURNS"
            assert (line in err) == b["overturned"], (line, err)
            if b.get("disagrees"):
                assert f"{c['name']}: {b['name']}: the surrogate" in err
    assert "margin: smallest factor on the record" in err  # definitions where they are read


def test_markdown_says_yes_no_and_names_files_as_given(tmp_path, monkeypatch):
    monkeypatch.chdir(ROOT)
    rel = "records/synthetic_ricker.mseed"
    report = assess.evaluate(ra.read_record(rel), outputs=["exact-map"], h_over_b=[4.0, 8.0], inv_p_s=[0.4])
    md = reports.markdown(reports.report_json(report), {})
    assert f"Records: {rel}" in md and str(ROOT) not in md.split("## SYN01.E")[0]
    assert not re.search(r"\b(True|False|None)\b", md), md
    assert "also available with a scene (--scene FILE): blocks, margin, surrogate" in md
    assert "not requested" not in md


def test_disagreements_are_flagged_per_block(tmp_path):
    rec = ra.read_record(EXAMPLE, component="E")[0]
    blocks = [SceneBlock(f"b{i}", ra.Block(b=0.05 + 0.02 * i, h=0.6)) for i in range(6)]
    report = assess.evaluate([rec], scene=Scene("x", blocks, ("blocks", "surrogate")))
    rows = report["components"][0]["blocks"]
    for row in rows:
        assert row["disagrees"] == ((row["surrogate_probability"] > 0.5) != row["overturned"])
    assert report["summary"]["disagreements"] == [f"SYN01.E: {r['name']}" for r in rows if r["disagrees"]]


def test_fail_on_judges_real_objects(tmp_path, capsys):
    out = str(tmp_path / "r")
    assert _evaluate([str(EXAMPLE), "--out", out, "--grid-size", "6", "--fail-on", "overturn"]) == 2
    assert "judges scene blocks" in capsys.readouterr().err
    assert _evaluate([str(EXAMPLE), "--out", out, "--grid-size", "6", "--fail-on", "map-share:0.2"]) == 1
    data = json.loads((tmp_path / "r" / "report.json").read_text())
    assert data["fail_on"] == {"condition": "map-share>0.2", "met": True}
    assert data["fail_on_detail"]["tripped_by"][0].startswith("SYN01.E: ")
    assert _evaluate([str(EXAMPLE), "--out", out, "--grid-size", "6", "--fail-on", "map-share>0.99"]) == 0
    scene = tmp_path / "scene.toml"
    scene.write_text(TOMB)
    assert (
        _evaluate([str(EXAMPLE), "--scene", str(scene), "--out", out, "--fail-on", "overturn", "--no-plots"])
        == 1
    )
    data = json.loads((tmp_path / "r" / "report.json").read_text())
    assert data["fail_on_detail"]["tripped_by"] == data["summary"]["overturned_blocks"] != []
    assert "--fail-on overturn: MET by SYN01.E: " in capsys.readouterr().out  # human output: stdout


def test_spectrum_bands_carry_the_mode_inside():
    spec = ra.overturning_spectrum("sine", ra.Block.from_alpha_p(alpha_c=0.25, p=2.14, r=0.8), [1.0])
    band = spec.bands[0][0]
    assert band["mode"] == 1  # at the lower edge: the minimum overturning amplitude's mode (V7)
    assert band["mode_inside"] == "no-impact"
    assert [m["mode"] for m in band["modes"]][:2] == [1, "no-impact"]
    mid = np.sqrt(band["lower"] * band["upper"])
    block = ra.Block.from_alpha_p(alpha_c=0.25, p=2.14, r=0.8)
    pulse = ra.pulse("sine", mid * spec.amplitude_unit_g, 2.14 / (2 * np.pi))
    assert ra.simulate(block, pulse).mode == "no-impact"


def test_fit_lists_pulses_in_the_order_it_states(shared_dir):
    rec = ra.read_record(shared_dir / "records" / "RSN1158_KOCAELI_DZC180.AT2")[0]
    fits = ra.fit_pulse(rec).fits
    keys = [(f["rocking_equivalent"], f["quality"]["acc_correlation_unfiltered"]) for f in fits]
    assert keys == sorted(keys, reverse=True)
    res = runner.invoke(app, ["fit", str(shared_dir / "records" / "RSN1158_KOCAELI_DZC180.AT2")])
    assert "rocking-equivalent types first, then by acceleration correlation" in " ".join(res.stdout.split())


def test_nothing_can_rock_is_said_and_skips_the_work(shared_dir, tmp_path, capsys):
    knet = shared_dir / "records" / "knet"
    files = [str(knet / f"AICH040010061330.{c}") for c in ("EW2", "NS2", "UD2")]
    assert _evaluate([*files, "--out", str(tmp_path / "r"), "--no-plots"]) == 0
    err = capsys.readouterr().err
    note = "vertical component UD2 is not assessed for rocking (rockassess inspect --vertical shows it)"
    assert note in " ".join(err.split())
    data = json.loads((tmp_path / "r" / "report.json").read_text())
    assert [c["component"] for c in data["components"]] == ["EW2", "NS2"]
    for c in data["components"]:
        assert "nothing can rock" in c["nothing_lifts"] and c["fit"] is None and c["map"] is None
    assert data["skipped"]["integrated_blocks"] == 0


def test_readers_say_what_they_drop_and_name_text_columns(shared_dir, tmp_path, capsys):
    ud = shared_dir / "records" / "knet" / "AICH040010061330.UD2"
    with pytest.raises(SystemExit) as exit_info:
        main(["inspect", str(ud)])
    assert exit_info.value.code == 2
    err = capsys.readouterr().err
    assert "holds only vertical components (UD2)" in err and "rockassess inspect --vertical" in err
    assert "vertical=True (--vertical)" not in err
    plain = tmp_path / "one.txt"
    plain.write_text("\n".join(f"{0.1 * np.sin(i / 5):.5f}" for i in range(100)))
    named = tmp_path / "two.csv"
    rows = "\n".join(f"{i * 0.01:.2f},{0.1 * np.sin(i / 5):.5f}" for i in range(100))
    named.write_text("time,acc_ns\n" + rows)
    recs = ra.read_record([plain, named], units="g", dt=0.01)
    assert [r.component for r in recs] == ["1", "acc_ns"]
    assert [r.name for r in recs] == ["1", "acc_ns"]


@pytest.mark.parametrize("command", ["simulate", "inspect", "fit", "campaign"])
def test_each_command_json_follows_its_schema(command, tmp_path, shared_dir):
    argv = {
        "simulate": [
            "simulate",
            "--pulse",
            "sine",
            "--amplitude",
            "0.5",
            "--frequency",
            "1.25",
            "--b",
            "0.25",
            "--h",
            "1",
            "--json",
        ],
        "inspect": ["inspect", str(EXAMPLE), "--json"],
        "fit": [
            "fit",
            str(shared_dir / "records" / "RSN1158_KOCAELI_DZC180.AT2"),
            "--pulse",
            "ricker",
            "--json",
        ],
        "campaign": [
            "campaign",
            str(shared_dir / "records" / "RSN1158_KOCAELI_DZC180.AT2"),
            "--scene",
            str(ROOT / "records" / "scene_example.toml"),
            "--out",
            str(tmp_path / "c"),
            "--workers",
            "1",
            "--json",
        ],
    }[command]
    res = runner.invoke(app, argv)
    assert res.exit_code == 0, res.stderr
    jsonschema.validate(json.loads(res.stdout), reports.schema(command))
    printed = runner.invoke(app, ["schema", command])
    assert printed.exit_code == 0 and json.loads(printed.stdout) == reports.schema(command)


def test_schema_lists_them_all_and_refuses_unknown(capsys):
    res = runner.invoke(app, ["schema"])
    for name in reports.SCHEMAS:
        assert name in res.stdout  # the list is human output: stdout
    with pytest.raises(SystemExit) as exit_info:
        main(["schema", "nope"])
    assert exit_info.value.code == 2 and "no schema named 'nope'" in capsys.readouterr().err


def test_an_internal_error_is_one_line_and_exit_3(monkeypatch, capsys):
    import rockassess.report.writers as rep

    def boom(name="report"):
        raise ZeroDivisionError("a bug")

    monkeypatch.setattr(rep, "schema", boom)
    with pytest.raises(SystemExit) as exit_info:
        main(["schema", "report"])
    err = capsys.readouterr().err.strip()
    assert exit_info.value.code == 3 and len(err.splitlines()) == 1 and "Traceback" not in err
    assert "internal error: ZeroDivisionError: a bug" in err
    log = Path(re.search(r"the traceback is in (\S+)\)", err).group(1))
    assert "Traceback" in log.read_text()


def test_version_short_help_and_a_bare_command(capsys):
    for argv, needle in (
        (["--version"], f"rockassess {ra.__version__}"),
        (["-h"], "Usage: rockassess"),
        ([], "Usage: rockassess"),
    ):
        with pytest.raises(SystemExit) as exit_info:
            main(argv)
        assert exit_info.value.code == 0 and needle in capsys.readouterr().out
    with pytest.raises(SystemExit):
        main(["--help"])
    assert "3 internal error" in " ".join(capsys.readouterr().out.split())


# -- maps anyone can read -------------------------------------------

#: Machado, Oliveira & Fernandes (2009) full-severity simulations, in linear RGB.
_CVD = {
    "deuteranopia": [
        [0.367322, 0.860646, -0.227968],
        [0.280085, 0.672501, 0.047413],
        [-0.011820, 0.042940, 0.968881],
    ],
    "protanopia": [
        [0.152286, 1.052583, -0.204868],
        [0.114503, 0.786281, 0.099216],
        [-0.003882, -0.048116, 1.051998],
    ],
    "tritanopia": [
        [1.255528, -0.076749, -0.178779],
        [-0.078411, 0.930809, 0.147602],
        [0.004733, 0.691367, 0.303900],
    ],
}


def _seen(hex_colour: str, matrix) -> np.ndarray:
    """sRGB (0-255) of a colour as a reader with that colour-vision deficiency sees it."""
    c = np.array([int(hex_colour[i : i + 2], 16) for i in (1, 3, 5)]) / 255
    lin = np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)
    out = np.clip(np.asarray(matrix) @ lin, 0, 1)
    return 255 * np.where(out <= 0.0031308, 12.92 * out, 1.055 * out ** (1 / 2.4) - 0.055)


def test_the_verdict_colours_stay_apart_for_colour_blind_readers_and_in_grey():
    from rockassess.report.plots import OVERTURNS, SURVIVES

    for name, matrix in _CVD.items():  # the red and green of before: 55 apart under deuteranopia
        assert np.linalg.norm(_seen(SURVIVES, matrix) - _seen(OVERTURNS, matrix)) > 150, name
    grey = [np.dot([0.2126, 0.7152, 0.0722], _seen(c, np.eye(3))) for c in (SURVIVES, OVERTURNS)]
    assert abs(grey[0] - grey[1]) > 40  # and in print without colour


def test_a_map_figure_draws_its_verdicts_in_those_colours(tmp_path):
    from matplotlib.image import imread

    from rockassess.dynamics import maps
    from rockassess.report import plots

    rec = ra.read_record(EXAMPLE, component="E")[0]
    hb, ip = np.linspace(2, 12, 12), np.linspace(0.1, 1.0, 12)
    m = maps.map_payload(hb, ip, maps.exact_map(rec, hb, ip), None)
    plots.plot_maps(m, str(tmp_path / "map.png"), "test")
    pixels = (imread(tmp_path / "map.png")[..., :3] * 255).round().reshape(-1, 3)
    for colour in (plots.SURVIVES, plots.OVERTURNS):
        rgb = np.array([int(colour[i : i + 2], 16) for i in (1, 3, 5)])
        assert np.sum(np.all(np.abs(pixels - rgb) <= 2, axis=1)) > 500, colour
    red_green = [(165, 0, 38), (0, 104, 55)]  # RdYlGn's ends, no longer drawn
    assert not any(np.sum(np.all(np.abs(pixels - c) <= 2, axis=1)) > 50 for c in red_green)


def test_every_report_opens_with_the_verdict_and_ends_with_the_glossary(tmp_path, capsys, monkeypatch):
    """Terminal, report.md, report.html and the step summary open
    with what overturns (full size, how, margin), the maps' shares and what tripped --fail-on;
    the glossary comes last (folded in the page); an impact count reads as one."""
    summary = tmp_path / "summary.md"
    monkeypatch.setenv("GITHUB_STEP_SUMMARY", str(summary))
    scene = tmp_path / "scene.toml"
    scene.write_text(TOMB)
    out = tmp_path / "r"
    code = _evaluate(
        [str(EXAMPLE), "--scene", str(scene), "--out", str(out), "--no-plots", "--fail-on", "overturn"]
    )
    terminal = capsys.readouterr().out
    data = json.loads((out / "report.json").read_text())
    overturned = [(c["name"], b) for c in data["components"] for b in c["blocks"] if b["overturned"]]
    assert code == (1 if overturned else 0)
    first = terminal.splitlines()[0]
    assert first.startswith("verdict: ")
    for text in ((out / "report.md").read_text(), summary.read_text()):
        titles = re.findall(r"^## (.+)$", text, re.M)
        assert titles[0] == "Verdict" and titles[-1] == "How to read this report", titles
        verdict = text.split("## Verdict", 1)[1].split("\n## ", 1)[0]
        assert "--fail-on overturn" in verdict
        for comp, b in overturned:
            assert f"{comp}: {b['name']} ({b['width_m']:.3g} m wide" in verdict
            how = "in its first excursion" if b["mode"] == "no-impact" else f"after {b['mode']} impact"
            assert how in verdict and "mode" not in verdict.split(b["name"], 1)[1].split("\n", 1)[0]
    page = (out / "report.html").read_text()
    assert page.index("<h2>Verdict</h2>") < page.index("How to read this report")
    assert "<details><summary><h2>How to read this report</h2></summary>" in page


def test_labels_read_as_what_they_count_and_every_figure_has_a_caption(tmp_path):
    """A rotated component reads 'Station, 75 deg'; an overturned
    block's theta_max/theta_c reads 'overturned' and its mode 'after N impacts'; safe islands
    are cells; every figure in report.md and report.html has a caption."""
    motion = ra.read_motion(EXAMPLE)[0]
    assert motion.along(75.0).name == "SYN01, 75 deg"
    scene = tmp_path / "scene.toml"
    scene.write_text(
        TOMB.replace(
            'outputs = ["blocks", "margin", "surrogate"]',
            'outputs = ["blocks", "margin", "surrogate", "exact-map"]',
        )
    )
    out = tmp_path / "r"
    assert _evaluate([str(EXAMPLE), "--scene", str(scene), "--out", str(out), "--grid-size", "8"]) in (0, 1)
    text = (out / "report.md").read_text()
    data = json.loads((out / "report.json").read_text())
    for c in data["components"]:
        for b in c["blocks"]:
            row = next(line for line in text.splitlines() if line.startswith(f"| {b['name']} |"))
            if b["overturned"]:
                assert "| overturned |" in row and ("impact" in row or "first excursion" in row), row
        if c["map"] and c["map"].get("safe_islands") is not None:
            assert f"{c['map']['safe_islands']} cells survive above the boundary" in text
    assert any(b["overturned"] for c in data["components"] for b in c["blocks"])  # a row to read
    figures = re.findall(r"^!\[[^\]]*\]\(([^)]+)\)$", text, re.M)
    assert figures and text.count("_Figure: ") == len(figures)
    page = (out / "report.html").read_text()
    assert page.count("<figcaption>") == page.count("<figure>") == len(figures)


def test_the_pulse_that_stands_for_the_record_is_named_in_the_text_the_table_and_the_figure(tmp_path, capsys):
    """The fit figure draws the pulse that stands for the record
    first (the rocking equivalent where there is one) and the kinematic fit beside it, each
    labelled; report.md and the terminal's table say which pulse they show."""
    out = tmp_path / "r"
    assert _evaluate([str(EXAMPLE), "--grid-size", "12", "--out", str(out)]) == 0
    terminal = capsys.readouterr().out
    data = json.loads((out / "report.json").read_text())
    text = (out / "report.md").read_text()
    for c in data["components"]:
        which = c["fit"]["stands_for_record"]
        assert which == ("rocking" if c["fit"]["rocking"] else "kinematic")
        assert f"Equivalent pulse ({which}, it stands for the record)" in text
        assert f"({which})" in terminal
        labels = [label for label, _ in labelled_pulses(c["fit"])]
        assert labels[0].endswith("(stands for the record)") and labels[0].startswith(which)
        assert len(labels) == (2 if which == "rocking" else 1)


def test_agreement_is_also_given_over_the_cells_inside_the_surrogates_ranges():
    from rockassess.dynamics import maps

    hb, ip = np.linspace(2, 12, 4), np.linspace(0.1, 1.0, 4)
    exact = maps.ExactMap(np.eye(4, dtype=bool), np.zeros((4, 4)), np.full((4, 4), np.nan), 16, 0, 4, 0)
    inside = np.zeros((4, 4), bool)
    inside[:2] = True
    surrogate = maps.SurrogateMap(np.zeros((4, 4)), inside, "x")
    m = maps.map_payload(hb, ip, exact, surrogate)
    assert m.agreement == pytest.approx(12 / 16)  # every cell
    assert m.agreement_in_domain == pytest.approx(6 / 8)  # rows 0-1: two diagonal cells wrong
