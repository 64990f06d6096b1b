"""Vertical ground acceleration in Eq. (2): theta'' = -p^2 [(1 + a_v) sin(phi) + a_h cos(phi)],
uplift when |a_h| > (1 + a_v) tan(theta_c), in the exact and linear solvers."""

import json
import math
import sys
from pathlib import Path

import jsonschema
import llvmlite.binding as llvm
import numba
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

import rockassess as ra
from rockassess import UnsupportedCaseError
from rockassess.cli import app
from rockassess.dynamics import maps
from rockassess.dynamics.maps import grid_blocks
from rockassess.errors import RockassessError
from rockassess.model.block import Blocks
from rockassess.model.excitation import Forcing, Vertical, on_common_nodes
from rockassess.report import writers as reports

DATA = Path(__file__).resolve().parents[1] / "data"
EXAMPLE = Path(ra.__file__).resolve().parents[1] / "records" / "synthetic_ricker.mseed"
runner = CliRunner()


def _example(component):
    return ra.read_record(EXAMPLE, component=component, vertical=True)[0]


def _similar(blocks, c):
    """Blocks under gravity times 1 + c: p^2 -> p^2 (1 + c)."""
    return Blocks(blocks.theta_c, blocks.p * np.sqrt(1 + c), blocks.r)


def test_without_a_vertical_the_kernels_give_todays_results_bit_for_bit():
    """golden_kernels.npz holds both kernels' outputs from before the vertical existed
    (tests/data/make_golden.py). On the toolchain that wrote it the results are identical to
    the last bit. Elsewhere (another CPU or numba, whose fused multiply-adds may differ) the
    verdicts are identical, and so are the exact solver's counts; every value of a block that
    never impacted agrees to 1e-12, and a block that impacted within its solver's error control
    over its steps, the linearised solver's chatter within a few impacts
    (``make_golden.tolerance``, where the reasoning and the measurements are written down)."""
    sys.path.insert(0, str(DATA))
    try:
        from make_golden import cases, options, outputs, tolerance
    finally:
        sys.path.remove(str(DATA))
    golden = np.load(DATA / "golden_kernels.npz")
    same_toolchain = (
        str(golden["numba"]) == numba.__version__ and str(golden["cpu"]) == llvm.get_host_cpu_name()
    )
    for name, blocks, exc, solver, t in cases():
        got = outputs(ra.simulate(blocks, exc, solver, t_eval=t, **options(solver)), t is not None)
        assert set(got) == {k.split("/", 1)[1] for k in golden.files if k.startswith(f"{name}/")}, name
        for key, value in got.items():
            want = golden[f"{name}/{key}"]
            rtol = tolerance(name, key, golden)
            if same_toolchain or rtol is None:
                assert np.array_equal(value, want, equal_nan=True), (name, key)
                continue
            finite = np.isfinite(want)  # NaN (not computed) and inf (no friction needed) exactly
            assert np.array_equal(value[~finite], want[~finite], equal_nan=True), (name, key)
            off = np.abs(value[finite] - want[finite])
            allowed = rtol[finite] * np.abs(want[finite]) + 1e-14
            assert np.all(off <= allowed), (
                f"{name}/{key}: {int((off > allowed).sum())} values beyond "
                f"the documented tolerance, worst {np.max(off / allowed):.3g}x"
            )


@pytest.mark.parametrize("solver", ["exact", "linear"])
@pytest.mark.parametrize("c", [0.3, -0.25])
def test_a_constant_vertical_is_gravity_scaled_by_one_plus_c(solver, c):
    """Exact similarity: a_v = c is the same block with p^2 (1 + c) under a_h / (1 + c)."""
    blocks = grid_blocks(np.linspace(2, 12, 8), np.linspace(0.1, 1.0, 8))
    pulse = ra.pulse("ricker", 0.4, 1.5)
    a = ra.simulate(blocks, pulse, solver, vertical=c)
    b = ra.simulate(_similar(blocks, c), pulse, solver, amplitude_scale=1 / (1 + c))
    assert a.overturned.sum() > 0 and (~a.overturned).sum() > 0
    np.testing.assert_array_equal(a.overturned, b.overturned)
    # the mode (impacts before overturning); a survivor's count of the chatter of tiny impacts
    # that ends at the rest threshold depends on rounding there, its motion does not
    np.testing.assert_array_equal(a.mode, b.mode)
    np.testing.assert_allclose(a.theta_max_ratio, b.theta_max_ratio, rtol=1e-8)
    np.testing.assert_allclose(a.t_overturn, b.t_overturn, rtol=1e-8)
    np.testing.assert_allclose(a.t_uplift, b.t_uplift, rtol=1e-12)
    if solver == "exact":  # H and V both scale by 1 + c: the friction the rocking needs is the same
        # (sampled at step ends, which the error control places a little differently)
        np.testing.assert_allclose(a.friction_ratio, b.friction_ratio, rtol=2e-3)
    # on a record (many impacts: chaotic in detail) the verdicts and the uplift agree
    rec = _example("E")
    a = ra.simulate(blocks, rec, solver, vertical=c)
    b = ra.simulate(_similar(blocks, c), rec, solver, amplitude_scale=1 / (1 + c))
    np.testing.assert_array_equal(a.overturned, b.overturned)
    np.testing.assert_allclose(a.t_uplift, b.t_uplift, rtol=1e-12)


@settings(max_examples=15, deadline=None)
@given(
    tc=st.floats(0.05, 0.5),
    inv_p=st.floats(0.1, 1.5),
    amp=st.floats(1.05, 5.0),
    c=st.floats(-0.5, 0.5),
    solver=st.sampled_from(["exact", "linear"]),
)
def test_mirror_symmetry_holds_with_a_vertical(tc, inv_p, amp, c, solver):
    """Flipping the horizontal, the vertical kept, mirrors the motion: the same outputs."""
    block = Blocks([tc], [1.0 / inv_p], [ra.housner_r(tc)])
    kw = dict(vertical=c, t_eval=np.linspace(0, 3, 31))
    up = ra.simulate(block, ra.pulse("sine", amp * math.tan(tc), 1.0), solver, **kw)
    down = ra.simulate(block, ra.pulse("sine", amp * math.tan(tc), 1.0, polarity=-1), solver, **kw)
    assert up.overturned[0] == down.overturned[0] and up.impacts[0] == down.impacts[0]
    assert down.theta_max_ratio[0] == pytest.approx(up.theta_max_ratio[0], rel=1e-9, abs=1e-12)
    np.testing.assert_allclose(down.theta, -up.theta, rtol=1e-7, atol=1e-10)


def test_uplift_where_the_horizontal_exceeds_one_plus_the_vertical_times_tan_theta_c():
    """By hand: both components are straight lines between samples, so the first crossing of
    |a_h| = (1 + a_v) tan(theta_c) is the root of a linear function on the first segment
    where it changes sign."""
    h, v = _example("E"), _example("Z")
    tc = 0.15
    T = math.tan(tc)
    expected = math.inf
    for sgn in (1.0, -1.0):
        g = sgn * h.acc_g - T * (1 + v.acc_g)
        i = int(np.argmax(g > 0))
        assert g[i] > 0 and g[i - 1] <= 0
        expected = min(expected, (i - 1 + g[i - 1] / (g[i - 1] - g[i])) * h.dt)
    res = ra.simulate(Blocks([tc], [2.0], [0.9]), h, "exact", vertical=v)
    assert res.t_uplift[0] == pytest.approx(expected, rel=1e-12)
    # and without the vertical it lifts elsewhere (the vertical matters here)
    alone = ra.simulate(Blocks([tc], [2.0], [0.9]), h, "exact")
    assert abs(alone.t_uplift[0] - expected) > 1e-4


def test_a_vertical_given_as_record_array_or_forcing_is_the_same():
    h, v = _example("E"), _example("Z")
    blocks = grid_blocks(np.linspace(3, 9, 5), np.linspace(0.2, 0.8, 5))
    base = ra.simulate(blocks, h, "exact", vertical=v)
    for other in (v.acc_g, v.forcing()):
        res = ra.simulate(blocks, h, "exact", vertical=other)
        np.testing.assert_array_equal(res.theta_max_ratio, base.theta_max_ratio)
    # the vertical changes the answer (the test above is not vacuous)
    assert not np.array_equal(ra.simulate(blocks, h, "exact").theta_max_ratio, base.theta_max_ratio)


def test_vertical_and_horizontal_on_different_time_bases_are_merged_exactly():
    """A vertical sampled at other times (offset, longer) is put on one node set with the
    horizontal: both keep their values everywhere, the horizontal is zero past its end."""
    h = Forcing.linear(0.0, 0.01, np.sin(np.linspace(0, 20, 1001)))
    v_f = Forcing.linear(0.003, 0.007, 0.2 * np.cos(np.linspace(0, 15, 2000)))
    hm, vm, after = on_common_nodes(h, Vertical(v_f))
    t = np.random.default_rng(1).uniform(0.0, 13.0, 5000)
    np.testing.assert_allclose(hm(t), h(t), atol=1e-13)
    inside = (t >= v_f.t[0]) & (t <= v_f.t[-1])
    np.testing.assert_allclose(vm(t)[inside], v_f(t)[inside], atol=1e-13)
    assert after == 0.0 and hm.t[-1] == pytest.approx(v_f.t[-1])
    # a pulse (degree 9 segments) with a sampled vertical: the Taylor-shifted pieces agree too
    pulse_f = ra.pulse("ricker", 0.4, 1.5).forcing(nodes_per_period=16, degree=9)
    pm, _vm, _ = on_common_nodes(pulse_f, Vertical(v_f))
    s = np.linspace(0.0, pulse_f.t[-1], 3001)
    np.testing.assert_allclose(pm(s), pulse_f(s), atol=1e-12)


def test_linear_and_exact_agree_with_a_vertical_for_slender_blocks():
    """The linearised model (vertical held per segment) approaches the exact one as blocks get
    slender, with the vertical as without it."""
    h, v = _example("E"), _example("Z")
    blocks = Blocks(np.full(4, math.atan(1 / 10)), np.array([1.5, 2.0, 3.0, 4.0]), np.full(4, 0.9))
    ex = ra.simulate(blocks, h, "exact", vertical=v)
    li = ra.simulate(blocks, h, "linear", vertical=v)
    np.testing.assert_allclose(li.t_uplift, ex.t_uplift, rtol=0.02)
    assert np.mean(li.overturned == ex.overturned) >= 0.75


def test_what_cannot_take_a_vertical_says_so():
    block = ra.Block(b=0.2, h=1.0)
    with pytest.raises(UnsupportedCaseError, match="closed-form.*vertical"):
        ra.simulate(block, ra.pulse("sine", 0.4, 1.0), "closed-form", vertical=0.1)
    with pytest.raises(RockassessError, match="-1 g or below"):
        ra.simulate(block, ra.pulse("sine", 0.4, 1.0), vertical=-1.0)
    with pytest.raises(RockassessError, match="for a pulse give a constant"):
        ra.simulate(block, ra.pulse("sine", 0.4, 1.0), vertical=np.zeros(10))
    with pytest.raises(RockassessError, match="3001"):
        ra.simulate(block, _example("E"), vertical=np.zeros(10))


def test_evaluate_carries_the_vertical_and_reports_what_it_changes(tmp_path):
    out = tmp_path / "rep"
    res = runner.invoke(
        app, ["evaluate", str(EXAMPLE), "--vertical", "--grid-size", "12", "--out", str(out), "--no-plots"]
    )
    assert res.exit_code == 0, res.output
    data = json.loads((out / "report.json").read_text())
    assert data["inputs"]["vertical"] is True
    for c in data["components"]:
        v = c["vertical"]
        assert v["component"] == "Z" and v["pga_g"] == pytest.approx(0.08)
        assert v["carried_in"] == ["exact-map"]
        assert v["overturned_fraction"] == pytest.approx(c["map"]["overturned_fraction"])
        with_v = np.asarray(c["map"]["exact_overturned"], bool)
        m = c["map"]
        alone = maps.exact_map(_example(c["component"]), m["h_over_b"], m["inv_p_s"])
        changed = int(np.sum(with_v != alone["overturned"]))
        only = v["cells_overturned_only_with_vertical"], v["cells_overturned_only_without_vertical"]
        assert changed == sum(only)
        assert v["overturned_fraction_horizontal_only"] == pytest.approx(alone["overturned"].mean())
    assert "carried in exact-map" in (out / "report.md").read_text()
    jsonschema.validate(data, reports.schema())
    # a component without a vertical: exit 2, one line naming it
    bad = runner.invoke(
        app,
        [
            "evaluate",
            str(EXAMPLE),
            "--component",
            "E",
            "--vertical",
            "--grid-size",
            "4",
            "--out",
            str(tmp_path / "bad"),
            "--no-plots",
        ],
    )
    assert bad.exit_code == 2 and "--vertical needs the station's vertical component" in bad.output


def test_simulate_and_spectrum_take_a_constant_vertical():
    args = ["--pulse", "sine", "--amplitude", "0.4", "--frequency", "1", "--b", "0.2", "--h", "1"]
    res = runner.invoke(app, ["simulate", *args, "--vertical", "-0.3", "--json"])
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout)
    direct = ra.simulate(ra.Block(b=0.2, h=1.0), ra.pulse("sine", 0.4, 1.0), vertical=-0.3)
    assert data["vertical_g"] == -0.3 and data["theta_max_ratio"] == pytest.approx(direct.theta_max_ratio)
    res = runner.invoke(app, ["simulate", *args, "--vertical", "0.2", "--solver", "closed-form"])
    assert res.exit_code == 2 and "does not take a vertical" in res.output
    spec = runner.invoke(
        app,
        [
            "spectrum",
            "--pulse",
            "sine",
            "--b",
            "0.2",
            "--h",
            "1",
            "--omega-ratio",
            "2",
            "--n-scan",
            "40",
            "--vertical",
            "-0.2",
            "--json",
        ],
    )
    assert spec.exit_code == 0, spec.output
    s = json.loads(spec.stdout)
    assert s["amplitude_unit_g"] == pytest.approx(0.8 * 0.2) and s["vertical_g"] == -0.2
    # in units of the uplift with the vertical, the spectrum is that of gravity times 0.8:
    # p -> p sqrt(0.8), so w/p -> 2 / sqrt(0.8)
    similar = ra.overturning_spectrum("sine", ra.Block(b=0.2, h=1.0), [2.0 / math.sqrt(0.8)], n_scan=40)
    assert s["spectrum"][0]["min_amplification"] == pytest.approx(similar.min_amplification[0], rel=1e-6)
