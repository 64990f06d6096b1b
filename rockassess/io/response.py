"""Elastic response of a record, as gmprocess and SeismoSignal show it: the pseudo-acceleration
response spectrum of a damped single-degree-of-freedom oscillator and the Fourier amplitude
spectrum of the acceleration.

The response spectrum is eqsig's (Nigam & Jennings 1969: exact for a piecewise-linear
excitation), the one fragility's ``sa:T`` uses; checked against the closed form of an
undamped oscillator under a sine and against scipy's ``lsim`` at 5 % (tests/io/test_response.py).
"""

from __future__ import annotations

import numpy as np

from ..constants import G

#: The periods (s) ``inspect --json`` gives Sa at: the short-period plateau to long periods
#: where near-fault pulses and rocking blocks live.
SPECTRUM_PERIODS_S = (
    0.01,
    0.02,
    0.05,
    0.1,
    0.15,
    0.2,
    0.3,
    0.4,
    0.5,
    0.75,
    1.0,
    1.5,
    2.0,
    3.0,
    4.0,
    5.0,
    7.5,
    10.0,
)
#: The damping ratio of the reported spectrum (the field's convention).
DAMPING = 0.05


def pseudo_acceleration_g(record, periods_s=SPECTRUM_PERIODS_S, damping: float = DAMPING) -> np.ndarray:
    """Sa(T) = (2 pi / T)^2 max|u| in g, for the oscillator periods ``periods_s`` (s); below 6 dt,
    where the samples cannot resolve the oscillator, eqsig gives the PGA (the spectrum's limit)."""
    from eqsig.sdof import pseudo_response_spectra

    periods = np.asarray(periods_s, dtype=float)
    return np.asarray(pseudo_response_spectra(record.acc_g * G, record.dt, periods, damping)[2]) / G


def fourier_amplitude(record) -> tuple[np.ndarray, np.ndarray]:
    """Frequencies (Hz, 0 to Nyquist) and the Fourier amplitude |dt sum a e^{-i 2 pi f t}| of the
    acceleration, in m/s (the continuous transform's units: m/s^2 times s)."""
    acc = record.acc_g * G
    return np.fft.rfftfreq(acc.size, record.dt), record.dt * np.abs(np.fft.rfft(acc))


def spectrum_entry(record) -> dict:
    """What ``inspect --json`` carries: Sa (g) at SPECTRUM_PERIODS_S, 5 % damped."""
    return {
        "damping": DAMPING,
        "periods_s": list(SPECTRUM_PERIODS_S),
        "sa_g": [float(x) for x in pseudo_acceleration_g(record)],
        "method": "eqsig pseudo_response_spectra (Nigam & Jennings 1969)",
    }


__all__ = ["DAMPING", "SPECTRUM_PERIODS_S", "fourier_amplitude", "pseudo_acceleration_g", "spectrum_entry"]
