"""Is there a velocity pulse? An indicator in the spirit of Shahi & Baker (2014).

1. Velocity (cm/s) of each horizontal; with two, every orientation 0-179 degrees is
   considered (the CWT is linear, so the rotated transforms are combinations of two).
2. A continuous wavelet transform (PyWavelets, Mexican-hat wavelet, which is a Ricker
   in velocity) finds the largest coefficient: its scale gives the pulse period Tp
   (the period at the peak of the wavelet's spectrum) and its time the pulse's position.
3. The pulse is extracted as up to 10 least-squares wavelets at that scale near that
   time; from the residual, the PGV ratio and the energy ratio give Shahi & Baker's
   principal component PC = 0.63 PGV_ratio + 0.777 E_ratio, and their published score
   (with the record's PGV) says pulse-like when it is positive and the pulse is not late
   (it starts after 17 % of the record's velocity energy has arrived).

Their classifier was calibrated with Daubechies-4 extractions; ours uses a Mexican hat by
default (``wavelet="db4"`` gives Baker's). On 27 synthetic cases (pulses of known period in
noise, noise alone, mixtures) the two give the same verdict on all 27 and Tp within 12 %;
Baker (2007)'s verdict beside it agrees on 23 (test). Scores near zero are ambiguous (reported
as such), and the result is a guide, not a verdict.

Baker (2007), from the same extraction, is reported beside it (``baker_2007``): the pulse
indicator PI = 1 / (1 + exp(-23.3 + 14.6 PGV_ratio + 20.5 E_ratio)) with pulse-like at
PI > 0.85 (non-pulse below 0.15, ambiguous between), the early-arrival condition (10 % of the
pulse's velocity energy arrives before 20 % of the record's) and PGV >= 30 cm/s, all three
required (Baker 2007, BSSA 97(5), thresholds of its section "Classification"). Its pulse
period is the period of the Fourier amplitude peak of the record's velocity over the
extracted pulse's span (1-99 % of its energy), which reproduces the period of a
Mavroeidis-Papageorgiou pulse to within 10 % (test); the CWT scale's pseudo-period
(``tp_s``, the Shahi & Baker convention) reads about 10 % longer on such pulses.
"""

from __future__ import annotations

import functools

import numpy as np
import pywt

from ..io.processing import velocity_m_s

WAVELET = "mexh"
N_WAVELETS = 10
#: Peak of the Mexican hat's Fourier transform (w^2 exp(-w^2/2) peaks at w = sqrt 2), cycles per
#: unit scale: the pseudo-frequency that turns the CWT scale into the pulse period Tp.
CENTRE_FREQUENCY = np.sqrt(2.0) / (2.0 * np.pi)


#: Baker (2007): pulse-like above this pulse indicator, non-pulse below NON_PULSE_PI.
PULSE_PI, NON_PULSE_PI = 0.85, 0.15
#: Baker (2007): a pulse-like record has PGV of at least this (cm/s).
MIN_PGV_CM_S = 30.0


def baker_2007(v: np.ndarray, pulse: np.ndarray, dt: float, pgv_ratio: float, energy_ratio: float) -> dict:
    """Baker's (2007) classification from an extracted velocity pulse (cm/s) and the residual's
    PGV and energy ratios: PI, early arrival, PGV, the verdict and the pulse period (s)."""
    pi = 1.0 / (1.0 + float(np.exp(-23.3 + 14.6 * pgv_ratio + 20.5 * energy_ratio)))
    e_rec = np.cumsum(v * v) / max(float(v @ v), 1e-300)
    e_pulse = np.cumsum(pulse * pulse) / max(float(pulse @ pulse), 1e-300)
    early = bool(np.searchsorted(e_pulse, 0.10) <= np.searchsorted(e_rec, 0.20))
    pgv = float(np.max(np.abs(v)))
    i0, i1 = int(np.searchsorted(e_pulse, 0.01)), int(np.searchsorted(e_pulse, 0.99))
    from scipy.signal.windows import tukey

    seg = v[i0 : i1 + 1] * tukey(i1 - i0 + 1, 0.2)
    nfft = 16 * max(seg.size, int(40.0 / dt))
    spec, f = np.abs(np.fft.rfft(seg, nfft)), np.fft.rfftfreq(nfft, dt)
    band = (f >= 1 / 20.0) & (f <= min(4.0, 0.2 / dt))
    tp = float(1.0 / f[band][np.argmax(spec[band])]) if band.any() else float("nan")
    is_pulse = bool(pi > PULSE_PI and early and pgv >= MIN_PGV_CM_S)
    if is_pulse:
        verdict = "pulse-like"
    elif pi > PULSE_PI:  # the indicator alone says pulse; a condition fails: never "pulse-like" then
        verdict = "non-pulse: " + ("the pulse arrives late" if not early else "PGV below 30 cm/s")
    else:
        verdict = "non-pulse" if pi < NON_PULSE_PI else "ambiguous"
    return {
        "pulse_indicator": pi,
        "classification": verdict,
        "early_arrival": early,
        "pgv_cm_s": pgv,
        "pgv_at_least_30_cm_s": pgv >= MIN_PGV_CM_S,
        "is_pulse": is_pulse,
        "tp_s": tp,
        "source": "Baker (2007), BSSA 97(5): PI > 0.85, early arrival, PGV >= 30 cm/s",
    }


def _score(pgv_cm_s: float, pgv_ratio: float, energy_ratio: float) -> float:
    """Shahi & Baker (2014) logistic-regression score from PC and PGV; > 0 is pulse-like."""
    pc = 0.63 * pgv_ratio + 0.777 * energy_ratio
    p = (pc - 1.208421) / 0.2462717
    v = (pgv_cm_s - 11.58861) / 18.88015
    return float(-7.817 - 0.5679 * p * p - 0.1516 * v * v - 3.0253 * p - 1.7396 * v - 2.7156 * p * v)


@functools.cache
def _shape(wavelet: str) -> tuple[np.ndarray, np.ndarray]:
    """The wavelet function psi on its grid x, centred on 0 (a discrete wavelet's support is);
    computed once per wavelet (every extraction step and every scale read it)."""
    if wavelet in pywt.wavelist(kind="continuous"):
        psi, x = pywt.ContinuousWavelet(wavelet).wavefun(level=12)
        return psi, x
    _, psi, x = pywt.Wavelet(wavelet).wavefun(level=10)
    return psi, x - 0.5 * (x[0] + x[-1])


def _wavelet_at(n: int, dt: float, scale: float, centre: int, wavelet: str = WAVELET) -> np.ndarray:
    """The wavelet of ``scale`` (samples) centred on sample ``centre``, length n."""
    psi, x = _shape(wavelet)
    t = (np.arange(n) - centre) / scale
    return np.interp(t, x, psi, left=0.0, right=0.0)


def _cwt(v: np.ndarray, scales, wavelet: str) -> np.ndarray:
    """CWT coefficients (scales x samples): PyWavelets' for a continuous wavelet; for a discrete
    one (Baker's Daubechies-4) the correlation with psi(t / s) / sqrt(s), as MATLAB's cwt."""
    if wavelet in pywt.wavelist(kind="continuous"):
        return pywt.cwt(v, scales, wavelet, method="fft")[0]
    from scipy.signal import fftconvolve

    psi, x = _shape(wavelet)
    out = np.empty((len(scales), v.size))
    for i, s in enumerate(scales):
        reach = int(np.ceil(x[-1] * s))
        kernel = np.interp(np.arange(-reach, reach + 1) / s, x, psi) / np.sqrt(s)
        out[i] = fftconvolve(v, kernel[::-1], mode="same")
    return out


def _extract(v: np.ndarray, dt: float, scale: float, centre: int, wavelet: str = WAVELET) -> np.ndarray:
    """Sum of up to N_WAVELETS least-squares wavelets at one scale near ``centre``."""
    pulse = np.zeros_like(v)
    resid = v.copy()
    reach = int(np.ceil(0.4 * scale))
    lo, hi = max(centre - reach, 0), min(centre + reach + 1, v.size)
    for _ in range(N_WAVELETS):
        coef = _cwt(resid, [scale], wavelet)
        k = lo + int(np.argmax(np.abs(coef[0, lo:hi])))
        w = _wavelet_at(v.size, dt, scale, k, wavelet)
        energy = float(w @ w)
        if energy <= 0:
            break
        amp = float(resid @ w) / energy
        pulse += amp * w
        resid = v - pulse
    return pulse


#: The finest sampling the velocity pulse is sought at (s): pulses of 0.25-20 s need no more, and
#: a record sampled finer (a 2 s record at 1e-5 s) is low-passed and decimated to it first, so
#: that the CWT's time and memory stay those of an ordinary record.
ANALYSIS_DT_S = 0.005


def _coarsened(vels: list[np.ndarray], dt: float) -> tuple[list[np.ndarray], float]:
    """The velocities decimated by the integer factor that brings dt up to ANALYSIS_DT_S (with
    scipy's anti-aliasing polyphase filter); unchanged at 0.0025 s and coarser."""
    q = int(ANALYSIS_DT_S // dt)
    if q < 2:
        return vels, dt
    from scipy.signal import resample_poly

    return [resample_poly(v, 1, q) for v in vels], dt * q


def pulse_indicator(records, wavelet: str = WAVELET) -> dict:
    """Pulse-likeness of one record or of its two horizontals over every orientation: is_pulse
    and its label ``classification`` (which never contradict), the score, Tp (s), the
    orientation (degrees from the first component, for a pair) and the pulse's peak velocity.

    ``wavelet``: the Mexican hat by default; ``"db4"`` extracts with Baker's Daubechies-4."""
    records = list(records)
    rec = records[0]
    dt, n = rec.dt, min(r.npts for r in records)
    vels = [100.0 * velocity_m_s(r)[:n] for r in records[:2]]
    vels, dt = _coarsened(vels, dt)
    n = vels[0].size
    f_lo, f_hi = 1 / 20.0, min(1 / 0.25, 0.2 / dt)  # Tp from 0.25 to 20 s
    centre_freq = CENTRE_FREQUENCY if wavelet == WAVELET else pywt.central_frequency(wavelet)
    scales = centre_freq / (np.geomspace(f_lo, f_hi, 80) * dt)
    coefs = [_cwt(v, scales, wavelet) for v in vels]
    angles = np.arange(0, 180, 1) if len(vels) == 2 else np.array([0])
    best = (-1.0, 0, 0, 0)
    for ang in angles:
        c = (
            coefs[0]
            if len(vels) == 1
            else (np.cos(np.radians(ang)) * coefs[0] + np.sin(np.radians(ang)) * coefs[1])
        )
        i, k = np.unravel_index(int(np.argmax(np.abs(c))), c.shape)
        if abs(c[i, k]) > best[0]:
            best = (float(abs(c[i, k])), int(ang), int(i), int(k))
    _, ang, i, k = best
    v = vels[0] if len(vels) == 1 else (np.cos(np.radians(ang)) * vels[0] + np.sin(np.radians(ang)) * vels[1])
    scale = float(scales[i])
    pulse = _extract(v, dt, scale, k, wavelet)
    resid = v - pulse
    pgv = float(np.max(np.abs(v)))
    pgv_ratio = float(np.max(np.abs(resid)) / pgv) if pgv > 0 else 1.0
    e_total = float(v @ v)
    energy_ratio = float(resid @ resid / e_total) if e_total > 0 else 1.0
    score = _score(pgv, pgv_ratio, energy_ratio)
    cum_v = np.cumsum(v * v) / max(e_total, 1e-300)
    cum_p = np.cumsum(pulse * pulse) / max(float(pulse @ pulse), 1e-300)
    start = int(np.searchsorted(cum_p, 0.05))
    late = bool(cum_v[min(start, n - 1)] >= 0.17)
    tp = dt * scale / centre_freq
    is_pulse, ambiguous = bool(score > 0 and not late), bool(abs(score) < 1.0)
    if is_pulse:
        label = "pulse-like" + (" (near the threshold)" if ambiguous else "")
    elif score > 0:
        label = "non-pulse: the pulse arrives late"
    else:
        label = "ambiguous (not pulse-like)" if ambiguous else "non-pulse"
    return {
        "is_pulse": is_pulse,
        "classification": label,
        "score": score,
        "ambiguous": ambiguous,
        "tp_s": float(tp),
        "pulse_pgv_cm_s": float(np.max(np.abs(pulse))),
        "orientation_deg": ang if len(vels) == 2 else None,
        "components": [r.component for r in records[:2]],
        "pgv_cm_s": pgv,
        "pgv_ratio": pgv_ratio,
        "energy_ratio": energy_ratio,
        "late": late,
        "pulse_time_s": k * dt,
        "method": "Shahi & Baker (2014) score; "
        + ("Mexican-hat" if wavelet == WAVELET else wavelet)
        + " CWT of velocity",
        "baker_2007": baker_2007(v, pulse, dt, pgv_ratio, energy_ratio),
    }


#: Bumped when pulse_indicator's output changes: its cached results are then recomputed.
LIKENESS_FORMAT = 1


def cached_pulse_indicator(records, wavelet: str = WAVELET) -> dict:
    """``pulse_indicator`` cached by content, like a fit: a warm run of a station's pair reads
    its classification back instead of recomputing the CWT over 180 orientations and importing
    scipy.signal (about 1.5 s of a warm evaluate)."""
    import json

    from .. import cache as caches

    records = list(records)
    key = caches.make_key(
        "pulse-likeness",
        LIKENESS_FORMAT,
        wavelet,
        *[(r.component, r.dt) for r in records],
        *[r.acc_g for r in records],
    )
    return caches.cached(
        "fits",
        key,
        "json",
        lambda: pulse_indicator(records, wavelet),
        lambda out: json.dumps(out).encode(),
        _decode_likeness,
    )


def _decode_likeness(payload: bytes) -> dict:
    import json

    out = json.loads(payload)
    if not (isinstance(out, dict) and {"is_pulse", "classification", "tp_s"} <= set(out)):
        raise ValueError("not a pulse-likeness")
    return out


__all__ = [
    "LIKENESS_FORMAT",
    "MIN_PGV_CM_S",
    "NON_PULSE_PI",
    "PULSE_PI",
    "baker_2007",
    "cached_pulse_indicator",
    "pulse_indicator",
]
