"""Record processing (each step optional, each recorded in the provenance) and intensity measures.

Nothing here runs unless asked: a clean PEER record passes through unchanged.
"""

from __future__ import annotations

import functools

import numpy as np

from ..constants import G
from ..errors import RockassessError
from .checks import shifted_start
from .records import Record


def _cumulative_trapezoid(y: np.ndarray, dx: float) -> np.ndarray:
    """The trapezoidal integral from 0 (scipy, imported where used: a warm evaluate needs none)."""
    from scipy.integrate import cumulative_trapezoid

    return cumulative_trapezoid(y, dx=dx, initial=0.0)


def velocity_m_s(record: Record) -> np.ndarray:
    """Ground velocity (m/s), the trapezoidal integral of the acceleration from rest."""
    return _cumulative_trapezoid(record.acc_g * G, record.dt)


def displacement_m(record: Record) -> np.ndarray:
    """Ground displacement (m), the integral of ``velocity_m_s``."""
    return _cumulative_trapezoid(velocity_m_s(record), record.dt)


def arias_fraction(record: Record) -> np.ndarray:
    """Cumulative Arias intensity normalised to 1 at the end (Husid plot)."""
    energy = _cumulative_trapezoid(record.acc_g**2, record.dt)
    total = energy[-1]
    return energy / total if total > 0 else np.zeros_like(energy)


def intensity_measures(record: Record) -> dict:
    """PGA (g), PGV (cm/s), PGD (cm), Arias intensity (m/s), significant duration D5-95 (s)."""
    acc = record.acc_g * G
    husid = arias_fraction(record)
    t = record.time_s
    d5_95 = float(np.interp(0.95, husid, t) - np.interp(0.05, husid, t)) if husid[-1] > 0 else 0.0
    return {
        "pga_g": record.pga_g,
        "pgv_cm_s": 100.0 * float(np.max(np.abs(velocity_m_s(record)))),
        "pgd_cm": 100.0 * float(np.max(np.abs(displacement_m(record)))),
        "arias_m_s": float(np.pi / (2 * G) * np.trapezoid(acc**2, dx=record.dt)),
        "d5_95_s": d5_95,
        **({"pgd_note": drift} if (drift := displacement_drift(record)) else {}),
    }


def displacement_drift(record: Record) -> str | None:
    """Why the record's PGD (raw double integration) cannot be read as the ground's, where its
    displacement is still growing at the end while the velocity has not returned to zero (the
    signature of an unprocessed record's baseline offset), or None."""
    v = velocity_m_s(record)
    d = displacement_m(record)
    peak_d, peak_v = float(np.max(np.abs(d))), float(np.max(np.abs(v)))
    if peak_d == 0 or peak_v == 0:
        return None
    end_d, end_v = abs(float(d[-1])), abs(float(v[-1]))
    if end_d < 0.8 * peak_d or end_v < 0.1 * peak_v:
        return None
    return (
        f"PGD {100 * peak_d:.3g} cm is raw double integration that drifts (still {100 * end_d:.3g} cm "
        f"at the end, the velocity {100 * end_v:.3g} cm/s): process the record first "
        "(--process demean,baseline or a band-pass, e.g. --process bandpass=0.1:25) before reading PGD"
    )


def process(
    record: Record,
    demean: bool = False,
    detrend: bool = False,
    baseline: bool = False,
    bandpass_hz: tuple[float, float] | None = None,
    trim_arias: tuple[float, float] | None = None,
    filter_order: int = 4,
) -> Record:
    """Apply the requested steps in a fixed order, each appended to the record's provenance.

    demean / detrend: remove the mean / the least-squares line of the acceleration.
    baseline: remove the derivative of a quadratic fitted to the velocity (a common
        baseline correction that keeps the final velocity near zero).
    bandpass_hz: (low, high) corner frequencies (Hz) of a zero-phase Butterworth filter
        (scipy ``sosfiltfilt``); low = 0 gives a low-pass, high >= Nyquist a high-pass.
    trim_arias: (start, end) fractions of the Arias intensity to keep, e.g. (0.001, 0.999).
    """
    rec = record
    if demean:
        rec = rec.with_(rec.acc_g - rec.acc_g.mean(), step="mean removed")
    if detrend:
        from scipy.signal import detrend

        rec = rec.with_(detrend(rec.acc_g, type="linear"), step="linear trend removed")
    if baseline:
        t = rec.time_s
        coef = np.polyfit(t, velocity_m_s(rec), 2)
        rec = rec.with_(
            rec.acc_g - np.polyval(np.polyder(coef), t) / G,
            step="baseline: derivative of a quadratic fit to velocity removed",
        )
    if bandpass_hz is not None:
        rec = _bandpass(rec, bandpass_hz, filter_order)
    if trim_arias is not None:
        lo, hi = trim_arias
        if not (0 <= lo < hi <= 1):
            raise RockassessError(f"trim fractions must satisfy 0 <= start < end <= 1, got {trim_arias}")
        husid = arias_fraction(rec)
        i0 = int(np.searchsorted(husid, lo, side="left"))
        i0 = max(i0 - 1, 0)
        i1 = int(np.searchsorted(husid, hi, side="left")) + 1
        i1 = min(max(i1, i0 + 2), rec.npts)
        rec = rec.with_(
            rec.acc_g[i0:i1],
            step=f"trimmed to {100 * lo:g}-{100 * hi:g} % Arias "
            f"intensity (samples {i0}..{i1 - 1}, from t = {i0 * rec.dt:g} s)",
            meta={**rec.meta, "trim_offset_s": i0 * rec.dt},
            start_time=shifted_start(rec, i0 * rec.dt),
        )  # components stay aligned
    return rec


def parse_steps(text: str | None) -> dict:
    """Keyword arguments of ``process`` from 'demean,detrend,baseline,bandpass=LO:HI,trim=A:B'."""
    steps: dict = {}
    for item in (text or "").split(","):
        key, _, value = item.strip().partition("=")
        if not key:
            continue
        try:
            if key in ("demean", "detrend", "baseline") and not value:
                steps[key] = True
            elif key in ("bandpass", "trim") and value:
                lo, hi = (float(x) for x in value.split(":"))
                steps["bandpass_hz" if key == "bandpass" else "trim_arias"] = (lo, hi)
            else:
                raise ValueError
        except ValueError:
            raise RockassessError(
                f"--process: cannot read step {item.strip()!r}; steps are demean, "
                "detrend, baseline, bandpass=LOW_HZ:HIGH_HZ, trim=START:END "
                "(Arias fractions), joined by commas"
            ) from None
    return steps


def butterworth(acc: np.ndarray, dt: float, low_hz: float, high_hz: float, order: int = 4) -> np.ndarray:
    """Zero-phase Butterworth filter of samples every dt (s): band-pass, or low-pass with
    low_hz = 0, or high-pass with high_hz at or above Nyquist; a copy when neither corner acts."""
    nyquist = 0.5 / dt
    if low_hz <= 0 and high_hz >= nyquist:
        return np.array(acc, dtype=float, copy=True)
    from scipy.signal import sosfiltfilt

    return sosfiltfilt(_butter_sos(order, float(low_hz), float(high_hz), float(dt)).copy(), acc)


@functools.lru_cache(maxsize=256)
def _butter_sos(order: int, low_hz: float, high_hz: float, dt: float) -> np.ndarray:
    """The Butterworth design (second-order sections), kept: a least-squares fit filters its
    model with the same design hundreds of times."""
    from scipy.signal import butter

    nyquist = 0.5 / dt
    if low_hz <= 0:
        sos = butter(order, high_hz, btype="lowpass", fs=1 / dt, output="sos")
    elif high_hz >= nyquist:
        sos = butter(order, low_hz, btype="highpass", fs=1 / dt, output="sos")
    else:
        sos = butter(order, [low_hz, high_hz], btype="bandpass", fs=1 / dt, output="sos")
    return sos


def _bandpass(rec: Record, band, order: int) -> Record:
    lo, hi = (float(x) for x in band)
    nyquist = 0.5 / rec.dt
    if not (lo >= 0 and hi > lo):
        raise RockassessError(f"band-pass corners must satisfy 0 <= low < high, got {band}")
    if lo == 0 and hi >= nyquist:
        return rec
    label = (
        f"low-pass {hi:g} Hz"
        if lo == 0
        else f"high-pass {lo:g} Hz"
        if hi >= nyquist
        else f"band-pass {lo:g}-{hi:g} Hz"
    )
    try:
        filtered = butterworth(rec.acc_g, rec.dt, lo, hi, order)
    except ValueError as exc:  # scipy: too few samples for the zero-phase filter's padding
        raise RockassessError(
            f"{rec.source or 'record'}: {rec.npts} samples are too few for a {label} "
            f"filter of order {order} ({exc})"
        ) from None
    return rec.with_(filtered, step=f"{label} (Butterworth order {order}, zero phase)")


__all__ = [
    "arias_fraction",
    "butterworth",
    "displacement_m",
    "intensity_measures",
    "parse_steps",
    "process",
    "velocity_m_s",
]
