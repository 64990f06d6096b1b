"""Plugin authors and campaigns: the contract kit, the out-of-tree example plugin, Dask scale-out."""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import rockassess as ra
from rockassess import registry
from rockassess.assess.campaign import run_campaign
from rockassess.cli import app
from rockassess.io.synthetic import synthetic_motion
from rockassess.testing import assert_plugin_ok, check_plugin, check_pulse

REPO = Path(__file__).resolve().parents[2]
EXAMPLE = REPO / "plugins" / "examples" / "rockassess-mp-pulse"


@pytest.mark.parametrize(
    "kind, name",
    [
        (k, n)
        for k in ("pulse", "solver", "surrogate", "reader")
        for n in (
            "sine",
            "cosine",
            "ricker",
            "tricker",
            "rect",
            "exact",
            "linear",
            "closed-form",
            "paper-mlp",
            "rocknet",
            "obspy",
            "peer-at2",
            "cosmos",
            "text",
        )
        if n in registry.names(k)
    ],
)
def test_every_builtin_obeys_its_contract(kind, name):
    sample = REPO / "records" / "synthetic_ricker.mseed" if name == "obspy" else None
    assert_plugin_ok(kind, name, **({"sample": sample} if sample else {}))


def test_the_kit_catches_a_broken_pulse():
    class Loud(ra.Pulse):
        """Peak twice the amplitude, and nonzero before its start."""

        name, formula = "loud", "a = 2 A sin(w t)"

        @property
        def duration_s(self):
            return 1.0 / self.frequency_hz

        def _unit_shape(self, s):
            return 2 * np.sin(self.omega * s), 2 * self.omega * np.cos(self.omega * s)

    failed = {c.name for c in check_pulse(Loud) if not c.passed}
    assert "samples" in failed


class Triangle(ra.Pulse):
    """A symmetric triangle: up to the amplitude at mid-duration, down to zero at the end."""

    name, formula = "triangle", "a = A (1 - |2 t / T - 1|), T = 1 / f"

    @property
    def duration_s(self):
        return 1.0 / self.frequency_hz

    def _unit_shape(self, s):
        x = s / self.duration_s
        up = x <= 0.5
        return np.where(up, 2 * x, 2 - 2 * x), np.where(up, 2.0, -2.0) / self.duration_s

    def _kinks(self):
        return [0.5 * self.duration_s]


def test_the_kit_accepts_a_valid_pulse_with_a_declared_kink():
    checks = {c.name: c for c in check_pulse(Triangle)}
    assert all(c.passed for c in checks.values()), [c.message for c in checks.values() if not c.passed]


def test_plugins_check_cli():
    ok = CliRunner().invoke(app, ["plugins", "check", "exact", "--json"])
    assert ok.exit_code == 0, ok.stderr
    data = json.loads(ok.stdout)
    assert data["kind"] == "solver" and data["passed"] and len(data["checks"]) == 4


@pytest.fixture(scope="module")
def example_plugin(tmp_path_factory):
    """Install the example distribution into a fresh folder on sys.path, as pip would into site-packages."""
    target = tmp_path_factory.mktemp("site")
    source = tmp_path_factory.mktemp("src") / EXAMPLE.name  # a copy: the build leaves no files in the repo
    shutil.copytree(EXAMPLE, source)
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "install",
            "--quiet",
            "--no-deps",
            "--no-build-isolation",
            "--target",
            str(target),
            str(source),
        ],
        check=True,
        capture_output=True,
    )
    sys.path.insert(0, str(target))
    registry.refresh()
    yield target
    sys.path.remove(str(target))
    for mod in [m for m in sys.modules if m.startswith("rockassess_mp_pulse")]:
        del sys.modules[mod]
    registry.refresh()


def test_example_plugin_is_discovered_and_passes_the_kit(example_plugin):
    assert "mavroeidis" in ra.pulse_names()
    info = registry.info("pulse", "mavroeidis")
    assert info.package == "rockassess-mp-pulse"
    assert all(c.passed for c in check_plugin("pulse", "mavroeidis"))


def test_example_plugin_works_in_simulate_spectrum_fit_and_evaluate(example_plugin, tmp_path):
    mp = ra.pulse("mavroeidis", amplitude=0.4, frequency=0.7, t0=2.0)
    res = ra.simulate(ra.Block.from_alpha_p(0.2, 2.0), mp)
    assert res.success and res.theta_max_ratio > 0
    spec = ra.overturning_spectrum("mavroeidis", 0.2, [1.0, 2.0], r=0.8, n_scan=60, a_max=6)
    assert np.all(np.isfinite(spec.min_amplification))
    rec = ra.Record(acc_g=mp.acceleration(0.01 * np.arange(1501)), dt=0.01, component="E")
    fit = ra.fit_pulse(rec, ["mavroeidis", "ricker"], cache=False)
    best = fit.fits[0]
    assert best["pulse"] == "mavroeidis" and best["frequency_hz"] == pytest.approx(0.7, rel=0.02)
    from rockassess.assess import pipeline as assess

    report = assess.evaluate([rec], outputs=["spectra"])
    assert report["components"][0]["fit"]["best"] == "mavroeidis"
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join([str(example_plugin), os.environ.get("PYTHONPATH", "")]),
    }
    cli = subprocess.run(
        [sys.executable, "-m", "rockassess.cli", "plugins", "check", "mavroeidis"],
        capture_output=True,
        text=True,
        env=env,
    )
    assert cli.returncode == 0, cli.stderr
    sim = subprocess.run(
        [
            sys.executable,
            "-m",
            "rockassess.cli",
            "simulate",
            "--pulse",
            "mavroeidis",
            "--amplitude",
            "0.4",
            "--frequency",
            "0.7",
            "--alpha-c",
            "0.2",
            "--p",
            "2",
            "--json",
        ],
        capture_output=True,
        text=True,
        env=env,
    )
    assert sim.returncode == 0 and json.loads(sim.stdout)["excitation"]["pulse"] == "mavroeidis"


SCENE = """outputs = ["blocks", "margin"]
[[block]]
name = "tall"
b = 0.15
h = 1.5
[[block]]
name = "squat"
b = 0.4
h = 0.6
"""


@pytest.mark.slow
def test_campaign_local_and_dask_give_identical_results(tmp_path):
    pytest.importorskip("dask.distributed")
    scene = tmp_path / "scene.toml"
    scene.write_text(SCENE)
    files = []
    for seed, name in enumerate(("ricker", "sine", "tricker")):
        pulse = ra.pulse(name, 0.3, 0.6, t0=2.0)
        acc = synthetic_motion(pulse, 10.0, 0.02, 0.08, seed=seed)
        path = tmp_path / f"r{seed}.csv"
        path.write_text("".join(f"{0.02 * i:.2f},{a:.8f}\n" for i, a in enumerate(acc)))
        files.append(path)
    broken = tmp_path / "broken.csv"
    broken.write_text("0.0,0.1\n0.02,nan\n0.04,0.2\n")
    files.append(broken)
    # the tricker record's velocity steps and never returns (an idealised pulse, not a recording):
    # the offset rule refuses it unless waived, as --allow-offset does
    options = {"read": {"units": "g"}, "evaluate": {}, "checks": {"allow_offset": True}}
    local = run_campaign(files, scene, "local", workers=2, options=options)
    dask = run_campaign(files, scene, "dask", workers=2, options=options)
    assert local["records"] == dask["records"]
    assert local["failed"] == [str(broken)] and "NaN" in local["records"][-1]["error"]
    assert all(r["ok"] for r in local["records"][:3])
    assert {row["record"] for row in local["summary"]} == {str(f) for f in files}


def test_campaign_cli_writes_the_combined_report(tmp_path):
    scene = tmp_path / "scene.toml"
    scene.write_text(SCENE)
    res = CliRunner().invoke(
        app,
        [
            "campaign",
            str(REPO / "records" / "synthetic_sine.mseed"),
            "--scene",
            str(scene),
            "--out",
            str(tmp_path / "c"),
            "--workers",
            "1",
            "--json",
        ],
    )
    assert res.exit_code == 0, res.stderr
    data = json.loads(res.stdout)
    assert data["summary"][0]["ok"] and (tmp_path / "c" / "campaign.md").exists()
    assert json.loads((tmp_path / "c" / "campaign.json").read_text())["records"] == data["records"]
