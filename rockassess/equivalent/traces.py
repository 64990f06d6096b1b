"""What the fit figure draws, computed where pulses live: the record's acceleration (g) and
velocity (cm/s) beside those of its equivalent pulses, each named, the one that stands for the
record first. The report layer only draws these arrays (it computes nothing)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..io.processing import velocity_m_s
from .fitting import fitted_pulse


def labelled_pulses(fit: dict) -> list[tuple[str, dict]]:
    """The fit figure's pulses, each named: the one that stands for the record first (the
    rocking equivalent where it exists), the kinematic one beside it."""
    if fit.get("rocking"):
        return [
            ("rocking equivalent (stands for the record)", fit["rocking"]),
            ("kinematic fit (the waveform)", fit["kinematic"]),
        ]
    return [("kinematic fit (stands for the record)", fit["kinematic"])]


@dataclass
class PulseTrace:
    """One pulse as the figure draws it: its label, its fit (pulse, amplitude_g, frequency_hz,
    ...), its acceleration (g) and velocity (cm/s) on the record's time grid."""

    label: str
    fit: dict
    acc_g: np.ndarray
    vel_cm_s: np.ndarray


@dataclass
class FitTraces:
    """A record and its equivalent pulses on its time grid (s): accelerations in g, velocities
    in cm/s."""

    name: str
    t_s: np.ndarray
    acc_g: np.ndarray
    vel_cm_s: np.ndarray
    pulses: list[PulseTrace] = field(default_factory=list)


def fit_traces(record, fit: dict) -> FitTraces:
    """The fit figure's data for ``record`` and its fit entry (``rocking`` and ``kinematic``)."""
    t = record.time_s
    out = FitTraces(record.name, t, np.asarray(record.acc_g), 100 * velocity_m_s(record))
    for label, entry in labelled_pulses(fit):
        a = fitted_pulse(entry).acceleration(t)
        out.pulses.append(PulseTrace(label, dict(entry), a, 100 * velocity_m_s(record.with_(a))))
    return out


__all__ = ["FitTraces", "PulseTrace", "fit_traces", "labelled_pulses"]
