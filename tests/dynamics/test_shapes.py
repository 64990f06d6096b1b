"""The shapes other work builds on: motions, the kernel output layout, capabilities, stages."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import script

import rockassess as ra
from rockassess import registry
from rockassess.assess import pipeline as assess
from rockassess.io.components import azimuth_from_name
from rockassess.io.records import Motion, group_motions

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "records" / "synthetic_ricker.mseed"


def test_the_example_is_one_motion_with_azimuths_and_a_vertical():
    (motion,) = ra.read_motion(EXAMPLE)
    assert [r.component for r in motion.horizontals] == ["E", "N"] and motion.vertical.component == "Z"
    assert motion.azimuths_deg() == [90.0, 0.0] and not motion.assumed_azimuths
    east, north = motion.horizontals
    np.testing.assert_allclose(motion.along(90.0).acc_g, east.acc_g, atol=1e-15)
    np.testing.assert_allclose(motion.along(0.0).acc_g, north.acc_g, atol=1e-15)
    # rotating the azimuth by 90 degrees swaps the roles of the components
    theta = 30.0
    a, b = motion.along(theta).acc_g, motion.along(theta + 90.0).acc_g
    t = np.radians(theta)
    np.testing.assert_allclose(a, north.acc_g * np.cos(t) + east.acc_g * np.sin(t), atol=1e-15)
    np.testing.assert_allclose(b, -north.acc_g * np.sin(t) + east.acc_g * np.cos(t), atol=1e-15)
    np.testing.assert_allclose(motion.along(theta + 180.0).acc_g, -a, atol=1e-15)


def test_two_peer_files_of_one_station_are_a_pair(shared_dir):
    files = sorted((shared_dir / "records").glob("RSN1158_KOCAELI_DZC*.AT2"))
    (motion,) = ra.read_motion(files)
    assert motion.azimuths_deg() == [180.0, 270.0] and motion.vertical is None
    assert len(ra.read_record(files)) == 2  # read_record keeps giving one Record per component


def test_unknown_azimuths_are_assumed_and_said():
    acc = np.sin(np.linspace(0, 6, 300))
    one = ra.Record(acc_g=acc, dt=0.01, component="1", station="S", source="x")
    two = ra.Record(acc_g=0.5 * acc, dt=0.01, component="2", station="S", source="x")
    (motion,) = group_motions([one, two])
    assert motion.assumed_azimuths and motion.azimuths_deg() == [0.0, 90.0]
    assert "assumed 0 and 90" in motion.along(45.0).provenance[-1]


@pytest.mark.parametrize(
    "name, azimuth",
    [
        ("HNE", 90.0),
        ("EW", 90.0),
        ("NS", 0.0),
        ("180", 180.0),
        ("H-E04230", 230.0),
        ("1", None),
        ("FN", None),
        ("UD", None),
    ],
)
def test_azimuths_from_component_names(name, azimuth):
    assert azimuth_from_name(name) == azimuth


def test_evaluate_takes_motions_and_assesses_their_horizontals():
    motions = ra.read_motion(EXAMPLE)
    report = assess.evaluate(motions, outputs=["exact-map"], h_over_b=[4.0, 8.0], inv_p_s=[0.5])
    assert [c["component"] for c in report["components"]] == ["E", "N"]
    assert [c["record"]["azimuth_deg"] for c in report["components"]] == [90.0, 0.0]


class _ExtraOutputSolver(ra.Solver):
    """The exact solver plus one per-block output it declares nowhere else."""

    name = "extra"
    options = {}

    def solve(self, blocks, excitation, scale, t_eval, **options):
        raw = registry.instance("solver", "exact").solve(blocks, excitation, scale, t_eval)
        raw["friction_ratio"] = np.full(len(blocks), 0.25)
        return raw


def test_simulate_passes_every_per_block_output_through():
    blocks = ra.Blocks([0.2, 0.25], [2.0, 2.0], [0.8, 0.8])
    res = ra.simulate(blocks, ra.pulse("ricker", 0.4, 0.8), _ExtraOutputSolver)
    np.testing.assert_array_equal(res.friction_ratio, [0.25, 0.25])
    one = ra.simulate(ra.Block(b=0.2, h=1.0), ra.pulse("ricker", 0.4, 0.8), _ExtraOutputSolver())
    assert one.friction_ratio == 0.25  # squeezed for a single block like every output


def test_blocks_that_never_lift_get_the_declared_outputs_and_nan_for_the_undeclared():
    """The house issue, solver outputs: simulate answers the blocks a record cannot lift without
    the solver; their outputs are the solver's declared at-rest values (friction ratio 0), and
    an output it declares nowhere is NaN there ("not computed"), never a plausible 0."""

    class Undeclared(_ExtraOutputSolver):
        name = "undeclared"
        at_rest = {"friction_ratio": 0.0}

        def solve(self, blocks, excitation, scale, t_eval, **options):
            raw = super().solve(blocks, excitation, scale, t_eval)
            raw["needs_review"] = np.ones(len(blocks), bool)
            return raw

    rec = ra.Record(acc_g=0.3 * np.sin(np.linspace(0, 20, 2001)), dt=0.01, component="X")
    blocks = ra.Blocks([0.1, 0.5], [2.0, 2.0], [0.8, 0.8])  # tan(0.5) > 0.3 g: the second never lifts
    exact = ra.simulate(blocks, rec, "exact")
    assert exact.friction_ratio[1] == 0.0 and exact.steps[1] == 0 and exact.t_quiet[1] == 0.0
    assert exact.friction_ratio[0] > 0
    odd = ra.simulate(blocks, rec, Undeclared)
    assert odd.friction_ratio.tolist() == [0.25, 0.0]  # as it declares
    assert odd.needs_review[0] == 1 and np.isnan(odd.needs_review[1])


def test_the_kernel_layout_is_declared_once():
    from rockassess_plugins.solvers import _common_kernel as k

    names = [name for name, _, _, _ in k.BLOCK_OUTPUTS]
    assert list(k.BLOCK_DTYPE.names) == names
    res = ra.simulate(ra.Blocks([0.2], [2.0], [0.8]), ra.pulse("sine", 0.5, 1.0))
    for name in names:
        assert (name if name != "theta_max" else "theta_max_ratio") in res


def test_capabilities_are_declared_and_refusals_say_why():
    exact = registry.instance("solver", "exact")
    closed = registry.instance("solver", "closed-form")
    assert exact.capabilities.uplift == "tan(theta_c)" and closed.capabilities.uplift == "theta_c"
    assert closed.uplift_acceleration(0.2) == pytest.approx(0.2)
    assert exact.uplift_acceleration(0.2) == pytest.approx(np.tan(0.2))
    rec = ra.read_record(EXAMPLE, component="E")[0]
    with pytest.raises(ra.UnsupportedCaseError, match="does not integrate a record .published criteria"):
        ra.simulate(ra.Block(b=0.2, h=1.0), rec, "closed-form")
    with pytest.raises(ra.UnsupportedCaseError, match="not time histories"):
        ra.simulate(ra.Block(b=0.2, h=1.0), ra.pulse("rect", 0.5, 1.0), "closed-form", t_eval=[0.5])


def test_blocks_that_cannot_lift_are_answered_without_the_solver():
    calls = []

    class Counting(ra.Solver):
        name = "counting"

        def solve(self, blocks, excitation, scale, t_eval, **options):
            calls.append(len(blocks))
            return registry.instance("solver", "exact").solve(blocks, excitation, scale, t_eval)

    rec = ra.read_record(EXAMPLE, component="E")[0]
    blocks = ra.Blocks(np.arctan([0.05, 0.1, 0.9, 1.0]), [2.0] * 4, [0.8] * 4)  # the last two stocky
    res = ra.simulate(blocks, rec, Counting)
    full = ra.simulate(blocks, rec, "exact")
    assert calls == [2]
    for key in ("overturned", "impacts", "theta_max_ratio", "status", "steps", "t_quiet"):
        np.testing.assert_array_equal(res[key], full[key])
    assert np.isnan(res.t_uplift[2:]).all() and np.isfinite(res.t_uplift[:2]).all()


def test_report_data_hold_no_objects_and_fail_on_is_decided_in_the_library():
    rec = ra.read_record(EXAMPLE, component="E")[0]
    report = assess.evaluate(
        [rec], outputs=["exact-map"], h_over_b=[4.0, 8.0], inv_p_s=[0.5, 1.0], fail_on="map-share>0"
    )
    json.dumps(report, allow_nan=True)  # plain data only: no default= needed
    assert report.artefacts[0]["record"] is rec
    assert report["fail_on"]["condition"] == "map-share>0"
    assert report["fail_on"]["met"] == bool(np.any(report["components"][0]["map"]["exact_overturned"]))
    assert set(report["skipped"]) >= {"no_uplift_blocks", "integrated_blocks", "not_computed"}


def test_motion_needs_a_component():
    with pytest.raises(ra.RockassessError):
        Motion(())


def test_the_tree_is_ruff_clean():
    ruff = script("ruff")
    if ruff is None:
        pytest.skip("ruff is not installed (it comes with the test extra)")
    out = subprocess.run([ruff, "check", str(ROOT)], capture_output=True, text=True, cwd=ROOT)
    assert out.returncode == 0, out.stdout[-3000:]
    # and formatted by ruff's formatter (the house issue, item 5): `ruff format .` before a commit
    out = subprocess.run([ruff, "format", "--check", str(ROOT)], capture_output=True, text=True, cwd=ROOT)
    assert out.returncode == 0, out.stdout[-3000:]


def test_the_vendored_dop853_tableau_is_scipys():
    from rockassess_plugins.solvers import _dop853_tableau as t
    from scipy.integrate._ivp import dop853_coefficients as d

    n = d.N_STAGES
    assert n == t.STAGES
    for ours, theirs in ((t.A, d.A[:n, :n]), (t.B, d.B), (t.C, d.C[:n]), (t.E3, d.E3), (t.E5, d.E5)):
        np.testing.assert_array_equal(ours, theirs)


def test_import_is_lazy():
    code = "import sys, rockassess; print('scipy' in sys.modules, 'numba' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "False"]


def test_the_orientation_envelope_covers_every_angle_and_both_components(tmp_path):
    (motion,) = ra.read_motion(EXAMPLE)
    hb, ip = np.linspace(3, 12, 8), np.linspace(0.2, 1.0, 8)
    report = assess.evaluate([motion], outputs=["exact-map"], h_over_b=hb, inv_p_s=ip, orientations=2)
    o = report["orientation"]
    assert o["azimuths_deg"] == [0.0, 90.0] and not o["azimuths_assumed"]
    east, north = (np.asarray(c["map"]["exact_overturned"]) for c in report["components"][:2])
    at = np.asarray(o["overturned"])
    np.testing.assert_array_equal(at[0], north)  # azimuth 0 is the N component, 90 the E one
    np.testing.assert_array_equal(at[1], east)
    envelope = np.asarray(o["envelope_overturned"])
    np.testing.assert_array_equal(envelope, north | east)
    four = assess.evaluate([motion], outputs=["exact-map"], h_over_b=hb, inv_p_s=ip, orientations=4)
    env4 = np.asarray(four["orientation"]["envelope_overturned"])
    assert np.all(env4 >= east) and np.all(env4 >= north)  # never below either component
    gov = four["components"][-1]
    assert gov["governing_orientation"]
    assert gov["record"]["azimuth_deg"] == four["orientation"]["governing_azimuth_deg"]
    with pytest.raises(ra.RockassessError, match="one station's two horizontal components"):
        assess.evaluate(ra.read_record(EXAMPLE, component="E"), outputs=["exact-map"], orientations=4)


def test_scene_blocks_take_their_own_azimuth(tmp_path):
    from rockassess.assess.scenes import load_scene

    scene = tmp_path / "s.toml"
    scene.write_text(
        'outputs = ["blocks"]\n[[block]]\nname = "facing east"\nb = 0.1\nh = 0.6\nazimuth_deg = 90\n'
        '[[block]]\nname = "unknown"\nb = 0.1\nh = 0.6\n'
    )
    (motion,) = ra.read_motion(EXAMPLE)
    report = assess.evaluate([motion], load_scene(scene), orientations=3)
    rows = {b["name"]: b for b in report["orientation"]["blocks"]}
    assert rows["facing east"]["azimuths_deg"] == [90.0] and rows["facing east"]["own_azimuth"]
    assert rows["unknown"]["azimuths_deg"] == [0.0, 60.0, 120.0]
    east = next(c for c in report["components"] if c["component"] == "E")
    assert rows["facing east"]["overturned"] == [east["blocks"][0]["overturned"]]
