"""The rocking spectra (paper Fig. 6): on the fixed test set of blocks (theta_c 0.2 rad, the
agreement periods), theta_max/theta_c and the least overturning PGA under the record and under
its equivalent pulse, side by side; cached by content as maps and fits are."""

from __future__ import annotations

import json
import math

import numpy as np

from .. import cache as caches
from ..dynamics.scans import min_overturning_factor
from ..dynamics.simulate import simulate
from .fitting import AGREEMENT_PERIODS_S, AGREEMENT_THETA_C, agreement_blocks, pulse_min_amplitude_g


def rocking_spectra(record, pulse) -> dict:
    """Paper Fig. 6: theta_max/theta_c and minimum overturning PGA against T_p, record vs pulse.
    Cached by content (record samples, pulse, package and solver versions), as maps are."""
    pulse_id = (
        None
        if pulse is None
        else (
            pulse.name,
            pulse.amplitude_g,
            pulse.frequency_hz,
            pulse.polarity,
            pulse.t0_s,
            sorted(pulse.shape.items()),
        )
    )
    key = caches.make_key(
        "spectra",
        record.acc_g,
        record.dt,
        pulse_id,
        AGREEMENT_THETA_C,
        list(AGREEMENT_PERIODS_S),
        plugins=[("solver", "exact")],
    )
    return caches.cached(
        "spectra",
        key,
        "json",
        lambda: _spectra(record, pulse),
        lambda spec: json.dumps(spec).encode(),
        _decode_spectra,
    )


def _decode_spectra(payload: bytes) -> dict:
    spec = json.loads(payload)
    if not isinstance(spec, dict) or "record_theta_max_ratio" not in spec:
        raise ValueError("not a spectra entry")
    return spec


#: The rocking spectra scale the record, and the pulse, up to this factor: a least overturning
#: PGA beyond it is "does not overturn" (null), never a value such as 17,000 g.
SPECTRA_MAX_SCALE = 4.0


def _spectra(record, pulse) -> dict:
    blocks = agreement_blocks()
    rec_res = simulate(blocks, record, "exact")
    spec = {
        "theta_c": AGREEMENT_THETA_C,
        "periods_s": list(AGREEMENT_PERIODS_S),
        "record_theta_max_ratio": np.asarray(rec_res.theta_max_ratio).tolist(),
        "record_overturned": np.asarray(rec_res.overturned).tolist(),
    }
    scales = np.tile(np.geomspace(0.25, SPECTRA_MAX_SCALE, 13), (len(blocks), 1))
    factor, _ = min_overturning_factor(record, blocks, scales)
    spec["record_min_overturning_pga_g"] = [
        None if not math.isfinite(x) else float(x * record.pga_g) for x in factor
    ]
    if pulse is not None:
        p_res = simulate(blocks, pulse, "exact")
        spec["pulse_theta_max_ratio"] = np.asarray(p_res.theta_max_ratio).tolist()
        spec["pulse_overturned"] = np.asarray(p_res.overturned).tolist()
        a_min = pulse_min_amplitude_g(pulse.name, pulse.shape, pulse.frequency_hz, blocks)[:, 0]
        cap = (
            SPECTRA_MAX_SCALE * pulse.amplitude_g
        )  # the record's scan reaches 4x its PGA: so does the pulse's
        spec["pulse_min_overturning_pga_g"] = [
            None if not (math.isfinite(x) and x <= cap) else float(x) for x in a_min
        ]
    return spec


__all__ = ["SPECTRA_MAX_SCALE", "rocking_spectra"]
