"""Bounds checked before work, and block sizes a person cannot get wrong."""

import pytest

import rockassess as ra
from rockassess.assess.scenes import load_scene
from rockassess.cli import main


def _fails(argv, needle, capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(argv)
    err = capsys.readouterr().err.strip()
    assert exit_info.value.code == 2 and len(err.splitlines()) == 1 and "Traceback" not in err, err
    assert needle in err, err


@pytest.mark.parametrize(
    "argv, needle",
    [
        (
            ["evaluate", "x.mseed", "--h-over-b", "1:1e15:1"],
            "gives 1,000,000,000,000,000 values; at most 100,000",
        ),
        (
            ["evaluate", "x.mseed", "--h-over-b", "2:12:0.01", "--inv-p", "0.1:1:0.001"],
            "exceeds the limit of 250,000",
        ),
        (
            [
                "spectrum",
                "--pulse",
                "sine",
                "--alpha-c",
                "0.2",
                "--p",
                "2",
                "--omega-ratio",
                "0.1:100:0.01",
                "--n-scan",
                "1000",
            ],
            "exceed the limit of 5,000,000 simulations",
        ),
        (
            ["spectrum", "--pulse", "sine", "--alpha-c", "0.2", "--p", "2", "--n-scan", "100000000"],
            "--n-scan",
        ),
        (["evaluate", "x.mseed", "--grid-size", "100000"], "--grid-size"),
    ],
)
def test_sizes_the_user_controls_are_bounded_before_work(argv, needle, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "x.mseed").write_bytes(
        (
            __import__("pathlib").Path(ra.__file__).parents[1] / "records" / "synthetic_ricker.mseed"
        ).read_bytes()
    )
    _fails(argv, needle, capsys)


def test_scenes_take_full_width_and_height(tmp_path):
    scene = tmp_path / "s.toml"
    scene.write_text(
        '[[block]]\nname = "cabinet"\nwidth = 0.6\nheight = 1.8\n[[block]]\nname = "same"\nb = 0.3\nh = 0.9\n'
    )
    a, b = (s.block for s in load_scene(scene).blocks)
    assert (a.b, a.h) == (0.3, 0.9) == (b.b, b.h)
    scene.write_text("[[block]]\nwidth = 0.6\nh = 0.9\n")
    with pytest.raises(
        ra.RockassessError, match="give either b and h .half-width, half-height, m., width and height"
    ):
        load_scene(scene)


def test_a_scene_has_a_bounded_number_of_blocks(tmp_path, monkeypatch):
    from rockassess.assess import scenes

    monkeypatch.setattr(scenes, "MAX_BLOCKS", 3)
    scene = tmp_path / "s.toml"
    scene.write_text("".join(f"[[block]]\nname = 'b{i}'\nb = 0.2\nh = 1\n" for i in range(4)))
    with pytest.raises(ra.RockassessError, match="4 blocks exceed the limit of 3 per scene"):
        load_scene(scene)


def test_the_cli_takes_full_width_and_height(capsys):
    argv = ["simulate", "--pulse", "sine", "--amplitude", "0.5", "--frequency", "1.25", "--width", "0.5"]
    with pytest.raises(SystemExit) as exit_info:
        main([*argv, "--height", "2", "--json"])
    assert exit_info.value.code == 0 and '"b_m": 0.25' in capsys.readouterr().out
    _fails([*argv, "--h", "2"], "--width and --height (full, in m)", capsys)


def test_solver_options_reach_the_solver_from_the_cli(capsys):
    import json

    argv = [
        "simulate",
        "--pulse",
        "sine",
        "--amplitude",
        "0.3",
        "--frequency",
        "1.25",
        "--b",
        "0.25",
        "--h",
        "1",
        "--json",
    ]  # a survivor: its theta_max shows the accuracy
    with pytest.raises(SystemExit):
        main([*argv, "--solver-option", "rtol=1e-13", "--solver-option", "max_steps=100000"])
    strict = json.loads(capsys.readouterr().out)["theta_max_ratio"]
    with pytest.raises(SystemExit):  # a coarse cubic forcing: close, and not the same
        main([*argv, "--solver-option", "nodes_per_period=4", "--solver-option", "degree=3"])
    coarse = json.loads(capsys.readouterr().out)["theta_max_ratio"]
    assert strict != coarse and strict == pytest.approx(0.1496511, rel=1e-6)  # the settings took effect
    with pytest.raises(SystemExit):
        main([*argv, "--solver-option", "bogus=1"])
    assert "ignores option(s) bogus" in capsys.readouterr().err
    _fails([*argv, "--solver-option", "rtol"], "--solver-option expects KEY=NUMBER", capsys)


def test_options_that_do_not_apply_are_named(shared_dir, capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["inspect", str(shared_dir / "records" / "RSN1158_KOCAELI_DZC180.AT2"), "--units", "g"])
    assert exit_info.value.code == 0
    assert "--units does not apply to PEER AT2" in capsys.readouterr().err


def test_quiet_silences_messages_not_errors(capsys):
    example = str(__import__("pathlib").Path(ra.__file__).parents[1] / "records" / "synthetic_ricker.mseed")
    with pytest.raises(SystemExit) as exit_info:
        main(["--quiet", "inspect", example])
    assert exit_info.value.code == 0 and capsys.readouterr().err == ""
    _fails(["--quiet", "inspect", "no-such-file.mseed"], "no such file", capsys)


def test_the_first_run_says_it_compiles(monkeypatch, capsys):
    from rockassess_plugins.solvers.exact import ExactSolver

    monkeypatch.setattr(ExactSolver, "compiled", lambda self: False)
    with pytest.raises(SystemExit) as exit_info:
        main(
            [
                "simulate",
                "--pulse",
                "sine",
                "--amplitude",
                "0.3",
                "--frequency",
                "1.25",
                "--b",
                "0.25",
                "--h",
                "1",
            ]
        )
    assert exit_info.value.code == 0
    assert "compiling the exact solver (first run only" in capsys.readouterr().err
    monkeypatch.undo()
    assert isinstance(ExactSolver().compiled(), bool)


@pytest.mark.parametrize(
    "argv",
    [
        [
            "spectrum",
            "--pulse",
            "sine",
            "--alpha-c",
            "0.2",
            "--p",
            "2",
            "--omega-ratio",
            "0.1:100:0.01",
            "--n-scan",
            "1000",
        ],
        ["fragility", "no-such-record.AT2", "--scene", "scene.toml", "--levels", "0.1,0.2"],
    ],
)
def test_a_bad_request_on_a_first_run_is_one_line_before_any_compiling(argv, capsys, tmp_path, monkeypatch):
    """On a fresh machine (the kernels not yet compiled) a request refused before any work is
    still one line: the compiling notice comes after the checks, never before the error."""
    from rockassess_plugins.solvers.exact import ExactSolver

    monkeypatch.chdir(tmp_path)
    (tmp_path / "scene.toml").write_text('[[block]]\nname = "pier"\nb = 0.15\nh = 1.5\n')
    monkeypatch.setattr(ExactSolver, "compiled", lambda self: False)
    with pytest.raises(SystemExit) as exit_info:
        main(argv)
    err = capsys.readouterr().err.strip().splitlines()
    assert exit_info.value.code == 2 and len(err) == 1 and "compil" not in err[0], err
