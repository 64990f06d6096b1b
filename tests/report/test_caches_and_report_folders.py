"""No silent wrong answers: truncated records, caches that heal, reports replaced whole, strict JSON."""

import json
import os
import shutil
import signal
import subprocess
import sys
import textwrap
import time
import warnings
from pathlib import Path

import numpy as np
import pytest

import rockassess as ra
from rockassess import cache
from rockassess.assess import pipeline as assess
from rockassess.cli import main
from rockassess.dynamics import maps

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "records" / "synthetic_ricker.mseed"


def _cut(tmp_path, nbytes, sidecar=True, inventory=True) -> Path:
    """The example miniSEED cut to its first ``nbytes``, with its StationXML and sidecar beside it."""
    out = tmp_path / f"cut{nbytes}.mseed"
    out.write_bytes(EXAMPLE.read_bytes()[:nbytes])
    if inventory:
        shutil.copy(EXAMPLE.with_suffix(".xml"), out.with_suffix(".xml"))
    if sidecar:
        shutil.copy(EXAMPLE.with_suffix(".json"), out.with_suffix(".json"))
    return out


def _inspect(argv, capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["inspect", *argv])
    return exit_info.value.code, capsys.readouterr()


@pytest.mark.parametrize(
    "nbytes, needle",
    [
        (20000, "HNN: 982 samples read, 1942 promised by its record headers"),  # inside a record
        (4097, "Last record only has 1 byte"),  # one byte past a record
        (4096, "lists channel HNN"),  # at a record boundary
        (12288, "lists channel HNN"),  # HNE whole, the rest gone
    ],
)
def test_truncated_miniseed_is_an_error_naming_the_file_and_counts(tmp_path, capsys, nbytes, needle):
    f = _cut(tmp_path, nbytes)
    code, out = _inspect([str(f)], capsys)
    line = out.err.strip()
    assert code == 2 and len(line.splitlines()) == 1 and "Traceback" not in out.err, out.err
    assert str(f) in line and "incomplete" in line and needle in line, line
    assert "--allow-partial" in line


def test_sidecar_counts_are_checked_without_an_inventory(tmp_path):
    f = _cut(tmp_path, 4096, inventory=False)
    with pytest.raises(
        ra.RecordError,
        match=r"HNE: the sidecar cut4096.json says 3001 samples, "
        r"the file holds 993",
    ):
        ra.read_record(f, sensitivity=1e6)


def test_allow_partial_keeps_what_was_read_and_says_what_is_missing(tmp_path):
    f = _cut(tmp_path, 20000)
    recs = ra.read_record(f, allow_partial=True)
    assert [r.npts for r in recs] == [3001, 982]
    assert all(any("982 samples read" in m for m in r.missing) for r in recs)
    assert recs[1].provenance[-1].startswith("PARTIAL: ")
    report = assess.evaluate(recs[1:], outputs=["exact-map"], h_over_b=[4.0], inv_p_s=[0.5])
    assert any("982 samples read" in m for m in report["components"][0]["record"]["missing"])


def test_complete_example_reads_with_nothing_missing():
    recs = ra.read_record(EXAMPLE)
    assert [r.npts for r in recs] == [3001, 3001] and all(r.missing == () for r in recs)


KNET_HEAD = """Origin Time       2018/01/24 19:51:00
Lat.              41.0
Long.             142.5
Depth. (km)       30
Mag.              6.2
Station Code      TST001
Station Lat.      41.5267
Station Long.     140.9244
Station Height(m) 39
Record Time       2018/01/24 19:51:43
Sampling Freq(Hz) 100Hz
Duration Time(s)  1
Dir.              E-W
Scale Factor      3920(gal)/6182761
Max. Acc. (gal)   {accmax}
Last Correction   2018/01/24 19:51:43
Memo.
"""


def _knet(tmp_path, rows: int) -> Path:
    counts = (100 * np.sin(np.arange(8 * rows) / 3)).astype(int)
    body = "\n".join(" ".join(f"{c:8d}" for c in counts[i : i + 8]) for i in range(0, counts.size, 8))
    accmax = np.max(np.abs((counts - counts.mean()) * 3920 / 6182761))
    f = tmp_path / "TST0011801241951.EW"
    f.write_text(KNET_HEAD.format(accmax=f"{accmax:.3f}") + body + "\n")
    return f


def test_truncated_knet_names_the_header_duration_and_the_samples(tmp_path, capsys):
    assert ra.read_record(_knet(tmp_path, 13))[0].npts == 104  # 1 s at 100 Hz: complete
    f = _knet(tmp_path, 6)
    code, out = _inspect([str(f)], capsys)
    assert code == 2 and str(f) in out.err
    assert "Duration Time 1 s (100 samples at 100 Hz) but the file holds 48" in out.err


def test_truncated_at2_names_both_counts(shared_dir, tmp_path, capsys):
    src = shared_dir / "records" / "RSN1158_KOCAELI_DZC180.AT2"
    lines = src.read_text(encoding="latin-1").splitlines()
    f = tmp_path / "cut.AT2"
    f.write_text("\n".join(lines[:200]) + "\n")
    code, out = _inspect([str(f)], capsys)
    assert code == 2 and str(f) in out.err
    assert "header says NPTS = 5437 but the file holds 980 values" in out.err


def test_compressed_files_are_refused_unread(tmp_path, capsys):
    import gzip

    f = tmp_path / "archive.mseed"
    f.write_bytes(gzip.compress(EXAMPLE.read_bytes()))
    code, out = _inspect([str(f), "--units", "m/s2"], capsys)
    assert code == 2 and "is gzip-compressed; unpack it first" in out.err


def test_a_fifo_is_refused_without_reading(tmp_path, capsys):
    f = tmp_path / "pipe.csv"
    os.mkfifo(f)
    code, out = _inspect([str(f), "--units", "g"], capsys)
    assert code == 2 and "is a FIFO" in out.err


# -- caches ---------------------------------------------------------------------------------


@pytest.fixture()
def fresh_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("ROCKASSESS_CACHE", str(tmp_path / "cache"))
    return tmp_path / "cache"


def _record():
    return ra.read_record(EXAMPLE, component="E")[0]


def _damage(kind: str, how: str, root: Path):
    for f in (root / kind).iterdir():
        raw = f.read_bytes()
        if how == "truncate":
            f.write_bytes(raw[: len(raw) // 2])
        elif how == "flip":
            f.write_bytes(raw[:-5] + bytes([raw[-5] ^ 0xFF]) + raw[-4:])
        elif how == "foreign":  # a valid-looking entry written for another key
            head, _, payload = raw.partition(b"\n")
            header = json.loads(head)
            header["key"] = "0" * 32
            f.write_bytes(json.dumps(header).encode() + b"\n" + payload)
        elif how == "wrong shape":  # a valid entry whose payload is not what the kind holds
            payload = b'{"fits": []}' if kind == "fits" else cache.npz_bytes(overturned=np.zeros(3))
            head = json.loads(raw.partition(b"\n")[0])
            f.unlink()
            cache.save(kind, head["key"], f.suffix[1:], payload)


@pytest.mark.parametrize("how", ["truncate", "flip", "foreign", "wrong shape"])
def test_damaged_map_and_fit_entries_are_recomputed(fresh_cache, how):
    rec = _record()
    hb, ip = np.array([3.0, 6.0]), np.array([0.3, 0.6])
    first_map = maps.exact_map(rec, hb, ip)
    first_fit = ra.fit_pulse(rec, ["ricker"])
    assert maps.exact_map(rec, hb, ip)["cached"] and ra.fit_pulse(rec, ["ricker"]).cached
    for kind in ("maps", "fits"):
        _damage(kind, how, fresh_cache)
    with pytest.warns(cache.CacheWarning, match="deleted and is recomputed"):
        again = maps.exact_map(rec, hb, ip)
    assert not again["cached"]
    np.testing.assert_array_equal(again["overturned"], first_map["overturned"])
    with pytest.warns(cache.CacheWarning):
        fit = ra.fit_pulse(rec, ["ricker"])
    assert not fit.cached and fit.fits[0]["amplitude_g"] == first_fit.fits[0]["amplitude_g"]
    assert maps.exact_map(rec, hb, ip)["cached"]  # healed: the next read is a hit


def test_damaged_table_entry_is_recomputed(fresh_cache):
    from rockassess.equivalent import fitting

    first = fitting.min_amplification_table("rect")
    (entry,) = (fresh_cache / "tables").iterdir()
    entry.write_bytes(entry.read_bytes()[:100])
    fitting._memo_table.cache_clear()
    with pytest.warns(cache.CacheWarning):
        again = fitting.min_amplification_table("rect")
    np.testing.assert_array_equal(first, again)


def test_a_plugin_version_change_invalidates_its_results(fresh_cache, monkeypatch):
    from rockassess import registry

    rec = _record()
    assert not ra.fit_pulse(rec, ["ricker"]).cached
    assert ra.fit_pulse(rec, ["ricker"]).cached
    real = registry.fingerprint
    monkeypatch.setattr(
        registry,
        "fingerprint",
        lambda kind, name: real(kind, name) + (("upgraded",) if (kind, name) == ("pulse", "ricker") else ()),
    )
    assert not ra.fit_pulse(rec, ["ricker"]).cached


def test_every_option_is_in_the_fit_key(fresh_cache):
    rec = _record()
    ra.fit_pulse(rec, ["ricker", "sine"])
    assert not ra.fit_pulse(rec, ["ricker", "sine"], tie_tolerance=0.0).cached


def test_bypass_turns_every_cache_off(fresh_cache):
    rec = _record()
    with cache.bypass():
        maps.exact_map(rec, [3.0], [0.3])
        ra.fit_pulse(rec, ["rect"])
    assert not fresh_cache.exists() or not any(fresh_cache.rglob("*.*"))


def test_cache_info_and_clear(fresh_cache, capsys):
    maps.exact_map(_record(), [3.0], [0.3])
    with pytest.raises(SystemExit):
        main(["cache", "info", "--json"])
    info = json.loads(capsys.readouterr().out)
    assert info["kinds"]["maps"]["entries"] == 1
    with pytest.raises(SystemExit):
        main(["cache", "clear"])
    assert cache.info()["kinds"]["maps"]["entries"] == 0


# -- reports replaced whole -----------------------------------------------------------------


def _small_report(tag: str) -> dict:
    rec = _record()
    report = assess.evaluate(
        [rec], outputs=["exact-map"], h_over_b=[4.0, 6.0], inv_p_s=[0.5, 0.7], stamp=False
    )
    report.report.created = tag  # a mark of which run wrote the folder (the typed report is written)
    return report


def test_rerun_replaces_the_folder_and_keeps_foreign_files(tmp_path):
    from rockassess.report import writers as reports

    out = tmp_path / "rep"
    reports.write(_small_report("old"), out, plots=True)
    assert (out / "map_SYN01.E.png").exists()
    (out / "notes.txt").write_text("mine")
    reports.write(_small_report("new"), out, plots=False)
    names = sorted(p.name for p in out.iterdir())
    assert names == [
        ".rockassess-manifest.json",
        "junit.xml",
        "map.csv",
        "notes.txt",
        "report.html",
        "report.json",
        "report.md",
    ]
    assert json.loads((out / "report.json").read_text())["created"] == "new"
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".rep")]


KILL_SCRIPT = textwrap.dedent("""
    import json, os, sys, time
    from pathlib import Path
    sys.path.insert(0, {root!r})
    from rockassess.report import folders
    from rockassess.report import writers as reports
    real_write = Path.write_text
    def slow_write(self, *a, **k):  # every file of the report takes a while
        time.sleep(0.15)
        return real_write(self, *a, **k)
    Path.write_text = slow_write
    real_swap = folders.swap_in
    def slow_swap(new, out):
        time.sleep(0.15)
        real_swap(new, out)
    folders.swap_in = slow_swap
    report = json.loads(Path(sys.argv[2]).read_text())
    print("start", flush=True)
    reports.write(report, sys.argv[1], plots=False)
    print("done", flush=True)
""")


def test_a_kill_at_any_moment_leaves_the_old_or_the_new_report(tmp_path):
    from rockassess.report import writers as reports

    out = tmp_path / "rep"
    old = reports.report_json(_small_report("old"))
    reports.write(old, out, plots=False)
    (out / "map_stale.png").write_bytes(b"png")  # an artefact of ours from an older run
    manifest = json.loads((out / ".rockassess-manifest.json").read_text())
    manifest["files"].append("map_stale.png")
    (out / ".rockassess-manifest.json").write_text(json.dumps(manifest))
    new = {**old, "created": "new"}
    data = tmp_path / "new.json"
    data.write_text(json.dumps(new))
    script = tmp_path / "kill.py"
    script.write_text(KILL_SCRIPT.format(root=str(ROOT)))
    seen = set()
    # writing takes 5 x 0.15 s, then the swap 0.15 s: kills inside each file, before and
    # after the swap, and none
    for delay in (0.05, 0.25, 0.4, 0.55, 0.7, 0.85, 1.2, 5.0):
        proc = subprocess.Popen(
            [sys.executable, str(script), str(out), str(data)],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        assert proc.stdout.readline().strip() == "start", proc.stderr.read()
        t0 = time.monotonic()
        while proc.poll() is None and time.monotonic() - t0 < delay:
            time.sleep(0.01)
        if proc.poll() is None:
            proc.send_signal(signal.SIGKILL)
        proc.wait()
        files = sorted(p.name for p in out.iterdir())
        tag = json.loads((out / "report.json").read_text())["created"]
        if tag == "new":
            assert files == [
                ".rockassess-manifest.json",
                "junit.xml",
                "map.csv",
                "report.html",
                "report.json",
                "report.md",
            ]
        else:
            assert "map_stale.png" in files and tag == "old"
        seen.add(tag)
        # the next run cleans up what a killed one left beside the folder
        reports.write(old, out, plots=False)
        (out / "map_stale.png").write_bytes(b"png")
        (out / ".rockassess-manifest.json").write_text(json.dumps(manifest))
        leftovers = [p.name for p in tmp_path.iterdir() if p.name.startswith(".rep")]
        assert leftovers == [], leftovers
    assert seen == {"old", "new"}  # both outcomes happened


# -- strict JSON and memory -----------------------------------------------------------------


def test_inspect_json_is_strict_with_an_infinite_value(tmp_path, capsys):
    f = tmp_path / "huge.csv"
    f.write_text("\n".join(f"{i * 0.01:.2f},{1e300 * (-1) ** i:.3e}" for i in range(50)) + "\n")
    with pytest.raises(SystemExit) as exit_info:
        main(["inspect", str(f), "--units", "m/s2", "--json"])
    out = capsys.readouterr().out
    assert exit_info.value.code == 0
    data = json.loads(out, parse_constant=lambda c: pytest.fail(f"non-JSON constant {c}"))
    reasons = data["non_finite"].values()
    assert reasons and all(v in ("Infinity", "-Infinity", "NaN") for v in reasons)


@pytest.mark.slow
def test_a_100_mb_csv_reads_within_1_gb(tmp_path):
    f = tmp_path / "big.csv"
    n = 5_000_000
    t = np.arange(n) * 0.001
    with open(f, "w") as fh:
        fh.write("# time (s), acceleration (g)\ntime,acc\n")
        for start in range(0, n, 500_000):
            sl = slice(start, start + 500_000)
            np.savetxt(fh, np.c_[t[sl], 0.1 * np.sin(t[sl])], fmt="%.3f,%.6e")
    assert f.stat().st_size > 100e6
    code = textwrap.dedent(f"""
        import resource, sys
        sys.path.insert(0, {str(ROOT)!r})
        import rockassess as ra
        before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        rec = ra.read_record({str(f)!r}, units="g")[0]
        after = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        print(rec.npts, (after - before) / 1024)
    """)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    npts, grown_mb = out.stdout.split()
    assert int(npts) == n
    assert float(grown_mb) < 1024, grown_mb


def test_warnings_print_as_one_line(capsys):
    from rockassess.cli import _show_warning

    with warnings.catch_warnings():
        _show_warning(cache.CacheWarning("cache entry X is truncated"), cache.CacheWarning, "f", 1)
    assert capsys.readouterr().err == "rockassess: warning: cache entry X is truncated\n"


def test_a_damaged_fragility_task_is_recomputed(fresh_cache):
    from rockassess.fragility import analysis as frag

    rec = _record()
    im = frag.IntensityMeasure.parse("pga")
    args = ([rec], ra.Blocks.of([ra.Block(b=0.1, h=0.5)]), ["tomb"], im, [0.2, 0.4])
    first = frag.analyse(*args, executor="serial")
    assert frag.analyse(*args, executor="serial")["tasks"]["cached"] == 1
    _damage("fragility", "flip", fresh_cache)
    with pytest.warns(cache.CacheWarning):
        again = frag.analyse(*args, executor="serial")
    assert again["tasks"]["computed"] == 1 and again["blocks"] == first["blocks"]


def test_bypass_reaches_worker_processes_and_is_undone(monkeypatch):
    import os
    import subprocess
    import sys

    monkeypatch.delenv("ROCKASSESS_NO_CACHE", raising=False)
    code = "from rockassess import cache; print(cache.enabled())"
    with cache.bypass():
        child = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True).stdout.strip()
    assert child == "False" and "ROCKASSESS_NO_CACHE" not in os.environ and cache.enabled()
