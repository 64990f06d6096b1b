"""The work-precision front for records (the fast-path issue): every way to answer a record's
60 x 60 map, its time and its share of wrong cells against the record's exact map, per shared
record and bundled example, all in one run. Writes benchmarks/results/fast_records.{json,md,png}.

Ways: the exact map (the reference, and its time); the exact map at rtol 1e-6; rocknet on the
kinematic pulse (the previous round's --fast: fit + surrogate); rocknet on the rocking pulse
(its time includes the exact map it needs); the design brief's baseline, exact verdicts on a
coarse sub-grid interpolated bilinearly (1/4, 1/9, 1/16 of the cells); the record surrogate
recordnet (features and map; its spot check, 100 exact cells, timed apart).
`python -m benchmarks.fast_records` runs it alone.
"""

from __future__ import annotations

import json
import platform
import time
import warnings
from pathlib import Path

import numpy as np

import rockassess as ra
from rockassess.assess import pipeline as assess
from rockassess.assess.spotcheck import spot_check
from rockassess.dynamics import maps
from rockassess.surrogate.contract import predict_record

OUT = Path(__file__).resolve().parent / "results"
ROOT = Path(__file__).resolve().parents[1]
SHARED = ROOT.parent / "shared" / "records"
REPEATS = 3


def _records():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        out = []
        for f in [
            *sorted(SHARED.glob("*.AT2")),
            ROOT / "records" / "synthetic_ricker.mseed",
            ROOT / "records" / "synthetic_sine.mseed",
        ]:
            out += ra.read_record(f)
    return out


def _best(fn, warm: bool = False):
    """fn's value and its best time of REPEATS (after one untimed call with ``warm``)."""
    if warm:
        fn()
    best, value = float("inf"), None
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        value = fn()
        best = min(best, time.perf_counter() - t0)
    return value, best


def _refined(rec, blocks, hb, ip):
    """What evaluate --fast delivers: the record surrogate's map, its least sure cells and its
    mistakes' neighbours settled exactly (``refine``, the default budget and ceiling)."""
    from rockassess.assess.refine import default_budget, default_ceiling, refine

    prob = np.asarray(predict_record(blocks, rec).probability).reshape(len(hb), len(ip))
    done = refine(rec, blocks, prob, default_budget(prob.size), ceiling=default_ceiling(prob.size))
    return done.overturned


def commands() -> dict:
    """``rockassess evaluate`` against ``evaluate --fast`` as commands, cold cache (no cache at
    all), wall time best of 2, on the bundled example and a shared record."""
    import os
    import subprocess
    import sys
    import tempfile

    exe = Path(sys.executable).parent / "rockassess"
    inputs = [ROOT / "records" / "synthetic_ricker.mseed", *sorted(SHARED.glob("*.AT2"))[:1]]
    rows = []
    env = {**os.environ, "ROCKASSESS_NO_CACHE": "1"}
    for f in inputs:
        times = {}
        for name, extra in (("evaluate", []), ("evaluate --fast", ["--fast"])):
            best = float("inf")
            for _ in range(2):
                with tempfile.TemporaryDirectory() as out:
                    t0 = time.perf_counter()
                    subprocess.run(
                        [str(exe), "evaluate", str(f), "--out", out, *extra],
                        env=env,
                        check=True,
                        capture_output=True,
                    )
                    best = min(best, time.perf_counter() - t0)
            times[name] = best
        rows.append({"record": f.name, **times, "ratio": times["evaluate --fast"] / times["evaluate"]})
    return {"rows": rows, "median_ratio": float(np.median([r["ratio"] for r in rows]))}


def _coarse(rec, hb, ip, step):
    """Exact verdicts every ``step``-th cell each way, bilinear on the 0/1 map, threshold 0.5."""
    from scipy.interpolate import RegularGridInterpolator

    hs, ps = hb[::step], ip[::step]
    if hs[-1] != hb[-1]:
        hs, ps = np.r_[hs, hb[-1]], np.r_[ps, ip[-1]]
    coarse = np.asarray(maps.exact_map(rec, hs, ps, cache=False)["overturned"], float)
    grid = np.stack(np.meshgrid(hb, ip, indexing="ij"), -1)
    return RegularGridInterpolator((hs, ps), coarse)(grid) > 0.5


def _kinematic_map(rec, hb, ip) -> np.ndarray:
    """rocknet's map on the record's kinematic pulse (the waveform fit): the previous round's
    --fast, which ``evaluate`` no longer offers (one record has one equivalent pulse, the
    rocking one); verdicts where the probability exceeds one half."""
    from rockassess.equivalent.fitting import fit_pulse, fitted_pulse
    from rockassess.surrogate.contract import get_surrogate

    fit = fit_pulse(rec, get_surrogate("rocknet").pulses, rocking=False)
    return np.asarray(maps.surrogate_map(fitted_pulse(fit.fits[0]), hb, ip)["probability"]) > 0.5


def run() -> dict:
    hb, ip = maps.grid_axes(n=60)
    blocks = maps.grid_blocks(hb, ip)
    rows = []
    for rec in _records():
        exact, t_exact = _best(
            lambda rec=rec: np.asarray(maps.exact_map(rec, hb, ip, cache=False)["overturned"])
        )
        row = {"record": rec.name, "exact_overturned": float(exact.mean()), "ways": {}}

        def add(name, said, seconds, row=row, exact=exact):
            said = np.asarray(said, bool).reshape(exact.shape)
            row["ways"][name] = {
                "time_s": seconds,
                "error": float(np.mean(said != exact)),
                "missed": float(np.mean(~said & exact)),
            }

        add("exact map", exact, t_exact)
        loose, t = _best(lambda rec=rec: maps.exact_map(rec, hb, ip, cache=False, rtol=1e-6)["overturned"])
        add("exact map, rtol 1e-6", loose, t)
        for step in (2, 3, 4):
            said, t = _best(lambda rec=rec, step=step: _coarse(rec, hb, ip, step))
            add(f"coarse exact 1/{step * step}, bilinear", said, t)
        with ra.cache.bypass():  # the fit computed each time, as the rocking way's exact map is
            kin, t = _best(lambda rec=rec: _kinematic_map(rec, hb, ip))
        add("rocknet on the kinematic pulse", kin, t)
        with ra.cache.bypass():
            rock, t = _best(
                lambda rec=rec: assess.evaluate(
                    [rec], outputs=["exact-map", "surrogate-map"], h_over_b=hb, inv_p_s=ip, stamp=False
                )
            )
        add(
            "rocknet on the rocking pulse (with its exact map)",
            np.asarray(rock["components"][0]["map"]["surrogate_probability"]) > 0.5,
            t,
        )
        res, t = _best(lambda rec=rec: predict_record(blocks, rec))
        add("recordnet (record surrogate)", res.overturned, t)
        refined, t = _best(lambda rec=rec: _refined(rec, blocks, hb, ip))
        add("recordnet + exact refinement (evaluate --fast)", refined, t)
        check, t_check = _best(lambda rec=rec, res=res: spot_check(rec, blocks, res.overturned))
        row["recordnet_spot_check"] = {
            "time_s": t_check,
            "estimate": check["error"]["estimate"],
            "low": check["error"]["low"],
            "high": check["error"]["high"],
        }
        rows.append(row)
        print(
            rec.name,
            {k: f"{v['error']:.3f} in {v['time_s']:.3f} s" for k, v in row["ways"].items()},
            flush=True,
        )
    ways = list(rows[0]["ways"])

    def ratio(r, w):
        return r["ways"][w]["time_s"] / r["ways"]["exact map"]["time_s"]

    summary = {
        w: {
            "median_error": float(np.median([r["ways"][w]["error"] for r in rows])),
            "median_time_ratio": float(np.median([ratio(r, w) for r in rows])),
        }
        for w in ways
    }
    return {
        "machine": {"machine": platform.machine(), "python": platform.python_version()},
        "grid": "60 x 60 default map",
        "rows": rows,
        "summary": summary,
    }


def fragility() -> dict:
    """fragility over the fragility benchmark's set (10 components x 20 PGA levels x the example
    scene): exact on the local pool against the record surrogate (one encoding per record, every
    level from it; its exact check of the first record included), and the medians of both."""
    from rockassess.assess.scenes import load_scene
    from rockassess.fragility import analysis as frag

    from .fragility import LEVELS, record_set

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        recs = record_set()
    scene = load_scene(ROOT / "records" / "scene_example.toml")
    blocks, names = ra.Blocks.of([s.block for s in scene.blocks]), [s.name for s in scene.blocks]
    im = frag.IntensityMeasure.parse("pga")
    with ra.cache.bypass():  # each warmed once (kernels loaded, the model's session open), best of 3
        exact, t_exact = _best(
            lambda: frag.analyse(recs, blocks, names, im, LEVELS, executor="local", workers=2), warm=True
        )
        fast, t_fast = _best(
            lambda: frag.analyse_surrogate(
                recs,
                blocks,
                names,
                im,
                LEVELS,
                surrogate="recordnet",
                exact_share=0.1,
                executor="local",
                workers=2,
            ),
            warm=True,
        )
    rows = []
    for e, f in zip(exact["blocks"], fast["blocks"], strict=True):
        em, fm = e["limit_states"][-1]["median"], f["limit_states"][-1]["median"]
        rows.append(
            {
                "block": e["name"],
                "exact_median_g": em,
                "surrogate_median_g": fm,
                "ratio": fm / em if em and fm else None,
            }
        )
    return {"exact_s": t_exact, "recordnet_s": t_fast, "speed_up": t_exact / t_fast, "medians": rows}


def write(data: dict) -> None:
    OUT.mkdir(exist_ok=True)
    (OUT / "fast_records.json").write_text(json.dumps(data, indent=1) + "\n")
    ways = list(data["summary"])
    lines = [
        "# Fast paths on records: time against error",
        "",
        "Each way to answer a record's 60 x 60 map, against the record's exact map (share of "
        "wrong cells), on the shared PEER records and the bundled examples; time as a ratio to "
        "the exact map's, best of 3, one run. The record surrogate's spot check (100 exact "
        "cells) is timed apart.",
        "",
        "| way | median error | median time / exact map |",
        "|---|---|---|",
    ]
    for w in ways:
        s = data["summary"][w]
        lines.append(f"| {w} | {s['median_error']:.1%} | {s['median_time_ratio']:.3f} |")
    lines += [
        "",
        "| record | exact overturned | " + " | ".join(ways) + " | spot check (s) |",
        "|---|---|" + "---|" * len(ways) + "---|",
    ]
    for r in data["rows"]:
        lines.append(
            f"| {r['record']} | {r['exact_overturned']:.1%} | "
            + " | ".join(f"{r['ways'][w]['error']:.1%} ({r['ways'][w]['time_s']:.3f} s)" for w in ways)
            + f" | {r['recordnet_spot_check']['time_s']:.3f} |"
        )
    cmd = data.get("commands")
    if cmd:
        lines += [
            "",
            "## evaluate --fast as a command",
            "",
            "Wall time of the whole command (reading, the map, the spot check, the plots and the "
            "report), no cache, best of 2.",
            "",
            "| record | evaluate (s) | evaluate --fast (s) | ratio |",
            "|---|---|---|---|",
        ]
        for r in cmd["rows"]:
            lines.append(
                f"| {r['record']} | {r['evaluate']:.2f} | {r['evaluate --fast']:.2f} | {r['ratio']:.2f} |"
            )
    fr = data.get("fragility")
    if fr:
        lines += [
            "",
            "## fragility --surrogate recordnet",
            "",
            f"10 components x 20 PGA levels x the example scene: exact {fr['exact_s']:.1f} s (local "
            f"pool, 2 workers), recordnet {fr['recordnet_s']:.2f} s including its exact check of one "
            f"record, its refinement (1/9 of the cases) and its batched bootstrap: "
            f"**{fr['speed_up']:.0f}x**.",
            "",
            "| block | exact median (g) | recordnet median (g) | ratio |",
            "|---|---|---|---|",
        ]
        for r in fr["medians"]:
            ratio = "-" if r["ratio"] is None else f"{r['ratio']:.2f}"
            lines.append(f"| {r['block']} | {r['exact_median_g']} | {r['surrogate_median_g']} | {ratio} |")
    (OUT / "fast_records.md").write_text("\n".join(lines) + "\n")
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.5, 4.8))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    for w in ways:
        s = data["summary"][w]
        ax.scatter(s["median_time_ratio"], 100 * s["median_error"], s=40)
        ax.annotate(
            w,
            (s["median_time_ratio"], 100 * s["median_error"]),
            fontsize=7,
            xytext=(4, 2),
            textcoords="offset points",
        )
    ax.set(
        xscale="log",
        xlabel="time / exact map's (median)",
        ylabel="wrong cells (%, median)",
        title="Records: work against precision of every fast path",
    )
    fig.tight_layout()
    fig.savefig(OUT / "fast_records.png", dpi=120)


if __name__ == "__main__":
    results = run()
    results["fragility"] = fragility()
    results["commands"] = commands()
    write(results)
