"""What the record surrogate reads: the record's history once, and each block's four numbers.

The record (``branch_input``): the acceleration low-passed at LOWPASS_HZ (``lowpass``), resampled every
BRANCH_DT_S and divided by its PGA, and the ground velocity from it (in g s per unit PGA), over
BRANCH_SAMPLES samples from just before the strong motion starts (Arias 0.1 %, less
LEAD_S). So the encoding holds the shape of the motion, not its size: a record scaled by any
factor (fragility levels, margins) keeps its encoding, and the amplitude enters with the block.

The block (``block_features``): ln(PGA / (g tan theta_c)) (the amplification over uplift),
ln(p T) with T = 1 s (its size), theta_c and r: the variables of the paper's similarity.
"""

from __future__ import annotations

import numpy as np

LOWPASS_HZ = 10.0
BRANCH_DT_S = 0.02
BRANCH_SAMPLES = 1536
LEAD_S = 1.0
CHANNELS = ("acceleration / PGA", "velocity / (PGA x 1 s)")


def lowpass(acc: np.ndarray, dt: float, corner_hz: float = LOWPASS_HZ, order: int = 4) -> np.ndarray:
    """Zero-phase low-pass with the gain of scipy's forward-backward digital Butterworth of
    ``order`` (``processing.butterworth``: bilinear, so 1 / (1 + (tan(pi f dt) / tan(pi f_c
    dt))^(2 order))), applied by FFT over the record padded with zeros (as long as it, so
    nothing wraps round): the same samples but near the ends, where the padding differs. numpy
    alone: scipy.signal's import (1.6 s) would cost a fast answer more than its whole map."""
    n = acc.size
    size = 1 << int(np.ceil(np.log2(2 * n)))
    f = np.fft.rfftfreq(size, dt)
    gain = 1.0 / (1.0 + (np.tan(np.pi * f * dt) / np.tan(np.pi * corner_hz * dt)) ** (2 * order))
    return np.fft.irfft(np.fft.rfft(acc, size) * gain, size)[:n]


def branch_input(acc_g: np.ndarray, dt: float) -> np.ndarray:
    """The record's history as the branch network reads it: (2, BRANCH_SAMPLES) float32.

    Parameters
    ----------
    acc_g : numpy.ndarray
        The record's acceleration samples (g).
    dt : float
        Their time step (s).

    Returns
    -------
    numpy.ndarray
        (2, BRANCH_SAMPLES) float32 (zeros for a record at rest).
    """
    acc = np.asarray(acc_g, float)
    pga = float(np.max(np.abs(acc)))
    if pga == 0:
        return np.zeros((2, BRANCH_SAMPLES), np.float32)
    if 0.5 / dt > LOWPASS_HZ:
        acc = lowpass(acc, dt)
    energy = np.cumsum(acc * acc)
    start = max(0.0, float(np.searchsorted(energy, 1e-3 * energy[-1])) * dt - LEAD_S)
    t = start + BRANCH_DT_S * np.arange(BRANCH_SAMPLES)
    t_rec = dt * np.arange(acc.size)
    a = np.interp(t, t_rec, acc, left=0.0, right=0.0) / pga
    v = np.cumsum(a) * BRANCH_DT_S
    return np.stack([a, v]).astype(np.float32)


def block_features(pga_g: float, theta_c, p, r) -> np.ndarray:
    """Each block's inputs (n, 4): ln(PGA / tan theta_c), ln(p x 1 s), theta_c, r.

    Parameters
    ----------
    pga_g : float
        The record's peak ground acceleration (g).
    theta_c, p, r : array_like
        The blocks' critical angles (rad), frequency parameters (rad/s) and restitutions.

    Returns
    -------
    numpy.ndarray
        (n, 4) float32, one row per block.
    """
    theta_c = np.asarray(theta_c, float)
    amp = np.log(np.maximum(pga_g, 1e-12) / np.tan(theta_c))
    return np.column_stack(
        [amp, np.log(np.asarray(p, float)), theta_c, np.broadcast_to(np.asarray(r, float), theta_c.shape)]
    ).astype(np.float32)


__all__ = [
    "BRANCH_DT_S",
    "BRANCH_SAMPLES",
    "CHANNELS",
    "LOWPASS_HZ",
    "block_features",
    "branch_input",
    "lowpass",
]
