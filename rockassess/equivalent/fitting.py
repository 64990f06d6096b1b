"""Equivalent-pulse fitting: the idealised pulse that stands for a record, for rocking.

Method, per pulse type (any registered pulse plugin):
1. Locate: a matched filter. For each trial frequency on a geometric grid, the unit pulse
   is correlated with the record's acceleration at every start time (scipy FFT
   correlation); the best signed amplitude is closed-form, so the best (f, t0, A) is the
   correlation peak.
2. Refine in acceleration: low-pass the record at ``lowpass_factor`` times that frequency
   (zero-phase Butterworth) and fit amplitude, frequency, start time (and any fittable
   shape parameter) by bounded least squares (scipy.optimize.least_squares).
3. Check and, where needed, refine for rocking. For the paper's Fig. 6 block set
   (theta_c = 0.2, block periods 2 pi / p from 0.5 to 5 s, Housner r) the record's
   minimum overturning factor is found per block (scan, then bisection); the pulse's
   minimum overturning amplitude at any frequency comes from a per-pulse similarity table.
   The rocking misfit is the RMS log-ratio of the two over the blocks. If the acceleration
   fit's misfit is within ``rocking_tolerance`` of the best rocking-equivalent pulse of the
   same type, it is kept (``method: "acceleration"``); otherwise the rocking-equivalent
   amplitude and frequency replace it (``method: "rocking"``), as the paper's equivalent
   Ricker for Duzce (0.28-0.33 g, 0.77-0.88 Hz) is rocking-equivalent, not a least-squares fit.
4. Measure: correlation and normalised error in acceleration and velocity, and the rocking
   agreement (share of block x amplitude-factor cells with the same exact verdict). The best
   pulse is the one whose rocking agrees best; types that agree within ``tie_tolerance`` are
   equally rocking-equivalent, and the acceleration correlation tells them apart.
"""

from __future__ import annotations

import functools
import io
import json
import math

import numpy as np

from .. import cache as caches
from ..dynamics.scans import min_overturning_factor, overturning_bands, verdict_grid  # re-exported
from ..errors import RockassessError
from ..io.checks import check_ground_motion
from ..io.processing import butterworth, velocity_m_s
from ..io.records import Record
from ..model.block import Blocks, housner_r
from ..model.pulses import pulse as make_pulse
from ..model.pulses import pulse_names
from ..model.results import Result

#: The rocking test set (paper Fig. 6): theta_c (rad), block periods 2 pi / p (s), Housner r.
AGREEMENT_THETA_C = 0.2
AGREEMENT_PERIODS_S = tuple(float(x) for x in np.round(np.geomspace(0.5, 5.0, 12), 4))
#: Factors on the record's (and the pulse's) amplitude for the verdict agreement.
AGREEMENT_SCALES = tuple(float(x) for x in np.round(np.geomspace(0.25, 4.0, 13), 4))
#: w/p nodes of the per-pulse table of minimum overturning amplification.
TABLE_RATIOS = np.geomspace(0.05, 25.0, 60)


def _lowpass(acc: np.ndarray, dt: float, cutoff_hz: float) -> np.ndarray:
    return butterworth(acc, dt, 0.0, cutoff_hz)


def matched_filter(record: Record, pulse_name: str, freqs_hz, shape: dict | None = None) -> dict:
    """Best (frequency, start time, signed amplitude) of one pulse type by correlation."""
    from scipy.signal import correlate  # imported where used: a cached fit needs no scipy.signal

    y, dt = record.acc_g, record.dt
    best = {"score": -1.0}
    for f in freqs_hz:
        unit = make_pulse(pulse_name, amplitude=1.0, frequency=float(f), **(shape or {}))
        n = max(int(round(unit.duration_s / dt)) + 1, 2)
        s = unit.acceleration(dt * np.arange(n))
        energy = float(s @ s)
        if n >= y.size or energy <= 0:
            continue
        c = correlate(y, s, mode="valid", method="fft")  # c[k] = sum y[k + j] s[j]
        k = int(np.argmax(np.abs(c)))
        score = c[k] ** 2 / energy
        if score > best["score"]:
            best = {
                "score": float(score),
                "frequency_hz": float(f),
                "t0_s": k * dt,
                "amplitude": float(c[k] / energy),
            }
    if best["score"] < 0:
        raise RockassessError(
            f"{record.source or 'record'}: too short for a {pulse_name} pulse at the trial frequencies"
        )
    return best


def _refine(
    record: Record, pulse_name: str, start: dict, shape: dict, fittable: tuple, lowpass_factor: float
) -> tuple[dict, np.ndarray]:
    f0 = start["frequency_hz"]
    cutoff = lowpass_factor * f0
    y = _lowpass(record.acc_g, record.dt, cutoff)
    t = record.time_s
    names = ["amplitude", "frequency_hz", "t0_s", *fittable]
    x0 = [start["amplitude"], f0, start["t0_s"], *[shape[k] for k in fittable]]
    peak = max(float(np.max(np.abs(y))), 1e-12)
    lo = [-5 * peak, 0.5 * f0, max(0.0, start["t0_s"] - 2 / f0), *[0.5 * shape[k] for k in fittable]]
    hi = [5 * peak, 2.0 * f0, start["t0_s"] + 2 / f0, *[2.0 * shape[k] for k in fittable]]
    x0 = np.clip(x0, np.nextafter(lo, np.inf), np.nextafter(hi, -np.inf))

    def model(x):  # the pulse through the same filter as the record, so sharp pulses are not biased
        sh = {**shape, **dict(zip(fittable, x[3:], strict=True))}
        a = make_pulse(
            pulse_name, amplitude=abs(x[0]), frequency=x[1], t0=x[2], polarity=1 if x[0] >= 0 else -1, **sh
        ).acceleration(t)
        return _lowpass(a, record.dt, cutoff)

    from scipy.optimize import least_squares

    # steps of ~1e-3 move a pulse's jumps across samples (smaller ones see a flat objective)
    sol = least_squares(
        lambda x: model(x) - y, x0, bounds=(lo, hi), x_scale="jac", diff_step=1e-3, max_nfev=400
    )
    params = dict(zip(names, sol.x, strict=True))
    return params, y


def _quality(record: Record, fitted, filtered: np.ndarray) -> dict:
    t = record.time_s
    a_fit = fitted.acceleration(t)
    rec_f = record.with_(filtered)
    v_rec = velocity_m_s(rec_f)
    v_fit = velocity_m_s(record.with_(a_fit))

    def corr(a, b):
        sa, sb = np.std(a), np.std(b)
        return float(np.corrcoef(a, b)[0, 1]) if sa > 0 and sb > 0 else 0.0

    def nerr(a, b):
        return float(np.linalg.norm(a - b) / max(np.linalg.norm(b), 1e-300))

    return {
        "acc_correlation": corr(a_fit, filtered),
        "acc_normalised_error": nerr(a_fit, filtered),
        "acc_correlation_unfiltered": corr(a_fit, record.acc_g),
        "vel_correlation": corr(v_fit, v_rec),
        "vel_normalised_error": nerr(v_fit, v_rec),
        "pgv_ratio": float(np.max(np.abs(v_fit)) / max(np.max(np.abs(v_rec)), 1e-300)),
    }


def agreement_blocks() -> Blocks:
    """The fixed rocking test set: theta_c = 0.2 rad at each period, Housner r."""
    period = np.asarray(AGREEMENT_PERIODS_S)
    tc = np.full(period.size, AGREEMENT_THETA_C)
    return Blocks(tc, 2 * math.pi / period, housner_r(tc))


def rocking_verdicts(excitation, blocks: Blocks | None = None, scales=AGREEMENT_SCALES) -> np.ndarray:
    """Exact overturning verdicts (blocks x scales) of an excitation scaled by each factor."""
    blocks = blocks or agreement_blocks()
    return verdict_grid(excitation, blocks, np.tile(np.asarray(scales, float), (len(blocks), 1)))


def _table_key(pulse_name: str, shape_items: tuple) -> str:
    return caches.make_key(
        "min-amplification",
        pulse_name,
        shape_items,
        AGREEMENT_THETA_C,
        TABLE_RATIOS,
        plugins=[("pulse", pulse_name), ("solver", "exact")],
    )


@functools.cache
def _memo_table(pulse_name: str, shape_items: tuple, key: str) -> np.ndarray:
    return _compute_table(pulse_name, shape_items, key)


def min_amplification_table(pulse_name: str, shape_items: tuple = ()) -> np.ndarray:
    """Minimum overturning a_p / (g tan theta_c) at theta_c = 0.2 for each w/p of TABLE_RATIOS.

    By similarity this one table gives every agreement block's minimum overturning amplitude
    under the pulse at any frequency; inf where none up to 60 times the uplift acceleration.
    Cached on disk by content and plugin versions, and in memory (not under ``cache.bypass``).
    """
    key = _table_key(pulse_name, shape_items)
    if not caches.enabled():
        return _compute_table(pulse_name, shape_items, key)
    return _memo_table(pulse_name, shape_items, key)


def _decode_table(payload: bytes) -> np.ndarray:
    table = np.load(io.BytesIO(payload), allow_pickle=False)
    if table.shape != TABLE_RATIOS.shape or table.dtype != np.float64:
        raise ValueError("table of the wrong shape")
    return table


def _compute_table(pulse_name: str, shape_items: tuple, key: str) -> np.ndarray:
    def compute() -> np.ndarray:
        unit = make_pulse(pulse_name, amplitude=1.0, frequency=1.0, **dict(shape_items))
        tc = np.full(TABLE_RATIOS.size, AGREEMENT_THETA_C)
        blocks = Blocks(tc, unit.omega / TABLE_RATIOS, housner_r(tc))
        grid = np.tan(tc)[:, None] * np.geomspace(1.0, 60.0, 36)[None, :]
        a_min, _ = min_overturning_factor(unit, blocks, grid)
        return a_min / np.tan(tc)

    def encode(table: np.ndarray) -> bytes:
        buf = io.BytesIO()
        np.save(buf, table)
        return buf.getvalue()

    return caches.cached("tables", key, "npy", compute, encode, _decode_table)


def pulse_min_amplitude_g(pulse_name: str, shape: dict, frequency_hz, blocks: Blocks) -> np.ndarray:
    """Minimum overturning amplitude (g) of each agreement block under the pulse (blocks x freqs)."""
    table = min_amplification_table(pulse_name, tuple(sorted(shape.items())))
    logs = np.log(np.where(np.isfinite(table), table, 1e6))
    ratio = 2 * math.pi * np.atleast_1d(frequency_hz)[None, :] / blocks.p[:, None]
    out = np.exp(np.interp(np.log(ratio), np.log(TABLE_RATIOS), logs, left=np.nan, right=np.nan))
    out = np.tan(blocks.theta_c)[:, None] * out
    return np.where(np.isnan(out) | (out > 1e5), np.inf, out)


def rocking_misfit(a_min_g: np.ndarray, record_factor: np.ndarray, amplitude_g=None):
    """RMS log-ratio of pulse and record minimum overturning amplitudes over shared blocks.

    a_min_g: (blocks x freqs) pulse minimum amplitudes; record_factor: (blocks,) record factors.
    With amplitude_g None the best amplitude per frequency is used (then the RMS is the
    standard deviation). Returns (misfit, best amplitude, blocks used) per frequency.
    """
    s = record_factor[:, None]
    ok = np.isfinite(a_min_g) & np.isfinite(s)
    logs = np.where(ok, np.log(np.where(ok, a_min_g / np.where(ok, s, 1.0), 1.0)), 0.0)
    n = ok.sum(axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = logs.sum(axis=0) / n
        centre = mean if amplitude_g is None else np.log(amplitude_g)
        misfit = np.sqrt((np.where(ok, logs - centre, 0.0) ** 2).sum(axis=0) / n)
    return misfit, np.exp(mean), n


def rocking_agreement(record_verdicts: np.ndarray, pulse_verdicts: np.ndarray) -> dict:
    """Share of (block, factor) cells with the same exact verdict."""
    return {
        "verdict_agreement": float(np.mean(record_verdicts == pulse_verdicts)),
        "cells": int(record_verdicts.size),
        "blocks_overturned_record": int(record_verdicts.any(axis=1).sum()),
        "blocks_overturned_pulse": int(pulse_verdicts.any(axis=1).sum()),
    }


def _rocking_refine(
    name: str, shape: dict, f_ls: float, a_ls: float, record_factor, freqs, tolerance: float
) -> dict:
    """The rocking-equivalent (A, f) of one pulse type and whether the acceleration fit stands."""
    blocks = agreement_blocks()
    grid = pulse_min_amplitude_g(name, shape, freqs, blocks)
    misfit, amp, used = rocking_misfit(grid, record_factor)
    misfit = np.where(used >= 3, misfit, np.inf)
    ls_misfit = float(
        rocking_misfit(pulse_min_amplitude_g(name, shape, f_ls, blocks), record_factor, a_ls)[0][0]
    )
    if not np.isfinite(misfit).any():
        return {"method": "acceleration", "misfit": ls_misfit, "best_misfit": None}
    best = float(np.nanmin(misfit))
    # Rocking is often equally well matched over a band of frequencies (the flat bottom);
    # of those, the one closest to the acceleration fit keeps the pulse nearest the waveform.
    near = np.flatnonzero(misfit <= best * 1.05 + 1e-3)
    f_best = float(freqs[near[np.argmin(np.abs(np.log(freqs[near] / f_ls)))]])
    m_best, a_best, _ = rocking_misfit(pulse_min_amplitude_g(name, shape, f_best, blocks), record_factor)
    out = {
        "misfit": ls_misfit,
        "best_misfit": float(m_best[0]),
        "rocking_amplitude_g": float(a_best[0]),
        "rocking_frequency_hz": f_best,
    }
    out["method"] = "acceleration" if not (ls_misfit > best + tolerance) else "rocking"
    return out


#: The layout of a cached fit: raised when its fields change, so that no older entry is read.
FIT_FORMAT = 2  # 2: pulse_likeness carries classification and pulse_pgv_cm_s


def _fit_key(record: Record, names, options: dict) -> str:
    return caches.make_key(
        "fit",
        FIT_FORMAT,
        record.acc_g,
        record.dt,
        sorted(names),
        sorted(options.items()),
        plugins=[("pulse", n) for n in sorted(names)] + [("solver", "exact")],
    )


_FIT_FIELDS = {"pulse", "amplitude_g", "frequency_hz", "t0_s", "polarity", "shape", "method", "quality"}


def _decode_fit(payload: bytes) -> dict:
    out = json.loads(payload)
    if not (
        isinstance(out, dict)
        and isinstance(out.get("fits"), list)
        and out["fits"]
        and all(isinstance(f, dict) and set(f) >= _FIT_FIELDS for f in out["fits"])
        and out.get("best") in {f["pulse"] for f in out["fits"]}
    ):
        raise ValueError("not a fit")
    return out


def fit_pulse(
    record: Record,
    pulses=None,
    *,
    lowpass_factor: float = 3.0,
    n_freqs: int = 48,
    rocking: bool = True,
    rocking_tolerance: float = 0.25,
    cache: bool = True,
    tie_tolerance: float = 0.05,
) -> Result:
    """Fit every registered pulse type (or those named) to one record component: the kinematic
    fit (a matched filter over frequency, then least squares), checked by rocking.

    Parameters
    ----------
    record : Record
        One horizontal component, in g.
    pulses : list of str, optional
        The pulse types to fit (default: every registered one).
    lowpass_factor : float
        The record is low-passed at this multiple of each trial frequency before matching.
    n_freqs : int
        Trial frequencies of the matched filter.
    rocking : bool
        False skips the rocking check and agreement (acceleration fit only).
    rocking_tolerance : float
        The acceleration fit is kept where its rocking misfit (RMS log-ratio of the minimum
        overturning amplitudes over the paper's Fig. 6 blocks) is within this of the best
        rocking-equivalent pulse of its type; otherwise that pulse replaces it.
    tie_tolerance : float
        The best is, among the types whose verdict agreement is within this of the highest,
        the one whose acceleration correlates best with the unfiltered record (one common
        yardstick for every type).
    cache : bool
        False neither reads nor writes this fit's cache entry (``rockassess.cache.bypass()``
        turns every cache off).

    Returns
    -------
    Result
        ``fits`` (one dict per pulse: pulse, amplitude_g, frequency_hz, t0_s, polarity, shape,
        method, quality) sorted best first, ``best`` (a pulse name), ``pulse_likeness`` of the
        record, and ``cached`` (True when read from the cache).
    """
    check_ground_motion(record)
    names = list(pulses) if pulses else pulse_names()
    options = {
        "lowpass_factor": lowpass_factor,
        "n_freqs": n_freqs,
        "rocking": rocking,
        "rocking_tolerance": rocking_tolerance,
        "tie_tolerance": tie_tolerance,
    }
    out = caches.cached(
        "fits",
        _fit_key(record, names, options),
        "json",
        lambda: {
            **_fit_all(record, names, lowpass_factor, n_freqs, rocking, rocking_tolerance, tie_tolerance),
            "cached": False,
        },
        lambda fit: json.dumps({k: v for k, v in fit.items() if k != "cached"}, default=float).encode(),
        lambda payload: {**_decode_fit(payload), "cached": True},
        use=cache,
    )
    return Result(**out)


def _fit_all(
    record: Record, names, lowpass_factor, n_freqs, rocking, rocking_tolerance, tie_tolerance
) -> dict:
    from .pulse_likeness import pulse_indicator

    likeness = pulse_indicator([record])
    f_hi = min(5.0, 0.2 / record.dt)
    freqs = np.geomspace(0.1, f_hi, n_freqs)
    if rocking:
        blocks = agreement_blocks()
        scales = np.tile(np.asarray(AGREEMENT_SCALES), (len(blocks), 1))
        record_factor, record_verdicts = min_overturning_factor(record, blocks, scales)
        dense = np.geomspace(0.1, f_hi, 240)
    fits = []
    for name in names:
        proto = make_pulse(name, amplitude=1.0, frequency=1.0)
        shape = dict(proto.shape)
        start = matched_filter(record, name, freqs, shape)
        params, filtered = _refine(record, name, start, shape, tuple(proto.fittable), lowpass_factor)
        shape.update({k: float(params[k]) for k in proto.fittable})
        amp, freq = abs(params["amplitude"]), params["frequency_hz"]
        polarity = 1 if params["amplitude"] >= 0 else -1
        check = {"method": "acceleration"}
        if rocking:
            check = _rocking_refine(name, shape, freq, amp, record_factor, dense, rocking_tolerance)
            if check["method"] == "rocking":  # rocking sets A and f; the waveform sets t0, polarity
                amp, freq = check["rocking_amplitude_g"], check["rocking_frequency_hz"]
                filtered_rec = record.with_(_lowpass(record.acc_g, record.dt, lowpass_factor * freq))
                placed = matched_filter(filtered_rec, name, [freq], shape)
                params["t0_s"] = placed["t0_s"]
                polarity = 1 if placed["amplitude"] >= 0 else -1
        fitted = make_pulse(
            name, amplitude=amp, frequency=freq, t0=params["t0_s"], polarity=polarity, **shape
        )
        quality = _quality(record, fitted, _lowpass(record.acc_g, record.dt, lowpass_factor * freq))
        if rocking:
            quality["rocking"] = {
                **rocking_agreement(record_verdicts, rocking_verdicts(fitted)),
                "misfit_log_rms": check["misfit"]
                if check["method"] == "acceleration"
                else check["best_misfit"],
                "acceleration_fit_misfit_log_rms": check["misfit"],
                "best_misfit_log_rms": check.get("best_misfit"),
            }
        fits.append(
            {
                "pulse": name,
                "amplitude_g": fitted.amplitude_g,
                "frequency_hz": fitted.frequency_hz,
                "t0_s": fitted.t0_s,
                "polarity": fitted.polarity,
                "shape": shape,
                "method": check["method"],
                "quality": quality,
            }
        )

    if rocking:  # rocking decides; types within tie_tolerance of the best are told apart by shape
        top = max(f["quality"]["rocking"]["verdict_agreement"] for f in fits)
        for f in fits:
            f["rocking_equivalent"] = f["quality"]["rocking"]["verdict_agreement"] >= top - tie_tolerance
    fits.sort(
        key=lambda f: (f.get("rocking_equivalent", True), f["quality"]["acc_correlation_unfiltered"]),
        reverse=True,
    )
    trust = (
        "pulse-like record: the equivalent pulse stands for it"
        if likeness["is_pulse"]
        else "no velocity pulse found: the equivalent pulse should not be trusted for this record"
    )
    out = {
        "record": record.source,
        "component": record.component,
        "fits": fits,
        "best": fits[0]["pulse"],
        "pulse_likeness": likeness,
        "trust": trust,
        "rocking_test_set": {
            "theta_c": AGREEMENT_THETA_C,
            "periods_s": list(AGREEMENT_PERIODS_S),
            "amplitude_factors": list(AGREEMENT_SCALES),
            "r": "Housner (Eq. 4)",
        }
        if rocking
        else None,
    }
    return out


def fitted_pulse(fit: dict):
    """The pulse object of one entry of ``fit_pulse(...).fits``."""
    return make_pulse(
        fit["pulse"],
        amplitude=fit["amplitude_g"],
        frequency=fit["frequency_hz"],
        t0=fit["t0_s"],
        polarity=fit["polarity"],
        **fit.get("shape", {}),
    )


__all__ = [
    "AGREEMENT_PERIODS_S",
    "AGREEMENT_SCALES",
    "AGREEMENT_THETA_C",
    "agreement_blocks",
    "fit_pulse",
    "fitted_pulse",
    "matched_filter",
    "min_overturning_factor",
    "overturning_bands",
    "rocking_agreement",
    "rocking_misfit",
    "rocking_verdicts",
    "verdict_grid",
]
