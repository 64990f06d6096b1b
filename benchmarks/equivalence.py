"""How well one pulse stands for a record: the equivalence error (exact map of the pulse against
the exact map of the record) of the kinematic pulse, the rocking pulse, the exhaustive
grid-search floor and, for Duzce 180, the paper's Ricker (0.33 g, 0.88 Hz); and the fits' time.

Writes benchmarks/results/equivalence.{json,md}. Reads ../shared/records (skipped where absent).
"""

from __future__ import annotations

import json
import math
import os
import time
from pathlib import Path

import numpy as np

import rockassess as ra
from rockassess.dynamics import maps
from rockassess.equivalent.equivalence import (
    MISSED_WEIGHT,
    Target,
    aligned_axes,
    errors,
    grid_search_floor,
    rocking_equivalent,
)
from rockassess.equivalent.fitting import fit_pulse

OUT = Path(__file__).resolve().parent / "results"
ROOT = Path(__file__).resolve().parents[1]
SHARED = Path(os.environ.get("ROCKASSESS_SHARED", ROOT.parent / "shared"))
TYPES = ["sine", "cosine", "ricker", "tricker", "rect"]
PAPER_DUZCE = ("ricker", 0.33, 0.88)


def _records():
    out = []
    for name in ("synthetic_ricker.mseed", "synthetic_sine.mseed"):
        out += ra.read_record(ROOT / "records" / name)
    if (SHARED / "records").is_dir():
        for path in sorted((SHARED / "records").glob("*.AT2")):
            out += ra.read_record(path)
    return out


def _err(pulse, target):
    return errors(ra.simulate(target.blocks, pulse).overturned, target.overturned)


def _row(rec, hb, ip, floor: bool, timed: bool = False):
    exact = maps.exact_map(rec, hb, ip)
    target = Target.of_map(maps.grid_blocks(hb, ip), exact["overturned"])
    secs_kin = secs_rock = math.inf
    for _ in range(3 if timed else 1):  # the fits' run time: best of 3 (this machine varies by ~30 %)
        t0 = time.perf_counter()
        kin = fit_pulse(rec, None, rocking=False, cache=False)
        t1 = time.perf_counter()
        rock = rocking_equivalent(rec, target, kin.fits, cache=False).fields
        secs_kin, secs_rock = min(secs_kin, t1 - t0), min(secs_rock, time.perf_counter() - t1)
    k = kin.fits[0]
    row = {
        "component": rec.name,
        "kinematic": {
            "pulse": k["pulse"],
            "amplitude_g": k["amplitude_g"],
            "frequency_hz": k["frequency_hz"],
            "errors": _err(ra.pulse(k["pulse"], k["amplitude_g"], k["frequency_hz"], **k["shape"]), target),
        },
        "rocking": {key: rock[key] for key in ("pulse", "amplitude_g", "frequency_hz", "errors", "at_bound")},
        "seconds_kinematic": secs_kin,
        "seconds_rocking": secs_rock,
    }
    if floor:
        row["floor"] = grid_search_floor(target, rec.pga_g, TYPES)["best"]
    if rec.name == "Duzce.180":
        row["paper"] = {
            "pulse": PAPER_DUZCE[0],
            "amplitude_g": PAPER_DUZCE[1],
            "frequency_hz": PAPER_DUZCE[2],
            "errors": _err(ra.pulse(*PAPER_DUZCE), target),
        }
    return row


def _pulse(p) -> str:
    return f"{p['pulse']} {p['amplitude_g']:.3f} g {p['frequency_hz']:.3f} Hz"


def _e(p) -> str:
    e = p["errors"]
    return f"{e['fraction']:.1%} ({e['missed']:.1%} / {e['false_alarm']:.1%})"


def equivalence_benchmark() -> list[str]:
    recs = _records()
    aligned = aligned_axes()
    default = maps.grid_axes()
    floor_rows = [_row(r, *aligned, floor=True) for r in recs]
    map_rows = [_row(r, *default, floor=False, timed=True) for r in recs]
    OUT.mkdir(exist_ok=True)
    (OUT / "equivalence.json").write_text(
        json.dumps({"aligned_20x20": floor_rows, "default_60x60": map_rows}, indent=2, default=float)
    )
    lines = [
        "# Equivalence",
        "",
        "The equivalence error: the exact map of a pulse against the exact map of the record, as the share "
        "of cells whose verdicts differ (missed overturns / false alarms in brackets). The rocking search "
        f"minimises {MISSED_WEIGHT:g} x missed + false alarms (`weighted` below).",
        "",
        "Against the exhaustive floor (5 types x 40 amplitudes 0.2-5 x PGA x 40 frequencies 0.1-10 Hz, each "
        "by its exact map) on a 20 x 20 map (h/b 2-12, 1/p geometric 0.1-0.94 s):",
        "",
        "| component | kinematic | rocking | floor | weighted: rocking / floor / kinematic |",
        "|---|---|---|---|---|",
    ]
    for r in floor_rows:
        w = [r[k]["errors"]["weighted"] for k in ("rocking", "floor", "kinematic")]
        lines.append(
            f"| {r['component']} | {_pulse(r['kinematic'])}: {_e(r['kinematic'])} | "
            f"{_pulse(r['rocking'])}: {_e(r['rocking'])} | {_pulse(r['floor'])}: {_e(r['floor'])} | "
            f"{w[0]:.3f} / {w[1]:.3f} / {w[2]:.3f} |"
        )
    gaps = [100 * (r["rocking"]["errors"]["weighted"] - r["floor"]["errors"]["weighted"]) for r in floor_rows]
    lines += [
        "",
        f"Rocking minus floor (weighted, points): largest {max(gaps):+.2f}, median "
        f"{float(np.median(gaps)):+.2f}.",
        "",
        "On the default 60 x 60 map (h/b 2-12, 1/p 0.1-1 s), with the fits' run time once the record's "
        "exact map exists (kinematic: the five waveform fits; rocking: the search):",
        "",
        "| component | kinematic | rocking | paper's Ricker | flags | time kinematic + rocking |",
        "|---|---|---|---|---|---|",
    ]
    for r in map_rows:
        paper = f"{_pulse(r['paper'])}: {_e(r['paper'])}" if "paper" in r else "-"
        flags = "; ".join(r["rocking"]["at_bound"]) or "-"
        lines.append(
            f"| {r['component']} | {_pulse(r['kinematic'])}: {_e(r['kinematic'])} | "
            f"{_pulse(r['rocking'])}: {_e(r['rocking'])} | {paper} | {flags} | "
            f"{r['seconds_kinematic']:.2f} + {r['seconds_rocking']:.2f} s |"
        )
    total = [r["seconds_kinematic"] + r["seconds_rocking"] for r in map_rows]
    rock_e = [r["rocking"]["errors"]["fraction"] for r in map_rows]
    kin_e = [r["kinematic"]["errors"]["fraction"] for r in map_rows]
    lines += [
        "",
        f"Median equivalence error: rocking {float(np.median(rock_e)):.1%}, kinematic "
        f"{float(np.median(kin_e)):.1%}. Both fits: median {float(np.median(total)):.2f} s, largest "
        f"{max(total):.2f} s per component.",
        "",
        "Regenerate: `python -m benchmarks`.",
    ]
    (OUT / "equivalence.md").write_text("\n".join(lines) + "\n")
    return lines


if __name__ == "__main__":
    print("\n".join(equivalence_benchmark()))
