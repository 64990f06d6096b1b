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

Their classifier was calibrated with Daubechies-4 extractions; ours uses a Mexican hat, so
scores near zero are ambiguous (reported as such), and the result is a guide, not a verdict.
"""

from __future__ import annotations

import numpy as np
import pywt

from .processing import velocity_m_s

WAVELET = "mexh"
N_WAVELETS = 10
#: Peak of the Mexican hat's Fourier transform (w^2 exp(-w^2/2) peaks at w = sqrt 2), cycles per
#: unit scale: the pseudo-frequency that turns the CWT scale into the pulse period Tp.
CENTRE_FREQUENCY = np.sqrt(2.0) / (2.0 * np.pi)


def _score(pgv_cm_s: float, pgv_ratio: float, energy_ratio: float) -> float:
    """Shahi & Baker (2014) logistic-regression score from PC and PGV; > 0 is pulse-like."""
    pc = 0.63 * pgv_ratio + 0.777 * energy_ratio
    p = (pc - 1.208421) / 0.2462717
    v = (pgv_cm_s - 11.58861) / 18.88015
    return float(-7.817 - 0.5679 * p * p - 0.1516 * v * v - 3.0253 * p - 1.7396 * v - 2.7156 * p * v)


def _wavelet_at(n: int, dt: float, scale: float, centre: int) -> np.ndarray:
    """The Mexican hat of ``scale`` (samples) centred on sample ``centre``, length n."""
    psi, x = pywt.ContinuousWavelet(WAVELET).wavefun(level=12)
    t = (np.arange(n) - centre) / scale
    return np.interp(t, x, psi, left=0.0, right=0.0)


def _extract(v: np.ndarray, dt: float, scale: float, centre: int) -> np.ndarray:
    """Sum of up to N_WAVELETS least-squares wavelets at one scale near ``centre``."""
    pulse = np.zeros_like(v)
    resid = v.copy()
    reach = int(np.ceil(0.4 * scale))
    lo, hi = max(centre - reach, 0), min(centre + reach + 1, v.size)
    for _ in range(N_WAVELETS):
        coef, _ = pywt.cwt(resid, [scale], WAVELET)
        k = lo + int(np.argmax(np.abs(coef[0, lo:hi])))
        w = _wavelet_at(v.size, dt, scale, k)
        energy = float(w @ w)
        if energy <= 0:
            break
        amp = float(resid @ w) / energy
        pulse += amp * w
        resid = v - pulse
    return pulse


def pulse_indicator(records) -> dict:
    """Pulse-likeness of one record or its two horizontals: is_pulse, score, Tp (s), orientation."""
    records = list(records)
    rec = records[0]
    dt, n = rec.dt, min(r.npts for r in records)
    vels = [100.0 * velocity_m_s(r)[:n] for r in records[:2]]
    f_lo, f_hi = 1 / 20.0, min(1 / 0.25, 0.2 / dt)  # Tp from 0.25 to 20 s
    centre_freq = CENTRE_FREQUENCY
    scales = centre_freq / (np.geomspace(f_lo, f_hi, 80) * dt)
    coefs = [pywt.cwt(v, scales, WAVELET)[0] for v in vels]
    angles = np.arange(0, 180, 1) if len(vels) == 2 else np.array([0])
    best = (-1.0, 0, 0, 0)
    for ang in angles:
        c = coefs[0] if len(vels) == 1 else (np.cos(np.radians(ang)) * coefs[0]
                                              + np.sin(np.radians(ang)) * coefs[1])
        i, k = np.unravel_index(int(np.argmax(np.abs(c))), c.shape)
        if abs(c[i, k]) > best[0]:
            best = (float(abs(c[i, k])), int(ang), int(i), int(k))
    _, ang, i, k = best
    v = vels[0] if len(vels) == 1 else (np.cos(np.radians(ang)) * vels[0] + np.sin(np.radians(ang)) * vels[1])
    scale = float(scales[i])
    pulse = _extract(v, dt, scale, k)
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
    return {"is_pulse": bool(score > 0 and not late), "score": score,
            "ambiguous": bool(abs(score) < 1.0), "tp_s": float(tp),
            "orientation_deg": ang if len(vels) == 2 else None,
            "components": [r.component for r in records[:2]],
            "pgv_cm_s": pgv, "pgv_ratio": pgv_ratio, "energy_ratio": energy_ratio, "late": late,
            "pulse_time_s": k * dt, "method": "Shahi & Baker (2014) score; Mexican-hat CWT of velocity"}


__all__ = ["pulse_indicator"]
