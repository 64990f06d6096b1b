"""Contract test kit for plugin authors: call it from your own pytest, or `rockassess plugins check`::

    from rockassess.testing import assert_plugin_ok
    def test_my_pulse_obeys_the_contract():
        assert_plugin_ok("pulse", "mypulse")

Each check returns (name, passed, message). The checks cover shapes, units, the symmetry the
physics demands where it applies, and error behaviour.
"""

from __future__ import annotations

import json
import warnings
from dataclasses import dataclass

import numpy as np

from . import registry
from .constants import API_VERSION
from .errors import RockassessError, UnsupportedCaseError
from .io.records import Motion
from .model.block import Blocks


@dataclass
class Check:
    """The outcome of one contract check."""

    name: str
    passed: bool
    message: str = ""


def _run(name, fn) -> Check:
    try:
        fn()
    except UnsupportedCaseError as exc:  # saying clearly "I cannot answer this" obeys the contract
        return Check(name, True, f"declined: {exc}")
    except AssertionError as exc:
        return Check(name, False, str(exc) or "assertion failed")
    except Exception as exc:  # noqa: BLE001 - a plugin may fail in any way; report it
        return Check(name, False, f"{type(exc).__name__}: {exc}")
    return Check(name, True)


def check_pulse(cls) -> list[Check]:
    """A pulse: peak = amplitude (g), zero outside its duration, polarity flips the sign, slope
    consistent with the values (away from the kinks ``_kinks()`` declares), shape errors raise
    RockassessError, describe() is JSON."""

    def make(**kw):
        args = dict(amplitude=0.5, frequency=1.2, t0=0.3)
        args.update(kw)
        return cls(**args)

    def attributes():
        assert cls.name and isinstance(cls.name, str), "a pulse needs a name"
        assert cls.api_version == API_VERSION, f"api_version must be {API_VERSION}"
        assert cls.formula, "a pulse states its formula"

    def samples():
        p = make()
        t = np.linspace(0.0, p.t0_s + p.duration_s + 1.0, 4001)
        a = p.acceleration(t)
        assert a.shape == t.shape and np.all(np.isfinite(a)), "acceleration(t) must be finite, shape of t"
        outside = (t < p.t0_s) | (t > p.t0_s + p.duration_s)
        assert np.all(a[outside] == 0.0), "the pulse must be zero outside [t0, t0 + duration]"
        peak = float(np.max(np.abs(a)))
        assert 0.98 * p.amplitude_g <= peak <= p.amplitude_g * (1 + 1e-6), (
            f"the peak |a| ({peak:.4g} g) must be the amplitude ({p.amplitude_g} g)"
        )

    def polarity_and_scaling():
        t = np.linspace(0, 3, 2001)
        a = make().acceleration(t)
        np.testing.assert_allclose(
            make(polarity=-1).acceleration(t),
            -a,
            atol=1e-15,
            err_msg="polarity -1 must flip the sign exactly",
        )
        np.testing.assert_allclose(
            make(amplitude=1.0).acceleration(t),
            2 * a,
            rtol=1e-12,
            atol=1e-15,
            err_msg="acceleration must scale with the amplitude",
        )

    def slope():
        p = make()
        t = p.t0_s + p.duration_s * np.linspace(0.05, 0.95, 37)
        h = 1e-6 * p.duration_s
        kinks = p.t0_s + np.asarray(p._kinks(), float)  # a declared kink has no slope to check
        if kinks.size:
            t = t[np.min(np.abs(t[:, None] - kinks[None, :]), axis=1) > 2 * h]
        fd = (p.acceleration(t + h) - p.acceleration(t - h)) / (2 * h)
        scale = p.amplitude_g / p.duration_s
        assert np.max(np.abs(p.rate(t) - fd)) <= 1e-4 * scale * 10, "rate(t) must be d a / dt (g/s)"

    def errors():
        for bad in (dict(amplitude=-1.0), dict(frequency=0.0), dict(polarity=2)):
            try:
                make(**bad)
            except RockassessError:
                continue
            raise AssertionError(f"{bad} must raise RockassessError")
        try:
            make(no_such_shape=1.0)
        except RockassessError:
            pass
        else:
            raise AssertionError("an unknown shape parameter must raise RockassessError")

    def describe():
        json.dumps(make().describe())

    def simulates():
        from .dynamics.simulate import simulate

        res = simulate(Blocks([0.2], [2.0], [0.8]), make(amplitude=0.6), "exact")
        assert res.success[0] and np.isfinite(res.theta_max_ratio[0])

    return [
        _run(n, f)
        for n, f in (
            ("attributes", attributes),
            ("samples", samples),
            ("polarity and scaling", polarity_and_scaling),
            ("slope", slope),
            ("errors", errors),
            ("describe", describe),
            ("simulates", simulates),
        )
    ]


def check_solver(cls) -> list[Check]:
    """A solver: the result dict's keys and shapes, no motion below uplift, mirror symmetry."""
    from .dynamics.simulate import get_solver, simulate
    from .model.pulses import pulse

    solver = get_solver(cls)
    blocks = Blocks([0.1, 0.2, 0.3], [2.0, 3.0, 1.5], [0.8, 0.9, 0.7])

    def contract():
        raw = solver.solve(blocks, pulse("sine", 1.0, 0.6), np.array([0.5, 1.0, 2.0]), None)
        for key in ("overturned", "mode", "impacts", "theta_max_ratio", "t_uplift", "t_overturn", "status"):
            assert key in raw, f"solve() must return {key!r}"
            assert np.asarray(raw[key]).shape == (3,), f"{key} must have one entry per block"

    def below_uplift():
        lift = np.asarray(solver.uplift_acceleration(blocks.theta_c))
        res = simulate(blocks, pulse("rect", 1.0, 1.0), solver, amplitude_scale=0.9 * lift)
        assert not np.any(res.overturned) and np.all(res.theta_max_ratio == 0), (
            "a block below its uplift acceleration must not move"
        )

    def mirror():
        a = simulate(blocks, pulse("rect", 0.5, 0.8), solver)
        b = simulate(blocks, pulse("rect", 0.5, 0.8, polarity=-1), solver)
        assert np.array_equal(a.overturned, b.overturned), (
            "a sign-flipped excitation must give the same verdicts"
        )
        np.testing.assert_allclose(a.theta_max_ratio, b.theta_max_ratio, rtol=1e-6, atol=1e-9)

    def unknown_option_warns():
        with warnings.catch_warnings(record=True) as seen:
            warnings.simplefilter("always")
            simulate(blocks, pulse("rect", 0.5, 1.0), solver, no_such_option=1)
        assert any("ignores option" in str(w.message) for w in seen), "unknown options must warn"

    def agrees_with_exact():
        """Verdicts on slender blocks (theta_c 0.1-0.2, where the linearised models hold too)
        under 2 Hz pulses, in cases whose exact verdict holds for +-25 % in amplitude: the one-
        cycle cosine at 1.5 g tan(theta_c) (lifts, survives), rect and sine at 15 (overturn)."""
        cases = Blocks([0.1, 0.15, 0.2, 0.1, 0.15, 0.2], [2.0, 2.0, 2.0, 4.0, 4.0, 4.0], [0.8] * 6)
        wrong = []
        for name, amp in (("cosine", 1.5), ("rect", 15.0), ("sine", 15.0)):
            scale = amp * np.tan(cases.theta_c)
            ref = simulate(cases, pulse(name, 1.0, 2.0), "exact", amplitude_scale=scale)
            got = simulate(cases, pulse(name, 1.0, 2.0), solver, amplitude_scale=scale)
            pairs = zip(cases.theta_c, cases.p, ref.overturned, got.overturned, strict=True)
            wrong += [
                f"{name} at {amp:g} g tan(theta_c), theta_c {tc:g}, p {p:g}"
                for tc, p, a, b in pairs
                if a != b
            ]
        assert not wrong, f"{len(wrong)} of 18 verdicts differ from the exact solver's: " + "; ".join(
            wrong[:3]
        )

    return [
        _run(n, f)
        for n, f in (
            ("contract", contract),
            ("below uplift", below_uplift),
            ("mirror symmetry", mirror),
            ("unknown option", unknown_option_warns),
            *([("agrees with exact", agrees_with_exact)] if solver.name != "exact" else []),  # the reference
        )
    ]


def check_surrogate(cls) -> list[Check]:
    """A surrogate: probabilities in [0, 1], in_domain flags, one entry per case, deterministic."""
    from .surrogate.contract import get_surrogate

    model = get_surrogate(cls)
    rng = np.random.default_rng(0)
    n = 64
    args = (
        rng.uniform(0.05, 1.0, n),
        rng.uniform(1.0, 20.0, n),
        rng.uniform(0.05, 0.4, n),
        rng.uniform(0.5, 5.0, n),
        np.full(n, 0.8),
    )

    def contract():
        kinds = tuple(getattr(model, "excitations", ("pulse",)))
        assert kinds and set(kinds) <= {"pulse", "record"}, "a surrogate declares pulse and/or record"
        if "record" in kinds:
            acc = 0.3 * np.sin(2 * np.pi * 0.8 * np.arange(2000) * 0.01) * np.exp(-np.arange(2000) / 600)
            enc = model.encode(acc, 0.01)
            out = model.predict_encoded(enc, 0.3, args[2], args[3], args[4])
            prob = np.asarray(out["probability"])
            assert prob.shape == (n,) and np.all((prob >= 0) & (prob <= 1)), "probabilities in [0, 1]"
            assert np.asarray(out["in_domain"]).dtype == bool, "in_domain must be boolean"
            assert isinstance(model.record_domain(acc, 0.01), (list, tuple)), "record_domain gives phrases"
        if "pulse" not in kinds:
            return
        assert model.pulses, "a pulse surrogate lists the pulses it answers"
        for pulse in model.pulses:
            out = model.predict_arrays(pulse, *args)
            prob = np.asarray(out["probability"])
            assert prob.shape == (n,) and np.all((prob >= 0) & (prob <= 1)), "probabilities in [0, 1]"
            assert np.asarray(out["in_domain"]).dtype == bool, "in_domain must be boolean"
            np.testing.assert_array_equal(model.predict_arrays(pulse, *args)["probability"], prob)

    def card():
        json.dumps(model.card())

    return [_run("contract", contract), _run("card", card)]


def check_reader(cls, sample=None) -> list[Check]:
    """A reader: sniff never raises on junk; with a sample file, Records in g with provenance."""
    import tempfile
    from pathlib import Path

    reader = registry.instance("reader", cls)

    def attributes():
        assert reader.name and reader.api_version == API_VERSION and isinstance(reader.priority, int)

    def sniff_junk():
        with tempfile.TemporaryDirectory() as d:
            junk = Path(d) / "junk.bin"
            junk.write_bytes(bytes(range(256)) * 4)
            assert reader.sniff(junk, junk.read_bytes()[:4096]) in (True, False)

    checks = [_run("attributes", attributes), _run("sniff junk", sniff_junk)]
    if sample is not None:

        def reads():
            items = reader.read(Path(sample))  # Records or Motions
            recs = [r for item in items for r in (item.components if isinstance(item, Motion) else [item])]
            assert recs and all(r.dt > 0 and r.units and np.all(np.isfinite(r.acc_g)) for r in recs)

        checks.append(_run("reads the sample", reads))
    return checks


CHECKS = {"pulse": check_pulse, "solver": check_solver, "surrogate": check_surrogate, "reader": check_reader}


def check_plugin(kind: str, name: str, **kwargs) -> list[Check]:
    """Load an installed plugin by kind and name and run its contract checks."""
    if kind not in CHECKS:
        raise RockassessError(f"unknown plugin kind {kind!r}; kinds are {', '.join(CHECKS)}")
    obj = registry.load(kind, name)
    return CHECKS[kind](obj, **kwargs)


def find_kind(name: str) -> str:
    """The kind of an installed plugin name (the first kind that has it)."""
    for kind in registry.GROUPS:
        if name.rpartition(":")[2] in registry.names(kind):  # a plain name or package:name
            return kind
    raise RockassessError(f"no installed plugin named {name!r}")


def assert_plugin_ok(kind: str, name: str, **kwargs) -> None:
    """For plugin authors' tests: raise AssertionError listing every failed check."""
    failed = [c for c in check_plugin(kind, name, **kwargs) if not c.passed]
    assert not failed, "; ".join(f"{c.name}: {c.message}" for c in failed)


__all__ = [
    "CHECKS",
    "Check",
    "assert_plugin_ok",
    "check_plugin",
    "check_pulse",
    "check_reader",
    "check_solver",
    "check_surrogate",
    "find_kind",
]
