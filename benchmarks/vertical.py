"""The vertical component, measured: how much carrying a_v in Eq. (2) changes the exact map
where a record has one, the effect of a constant vertical on the shared two-component records,
and what the vertical costs in run time (same blocks, same run).

Writes benchmarks/results/vertical.{json,md}. The K-NET/KiK-net records in ../shared are weak
motion (PGA about 0.005 g): they are scaled, all three components by one factor, to a horizontal
PGA of 0.5 g, and said so.
"""

from __future__ import annotations

import json
import os
import time
from pathlib import Path

import numpy as np

import rockassess as ra
from rockassess.dynamics import maps

OUT = Path(__file__).resolve().parent / "results"
ROOT = Path(__file__).resolve().parents[1]
SHARED = Path(os.environ.get("ROCKASSESS_SHARED", ROOT.parent / "shared"))
GRID = 30
SCALED_PGA_G = 0.5
CONSTANTS_G = (-0.3, -0.1, 0.1, 0.3)
PAIRS = {
    "Duzce 180": "RSN1158_KOCAELI_DZC180.AT2",
    "El Centro #4 140": "RSN179_IMPVALL_H-E04140.AT2",
    "Rinaldi 228": "RSN1063_NORTHR_RRS228_short.AT2",
}


def _timed_map(rec, hb, ip, vertical=None):
    t0 = time.perf_counter()
    out = maps.exact_map(rec, hb, ip, cache=False, vertical=vertical)
    return np.asarray(out["overturned"], bool), time.perf_counter() - t0


def _motions():
    """(label, motion, scale note) of every station with a vertical: the bundled example and
    the shared K-NET/KiK-net stations scaled to SCALED_PGA_G."""
    (example,) = ra.read_motion([ROOT / "records" / "synthetic_ricker.mseed"])
    yield "synthetic example (records/)", example, "as recorded"
    knet = SHARED / "records" / "knet"
    for station in ("AICH04", "AOM001"):
        files = sorted(knet.glob(f"{station}*")) if knet.is_dir() else []
        if not files:
            continue
        (m,) = ra.read_motion(files)
        k = SCALED_PGA_G / max(h.pga_g for h in m.horizontals)
        scaled = ra.Motion(
            tuple(h.with_(acc_g=k * h.acc_g) for h in m.horizontals),
            m.vertical.with_(acc_g=k * m.vertical.acc_g),
        )
        yield f"K-NET {station}", scaled, f"all components x{k:.0f} (horizontal PGA {SCALED_PGA_G} g)"


def vertical_benchmark() -> list[str]:
    hb, ip = np.linspace(2, 12, GRID), np.linspace(0.1, 1.0, GRID)
    (warm,) = ra.read_record(ROOT / "records" / "synthetic_ricker.mseed", component="E")
    _timed_map(warm, hb[:2], ip[:2], vertical=0.1)  # compiled before anything is timed
    recorded = []
    for label, motion, note in _motions():
        for h in motion.horizontals:
            alone, t_alone = _timed_map(h, hb, ip)
            with_v, t_with = _timed_map(h, hb, ip, vertical=motion.vertical)
            recorded.append(
                {
                    "record": label,
                    "component": h.component,
                    "scaling": note,
                    "pga_h_g": h.pga_g,
                    "pga_v_g": motion.vertical.pga_g,
                    "share_without": float(alone.mean()),
                    "share_with": float(with_v.mean()),
                    "only_with": int(np.sum(with_v & ~alone)),
                    "only_without": int(np.sum(alone & ~with_v)),
                    "seconds_without": t_alone,
                    "seconds_with": t_with,
                }
            )
    constant = []
    records = SHARED / "records"
    for label, name in PAIRS.items():
        if not (records / name).is_file():
            continue
        (rec,) = ra.read_record(records / name)
        alone, _ = _timed_map(rec, hb, ip)
        row = {"record": label, "share_without": float(alone.mean()), "with": {}}
        for c in CONSTANTS_G:
            ov, _ = _timed_map(rec, hb, ip, vertical=c)
            row["with"][str(c)] = {"share": float(ov.mean()), "changed": int(np.sum(ov != alone))}
        constant.append(row)
    OUT.mkdir(exist_ok=True)
    (OUT / "vertical.json").write_text(
        json.dumps({"grid": GRID, "recorded": recorded, "constant": constant}, indent=2)
    )
    lines = [
        "# Vertical acceleration",
        "",
        f"Exact {GRID} x {GRID} maps (h/b 2-12, 1/p 0.1-1 s) with the record's vertical component in Eq. (2) "
        "(`evaluate --vertical`) and without it: the share of the map that overturns, the cells whose "
        "verdict the vertical changes, and the map's run time both ways (same blocks, same run, no cache).",
        "",
        "| record | component | scaling | PGA h / v (g) | overturned without | with | cells only with "
        "| only without | time with / without |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in recorded:
        lines.append(
            f"| {r['record']} | {r['component']} | {r['scaling']} | {r['pga_h_g']:.3f} / {r['pga_v_g']:.3f} "
            f"| {r['share_without']:.1%} | {r['share_with']:.1%} | {r['only_with']} | {r['only_without']} "
            f"| {r['seconds_with']:.2f} s / {r['seconds_without']:.2f} s "
            f"({r['seconds_with'] / r['seconds_without']:.2f}x) |"
        )
    if constant:
        heads = " | ".join(f"a_v = {c:+g} g" for c in CONSTANTS_G)
        lines += [
            "",
            "A constant vertical acceleration (the shared PEER records have no vertical file): gravity "
            "times 1 + a_v. Share of the map that overturns (cells changed against none):",
            "",
            f"| record | none | {heads} |",
            "|---|---|" + "---|" * len(CONSTANTS_G),
        ]
        for row in constant:
            cells = " | ".join(
                f"{row['with'][str(c)]['share']:.1%} ({row['with'][str(c)]['changed']})" for c in CONSTANTS_G
            )
            lines.append(f"| {row['record']} | {row['share_without']:.1%} | {cells} |")
    else:
        lines += ["", f"Constant verticals on the shared records: skipped ({records} is absent)."]
    lines += ["", "Regenerate: `python -m benchmarks`."]
    (OUT / "vertical.md").write_text("\n".join(lines) + "\n")
    return lines


if __name__ == "__main__":
    print("\n".join(vertical_benchmark()))
