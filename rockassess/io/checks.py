"""Is a record fit to assess? Its peak (counts are never taken for acceleration), its sampling,
its offset and drift, its strong-motion window for long records, and what that window shifts:
each judged here, with the way to override it where an override makes sense."""

from __future__ import annotations

import warnings

import numpy as np

from ..constants import G
from .records import Record, RecordError, _start_s, shown_name

#: The largest peak acceleration (g) read as a ground motion (recorded PGAs stay below 5 g):
#: above it the values are counts or the wrong units, which must not pass as acceleration.
MAX_PGA_G = 50.0
#: Above this peak (g) a record is assessed with a warning that names the likely unit mix-up: the
#: largest peaks recorded are about 3-4 g, and a value in m/s^2 read as g is 9.81 times too large.
PLAUSIBLE_PGA_G = 2.5
#: The coarsest sampling interval (s) assessed without ``allow_coarse_dt`` (``check_recorded``):
#: at 0.05 s the Nyquist frequency is 10 Hz; a coarser record cannot carry what rocks small blocks.
MAX_DT_S = 0.05
#: The offset rule: a component whose velocity (the integral from rest) ends above this fraction
#: of its peak velocity has a DC offset or a trend in its acceleration (a clean or baseline-corrected
#: record ends near rest; so does a fling step, whose displacement is permanent but whose velocity
#: returns to zero). It is refused unless processed (demean, baseline) or ``allow_offset``
#: (``check_recorded``).
MAX_FINAL_VELOCITY_FRACTION = 0.5
#: Records longer than this (s) are assessed on their strong-motion window (``windowed``): from
#: WINDOW_PAD_S before the first sample above WINDOW_FRACTION of the PGA (about the median) to
#: WINDOW_PAD_S after the last. Before the window no block whose uplift acceleration g tan(alpha)
#: exceeds that level can move (so the lead trim is exact); after it, the blocks rock freely for
#: WINDOW_PAD_S, as they do when any record ends.
LONG_RECORD_S = 300.0
WINDOW_FRACTION = 0.05
WINDOW_PAD_S = 30.0
#: A strong-motion window longer than this (s) is refused: cut the record to the event first.
MAX_WINDOW_S = 1800.0


class ImplausibleRecordWarning(UserWarning):
    """A record that is read but looks like a unit mix-up (a peak above PLAUSIBLE_PGA_G)."""


def check_ground_motion(rec: Record) -> Record:
    """A record to be assessed must be a ground acceleration: a peak above MAX_PGA_G is an error
    naming it, a peak above PLAUSIBLE_PGA_G warns (``inspect`` still shows such a file as it is)."""
    name, where = _check_peak(rec)
    if rec.pga_g > PLAUSIBLE_PGA_G:
        warnings.warn(
            f"{shown_name(where)}: {name}: PGA {rec.pga_g:.3g} g is above {PLAUSIBLE_PGA_G:g} g, "
            "more than any record shows: are the samples in m/s^2 or cm/s^2 rather than g "
            f"({rec.pga_g / G:.3g} g if m/s^2)?",
            ImplausibleRecordWarning,
            stacklevel=2,
        )
    return rec


def _check_peak(rec: Record) -> tuple[str, str]:
    """A peak above MAX_PGA_G is an error naming the record; returns its (component, source)."""
    name = rec.component or "component"
    where = rec.source or "record"
    if rec.pga_g > MAX_PGA_G:
        raise RecordError(
            where,
            f"{name}: peak |a| = {rec.pga_g:.3g} g "
            f"exceeds {MAX_PGA_G:g} g, so these values are not a ground acceleration (counts, "
            "or the wrong --units or --sensitivity?)",
        )
    return name, where


def check_recorded(rec: Record, allow_offset: bool = False, allow_coarse_dt: bool = False) -> Record:
    """What a recorded motion read from a file must pass before it is assessed (the commands
    that assess call it on what they read; idealised motions built in code, such as a one-signed
    pulse whose velocity never returns, are not recordings and are not checked): a sampling
    interval above MAX_DT_S and an offset or drift (the offset rule, MAX_FINAL_VELOCITY_FRACTION)
    are errors naming the record and the way out (after the peak's own limit, MAX_PGA_G). A
    waiver used is said in the provenance."""
    name, where = _check_peak(rec)
    if rec.dt > MAX_DT_S:
        if not allow_coarse_dt:
            raise RecordError(
                where,
                f"{name}: dt = {rec.dt:g} s is coarser than {MAX_DT_S:g} s (Nyquist "
                f"{0.5 / rec.dt:g} Hz): too coarse for rocking; pass --allow-coarse-dt to "
                "assess it anyway",
            )
        rec = rec.with_(step=f"dt = {rec.dt:g} s above {MAX_DT_S:g} s accepted (--allow-coarse-dt)")
    drift = offset_drift(rec)
    if drift is not None:
        if not allow_offset:
            raise RecordError(
                where,
                f"{name}: {drift}; pass --process demean,baseline to correct it, "
                "or --allow-offset to assess it as it is",
            )
        rec = rec.with_(step=f"assessed with its offset or drift (--allow-offset): {drift}")
    return rec


def _window_s(rec: Record) -> tuple[float, float]:
    """Start and end (s, on the record's own clock) of the strong-motion window of one record."""
    deviation = np.abs(rec.acc_g - np.median(rec.acc_g))  # about the median: an offset moves no window
    strong = np.flatnonzero(deviation >= WINDOW_FRACTION * deviation.max())
    base = _start_s(rec) or 0.0
    return base + strong[0] * rec.dt - WINDOW_PAD_S, base + strong[-1] * rec.dt + WINDOW_PAD_S


def windowed(records: list[Record]) -> list[Record]:
    """Records longer than LONG_RECORD_S cut to their strong-motion window (said in the
    provenance); the components of one station get one window (the union of theirs), so that
    they stay aligned. Time and memory then follow the event, not the length of the file."""
    groups: dict[tuple, list[tuple[float, float]]] = {}

    def key(rec: Record) -> tuple:
        return (rec.network, rec.station, round(rec.dt, 12)) if rec.station else (rec.source,)

    long = [rec.duration_s > LONG_RECORD_S and np.ptp(rec.acc_g) > 0 for rec in records]
    for rec, is_long in zip(records, long, strict=True):
        if is_long:
            groups.setdefault(key(rec), []).append(_window_s(rec))
    out = []
    for rec, is_long in zip(records, long, strict=True):
        if not is_long:
            out.append(rec)
            continue
        spans = groups[key(rec)]
        t_first, t_last = min(a for a, _ in spans), max(b for _, b in spans)
        base = _start_s(rec) or 0.0
        i0 = max(0, int(round((t_first - base) / rec.dt)))
        i1 = min(rec.npts, int(round((t_last - base) / rec.dt)) + 1)
        span_s = (i1 - i0) * rec.dt
        if span_s > MAX_WINDOW_S:
            raise RecordError(
                rec.source or "record",
                f"{rec.component or 'component'}: its strong motion (samples above {WINDOW_FRACTION:.0%} "
                f"of the PGA) spans {span_s:.0f} s of this {rec.duration_s:.0f} s record, more than the "
                f"{MAX_WINDOW_S:g} s assessed at once: cut the record to the event first",
            )
        out.append(
            rec.with_(
                acc_g=rec.acc_g[i0:i1],
                start_time=shifted_start(rec, i0 * rec.dt),
                step=f"assessed on its strong-motion window, {i0 * rec.dt:g}-{i1 * rec.dt:g} s "
                f"of {rec.duration_s:g} s (records longer than {LONG_RECORD_S:g} s are: "
                f"{WINDOW_PAD_S:g} s either side of the samples above "
                f"{WINDOW_FRACTION:.0%} of the PGA)",
                meta={**rec.meta, "window_offset_s": i0 * rec.dt},
            )
        )
    return out


def shifted_start(rec: Record, seconds: float) -> str:
    """The record's start time moved on by ``seconds`` (ISO 8601), or '' where it has none."""
    import datetime

    start = _start_s(rec)
    if start is None:
        return rec.start_time
    moved = datetime.datetime.fromtimestamp(start + seconds, tz=datetime.UTC)
    return moved.isoformat().replace("+00:00", "Z")


def assessable(
    records: list[Record], allow_offset: bool = False, allow_coarse_dt: bool = False
) -> list[Record]:
    """Records read from files made ready to assess: long ones cut to their strong-motion window
    (``windowed``), then each passes ``check_recorded`` (with the user's waivers) on what is
    assessed (24 hours of a continuous record drift, its event need not)."""
    return [check_recorded(rec, allow_offset, allow_coarse_dt) for rec in windowed(records)]


def offset_drift(rec: Record) -> str | None:
    """What the offset rule finds (one phrase), or None: the velocity, integrated from rest, ends
    above MAX_FINAL_VELOCITY_FRACTION of its peak."""
    # m/s, trapezoidal as processing.velocity_m_s, in numpy: scipy's import would cost every read
    vel = np.cumsum(0.5 * (rec.acc_g[1:] + rec.acc_g[:-1])) * rec.dt * G
    pgv = float(np.max(np.abs(vel))) if vel.size else 0.0
    if pgv == 0.0 or abs(vel[-1]) <= MAX_FINAL_VELOCITY_FRACTION * pgv:
        return None
    return (
        f"the velocity ends at {100 * vel[-1]:.3g} cm/s, {abs(vel[-1]) / pgv:.0%} of its peak "
        f"(mean acceleration {rec.acc_g.mean():.3g} g): a DC offset or a trend, not a ground motion "
        "that ends at rest"
    )
