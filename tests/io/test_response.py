"""Spectra in inspect: the 5 %-damped pseudo-acceleration spectrum
(eqsig) and the Fourier amplitude spectrum, checked against independent computations: the
closed form of an undamped oscillator under a sine, scipy's lsim, and a sine's transform."""

import json
from pathlib import Path

import jsonschema
import numpy as np
import pytest
from scipy.signal import lsim

import rockassess as ra
from rockassess.cli import main
from rockassess.io.response import SPECTRUM_PERIODS_S, fourier_amplitude, pseudo_acceleration_g
from rockassess.report.writers import schema

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "records" / "synthetic_ricker.mseed"


def _sine(amplitude_g=0.3, frequency_hz=1.0, duration_s=20.0, dt=0.002):
    t = np.arange(0.0, duration_s, dt)
    return ra.Record(acc_g=amplitude_g * np.sin(2 * np.pi * frequency_hz * t), dt=dt, component="X"), t


@pytest.mark.parametrize("period_s", [0.3, 0.7, 1.5, 3.0])
def test_undamped_sa_under_a_sine_is_the_closed_form(period_s):
    # u'' + wn^2 u = -a sin(w t) from rest: u = -a / (wn^2 - w^2) (sin w t - (w / wn) sin wn t)
    rec, t = _sine()
    w, wn = 2 * np.pi * 1.0, 2 * np.pi / period_s
    u = -0.3 * ra.G / (wn**2 - w**2) * (np.sin(w * t) - (w / wn) * np.sin(wn * t))
    expected = wn**2 * np.max(np.abs(u)) / ra.G
    assert pseudo_acceleration_g(rec, [period_s], damping=0.0)[0] == pytest.approx(expected, rel=1e-3)


def test_five_percent_sa_of_a_record_is_scipy_lsim_s():
    rec = ra.read_record(EXAMPLE)[0]
    periods = [0.1, 0.3, 1.0, 2.0, 5.0]
    ours = pseudo_acceleration_g(rec, periods)
    for period, sa in zip(periods, ours, strict=True):
        wn = 2 * np.pi / period
        # x = (u, u'), x' = (u', -wn^2 u - 2 xi wn u' - a); the input linearly interpolated (as N & J)
        system = (
            np.array([[0.0, 1.0], [-(wn**2), -2 * 0.05 * wn]]),
            np.array([[0.0], [-1.0]]),
            np.array([[1.0, 0.0]]),
            np.array([[0.0]]),
        )
        _, u, _ = lsim(system, rec.acc_g * ra.G, rec.time_s)
        assert sa == pytest.approx(wn**2 * np.max(np.abs(u)) / ra.G, rel=1e-4), period


def test_the_fourier_amplitude_of_a_sine_peaks_at_its_frequency_with_a_t_over_2():
    rec, _ = _sine(amplitude_g=0.2, frequency_hz=2.0, duration_s=10.0, dt=0.005)
    f, amplitude = fourier_amplitude(rec)
    k = int(np.argmax(amplitude))
    assert f[k] == pytest.approx(2.0)
    assert amplitude[k] == pytest.approx(0.2 * ra.G * 10.0 / 2, rel=1e-9)
    assert f[-1] == pytest.approx(0.5 / rec.dt)


def test_inspect_json_gives_sa_at_the_documented_periods(capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["inspect", str(EXAMPLE), "--json"])
    assert exit_info.value.code in (0, None)
    data = json.loads(capsys.readouterr().out)
    jsonschema.validate(data, schema("inspect"))
    rows = data["records"]
    for row, rec in zip(rows, ra.read_record(EXAMPLE), strict=True):
        spectrum = row["response_spectrum"]
        assert spectrum["damping"] == 0.05 and spectrum["periods_s"] == list(SPECTRUM_PERIODS_S)
        assert spectrum["sa_g"] == pytest.approx(pseudo_acceleration_g(rec).tolist(), rel=1e-12)
        assert spectrum["sa_g"][0] == pytest.approx(rec.pga_g)  # the short-period limit is the PGA


def test_inspect_plot_draws_the_spectra_beside_the_time_histories(tmp_path):
    from matplotlib.image import imread

    path = tmp_path / "record.png"
    with pytest.raises(SystemExit) as exit_info:
        main(["inspect", str(EXAMPLE), "--plot", str(path)])
    assert exit_info.value.code in (0, None)
    image = imread(path)
    assert image.shape[1] == pytest.approx(2 * image.shape[0], rel=0.01)  # 13 x 6.5 in: two columns
    right = image[:, int(0.65 * image.shape[1]) :, :3]
    assert (right < 0.5).mean() > 0.01  # the spectra's axes and curves are drawn there
