"""What every solver gives: each per-block output passed through, the kernel layout declared once,
capabilities that say why a case is refused, blocks that cannot lift answered without the solver,
and report data that hold no objects."""

import json
from pathlib import Path

import numpy as np
import pytest

import rockassess as ra
from rockassess import registry
from rockassess.assess import pipeline as assess

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "records" / "synthetic_ricker.mseed"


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
    """Solver outputs: simulate answers the blocks a record cannot lift without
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
    assert report.artefacts[0].record is rec
    assert report["fail_on"]["condition"] == "map-share>0"
    assert report["fail_on"]["met"] == bool(np.any(report["components"][0]["map"]["exact_overturned"]))
    assert set(report["skipped"]) >= {"no_uplift_blocks", "integrated_blocks", "not_computed"}
