"""The command line: JSON on stdout alone, human output on stderr, one-line errors with exit 2."""

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from rockassess.cli import app, main

runner = CliRunner()
EXAMPLE = str(Path(__file__).resolve().parents[2] / "records" / "synthetic_ricker.mseed")


def test_help_lists_the_commands():
    res = runner.invoke(app, ["--help"])
    assert res.exit_code == 0
    for cmd in ("simulate", "spectrum", "plugins"):
        assert cmd in res.output


def test_simulate_json_is_machine_output_alone():
    res = runner.invoke(
        app,
        [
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
    )
    assert res.exit_code == 0, res.stderr
    data = json.loads(res.stdout)
    assert data["schema_version"] == 1
    assert data["overturned"] is True and data["mode"] == 1
    assert data["block"]["alpha_c_g"] == pytest.approx(0.25)


def test_spectrum_table_json_and_plot(tmp_path):
    png = tmp_path / "spec.png"
    res = runner.invoke(
        app,
        [
            "spectrum",
            "--pulse",
            "sine",
            "--alpha-c",
            "0.25",
            "--p",
            "2.14",
            "--r",
            "0.8",
            "--omega-ratio",
            "0.5:8:0.25",
            "--json",
            "--plot",
            str(png),
        ],
    )
    assert res.exit_code == 0, res.stderr
    data = json.loads(res.stdout)
    assert len(data["spectrum"]) == 31
    first = data["spectrum"][2]  # w/p = 1
    assert first["omega_ratio"] == 1.0 and first["bands"][0]["mode"] == 1
    assert png.stat().st_size > 10_000 and png.read_bytes()[:4] == b"\x89PNG"
    human = runner.invoke(
        app, ["spectrum", "--pulse", "rect", "--alpha-c", "0.25", "--p", "2.14", "--omega-ratio", "1,2"]
    )
    # human output on stdout (it was stderr): the table, no JSON
    assert human.exit_code == 0 and "Overturning" in human.stdout
    assert not human.stdout.lstrip().startswith("{")


def test_plugins_json_lists_builtins():
    res = runner.invoke(app, ["plugins", "--json"])
    assert res.exit_code == 0
    names = {(p["kind"], p["name"]) for p in json.loads(res.stdout)["plugins"]}
    assert {("pulse", "tricker"), ("solver", "exact"), ("solver", "closed-form")} <= names


@pytest.mark.parametrize(
    "argv, needle",
    [
        (
            ["simulate", "--pulse", "sine", "--amplitude", "x", "--frequency", "1", "--b", "1", "--h", "2"],
            "--amplitude",
        ),
        (
            ["simulate", "--pulse", "nope", "--amplitude", "1", "--frequency", "1", "--b", "1", "--h", "2"],
            "installed",
        ),
        (["simulate", "--pulse", "sine", "--amplitude", "1", "--frequency", "1", "--b", "1"], "--b and --h"),
        (
            ["simulate", "--pulse", "sine", "--amplitude", "1", "--frequency", "-1", "--b", "1", "--h", "2"],
            "frequency",
        ),
        (
            [
                "simulate",
                "--pulse",
                "sine",
                "--amplitude",
                "1",
                "--frequency",
                "1",
                "--b",
                "1",
                "--h",
                "2",
                "--r",
                "2",
            ],
            "restitution",
        ),
        (
            ["spectrum", "--pulse", "sine", "--alpha-c", "0.2", "--p", "2", "--omega-ratio", "3:1:1"],
            "START:STOP:STEP",
        ),
        (["spectrum", "--pulse", "sine", "--alpha-c", "0.2", "--p", "2", "--plot", "x.pdf"], ".png"),
        (["spectrum", "--pulse", "sine", "--alpha-c", "0.2", "--p", "2", "--shape", "cycles"], "KEY=NUMBER"),
        (["nosuchcommand"], "No such command"),
    ],
)
def test_bad_input_is_one_line_exit_2(argv, needle, capsys):
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    lines = [line for line in captured.err.splitlines() if line.strip()]
    assert len(lines) == 1 and needle in lines[0] and "Traceback" not in captured.err


def test_inspect_a_bundled_example_json_and_plot(tmp_path):
    png = tmp_path / "traces.png"
    res = runner.invoke(app, ["inspect", EXAMPLE, "--json", "--plot", str(png)])
    assert res.exit_code == 0, res.stderr
    data = json.loads(res.stdout)
    east = data["records"][0]
    assert east["component"] == "E" and east["npts"] == 3001
    assert east["pga_g"] == pytest.approx(0.31, abs=0.01)
    assert {"pgv_cm_s", "pgd_cm", "arias_m_s", "d5_95_s", "provenance"} <= set(east)
    assert png.read_bytes()[:4] == b"\x89PNG"


def test_the_console_script_is_main_with_the_collector_set_for_a_short_process(monkeypatch, capsys):
    """The installed script calls console(): main's exit code and output unchanged, the garbage
    collector's thresholds raised and what lives at the end frozen (restored here)."""
    import gc
    import tomllib

    from rockassess.cli import console

    scripts = tomllib.loads((Path(__file__).resolve().parents[2] / "pyproject.toml").read_text())
    assert scripts["project"]["scripts"]["rockassess"] == "rockassess.cli:console"
    saved = gc.get_threshold()
    monkeypatch.setattr("sys.argv", ["rockassess", "nosuchcommand"])
    try:
        with pytest.raises(SystemExit) as exc:
            console()
        assert exc.value.code == 2 and "No such command" in capsys.readouterr().err
        assert gc.get_threshold()[0] == 50_000 and gc.get_freeze_count() > 0
    finally:
        gc.unfreeze()
        gc.set_threshold(*saved)
