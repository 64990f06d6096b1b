"""What the record figure (``inspect --plot``) draws, computed where records live: each
component's acceleration (g), velocity (cm/s) and displacement (cm), its 5 %-damped
pseudo-acceleration spectrum (g) and its Fourier amplitudes (m/s). The report layer only draws."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .processing import displacement_m, velocity_m_s
from .response import DAMPING, fourier_amplitude, pseudo_acceleration_g


@dataclass
class RecordTraces:
    """One component's time histories (s, g, cm/s, cm) and spectra (s, g; Hz, m/s)."""

    name: str
    source: str
    t_s: np.ndarray
    acc_g: np.ndarray
    vel_cm_s: np.ndarray
    disp_cm: np.ndarray
    periods_s: np.ndarray
    sa_g: np.ndarray
    f_hz: np.ndarray
    fourier_m_s: np.ndarray
    damping: float = DAMPING


def record_traces(records) -> list[RecordTraces]:
    """The record figure's data for each component, on common spectrum periods (from 6 dt up:
    below it eqsig gives the PGA, ``rockassess.io.response``)."""
    periods = np.geomspace(max(0.02, 6 * max(r.dt for r in records)), 10.0, 120)
    out = []
    for rec in records:
        f, amplitude = fourier_amplitude(rec)
        keep = f > 0
        out.append(
            RecordTraces(
                rec.name,
                str(rec.source),
                rec.time_s,
                np.asarray(rec.acc_g),
                100 * velocity_m_s(rec),
                100 * displacement_m(rec),
                periods,
                np.asarray(pseudo_acceleration_g(rec, periods)),
                f[keep],
                amplitude[keep],
            )
        )
    return out


__all__ = ["RecordTraces", "record_traces"]
