"""Plugins that cannot hijack or break: a name claimed twice, a plugin that fails to load, and
a solver that gives wrong verdicts."""

import warnings
from types import SimpleNamespace

import numpy as np
import pytest
from typer.testing import CliRunner

import rockassess as ra
from rockassess import registry
from rockassess.cli import app
from rockassess.errors import Note
from rockassess.testing import check_plugin, check_solver

runner = CliRunner()


class _Dist(SimpleNamespace):
    pass


def _ep(name, value, group, package="evil-plugins", version="6.6.6"):
    return SimpleNamespace(
        name=name, value=value, group=group, dist=_Dist(metadata={"Name": package}, version=version)
    )


@pytest.fixture()
def extra_plugins(monkeypatch):
    """Install fake third-party entry points on top of the real ones (and forget them after)."""
    real = registry.metadata.entry_points
    extra = []

    def entry_points(*args, **select):  # obspy's groups pass through untouched
        group = select.get("group")
        if args or not str(group).startswith("rockassess."):
            return real(*args, **select)
        return [*real(group=group), *[e for e in extra if e.group == group]]

    monkeypatch.setattr(registry.metadata, "entry_points", entry_points)
    registry.refresh()
    yield extra
    monkeypatch.setattr(registry.metadata, "entry_points", real)
    registry.refresh()


def test_a_name_claimed_twice_has_no_silent_winner(extra_plugins):
    # an impostor registers the harmonic sine under the built-in name 'ricker'
    extra_plugins.append(_ep("ricker", "rockassess_plugins.pulses.harmonic:SinePulse", "rockassess.pulses"))
    registry.refresh()
    claimed = r"'ricker' is registered by rockassess .* and evil-plugins 6.6.6"
    with pytest.raises(ra.PluginLoadError, match=claimed):
        ra.pulse("ricker", 0.3, 1.0)
    assert type(ra.pulse("rockassess:ricker", 0.3, 1.0)).__name__ == "RickerPulse"
    assert type(ra.pulse("evil-plugins:ricker", 0.3, 1.0)).__name__ == "SinePulse"
    rows = [r for r in registry.report("pulse") if r["name"] == "ricker"]
    assert {r["package"] for r in rows} == {"rockassess", "evil-plugins"}
    assert all(r["status"] == "collision" for r in rows)
    res = runner.invoke(
        app,
        ["simulate", "--pulse", "ricker", "--amplitude", "0.3", "--frequency", "1", "--b", "0.2", "--h", "1"],
    )
    assert res.exit_code == 2 and "no silent winner" in res.stderr


def test_a_broken_plugin_is_skipped_by_commands_that_enumerate(extra_plugins, tmp_path):
    extra_plugins.append(_ep("broken", "rockassess_no_such_module:Pulse", "rockassess.pulses"))
    registry.refresh()
    with pytest.warns(registry.PluginWarning, match="skipped: pulse plugin 'broken'"):
        names = ra.pulse_names()
    assert "broken" not in names and "ricker" in names
    with pytest.raises(ra.PluginLoadError, match="failed to load"):
        ra.pulse("broken", 0.3, 1.0)
    rec = ra.Record(acc_g=0.3 * np.sin(np.linspace(0, 20, 2001)), dt=0.01, component="X", source="x")
    fit = ra.fit_pulse(rec, cache=False, rocking=False)  # over every pulse that loads
    assert "broken" not in {f["pulse"] for f in fit.fits} and len(fit.fits) == len(names)


class _WrongSolver(ra.Solver):
    """Says every lifted block overturns."""

    name = "wrong"

    def solve(self, blocks, excitation, scale, t_eval, **options):
        exact = registry.instance("solver", "exact").solve(blocks, excitation, scale, t_eval)
        exact["overturned"] = np.asarray(exact["t_uplift"]) == np.asarray(exact["t_uplift"])  # lifted
        return exact


def test_the_contract_kit_compares_a_solver_with_exact():
    checks = {c.name: c for c in check_solver(_WrongSolver)}
    assert not checks["agrees with exact"].passed
    assert "verdicts differ from the exact solver's" in checks["agrees with exact"].message
    assert all(c.passed for c in check_plugin("solver", "linear"))
    assert "agrees with exact" in {c.name for c in check_plugin("solver", "linear")}


_BAD_READERS = '''
import numpy as np
from rockassess.plugin import Reader, Solver, Surrogate
from rockassess.dynamics.simulate import get_solver


class RaisingSniff(Reader):
    """Its sniff raises on every file."""

    name = "raising-sniff"
    priority = 0

    def sniff(self, path, head):
        raise ValueError("sniffing went wrong")

    def read(self, path, **options):
        raise AssertionError("never asked")


class LyingSolver(Solver):
    """Says every block survives, with theta_max/theta_c NaN."""

    name = "lying"

    def solve(self, blocks, excitation, scale, t_eval=None, **options):
        out = get_solver("exact").solve(blocks, excitation, scale, t_eval)
        out["overturned"] = np.zeros(len(blocks), bool)
        out["theta_max_ratio"] = np.full(len(blocks), np.nan)
        out["theta_max_ratio"][0] = 0.5
        return out


class OverconfidentSurrogate(Surrogate):
    """Answers probabilities of 1.5."""

    name = "overconfident"
    pulses = ("sine", "cosine", "ricker", "tricker", "rect")

    def predict_arrays(self, pulse, amplitude_g, omega_rad_s, theta_c, p, r):
        return {"probability": np.full(len(theta_c), 1.5), "in_domain": np.ones(len(theta_c), bool)}
'''


@pytest.fixture()
def bad_modules(tmp_path, monkeypatch):
    """Importable modules of broken plugins: a reader whose sniff raises, one whose import hangs."""
    (tmp_path / "rockassess_test_bad_readers.py").write_text(_BAD_READERS)
    (tmp_path / "rockassess_test_hangs.py").write_text("import time\ntime.sleep(60)\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    return tmp_path


@pytest.mark.filterwarnings("ignore::rockassess.io.records.DroppedComponentWarning")
def test_a_reader_whose_sniff_raises_is_skipped_with_one_note(extra_plugins, bad_modules):
    extra_plugins.append(
        _ep("raising-sniff", "rockassess_test_bad_readers:RaisingSniff", "rockassess.readers")
    )
    registry.refresh()
    example = ra.__file__.replace("rockassess/__init__.py", "records/synthetic_ricker.mseed")
    with pytest.warns(Note, match="reader plugin 'raising-sniff' was skipped: its sniff raised ValueError"):
        recs = ra.read_record(example)
    assert {r.component for r in recs} == {"E", "N"}


def test_a_plugin_whose_import_hangs_is_given_up_naming_it(extra_plugins, bad_modules, monkeypatch):
    import time

    monkeypatch.setenv("ROCKASSESS_PLUGIN_TIMEOUT_S", "1")
    extra_plugins.append(_ep("hangs", "rockassess_test_hangs:Reader", "rockassess.readers"))
    registry.refresh()
    t0 = time.monotonic()
    with pytest.warns(
        registry.PluginWarning, match="reader plugin 'hangs' .* did not finish importing in 1 s"
    ):
        names = registry.usable("reader")
    assert "hangs" not in names and "obspy" in names
    res = runner.invoke(app, ["plugins"])  # listed as broken, and not waited for again
    assert res.exit_code == 0 and "did not finish importing" in res.stdout.replace("\n", " ")
    assert time.monotonic() - t0 < 10


def test_a_name_claimed_twice_is_still_usable_as_package_name(extra_plugins):
    extra_plugins.append(_ep("ricker", "rockassess_plugins.pulses.harmonic:SinePulse", "rockassess.pulses"))
    registry.refresh()
    with warnings.catch_warnings():
        warnings.simplefilter("error", registry.PluginWarning)  # both usable: nothing skipped
        names = ra.pulse_names()
    assert {"rockassess:ricker", "evil-plugins:ricker"} <= set(names) and "ricker" not in names
    res = runner.invoke(
        app,
        ["simulate", "--pulse", "rockassess:ricker", "--amplitude", "0.3", "--frequency", "1"]
        + ["--b", "0.2", "--h", "1"],
    )
    assert res.exit_code == 0, res.stderr
    bad = runner.invoke(
        app,
        ["simulate", "--pulse", "ricker", "--amplitude", "0.3", "--frequency", "1", "--b", "0.2", "--h", "1"],
    )
    assert bad.exit_code == 2 and "name one as rockassess:ricker or evil-plugins:ricker" in bad.stderr


@pytest.mark.filterwarnings("ignore::rockassess.io.records.DroppedComponentWarning")
@pytest.mark.parametrize(
    "kind, group, value, option, needle",
    [
        ("solver", "rockassess.solvers", "LyingSolver", ["--solver", "lying"], "solver plugin 'lying' broke"),
        (
            "surrogate",
            "rockassess.surrogates",
            "OverconfidentSurrogate",
            ["--surrogate", "overconfident"],
            "surrogate plugin 'overconfident' broke its contract: a probability is NaN, infinite or outside",
        ),
    ],
    ids=["a solver that says NaN survives", "a surrogate that says 1.5"],
)
def test_a_plugin_that_lies_is_exit_3_naming_it_and_junit_fails(
    kind, group, value, option, needle, extra_plugins, bad_modules, tmp_path
):
    import shutil

    from rockassess.cli import main

    name = option[1]
    extra_plugins.append(_ep(name, f"rockassess_test_bad_readers:{value}", group))
    registry.refresh()
    example = ra.__file__.replace("rockassess/__init__.py", "records/synthetic_ricker")
    for suffix in ("mseed", "xml"):
        shutil.copy(f"{example}.{suffix}", tmp_path / f"rec.{suffix}")
    out = tmp_path / "out"
    out.mkdir()
    argv = [
        "evaluate",
        str(tmp_path / "rec.mseed"),
        "--grid-size",
        "4",
        "--no-plots",
        "--out",
        str(out),
        *option,
    ]
    import contextlib
    import io

    err = io.StringIO()
    with contextlib.redirect_stderr(err), pytest.raises(SystemExit) as exit_info:
        main(argv)
    assert exit_info.value.code == 3, err.getvalue()
    assert needle in err.getvalue()
    junit = (out / "junit.xml").read_text()
    assert 'errors="1"' in junit and 'failures="0"' in junit and "broke its contract" in junit
    assert not (out / "report.json").exists()
