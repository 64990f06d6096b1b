"""What CI reads agrees with the exit code: campaign --fail-on and junit, failed records, a Dask
run without workers (bounded, partial results written; a scheduler that does not answer is in
test_found), bad input's junit, and the step summary's images."""

import json
import subprocess
import time
from pathlib import Path

import pytest
from conftest import script
from typer.testing import CliRunner

import rockassess as ra
from rockassess.cli import app

REPO = Path(ra.__file__).resolve().parents[1]
EXAMPLE = str(REPO / "records" / "synthetic_ricker.mseed")
SCENE = str(REPO / "records" / "scene_example.toml")
runner = CliRunner()


def _junit_counts(path: Path) -> dict:
    head = path.read_text().splitlines()[1]
    return {k: int(head.split(f'{k}="')[1].split('"')[0]) for k in ("tests", "failures", "errors")}


@pytest.mark.filterwarnings("ignore::rockassess.io.records.DroppedComponentWarning")
def test_campaign_fail_on_trips_exactly_on_the_overturned_blocks(tmp_path):
    gated = runner.invoke(
        app,
        [
            "campaign",
            EXAMPLE,
            "--scene",
            SCENE,
            "--fail-on",
            "overturn",
            "--workers",
            "1",
            "--out",
            str(tmp_path / "g"),
        ],
    )
    assert gated.exit_code == 1, gated.output
    data = json.loads((tmp_path / "g" / "campaign.json").read_text())
    overturned = [
        b for c in data["records"][0]["report"]["components"] for b in c["blocks"] if b["overturned"]
    ]
    assert overturned and data["fail_on"]["met"] and len(data["fail_on"]["tripped_by"]) >= 1
    counts = _junit_counts(tmp_path / "g" / "junit.xml")
    assert counts["failures"] == len(overturned) and counts["errors"] == 0
    plain = runner.invoke(
        app, ["campaign", EXAMPLE, "--scene", SCENE, "--workers", "1", "--out", str(tmp_path / "p")]
    )
    assert plain.exit_code == 0, plain.output
    assert _junit_counts(tmp_path / "p" / "junit.xml")["failures"] == 0  # without --fail-on nothing fails
    bad = runner.invoke(
        app,
        ["campaign", EXAMPLE, "--scene", SCENE, "--fail-on", "probability>0.5", "--out", str(tmp_path / "b")],
    )
    assert bad.exit_code == 2 and "takes 'overturn'" in bad.output


@pytest.mark.filterwarnings("ignore::rockassess.io.records.DroppedComponentWarning")
def test_a_record_that_fails_makes_the_campaign_exit_2_after_writing_the_rest(tmp_path):
    broken = tmp_path / "broken.csv"
    broken.write_text("not a record\n")
    res = runner.invoke(
        app,
        ["campaign", EXAMPLE, str(broken), "--scene", SCENE, "--workers", "1", "--out", str(tmp_path / "c")],
    )
    assert res.exit_code == 2 and "could not be assessed" in res.output and "Traceback" not in res.output
    data = json.loads((tmp_path / "c" / "campaign.json").read_text())
    assert data["records"][0]["ok"] and not data["records"][1]["ok"]
    assert _junit_counts(tmp_path / "c" / "junit.xml")["errors"] == 1


@pytest.fixture()
def no_worker_scheduler():
    distributed = pytest.importorskip("distributed")
    cluster = distributed.LocalCluster(n_workers=0, processes=True, dashboard_address=None)
    yield cluster.scheduler_address
    cluster.close()


def test_a_dask_campaign_without_workers_stops_in_bounded_time_with_partial_results(
    tmp_path, no_worker_scheduler
):
    exe = script("rockassess")
    t0 = time.perf_counter()
    res = subprocess.run(
        [
            exe,
            "campaign",
            EXAMPLE,
            "--scene",
            SCENE,
            "--executor",
            "dask",
            "--scheduler",
            no_worker_scheduler,
            "--worker-timeout",
            "3",
            "--out",
            str(tmp_path / "d"),
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert time.perf_counter() - t0 < 60
    assert res.returncode == 2 and "Traceback" not in res.stderr
    assert "no live Dask worker" in res.stderr
    data = json.loads((tmp_path / "d" / "campaign.json").read_text())
    assert data["failed"] == [EXAMPLE] and "--worker-timeout" in data["records"][0]["error"]
    assert _junit_counts(tmp_path / "d" / "junit.xml")["errors"] == 1


@pytest.mark.filterwarnings("ignore::rockassess.io.records.DroppedComponentWarning")
def test_bad_input_leaves_one_error_case_in_junit_and_no_stale_report(tmp_path):
    out = tmp_path / "r"
    ok = runner.invoke(app, ["evaluate", EXAMPLE, "--grid-size", "4", "--no-plots", "--out", str(out)])
    assert ok.exit_code == 0 and (out / "report.json").exists()
    broken = tmp_path / "broken.csv"
    broken.write_text("not a record\n")
    bad = runner.invoke(app, ["evaluate", str(broken), "--out", str(out)])
    assert bad.exit_code == 2
    assert sorted(p.name for p in out.iterdir() if not p.name.startswith(".")) == ["junit.xml"]
    counts = _junit_counts(out / "junit.xml")
    assert counts == {"tests": 1, "failures": 0, "errors": 1}
    assert "broken.csv" in (out / "junit.xml").read_text()


@pytest.mark.filterwarnings("ignore::rockassess.io.records.DroppedComponentWarning")
def test_the_step_summary_has_no_unresolvable_images(tmp_path, monkeypatch):
    summary = tmp_path / "summary.md"
    monkeypatch.setenv("GITHUB_STEP_SUMMARY", str(summary))
    res = runner.invoke(app, ["evaluate", EXAMPLE, "--grid-size", "4", "--out", str(tmp_path / "r")])
    assert res.exit_code == 0
    text = summary.read_text()
    assert "![" not in text and "Plots are in the report folder" in text
    assert "![" in (tmp_path / "r" / "report.md").read_text()  # the report itself links them
