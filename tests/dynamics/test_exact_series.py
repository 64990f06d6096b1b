"""The exact solver's series arcs: the motion to the next impact or forcing node taken in one go by
the Taylor series of Eq. (2) where it is a concave arc (``_exact_kernel._arc``), against an
independent integration of the same arc and against the step path (``series_cycles=False``) on
maps."""

import math
from pathlib import Path

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from rockassess_plugins.solvers import _exact_kernel as k
from scipy.integrate import solve_ivp

import rockassess as ra
from rockassess.dynamics.maps import grid_blocks

EXAMPLE = Path(__file__).resolve().parents[2] / "records" / "synthetic_ricker.mseed"


def _arc(tc, p, side, a0, a1, v, th0=0.0, av0=None, av1=0.0, room=1e9):
    """The kernel's series arc from (th0, v) on a linear ground acceleration a0 + a1 t (g) and, if
    given, a linear vertical av0 + av1 t (g): (what, duration, theta, omega at the end, top)."""
    c = np.array([[a0, a1]])
    cv = k.NO_VERTICAL if av0 is None else np.array([[av0, av1]])
    work = np.empty((5, k.ARC_TERMS))
    phi = side * tc - th0
    what, dur, th, wn, _fn, top, s_end, c_end = k._arc(
        0.0, th0, v, side, math.sin(phi), math.cos(phi), tc, p, c, cv, 0, 1.0, room, 1e-14, 1e-22, 0.0, work
    )
    if what != k.ARC_DECLINED:  # the series of sin and cos of phi agree with phi's own at the end
        phi_end = side * tc - th
        assert abs(s_end - math.sin(phi_end)) <= 1e-12 and abs(c_end - math.cos(phi_end)) <= 1e-12
    return what, dur, th, wn, top


def _arc_ivp(tc, p, side, a0, a1, v, th0, av0, av1, unit, t_end):
    """The same arc by scipy's DOP853 at its tightest, to t_end or the return to theta = 0, with
    its top. Time runs in units of `unit` (s), so that the event times, found to an absolute
    tolerance, are of order one. Returns (end time, theta and omega there, top or None)."""

    def rhs(u, y):
        t = unit * u
        phi = side * tc - y[0]
        acc = -p * p * ((1 + av0 + av1 * t) * math.sin(phi) + (a0 + a1 * t) * math.cos(phi))
        return [unit * y[1], unit * acc]

    def back(u, y):
        return side * y[0] if u > 0 else 1.0

    def turn(u, y):
        return side * y[1]

    back.terminal, back.direction, turn.direction = True, -1, -1
    size = abs(v) + abs(th0) / unit
    atol = [1e-16 * size * unit, 1e-16 * size]  # absolute tolerances at the arc's own size
    sol = solve_ivp(
        rhs,
        (0, t_end / unit),
        [th0, v],
        method="DOP853",
        rtol=1e-13,
        atol=atol,
        events=(back, turn),
        max_step=0.01 * t_end / unit,
    )
    top = side * sol.y_events[1][0][0] if sol.t_events[1].size else None
    if sol.t_events[0].size:
        return unit * sol.t_events[0][0], 0.0, sol.y_events[0][0][1], top
    return unit * sol.t[-1], sol.y[0, -1], sol.y[1, -1], top


@settings(max_examples=60, deadline=None)
@given(
    tc=st.floats(0.05, 0.5),
    p=st.floats(0.5, 20.0),
    side=st.sampled_from([-1.0, 1.0]),
    push=st.floats(-0.95, 0.95),
    slope=st.floats(-30.0, 30.0),
    speed=st.floats(-7.0, -1.0),
    vertical=st.booleans(),
)
def test_a_series_cycle_matches_an_independent_integration(tc, p, side, push, slope, speed, vertical):
    """A cycle from theta = 0 back to it (the chatter between impacts): return time, exit velocity
    and top agree with solve_ivp DOP853 (rtol 1e-13) to 1e-10 relative, wherever the kernel takes
    it by its series."""
    a0 = push * math.tan(tc)
    v = side * 10.0**speed * p * tc
    av0, av1 = (0.2 * push, 0.5 * slope) if vertical else (0.0, 0.0)
    what, dur, _th, wn, top = _arc(tc, p, side, a0, slope, v, av0=av0 if vertical else None, av1=av1)
    if what == k.ARC_DECLINED:  # the steps take it (checked on maps below)
        return
    assert what == k.ARC_IMPACT
    t_ret, _t, w_ret, top_ivp = _arc_ivp(tc, p, side, a0, slope, v, 0.0, av0, av1, dur, 10 * dur)
    assert abs(dur - t_ret) <= 1e-10 * t_ret
    assert abs(wn - w_ret) <= 1e-10 * abs(v)
    assert abs(top - top_ivp) <= 1e-9 * top_ivp


@settings(max_examples=60, deadline=None)
@given(
    tc=st.floats(0.05, 0.5),
    p=st.floats(0.5, 10.0),
    side=st.sampled_from([-1.0, 1.0]),
    push=st.floats(-0.95, 0.95),
    slope=st.floats(-30.0, 30.0),
    lift=st.floats(-4.0, -0.05),
    speed=st.floats(-1.0, 1.0),
    room=st.floats(0.001, 0.05),
)
def test_a_series_arc_matches_an_independent_integration(tc, p, side, push, slope, lift, speed, room):
    """An arc from anywhere (theta0 from 1e-4 to 0.9 theta_c, moving in or out) to the next impact
    or to the segment's end `room` s away (a record's sample interval or more): where the kernel
    takes it, the end, the state there and the top agree with solve_ivp DOP853 (rtol 1e-13) to
    1e-10."""
    a0 = push * math.tan(tc)
    th0, v = side * 10.0**lift * tc, side * speed * 0.3 * p * tc
    what, dur, th, wn, top = _arc(tc, p, side, a0, slope, v, th0=th0, room=room)
    if what == k.ARC_DECLINED:
        return
    t_end, th_ivp, w_ivp, top_ivp = _arc_ivp(tc, p, side, a0, slope, v, th0, 0.0, 0.0, room, room)
    assert (what == k.ARC_IMPACT) == (th_ivp == 0.0)
    assert abs(dur - t_end) <= 1e-10 * room
    assert abs(th - th_ivp) <= 1e-10 * tc
    assert abs(wn - w_ivp) <= 1e-10 * (abs(v) + p * tc)
    if top > 0:
        assert abs(top - top_ivp) <= 1e-10 * tc


def test_an_arc_is_declined_where_the_series_cannot_vouch_for_it():
    """Ground pushing outward (no return guaranteed), a block moving inwards at theta = 0, and an
    arc too long for the series to converge: all go to the steps. A cycle longer than the
    segment ends at the segment's end."""
    tc, p = 0.2, 3.0
    thr = math.tan(tc)
    assert _arc(tc, p, 1.0, 0.0, 0.0, 1e-4)[0] == k.ARC_IMPACT  # the plain case is taken
    assert _arc(tc, p, 1.0, -1.2 * thr, 0.0, 1e-4)[0] == k.ARC_DECLINED  # pushed out: beyond the threshold
    assert _arc(tc, p, 1.0, 0.0, 0.0, -1e-4)[0] == k.ARC_DECLINED  # moving in, not out
    assert _arc(tc, p, 1.0, 0.0, 0.0, 0.5 * p * tc)[0] == k.ARC_DECLINED  # a large cycle: p T near 1
    what, dur, th, _w, _top = _arc(tc, p, 1.0, 0.0, 0.0, 1e-4, room=1e-6)
    assert what == k.ARC_SEGMENT and dur == 1e-6 and th > 0


def _both(blocks, excitation, **kw):
    return (
        ra.simulate(blocks, excitation, series_cycles=True, **kw),
        ra.simulate(blocks, excitation, series_cycles=False, **kw),
    )


def test_series_cycles_leave_a_record_map_as_the_steps_give_it():
    """On the example record (hundreds of impacts per block, most of them series cycles): the
    same verdicts and overturning times, impact counts within the chatter's rounding,
    theta_max/theta_c equal to 1e-12 for the median block and to 1e-8 for 95 % (the rest:
    blocks whose largest excursion follows hundreds of impacts, where any rounding-level
    change shows)."""
    rec = ra.read_record(EXAMPLE, component="E")[0]
    blocks = grid_blocks(np.linspace(2, 12, 24), np.linspace(0.1, 1.0, 24))
    fast, steps = _both(blocks, rec)
    assert fast.overturned.sum() > 50 and (~fast.overturned).sum() > 50
    np.testing.assert_array_equal(fast.overturned, steps.overturned)
    ov = steps.overturned
    assert np.median(np.abs(fast.t_overturn[ov] - steps.t_overturn[ov])) <= 1e-10
    err = np.abs(fast.theta_max_ratio - steps.theta_max_ratio)
    assert np.median(err) <= 1e-12 and np.quantile(err, 0.95) <= 1e-8, (
        np.median(err),
        np.quantile(err, 0.95),
    )
    np.testing.assert_allclose(fast.t_uplift, steps.t_uplift, rtol=1e-14)
    assert steps.impacts.sum() > 100 * len(blocks)
    assert np.median(np.abs(fast.impacts - steps.impacts)) <= 2


def test_series_cycles_with_a_vertical_and_on_a_pulse():
    """The vertical enters the series as it enters the steps; on a pulse, overturning times agree."""
    rec = ra.read_record(EXAMPLE, component="E")[0]
    blocks = grid_blocks(np.linspace(2, 12, 12), np.linspace(0.1, 1.0, 12))
    fast, steps = _both(blocks, rec, vertical=0.5 * rec.acc_g[::-1])
    np.testing.assert_array_equal(fast.overturned, steps.overturned)
    assert np.median(np.abs(fast.theta_max_ratio - steps.theta_max_ratio)) <= 1e-12
    fast, steps = _both(blocks, ra.pulse("ricker", 0.4, 1.5))
    np.testing.assert_array_equal(fast.overturned, steps.overturned)
    np.testing.assert_allclose(fast.t_overturn, steps.t_overturn, rtol=1e-8)
    np.testing.assert_allclose(fast.theta_max_ratio, steps.theta_max_ratio, rtol=1e-8)
