"""Make the bundled example records: synthetic near-fault accelerograms with known pulses.

Run from the repository root: ``python records/make_examples.py``. Each example is
``<name>.mseed`` (int32 counts, channels HNE, HNN, HNZ, 100 Hz, 30 s), ``<name>.xml``
(StationXML, flat accelerometer response of 1e6 counts per m/s^2) and ``<name>.json``
(the embedded pulses and the noise, so fits can be checked against the truth).
Deterministic: fixed seeds.
"""

from __future__ import annotations

from pathlib import Path

import rockassess as ra
from rockassess.io.synthetic import synthetic_motion, write_mseed_with_response

HERE = Path(__file__).resolve().parent
DT_S, DURATION_S = 0.01, 30.0

#: name -> component -> (pulse or None, noise PGA in g, seed)
EXAMPLES = {
    "synthetic_ricker": {
        "E": (dict(name="ricker", amplitude=0.30, frequency=0.8, t0=8.0), 0.12, 11),
        "N": (None, 0.15, 12),
        "Z": (None, 0.08, 13),
    },
    "synthetic_sine": {  # a one-cycle sine: a fling-like permanent displacement
        "E": (None, 0.10, 21),
        "N": (dict(name="sine", amplitude=0.25, frequency=1.0, t0=9.0, polarity=-1), 0.10, 22),
        "Z": (None, 0.06, 23),
    },
}


def make(name: str, spec: dict, folder: Path = HERE) -> list[Path]:
    components, meta = {}, {"components": {}}
    for comp, (pulse_args, noise_pga_g, seed) in spec.items():
        pulse = None
        if pulse_args:
            args = dict(pulse_args)
            pulse = ra.pulse(args.pop("name"), **args)
        components[comp] = synthetic_motion(pulse, DURATION_S, DT_S, noise_pga_g, seed)
        meta["components"][f"HN{comp}"] = {
            "pulse": pulse.describe() if pulse else None,
            "noise_pga_g": noise_pga_g,
            "noise_seed": seed,
            "npts": int(components[comp].size),  # what a reader checks the file against
        }
    return write_mseed_with_response(folder / name, components, DT_S, meta)


if __name__ == "__main__":
    for name, spec in EXAMPLES.items():
        for path in make(name, spec):
            print(f"wrote {path.relative_to(HERE.parent)} ({path.stat().st_size} bytes)")
