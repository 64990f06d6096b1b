"""OpenQuake fragility models: `fragility --openquake` writes
NRML 0.5 that OpenQuake's own readers parse, with probabilities of exceedance equal to ours at
every level to 1e-6; and the worked example (docs/examples/openquake) runs as an OpenQuake
scenario-damage calculation whose damage distribution is ours.

OpenQuake runs in a Python of its own (its engine pins numba~=0.61 and GDAL, see
.ci/openquake-requirements.txt): ROCKASSESS_OQ_PYTHON names it; .ci/run builds it."""

import json
import math
import os
import re
import shutil
import subprocess
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from rockassess.cli import main
from rockassess.fragility import nrml
from rockassess.fragility.analysis import probability

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "docs" / "examples" / "openquake"
RECORDS = [ROOT / "records" / name for name in ("synthetic_ricker.mseed", "synthetic_sine.mseed")]
NS = {"n": nrml.NAMESPACE}


def _oq_python() -> str:
    python = os.environ.get("ROCKASSESS_OQ_PYTHON")
    if not python or not Path(python).exists():
        pytest.skip(
            "no OpenQuake engine: set ROCKASSESS_OQ_PYTHON to a Python that has it (.ci/run "
            "builds one from .ci/openquake-requirements.txt)"
        )
    return python


def _oq(python: str, script: str, cwd: Path, *args) -> subprocess.CompletedProcess:
    # its home is the test's folder: OpenQuake keeps its database and datastores under ~/oqdata
    env = {**os.environ, "HOME": str(cwd), "OQ_DATADIR": str(cwd / "oqdata"), "OQ_DISTRIBUTE": "no"}
    (cwd / "oqdata").mkdir(exist_ok=True)
    return subprocess.run(
        [python, "-c", script, *args], cwd=cwd, env=env, capture_output=True, text=True, timeout=600
    )


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    """fragility --openquake on the bundled records for three IMs: (fragility.json data, xml path)."""
    folder = tmp_path_factory.mktemp("oq")
    runs = {}
    for im, levels in (("pga", "0.1:0.7:0.2"), ("pgv", "0.1:0.9:0.4"), ("pga-star", "0.5:3:0.5")):
        out, xml = folder / im, folder / f"{im}.xml"
        with pytest.raises(SystemExit) as exit_info:
            main(
                [
                    "fragility",
                    *map(str, RECORDS),
                    "--scene",
                    str(EXAMPLE / "scene.toml"),
                    "--im",
                    im,
                    "--levels",
                    levels,
                    "--out",
                    str(out),
                    "--executor",
                    "serial",
                    "--no-plots",
                    "--openquake",
                    str(xml),
                ]
            )
        assert exit_info.value.code == 0
        runs[im] = (json.loads((out / "fragility.json").read_text()), xml)
    return runs


def test_the_model_is_nrml_with_a_function_per_block_in_openquake_s_convention(exported):
    data, xml = exported["pga"]
    root = ET.parse(xml).getroot()
    model = root.find("n:fragilityModel", NS)
    assert root.tag == f"{{{nrml.NAMESPACE}}}nrml" and model is not None
    states = model.find("n:limitStates", NS).text.split()
    assert states == ["theta_gt_0p1", "theta_gt_0p5", "theta_gt_1", "overturn"]
    functions = model.findall("n:fragilityFunction", NS)
    assert [f.get("id") for f in functions] == ["transformer-T1", "tomb", "plinth", "pier"]  # the scene's
    for function, block in zip(functions, data["blocks"], strict=True):
        assert block["taxonomy"] == function.get("id")
        imls = function.find("n:imls", NS)
        assert imls.get("imt") == "PGA"
        if function.get("format") == "continuous":  # the IML's mean and standard deviation
            assert float(imls.get("minIML")) == data["levels"][0]
            assert float(imls.get("maxIML")) == pytest.approx(data["levels"][-1])
            for params, state in zip(function.findall("n:params", NS), block["limit_states"], strict=True):
                mean, stddev = float(params.get("mean")), float(params.get("stddev"))
                # OpenQuake's own conversion back (risklib.scientific.FragilityFunctionContinuous)
                sigma = math.sqrt(math.log(stddev**2 / mean**2 + 1))
                mu = mean**2 / math.sqrt(stddev**2 + mean**2)
                assert mu == pytest.approx(state["median"], rel=1e-12)
                assert sigma == pytest.approx(state["beta"], rel=1e-12)
        else:  # a state without a fit or with a step: our probability at every level
            assert [float(x) for x in imls.text.split()] == pytest.approx(data["levels"])
            for poes, state in zip(function.findall("n:poes", NS), block["limit_states"], strict=True):
                expected = [probability(state, x) for x in data["levels"]]
                assert [float(x) for x in poes.text.split()] == expected


def test_dimensionless_measures_are_written_per_block_in_physical_units(exported):
    data, xml = exported["pga-star"]
    functions = ET.parse(xml).getroot().findall("n:fragilityModel/n:fragilityFunction", NS)
    for function, block in zip(functions, data["blocks"], strict=True):
        imls = function.find("n:imls", NS)
        assert imls.get("imt") == "PGA"  # PGA = pga-star x g tan(theta_c), in g
        lowest = float(imls.get("minIML") or imls.text.split()[0])
        assert lowest == pytest.approx(data["levels"][0] * math.tan(block["theta_c_rad"]), rel=1e-9)
    pgv, _ = exported["pgv"]
    assert nrml.imt(pgv) == "PGV" and nrml.block_factor(pgv, pgv["blocks"][0]) == 100.0  # m/s -> cm/s


def test_an_export_that_cannot_be_made_is_refused_before_anything_is_written(tmp_path, capsys):
    scene = tmp_path / "scene.toml"
    scene.write_text((EXAMPLE / "scene.toml").read_text().replace('taxonomy = "tomb"', 'taxonomy = "pier"'))
    out, xml = tmp_path / "out", tmp_path / "model.xml"
    with pytest.raises(SystemExit) as exit_info:
        main(
            [
                "fragility",
                str(RECORDS[0]),
                "--scene",
                str(scene),
                "--levels",
                "0.2,0.4",
                "--out",
                str(out),
                "--executor",
                "serial",
                "--no-plots",
                "--openquake",
                str(xml),
            ]
        )
    assert exit_info.value.code == 2
    err = [line for line in capsys.readouterr().err.splitlines() if "error" in line]
    assert len(err) == 1 and "taxonomy 'pier' is given to two blocks" in err[0], err
    assert not xml.exists() and not out.exists()
    with pytest.raises(SystemExit) as exit_info:
        main(
            [
                "fragility",
                str(RECORDS[0]),
                "--scene",
                str(scene),
                "--levels",
                "0.2,0.4",
                "--out",
                str(out),
                "--openquake",
                str(tmp_path / "model.txt"),
            ]
        )
    assert exit_info.value.code == 2 and "give a name ending in .xml" in capsys.readouterr().err


_POES = """
import json, sys
import numpy
from openquake.hazardlib import nrml
from openquake.risklib import read_nrml  # registers the fragility model reader
out = {}
for path, levels in json.loads(sys.argv[1]):
    model = nrml.to_python(path)
    out[path] = {f"{imt} {taxonomy}": [list(map(float, f(numpy.array(levels[taxonomy]))))
                                       for f in functions.build(model.limitStates)]
                 for (imt, taxonomy), functions in model.items()}
print(json.dumps(out))
"""


def test_openquake_reads_the_model_and_gives_our_probabilities_at_every_level(exported, tmp_path):
    python = _oq_python()
    ask, ours = [], {}
    for data, xml in exported.values():
        levels = {
            b["taxonomy"]: [nrml.block_factor(data, b) * x for x in data["levels"]] for b in data["blocks"]
        }
        ask.append((str(xml), levels))
        ours[str(xml)] = {
            f"{nrml.imt(data)} {b['taxonomy']}": [
                [probability(s, x) for x in data["levels"]] for s in b["limit_states"]
            ]
            for b in data["blocks"]
        }
    done = _oq(python, _POES, tmp_path, json.dumps(ask))
    assert done.returncode == 0, done.stderr[-3000:]
    theirs = json.loads(done.stdout.strip().splitlines()[-1])
    assert theirs.keys() == ours.keys()
    for path, functions in ours.items():
        assert theirs[path].keys() == functions.keys(), path
        for key, states in functions.items():
            for mine, oq in zip(states, theirs[path][key], strict=True):
                assert oq == pytest.approx(mine, abs=1e-6), (path, key)


def test_the_worked_example_runs_in_openquake_and_its_damage_is_ours(tmp_path, monkeypatch):
    """docs/examples/openquake: the command it shows writes fragility.xml (the committed one is
    its output); OpenQuake's scenario damage of ten of each block under PGA 0.5 g gives, per
    block, ten times our probability of each damage state (to the export's 7 digits)."""
    python = _oq_python()
    work = tmp_path / "example"
    shutil.copytree(EXAMPLE, work)
    readme = (EXAMPLE / "README.md").read_text()
    command = re.search(r"^rockassess fragility .*$", readme, re.M).group(0)
    args = command.split()[1:]
    args[args.index("--openquake") + 1] = str(work / "fragility.xml")
    args[args.index("--out") + 1] = str(tmp_path / "fragility")
    monkeypatch.chdir(ROOT)  # the command's paths are the clone's
    with pytest.raises(SystemExit) as exit_info:
        main([*args, "--executor", "serial", "--no-plots"])
    assert exit_info.value.code == 0
    committed = ET.parse(EXAMPLE / "fragility.xml").getroot()
    written = ET.parse(work / "fragility.xml").getroot()
    for a, b in zip(committed.iter(), written.iter(), strict=True):  # the committed file is its output
        assert a.tag == b.tag and a.attrib.keys() == b.attrib.keys()
        for key in ("mean", "stddev", "minIML", "maxIML"):
            if key in a.attrib:
                assert float(a.attrib[key]) == pytest.approx(float(b.attrib[key]), rel=1e-9)
    done = _oq(
        python, "from openquake.commands.__main__ import oq; oq()", work, "run", "job.ini", "--exports", "csv"
    )
    assert done.returncode == 0, (done.stdout[-2000:], done.stderr[-3000:])
    (table,) = (work / "out").glob("avg_damages-rlz-000_*.csv")
    lines = [line for line in table.read_text().splitlines() if not line.startswith("#")]
    header, *rows = [line.split(",") for line in lines]
    data = json.loads((tmp_path / "fragility" / "fragility.json").read_text())
    by_taxonomy = {b["taxonomy"]: b for b in data["blocks"]}
    pga = float((EXAMPLE / "gmf.csv").read_text().splitlines()[1].split(",")[-1])
    assert pga in data["levels"]
    assert header[4:] == [
        f"structural-{s}" for s in ["no_damage", "theta_gt_0p1", "theta_gt_0p5", "theta_gt_1", "overturn"]
    ]
    assert sorted(row[1] for row in rows) == sorted(by_taxonomy)
    for row in rows:
        poes = [probability(s, pga) for s in by_taxonomy[row[1]]["limit_states"]]
        shares = [1 - poes[0], *(a - b for a, b in zip(poes, poes[1:], strict=False)), poes[-1]]
        assert [float(x) for x in row[4:]] == pytest.approx([10 * x for x in shares], abs=5e-6 * 10), row


@pytest.mark.parametrize("taxonomy", ["two words", "it's", "#1", "ümlaut"])
def test_a_taxonomy_openquake_cannot_hold_is_refused_in_the_scene(tmp_path, capsys, taxonomy):
    scene = tmp_path / "scene.toml"
    scene.write_text((EXAMPLE / "scene.toml").read_text().replace('"tomb"', json.dumps(taxonomy), 1))
    with pytest.raises(SystemExit) as exit_info:
        main(
            [
                "fragility",
                str(RECORDS[0]),
                "--scene",
                str(scene),
                "--levels",
                "0.2,0.4",
                "--out",
                str(tmp_path / "out"),
            ]
        )
    assert exit_info.value.code == 2
    err = [line for line in capsys.readouterr().err.splitlines() if "error" in line]
    assert len(err) == 1 and "taxonomy must be printable ASCII without spaces" in err[0], err


_HAZARD = "#,,,,\"investigation_time=50.0, imt='PGA'\"\nlon,lat,depth,{header}\n23.70,38.00,0.0,{poes}\n"
_CLASSICAL_DAMAGE = """[general]
description = Classical damage of the example's blocks over a power-law hazard curve
calculation_mode = classical_damage
[hazard]
hazard_curves_csv = hazard.csv
investigation_time = 50.0
risk_investigation_time = 50.0
continuous_fragility_discretization = {n}
reference_vs30_value = 800.0
[exposure]
exposure_file = exposure.xml
[fragility]
structural_fragility_file = fragility.xml
[export]
export_dir = out
"""


def test_openquake_classical_damage_of_our_model_is_rockassess_risk(exported, tmp_path):
    """OpenQuake's own classical_damage on the NRML that fragility --openquake wrote and an
    OpenQuake hazard-curve CSV gives, for ten of each block, ten times the damage-state
    probabilities of `rockassess risk` on the same files (and on fragility.json itself)."""
    import numpy as np

    from rockassess.risk.analysis import risk

    python = _oq_python()
    data, xml = exported["pga"]
    work = tmp_path / "cd"
    work.mkdir()
    shutil.copy(xml, work / "fragility.xml")
    shutil.copy(EXAMPLE / "exposure.xml", work / "exposure.xml")
    levels = np.linspace(data["levels"][0], data["levels"][-1], 13)
    poes = -np.expm1(-2e-4 * levels**-2.2 * 50.0)
    (work / "hazard.csv").write_text(
        _HAZARD.format(
            header=",".join(f"poe-{x:.12g}" for x in levels), poes=",".join(f"{p:.9E}" for p in poes)
        )
    )
    (work / "job.ini").write_text(_CLASSICAL_DAMAGE.format(n=levels.size))
    done = _oq(
        python, "from openquake.commands.__main__ import oq; oq()", work, "run", "job.ini", "--exports", "csv"
    )
    assert done.returncode == 0, (done.stdout[-2000:], done.stderr[-3000:])
    (table,) = (work / "out").glob("damages-rlz-000_*.csv")
    lines = [line for line in table.read_text().splitlines() if not line.startswith("#")]
    header, *rows = [line.split(",") for line in lines]
    ours = {b.taxonomy: b for b in risk(work / "fragility.xml", work / "hazard.csv", 50.0).sites[0].blocks}
    direct = {b.taxonomy: b for b in risk(data, work / "hazard.csv", 50.0).sites[0].blocks}
    assert sorted(row[1] for row in rows) == sorted(ours)
    for row in rows:
        mine = list(ours[row[1]].damage_states.values())
        assert [float(x) for x in row[4:]] == pytest.approx([10 * x for x in mine], abs=1e-5), row
        assert list(direct[row[1]].damage_states.values()) == pytest.approx(mine, abs=1e-12)
