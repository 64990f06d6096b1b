"""Equivalent-pulse fitting: known embedded pulses are recovered; real records as published."""

import json

import numpy as np
import pytest
from typer.testing import CliRunner

import rockassess as ra
from rockassess.cli import app
from rockassess.equivalent.fitting import fit_pulse, fitted_pulse
from rockassess.equivalent.pulse_likeness import pulse_indicator
from rockassess.io.synthetic import synthetic_motion

#: Per type: nominal amplitude (g) and the frequency range (Hz) drawn. Fling (T-Ricker) pulses
#: are long-period (2-7 s), the others 0.4-1.1 Hz: near-fault pulses of 1-2.5 s.
BUILTIN = ["sine", "cosine", "ricker", "tricker", "rect"]  # other installed pulses stay out
CASES = {
    "ricker": (0.30, (0.42, 1.12)),
    "sine": (0.25, (0.42, 1.12)),
    "cosine": (0.25, (0.42, 1.12)),
    "rect": (0.20, (0.42, 1.12)),
    "tricker": (0.30, (0.15, 0.45)),
}


def _synthetic_case(name: str, seed: int):
    """A pulse of random amplitude, frequency, start and polarity in noise of 0.5-1 times its PGA."""
    amp0, (f_lo, f_hi) = CASES[name]
    rng = np.random.default_rng(100 + seed)
    freq = rng.uniform(f_lo, f_hi)
    amp = amp0 * rng.uniform(0.8, 1.3)
    pulse = ra.pulse(name, amp, freq, t0=rng.uniform(3, 8), polarity=int(rng.choice([-1, 1])))
    acc = synthetic_motion(pulse, 25.0, 0.01, noise_pga_g=amp * rng.uniform(0.5, 1.0), seed=seed)
    return pulse, ra.Record(acc_g=acc, dt=0.01, source=f"synthetic-{name}-{seed}")


@pytest.mark.slow
@pytest.mark.parametrize("name", list(CASES))
def test_embedded_pulses_are_recovered_in_nine_of_ten_cases(name):
    hits = []
    for seed in range(10):
        truth, rec = _synthetic_case(name, seed)
        res = fit_pulse(rec, BUILTIN, cache=False)
        fit = next(f for f in res.fits if f["pulse"] == name)
        hits.append(
            res.best == name
            and abs(fit["frequency_hz"] / truth.frequency_hz - 1) <= 0.05
            and abs(fit["amplitude_g"] / truth.amplitude_g - 1) <= 0.10
            and fit["polarity"] == truth.polarity
        )
    assert sum(hits) >= 9, hits


def test_a_clean_pulse_is_recovered_exactly():
    pulse = ra.pulse("ricker", 0.3, 0.8, t0=5.0, polarity=-1)
    rec = ra.Record(acc_g=pulse.acceleration(0.01 * np.arange(2001)), dt=0.01)
    res = fit_pulse(rec, ["ricker"], rocking=False, cache=False)
    fit = res.fits[0]
    assert fit["method"] == "acceleration"
    assert fit["frequency_hz"] == pytest.approx(0.8, rel=1e-6)
    assert fit["amplitude_g"] == pytest.approx(0.3, rel=1e-6)
    assert fit["t0_s"] == pytest.approx(5.0, abs=1e-5) and fit["polarity"] == -1


@pytest.fixture(scope="module")
def duzce(shared_dir):
    rec = ra.read_record(shared_dir / "records/RSN1158_KOCAELI_DZC180.AT2")[0]
    return rec, fit_pulse(rec, BUILTIN, cache=False)


def test_duzce_ricker_is_the_papers_equivalent_pulse(duzce):
    """Paper: 0.28 g / 0.77 Hz and 0.33 g / 0.88 Hz reproduce Duzce's rocking."""
    _, res = duzce
    ricker = next(f for f in res.fits if f["pulse"] == "ricker")
    assert 0.7 <= ricker["frequency_hz"] <= 1.0
    assert 0.25 <= ricker["amplitude_g"] <= 0.40
    rocking = ricker["quality"]["rocking"]
    assert rocking["verdict_agreement"] >= 0.9 and rocking["cells"] == 156
    assert ricker["method"] == "rocking"  # the least-squares fit alone does not reproduce rocking
    assert rocking["acceleration_fit_misfit_log_rms"] > rocking["misfit_log_rms"] + 0.25


def test_fits_are_cached_by_content(duzce, tmp_path, monkeypatch):
    monkeypatch.setenv("ROCKASSESS_CACHE", str(tmp_path))
    rec, _ = duzce
    first = fit_pulse(rec, ["ricker", "sine"])
    again = fit_pulse(rec, ["ricker", "sine"])
    assert not first.cached and again.cached
    assert again.fits == json.loads(json.dumps(first.fits))
    changed = fit_pulse(rec.with_(rec.acc_g * 1.01), ["ricker", "sine"])
    assert not changed.cached


def test_el_centro_4_is_pulse_like_near_4_8_s(shared_dir):
    recs = ra.read_record(
        [
            shared_dir / "records/RSN179_IMPVALL_H-E04140.AT2",
            shared_dir / "records/RSN179_IMPVALL_H-E04230.AT2",
        ]
    )
    like = pulse_indicator(recs)
    assert like["is_pulse"] and not like["late"]
    assert like["tp_s"] == pytest.approx(4.79, rel=0.05)
    assert abs(like["orientation_deg"] - 89) <= 10  # Shahi & Baker: about 89 degrees from 140


def test_el_centro_1940_has_no_pulse_and_the_fit_says_so(shared_dir):
    rec = ra.read_record(shared_dir / "records/RSN6_IMPVALL_I-ELC180.AT2")[0]
    res = fit_pulse(rec, ["ricker"], cache=False)
    assert not res.pulse_likeness["is_pulse"]
    assert "should not be trusted" in res.trust


def test_fit_cli_json_and_plot(tmp_path):
    pulse = ra.pulse("sine", 0.25, 0.8, t0=4.0)
    rec = ra.Record(acc_g=synthetic_motion(pulse, 15.0, 0.01, 0.1, seed=1), dt=0.01)
    csv = tmp_path / "rec.csv"
    csv.write_text("".join(f"{a:.8f}\n" for a in rec.acc_g))
    png = tmp_path / "fit.png"
    res = CliRunner().invoke(
        app,
        [
            "fit",
            str(csv),
            "--units",
            "g",
            "--dt",
            "0.01",
            "--pulse",
            "sine",
            "--pulse",
            "ricker",
            "--json",
            "--plot",
            str(png),
            "--no-cache",
        ],
    )
    assert res.exit_code == 0, res.stderr
    data = json.loads(res.stdout)
    assert data["best"] == "sine" and {f["pulse"] for f in data["fits"]} == {"sine", "ricker"}
    best = data["fits"][0]
    assert {"amplitude_g", "frequency_hz", "t0_s", "polarity", "quality"} <= set(best)
    assert best["frequency_hz"] == pytest.approx(0.8, rel=0.05)
    assert png.read_bytes()[:4] == b"\x89PNG"
    assert fitted_pulse(best).name == "sine"
