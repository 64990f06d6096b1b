"""Answers that say what they stand for: a rocking pulse with a net velocity the record lacks
says so, the spectra never quote an overturning PGA they cannot have, a weak record says nothing
lifts, inspect flags a drifting PGD, and fit --plot draws every component it fitted."""

import shutil
from pathlib import Path

import numpy as np
import pytest

import rockassess as ra
from rockassess.assess import pipeline as assess
from rockassess.cli import main
from rockassess.equivalent.equivalence import net_velocity_note
from rockassess.equivalent.rocking_spectra import SPECTRA_MAX_SCALE
from rockassess.io.processing import displacement_drift
from rockassess.model.codec import as_model
from rockassess.model.report import Report as ReportModel
from rockassess.report import text
from rockassess.report.writers import plain

REPO = Path(ra.__file__).resolve().parents[1]


class _Step:
    """A one-signed acceleration pulse: 0.2 g for 1 s, a 1.96 m/s step in velocity."""

    def acceleration(self, t):
        return np.where((t >= 2.0) & (t < 3.0), 0.2, 0.0)


def test_a_rocking_pulse_with_a_net_velocity_says_it_stands_for_the_rocking_only():
    t = np.arange(0, 20, 0.01)
    two_sided = 0.2 * np.sin(2 * np.pi * 0.5 * t) * (t < 2.0)  # one whole cycle: the velocity returns
    rec = ra.Record(acc_g=two_sided, dt=0.01, component="X", source="directivity")
    note = net_velocity_note(rec, _Step())
    assert note and "+1.96 m/s" in note and "an equivalent for the rocking, not for the motion" in note
    assert net_velocity_note(rec, _Same(two_sided)) is None


class _Same:
    def __init__(self, acc):
        self.acc = acc

    def acceleration(self, t):
        return self.acc


@pytest.mark.filterwarnings("ignore::rockassess.io.records.DroppedComponentWarning")
def test_the_spectra_never_quote_an_overturning_pga_beyond_their_scan():
    rec = ra.read_record(REPO / "records" / "synthetic_ricker.mseed", component="E")[0]
    c = assess.evaluate([rec], outputs=["spectra"])["components"][0]
    spec, pulse = c["spectra"], c["fit"]["pulse"]
    values = [v for v in spec["pulse_min_overturning_pga_g"] if v is not None]
    assert values and max(values) <= SPECTRA_MAX_SCALE * pulse["amplitude_g"] * (1 + 1e-12)
    record = [v for v in spec["record_min_overturning_pga_g"] if v is not None]
    assert max(record) <= SPECTRA_MAX_SCALE * rec.pga_g * (1 + 1e-9)


def test_a_weak_record_says_nothing_lifts():
    t = np.arange(0, 10, 0.01)
    rec = ra.Record(acc_g=0.001 * np.sin(2 * np.pi * t), dt=0.01, component="X", source="weak", station="W")
    report = assess.evaluate([rec], stamp=False)
    model = as_model(ReportModel, plain(dict(report)))
    said = "\n".join(text.verdict_lines(model))
    assert "nothing lifts" in said and "nothing was assessed" not in said


def test_a_drifting_pgd_is_flagged_and_a_processed_one_is_not(tmp_path, monkeypatch, capsys):
    t = np.arange(0, 20, 0.01)
    acc = 0.2 * np.sin(2 * np.pi * t) * np.exp(-(((t - 5) / 2) ** 2))
    drifting = ra.Record(acc_g=acc + 0.002, dt=0.01, component="X", source="raw")
    assert "drifts" in displacement_drift(drifting) and "--process" in displacement_drift(drifting)
    assert displacement_drift(ra.Record(acc_g=acc, dt=0.01, component="X", source="clean")) is None
    np.savetxt(tmp_path / "raw.csv", acc + 0.002)
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as exit_info:
        main(["inspect", "raw.csv", "--units", "g", "--dt", "0.01"])
    assert exit_info.value.code == 0 and "raw double integration that drifts" in capsys.readouterr().out


@pytest.mark.filterwarnings("ignore::rockassess.io.records.DroppedComponentWarning")
def test_fit_plot_draws_every_component(tmp_path, monkeypatch, capsys):
    from PIL import Image

    for suffix in ("mseed", "xml"):
        shutil.copy(REPO / "records" / f"synthetic_ricker.{suffix}", tmp_path / f"rec.{suffix}")
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as exit_info:
        main(["fit", "rec.mseed", "--rocking-grid", "8", "--plot", "both.png"])
    assert exit_info.value.code == 0
    with pytest.raises(SystemExit):
        main(["fit", "rec.mseed", "--component", "E", "--rocking-grid", "8", "--plot", "one.png"])
    both, one = Image.open(tmp_path / "both.png"), Image.open(tmp_path / "one.png")
    assert both.size[1] > 1.8 * one.size[1]  # two components, two pairs of panels


def test_an_exact_map_beyond_the_work_bound_is_refused_before_any_work():
    import time

    from rockassess.errors import RockassessError

    t = np.arange(6_000_000) * 1e-6  # 6 s at 1 MHz: 6 million samples
    rec = ra.Record(acc_g=0.3 * np.sin(2 * np.pi * t), dt=1e-6, component="X", source="fine.csv")
    t0 = time.perf_counter()
    with pytest.raises(
        RockassessError, match=r"fine.csv: X: an exact map of 3,600 cells over 6,000,000 samples"
    ):
        assess.evaluate([rec])
    assert time.perf_counter() - t0 < 5


def test_a_finely_sampled_record_s_pulse_likeness_costs_what_an_ordinary_one_does():
    from rockassess.equivalent.pulse_likeness import pulse_indicator

    t = np.arange(0, 4, 0.005)
    acc = 0.3 * np.sin(2 * np.pi * 0.8 * t) * np.exp(-(((t - 2) / 0.6) ** 2))
    coarse = ra.Record(acc_g=acc, dt=0.005, component="X", source="c")
    tf = np.arange(0, 4, 0.0001)
    fine = ra.Record(acc_g=np.interp(tf, t, acc), dt=0.0001, component="X", source="f")
    a, b = pulse_indicator([coarse]), pulse_indicator([fine])
    assert a["classification"] == b["classification"]
    assert b["tp_s"] == pytest.approx(a["tp_s"], rel=0.02) and b["score"] == pytest.approx(
        a["score"], abs=0.2
    )
