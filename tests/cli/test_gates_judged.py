"""A --fail-on that the run cannot judge is refused before any work, in one line (exit 2): a gate
that cannot trip would pass every CI run."""

import shutil
from pathlib import Path

import pytest

import rockassess as ra
from rockassess.assess import gates
from rockassess.cli import main
from rockassess.model.codec import typed

REPO = Path(ra.__file__).resolve().parents[1]


@pytest.fixture()
def here(tmp_path, monkeypatch):
    for suffix in ("mseed", "xml"):
        shutil.copy(REPO / "records" / f"synthetic_ricker.{suffix}", tmp_path / f"rec.{suffix}")
    (tmp_path / "verdicts.toml").write_text('outputs = ["blocks"]\n[[block]]\nname = "a"\nb = 0.2\nh = 1.0\n')
    monkeypatch.chdir(tmp_path)
    return tmp_path


CASES = [
    (
        "probability without the surrogate output",
        ["evaluate", "rec.mseed", "--scene", "verdicts.toml", "--fail-on", "probability:0.5"],
        "computes none (add surrogate to the scene's outputs)",
    ),
    (
        "a fragility limit state the analysis does not fit",
        ["fragility", "rec.mseed", "--scene", "verdicts.toml", "--levels", "0.1,0.2"]
        + ["--fail-on", "theta>0.3@0.2:0.1"],
        "limit state 'theta>0.3'; this analysis fits theta>0.1, theta>0.5, theta>1, overturn",
    ),
]


@pytest.mark.parametrize("what, argv, needle", CASES, ids=[c[0] for c in CASES])
def test_a_gate_that_cannot_be_judged_is_refused_before_work(what, argv, needle, here, capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(argv)
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if "note:" not in line and line.strip()]
    assert exit_info.value.code == 2 and len(lines) == 1 and needle in lines[0], err
    assert sorted(p.name for p in here.iterdir()) == ["rec.mseed", "rec.xml", "verdicts.toml"]


def test_help_texts_come_from_the_code_s_own_tables(capsys):
    def help_of(command):
        with pytest.raises(SystemExit):
            main([command, "--help"])
        text = " ".join(capsys.readouterr().out.replace("│", " ").split())
        return text.replace("- ", "-")  # rich wraps lines at hyphens: map-share>X may end a line at map-

    evaluate = help_of("evaluate")
    for gate in gates.CONDITIONS:
        assert gate in evaluate, gate
        gates.evaluate_condition(gate.replace("X", "0.5"), scene=True)  # each one the code accepts
    names = {c.partition(">")[0] for c in gates.CONDITIONS}  # the table and the parser's sets agree
    assert names == {*gates._SCENE_CONDITIONS, *gates._SUMMARY_KEYS}
    for command in ("campaign", "fragility"):  # they take no --process, so their help names none
        assert "--process" not in help_of(command), command


@pytest.mark.filterwarnings("ignore::rockassess.io.records.DroppedComponentWarning")
def test_each_case_s_verdict_is_recorded_and_junit_reads_it(here):
    import json

    (here / "pier.toml").write_text(
        'outputs = ["blocks"]\n[[block]]\nname = "pier"\nb = 0.15\nh = 1.5\n'
        '[[block]]\nname = "plinth"\nb = 0.5\nh = 0.6\n'
    )
    with pytest.raises(SystemExit) as exit_info:
        main(
            [
                "evaluate",
                "rec.mseed",
                "--scene",
                "pier.toml",
                "--fail-on",
                "overturn",
                "--no-plots",
                "--out",
                "o",
            ]
        )
    assert exit_info.value.code == 1
    report = json.loads((here / "o" / "report.json").read_text())
    tripped = [
        (c["name"], b["name"], b["fail_on_tripped"])
        for c in report["components"]
        for b in c["blocks"]
        if "fail_on_tripped" in b
    ]
    assert tripped and all(b == "pier" and why.startswith("overturns") for _, b, why in tripped)
    junit = (here / "o" / "junit.xml").read_text()
    assert f'failures="{len(tripped)}"' in junit and junit.count("<failure") == len(tripped)
    condition = gates.evaluate_condition("overturn")
    assert isinstance(condition, gates.Condition) and condition.judge(typed(report))
