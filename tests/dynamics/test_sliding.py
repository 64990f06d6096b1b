"""When a block slides instead of rocking: the friction the rocking needs (a solver output
declared once) and the flags that say where sliding may govern."""

import math

import numpy as np
import pytest
from rockassess_plugins.solvers._exact_kernel import friction_ratio

import rockassess as ra
from rockassess.assess import pipeline as assess
from rockassess.assess.scenes import Scene, SceneBlock


def test_the_friction_ratio_by_hand():
    # at rest, and at the instant of uplift, the contact carries the ground's inertia alone: |a|
    assert friction_ratio(0.0, 0.0, 0.0, 0.2, 1.0, 0.2, 4.0) == pytest.approx(0.2)
    # theta 0.1, omega 0.5, theta'' -2, a 0.1 g, pivot side +1, theta_c 0.2, p^2 4: phi = 0.1,
    # R/g = 3/(4 p^2) = 0.1875; H/mg = 0.1 + 0.1875 (cos 0.1 (-2) + sin 0.1 0.25) = -0.268445,
    # V/mg = 1 + 0.1875 (sin 0.1 (-2) - cos 0.1 0.25) = 0.915922
    assert friction_ratio(0.1, 0.5, -2.0, 0.1, 1.0, 0.2, 4.0) == pytest.approx(0.268445 / 0.915922, rel=1e-5)
    assert friction_ratio(0.0, 20.0, 0.0, 0.0, 1.0, 0.2, 4.0) == math.inf  # V <= 0: it would leave the ground


def test_the_friction_ratio_agrees_with_the_motion_itself():
    """Forces from the centre of mass's acceleration, by finite differences of a dense time
    history of a survivor: their largest |H|/V while it rocks is the solver's output."""
    tc, p, r = 0.2, 2.5, 0.85
    pulse = ra.pulse("sine", 1.2 * math.tan(tc), 1.0)
    t = np.linspace(0.0, pulse.t_end_s, 200001)
    res = ra.simulate(ra.Blocks([tc], [p], [r]), pulse, t_eval=t)
    assert not res.overturned[0] and res.impacts[0] >= 1
    th = res.theta[0]
    g, R = ra.G, 3 * ra.G / (4 * p * p)
    side = np.sign(th)
    phi = side * tc - th
    x, y = -R * np.sin(phi), R * np.cos(phi)
    dt = t[1] - t[0]
    xdd, ydd = np.gradient(np.gradient(x, dt), dt), np.gradient(np.gradient(y, dt), dt)
    rocking = np.abs(th) > 1e-3 * tc
    rocking[:2] = rocking[-2:] = False
    rocking &= np.convolve(rocking, np.ones(5), "same") == 5  # away from impacts (kinks)
    h = pulse.acceleration(t) * g + xdd
    v = g + ydd
    measured = np.max(np.abs(h[rocking]) / v[rocking])
    assert res.friction_ratio[0] == pytest.approx(measured, rel=0.02)


def test_scene_blocks_say_where_sliding_may_govern():
    rec = ra.read_record(
        ra.__file__.replace("rockassess/__init__.py", "records/synthetic_ricker.mseed"), component="E"
    )[0]
    blocks = [
        SceneBlock("slippery stocky", ra.Block(b=0.5, h=0.8), friction=0.1),
        SceneBlock("rough stocky", ra.Block(b=0.5, h=0.8), friction=0.8),
        SceneBlock("slender on ice", ra.Block(b=0.1, h=0.6), friction=0.05),
    ]
    report = assess.evaluate([rec], scene=Scene("x", blocks, ("blocks",)))
    rows = {b["name"]: b for b in report["components"][0]["blocks"]}
    slippery = rows["slippery stocky"]["sliding"]
    first = float(np.argmax(np.abs(rec.acc_g) > 0.1) * rec.dt)
    assert slippery["may_govern"] and "slides before it can uplift" in slippery["reason"]
    assert slippery["t_s"] == pytest.approx(first)
    assert not rows["rough stocky"]["sliding"]["may_govern"]  # it never lifts and 0.8 g is never reached
    ice = rows["slender on ice"]
    assert ice["sliding"]["may_govern"] and "slides before it can uplift" in ice["sliding"]["reason"]
    assert ice["overturned"] in (True, False)  # the verdict stays that of pure rocking


def test_map_cells_say_where_sliding_may_govern():
    rec = ra.read_record(
        ra.__file__.replace("rockassess/__init__.py", "records/synthetic_ricker.mseed"), component="E"
    )[0]
    hb, ip = np.array([1.5, 3.0, 8.0]), np.array([0.3, 0.6])
    report = assess.evaluate([rec], outputs=["exact-map"], h_over_b=hb, inv_p_s=ip, friction=0.2)
    m = report["components"][0]["map"]
    flags = np.asarray(m["sliding_may_govern"])
    assert flags.shape == (3, 2) and m["friction_mu"] == 0.2
    assert flags[0].all()  # h/b 1.5: tan(theta_c) 0.67 > mu 0.2 and the PGA 0.3 g > 0.2 g: slides first
    with pytest.raises(ra.RockassessError, match="--friction must be a positive"):
        assess.evaluate([rec], outputs=["exact-map"], h_over_b=hb, inv_p_s=ip, friction=-1)
