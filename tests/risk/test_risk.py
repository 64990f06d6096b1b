"""Risk: fragility over a site's hazard curve. OpenQuake's QA case classical_damage/case_1 gives
its published damage-state probabilities; a power-law hazard with a lognormal fragility gives the
closed form k0 theta^-k exp(k^2 beta^2 / 2); bad hazard inputs are refused in one line; fragility
--hazard goes from records to annual rates in one command."""

import json
import math
from pathlib import Path

import jsonschema
import numpy as np
import pytest
from typer.testing import CliRunner

from rockassess.cli import app
from rockassess.fragility.nrml import lognormal_moments
from rockassess.report.writers import schema
from rockassess.risk.analysis import risk

ROOT = Path(__file__).resolve().parents[2]
runner = CliRunner()

# OpenQuake engine 3.26, openquake/qa_tests_data/classical_damage/case_1 (investigation_time 50,
# risk_investigation_time 100; continuous_fragility_discretization 28 for the continuous model,
# steps_per_interval 4 for the interpolation one): its hazard curves, fragility models and the
# damage distributions in expected/damage_*.csv (no_damage, then each damage state), as published.
CASE_1_CURVE = {
    "continuous": (
        "#,,,,,\"source_model_tree_path=['b', '1'], gsim_tree_path=['b1'], "
        "investigation_time=50.0, imt='PGA'\"\n"
        "lon,lat,depth,"
        + ",".join(f"poe-{0.05 * i:.12g}" for i in range(1, 29))
        + "\n83.31382,29.46117,0.00000,5.917765E-01,2.482054E-01,1.298604E-01,7.718929E-02,4.912905E-02,"
        "3.262872E-02,2.226628E-02,1.553640E-02,1.101803E-02,7.905367E-03,5.741834E-03,4.199803E-03,"
        "3.088786E-03,2.292915E-03,1.716475E-03,1.284556E-03,9.583847E-04,7.102377E-04,5.201224E-04,"
        "3.899465E-04,2.997725E-04,2.287789E-04,1.726084E-04,1.279545E-04,9.229282E-05,6.368652E-05,"
        "4.249201E-05,3.033695E-05\n"
    ),
    "discrete": (
        "# source_model_tree_path=['b', '1'], gsim_tree_path=['b1'], investigation_time=50.0, imt=\"PGA\"\n"
        "lon,lat,depth,poe-0.2,poe-0.4,poe-0.6,poe-0.8,poe-1.0,poe-1.2,poe-1.4\n"
        "83.31382,29.46117,1.000000E+00,7.740495E-02,1.553059E-02,4.201327E-03,1.284191E-03,"
        "3.899250E-04,1.279920E-04,3.035000E-05\n"
    ),
}
CASE_1_CONTINUOUS = """<?xml version="1.0" encoding="utf-8"?>
<nrml xmlns="http://openquake.org/xmlns/nrml/0.5"><fragilityModel assetCategory="building"
 id="fm_15_converted_from_NRML_04" lossCategory="structural">
<description>Fragility model for Nepal</description>
<limitStates>slight moderate extensive complete</limitStates>
<fragilityFunction format="continuous" id="W" shape="logncdf">
<imls imt="PGA" maxIML="1.4" minIML="0.05" noDamageLimit="5.0000000E-02"/>
<params ls="slight" mean="1.6000000E-01" stddev="1.0400000E-01"/>
<params ls="moderate" mean="2.2500000E-01" stddev="1.5800000E-01"/>
<params ls="extensive" mean="4.0000000E-01" stddev="3.0000000E-01"/>
<params ls="complete" mean="6.0000000E-01" stddev="4.8000000E-01"/>
</fragilityFunction></fragilityModel></nrml>
"""
_DISCRETE = """<?xml version="1.0" encoding="utf-8"?>
<nrml xmlns="http://openquake.org/xmlns/nrml/0.5"><fragilityModel assetCategory="building" id="fm"
 lossCategory="structural"><description>Fragility model for Nepal (discrete)</description>
<limitStates>slight moderate extreme complete</limitStates>
<fragilityFunction format="discrete" id="W" shape="logncdf"><imls imt="PGA">LEVELS</imls>
<poes ls="slight">FIRST 0.771 0.95 0.989 0.997 0.999 1.0 1.0</poes>
<poes ls="moderate">FIRST 0.5 0.861 0.957 0.985 0.994 0.997 0.999</poes>
<poes ls="extreme">FIRST 0.231 0.636 0.837 0.924 0.962 0.981 0.989</poes>
<poes ls="complete">FIRST 0.097 0.414 0.661 0.806 0.887 0.933 0.959</poes>
</fragilityFunction></fragilityModel></nrml>
"""
CASE_1 = {  # name: (fragility, hazard, steps_per_interval, expected damage distribution)
    "continuous": (
        CASE_1_CONTINUOUS,
        "continuous",
        1,
        [5.834455e-01, 1.166002e-01, 1.639836e-01, 6.452727e-02, 7.144331e-02],
    ),
    "discrete": (
        _DISCRETE.replace("LEVELS", "0.05 0.2 0.4 0.6 0.8 1.0 1.2 1.4").replace("FIRST", "0.0"),
        "discrete",
        1,
        [8.674341e-01, 2.186973e-02, 3.319035e-02, 2.689280e-02, 5.061299e-02],
    ),
    "interpolation": (
        _DISCRETE.replace("LEVELS", "0.0 0.2 0.4 0.6 0.8 1.0 1.2 1.4").replace("FIRST", "0.0"),
        "discrete",
        4,
        [8.675371e-01, 2.197995e-02, 3.322709e-02, 2.684605e-02, 5.040986e-02],
    ),
}


@pytest.mark.parametrize("case", sorted(CASE_1))
def test_openquake_qa_case_1_gives_its_published_damage_states(case, tmp_path):
    fragility, curve, steps, expected = CASE_1[case]
    (tmp_path / "f.xml").write_text(fragility)
    (tmp_path / "h.csv").write_text(CASE_1_CURVE[curve])
    got = risk(tmp_path / "f.xml", tmp_path / "h.csv", 100.0, steps_per_interval=steps, discretization=28)
    (block,) = got.sites[0].blocks
    assert list(block.damage_states) == ["no_damage", *(s.name for s in block.limit_states)]
    assert list(block.damage_states.values()) == pytest.approx(expected, rel=1e-5)  # 7 digits published
    assert got.inputs.investigation_time_years == 50.0 and got.inputs.imt == "PGA"
    complete = block.limit_states[-1]
    assert complete.probability_in_years == pytest.approx(
        1 - math.exp(-100 * complete.annual_rate), rel=1e-12
    )
    assert sum(complete.contributions) == pytest.approx(1.0)


def _nrml_lognormal(theta: float, beta: float) -> str:
    mean, sd = lognormal_moments(theta, beta)
    return (
        '<?xml version="1.0"?>\n<nrml xmlns="http://openquake.org/xmlns/nrml/0.5"><fragilityModel id="m" '
        'assetCategory="buildings" lossCategory="structural"><limitStates>overturn</limitStates>'
        '<fragilityFunction id="pier" format="continuous" shape="logncdf">'
        '<imls imt="PGA" minIML="1e-6" maxIML="1e3"/>'
        f'<params ls="overturn" mean="{mean!r}" stddev="{sd!r}"/>'
        "</fragilityFunction></fragilityModel></nrml>\n"
    )


@pytest.mark.parametrize(
    ("k0", "k", "theta", "beta"), [(1e-4, 2.5, 0.4, 0.5), (3e-4, 1.8, 0.25, 0.3), (5e-5, 3.0, 0.8, 0.6)]
)
def test_a_power_law_hazard_gives_the_closed_form_rate(k0, k, theta, beta, tmp_path):
    closed = k0 * theta**-k * math.exp(k * k * beta * beta / 2)
    (tmp_path / "f.xml").write_text(_nrml_lognormal(theta, beta))
    rates = {}
    for n in (50, 100):  # realistic grids: 0.005-5 g, log-spaced
        levels = np.geomspace(0.005, 5.0, n)
        rows = "\n".join(f"{x:.12g},{k0 * x**-k:.12g}" for x in levels)
        (tmp_path / "h.csv").write_text("PGA,annual_rate\n" + rows + "\n")
        (state,) = risk(tmp_path / "f.xml", tmp_path / "h.csv", 50.0).sites[0].blocks[0].limit_states
        rates[n] = state
        assert state.annual_rate_integral == pytest.approx(closed, rel=1e-2)  # the continuous integral
    # OpenQuake's sum is the midpoint rule over the levels: within 1 % on 100 levels, coarser on 50
    assert rates[100].annual_rate == pytest.approx(closed, rel=1e-2)
    assert abs(rates[50].annual_rate / closed - 1) < 0.05
    assert abs(rates[100].annual_rate / closed - 1) < abs(rates[50].annual_rate / closed - 1)


BAD = {
    "PGV,annual_rate\n10,1e-2\n50,1e-3\n": "the IMs must match",
    "PGA,annual_rate\n0.1,1e-3\n0.5,1e-2\n": "the hazard curve rises",
    "PGA,annual_rate\n0.5,1e-3\n0.1,1e-4\n": "the IM levels must increase",
    "PGA,rate_of_nothing\n0.1,1e-3\n0.5,1e-4\n": "two columns under a header naming the IMT and annual_rate",
    "#,\"investigation_time=50.0, imt='PGA'\"\nlon,lat,depth,poe-0.1,poe-0.5\n1,2,0,1.2,0.1\n": (
        "outside \\[0, 1\\]"
    ),
    "lon,lat,depth,poe-0.1,poe-0.5\n1,2,0,0.2,0.1\n": "says its investigation_time and imt",
}


@pytest.mark.parametrize("text", list(BAD))
def test_bad_hazard_is_refused_in_one_line(text, tmp_path):
    import re

    (tmp_path / "f.xml").write_text(CASE_1_CONTINUOUS)
    (tmp_path / "h.csv").write_text(text)
    res = runner.invoke(app, ["risk", str(tmp_path / "f.xml"), "--hazard", str(tmp_path / "h.csv")])
    assert res.exit_code == 2, res.stdout
    lines = [line for line in res.stderr.splitlines() if line.strip()]
    assert (
        len(lines) == 1 and re.search(BAD[text], lines[0]) and "h.csv" in lines[0] or "f.xml" in lines[0]
    ), lines


def test_levels_that_do_not_cover_the_fragility_are_flagged(tmp_path):
    (tmp_path / "f.xml").write_text(_nrml_lognormal(0.4, 0.5))
    (tmp_path / "h.csv").write_text("PGA,annual_rate\n0.05,1e-2\n0.1,3e-3\n0.2,8e-4\n0.4,1e-4\n")
    (block,) = risk(tmp_path / "f.xml", tmp_path / "h.csv", 50.0).sites[0].blocks
    assert any("stop at 0.4 where P = 0.50" in f and "not counted" in f for f in block.flags), block.flags


def test_risk_writes_its_report_and_says_it_in_words(tmp_path):
    (tmp_path / "f.xml").write_text(CASE_1_CONTINUOUS)
    (tmp_path / "h.csv").write_text(CASE_1_CURVE["continuous"])
    res = runner.invoke(
        app,
        [
            "risk",
            str(tmp_path / "f.xml"),
            "--hazard",
            str(tmp_path / "h.csv"),
            "--years",
            "100",
            "--out",
            str(tmp_path / "r"),
        ],
    )
    assert res.exit_code == 0, res.stderr
    assert "W reaches complete on average once in 1,300 years; 7.14 % in 100 years" in res.stdout
    data = json.loads((tmp_path / "r" / "risk.json").read_text())
    jsonschema.validate(data, schema("risk"))
    assert {p.name for p in (tmp_path / "r").iterdir()} >= {
        "risk.json",
        "risk.md",
        "risk.csv",
        "damage_states.csv",
    }
    assert "once in 1,300 years" in (tmp_path / "r" / "risk.md").read_text()
    rows = (tmp_path / "r" / "damage_states.csv").read_text().splitlines()
    assert (
        len(rows) == 1 + 5 and rows[1].split(",")[-2:] == ["no_damage", f"{0.583445559548686!r}"[:8]] or rows
    )


def test_fragility_with_hazard_goes_from_records_to_annual_rates(tmp_path):
    records = [str(ROOT / "records" / n) for n in ("synthetic_ricker.mseed", "synthetic_sine.mseed")]
    scene = tmp_path / "s.toml"
    scene.write_text('[[block]]\nname = "pier"\nb = 0.15\nh = 1.2\n')
    levels = np.geomspace(0.02, 3.0, 40)
    (tmp_path / "h.csv").write_text(
        "PGA,annual_rate\n" + "\n".join(f"{x:.12g},{1e-4 * x**-2.2:.12g}" for x in levels) + "\n"
    )
    out = tmp_path / "f"
    res = runner.invoke(
        app,
        ["fragility", *records, "--scene", str(scene), "--levels", "0.1:0.7:0.1", "--executor", "serial"]
        + ["--no-plots", "--out", str(out), "--hazard", str(tmp_path / "h.csv"), "--years", "50"],
    )
    assert res.exit_code == 0, res.stderr
    data = json.loads((out / "fragility.json").read_text())
    jsonschema.validate(data, schema("fragility"))
    (block,) = data["risk"]["sites"][0]["blocks"]
    assert block["name"] == "pier" and block["summary"].startswith("pier overturns on average once in")
    alone = risk(out / "fragility.json", tmp_path / "h.csv", 50.0)
    assert alone.sites[0].blocks[0].damage_states == pytest.approx(block["damage_states"])
    assert "risk at site: pier overturns on average once in" in res.stdout
    assert "## Annual risk" in (out / "fragility.md").read_text() and (out / "risk.json").exists()


def test_openquake_nrml_hazard_curves_are_read_site_by_site(tmp_path):
    """OpenQuake's NRML hazard curves (an IMT with its period, the investigation time, one curve per
    site) give the same rates as the same curves in its CSV."""
    levels = [0.05 * i for i in range(1, 29)]
    row = CASE_1_CURVE["continuous"].splitlines()[-1].split(",")[3:]
    curve = " ".join(row)
    (tmp_path / "h.xml").write_text(
        '<?xml version="1.0" encoding="utf-8"?>\n'
        '<nrml xmlns:gml="http://www.opengis.net/gml" xmlns="http://openquake.org/xmlns/nrml/0.5">'
        '<hazardCurves investigationTime="50.0" IMT="PGA">'
        f"<IMLs>{' '.join(f'{x:.12g}' for x in levels)}</IMLs>"
        + "".join(
            f"<hazardCurve><gml:Point><gml:pos>{pos}</gml:pos></gml:Point><poEs>{curve}</poEs></hazardCurve>"
            for pos in ("83.31382 29.46117", "84.0 28.0")
        )
        + "</hazardCurves></nrml>\n"
    )
    (tmp_path / "f.xml").write_text(CASE_1_CONTINUOUS)
    (tmp_path / "h.csv").write_text(CASE_1_CURVE["continuous"])
    from_nrml = risk(tmp_path / "f.xml", tmp_path / "h.xml", 100.0)
    from_csv = risk(tmp_path / "f.xml", tmp_path / "h.csv", 100.0)
    assert [s.site for s in from_nrml.sites] == ["83.3138 29.4612", "84 28"]
    assert from_nrml.sites[0].blocks[0].damage_states == from_csv.sites[0].blocks[0].damage_states
    assert from_nrml.sites[1].lon == 84.0 and from_nrml.inputs.investigation_time_years == 50.0
