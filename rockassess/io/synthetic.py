"""Synthetic near-fault accelerograms: a known pulse plus enveloped broadband noise.

Used for the bundled example records (``records/make_examples.py``) and for tests that
need a record whose embedded pulse is known. Written as miniSEED in integer counts with a
StationXML whose flat acceleration response turns them back into m/s^2, so reading them
exercises the same path as an agency's files.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..constants import G
from ..model.pulses import Pulse
from .processing import butterworth

#: Counts per m/s^2 of the synthetic accelerometer (1 count = 1e-6 m/s^2 ~ 1e-7 g).
SENSITIVITY = 1.0e6


def broadband_noise(
    npts: int,
    dt: float,
    pga_g: float,
    seed: int,
    band_hz: tuple[float, float] = (1.0, 20.0),
    t_peak_s: float = 6.0,
) -> np.ndarray:
    """Band-limited Gaussian noise (g) under a t^2 e^(-t/tau) envelope, scaled to ``pga_g``."""
    rng = np.random.default_rng(seed)
    white = rng.standard_normal(npts)
    noise = butterworth(white, dt, band_hz[0], min(band_hz[1], 0.45 / dt))
    t = dt * np.arange(npts)
    tau = t_peak_s / 2.0
    env = (t / t_peak_s) ** 2 * np.exp(2.0 - t / tau)  # peaks at 1 at t_peak_s
    noise *= env
    peak = np.max(np.abs(noise))
    return noise * (pga_g / peak) if peak > 0 and pga_g > 0 else np.zeros(npts)


def synthetic_motion(
    pulse: Pulse | None, duration_s: float = 30.0, dt: float = 0.01, noise_pga_g: float = 0.1, seed: int = 0
) -> np.ndarray:
    """Samples (g) every dt of ``pulse`` (may be None) plus broadband noise of peak noise_pga_g."""
    npts = int(round(duration_s / dt)) + 1
    acc = broadband_noise(npts, dt, noise_pga_g, seed)
    if pulse is not None:
        acc = acc + pulse.acceleration(dt * np.arange(npts))
    return acc


def write_mseed_with_response(
    stem,
    components: dict[str, np.ndarray],
    dt: float,
    meta: dict | None = None,
    network: str = "XX",
    station: str = "SYN01",
    starttime: str = "2026-01-01T00:00:00",
) -> list[Path]:
    """Write ``stem``.mseed (int32 counts, channels HN<c>), ``stem``.xml and ``stem``.json.

    components maps a component letter (E, N, Z) to acceleration samples in g; meta
    (e.g. the embedded pulses) goes into the JSON sidecar.
    """
    import obspy
    from obspy.core.inventory import Channel, Inventory, Network, Site, Station
    from obspy.core.inventory.response import Response

    stem = Path(stem)
    t0 = obspy.UTCDateTime(starttime)
    traces, channels = [], []
    for comp, acc_g in components.items():
        counts = np.round(np.asarray(acc_g) * G * SENSITIVITY).astype(np.int32)
        tr = obspy.Trace(
            counts,
            header=dict(
                network=network, station=station, location="", channel=f"HN{comp}", delta=dt, starttime=t0
            ),
        )
        traces.append(tr)
        resp = Response.from_paz(
            zeros=[],
            poles=[],
            stage_gain=SENSITIVITY,
            stage_gain_frequency=1.0,
            input_units="M/S**2",
            output_units="COUNTS",
            normalization_frequency=1.0,
        )
        dip = -90.0 if comp == "Z" else 0.0
        azimuth = {"E": 90.0, "N": 0.0}.get(comp, 0.0)
        channels.append(
            Channel(
                code=f"HN{comp}",
                location_code="",
                latitude=0.0,
                longitude=0.0,
                elevation=0.0,
                depth=0.0,
                azimuth=azimuth,
                dip=dip,
                sample_rate=1.0 / dt,
                response=resp,
            )
        )
    sta = Station(
        code=station,
        latitude=0.0,
        longitude=0.0,
        elevation=0.0,
        channels=channels,
        site=Site(name="synthetic near-fault example"),
    )
    inv = Inventory(
        networks=[Network(code=network, stations=[sta])], source="rockassess synthetic", created=t0
    )  # a fixed creation time keeps the files reproducible byte for byte
    paths = [stem.with_suffix(".mseed"), stem.with_suffix(".xml"), stem.with_suffix(".json")]
    obspy.Stream(traces).write(str(paths[0]), format="MSEED", encoding="STEIM2", reclen=4096)
    inv.write(str(paths[1]), format="STATIONXML")
    paths[2].write_text(
        json.dumps(
            {
                "generator": "rockassess.synthetic",
                "dt_s": dt,
                "sensitivity_counts_per_m_s2": SENSITIVITY,
                **(meta or {}),
            },
            indent=2,
        )
        + "\n"
    )
    return paths


__all__ = ["SENSITIVITY", "broadband_noise", "synthetic_motion", "write_mseed_with_response"]
