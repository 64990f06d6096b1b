"""Broken input: each kind gets one line on stderr naming the file and the problem, exit code 2."""

import numpy as np
import obspy
import pytest

from rockassess.cli import main
from rockassess.io.synthetic import write_mseed_with_response

AT2_HEAD = (
    "PEER NGA STRONG MOTION DATABASE RECORD\nTest, 1/1/2000, STA, 090\n"
    "ACCELERATION TIME SERIES IN UNITS OF G\n"
)


def _at2(values, npts=None, dt="0.0100"):
    npts = len(values) if npts is None else npts
    return AT2_HEAD + f"NPTS= {npts}, DT= {dt} SEC,\n" + "\n".join(values) + "\n"


GOOD = [f"{0.1 * np.sin(0.1 * i):.6E}" for i in range(20)]
CSV = "".join(f"{0.01 * i:.2f},{0.1 * np.sin(0.1 * i):.5f}\n" for i in range(20))


def _csv_with(replaced: dict) -> str:
    """The good CSV with some lines (index -> text) replaced."""
    rows = CSV.splitlines()
    for i, text in replaced.items():
        rows[i] = text
    return "\n".join(rows) + "\n"


def _mseed(folder, name, gap=False, overlap=False, nan=False, inventory=True):
    acc = {"E": 0.1 * np.sin(np.linspace(0, 20, 500)), "N": 0.1 * np.cos(np.linspace(0, 20, 500))}
    paths = write_mseed_with_response(folder / name, acc, 0.01)
    if not inventory:
        paths[1].unlink()
    if gap or overlap or nan:
        st = obspy.read(str(paths[0])).select(channel="HNE")
        tr = st[0]
        tr.data = tr.data.astype(np.float64)
        if nan:
            tr.data[100] = np.nan
            st = obspy.Stream([tr])
        else:
            a, b = tr.slice(tr.stats.starttime, tr.stats.starttime + 2), tr.copy()
            b.trim(tr.stats.starttime + (1.5 if overlap else 3.0))
            st = obspy.Stream([a, b])
        st.write(str(paths[0]), format="MSEED")
    return paths[0]


def _case(tmp_path, kind):
    """Build one broken input; returns (argv after the command, text the message must hold)."""
    f = tmp_path / "rec"
    if kind == "missing":
        return [str(tmp_path / "nope.AT2")], "no such file"
    if kind == "empty":
        f.write_bytes(b"")
        return [str(f)], "is empty"
    if kind == "directory":
        return [str(tmp_path)], "is a directory"
    if kind == "binary junk":
        f.write_bytes(np.random.default_rng(0).integers(0, 256, 3000, dtype=np.uint8).tobytes())
        return [str(f)], "not a record format"
    if kind == "at2 truncated":
        f.write_text(_at2(GOOD[:12], npts=20))
        return [str(f)], "NPTS = 20 but the file holds 12"
    if kind == "at2 nan":
        f.write_text(_at2(GOOD[:5] + ["NaN"] + GOOD[6:]))
        return [str(f)], "NaN or infinite"
    if kind == "at2 zero dt":
        f.write_text(_at2(GOOD, dt="0.0000"))
        return [str(f)], "DT = 0"
    if kind == "at2 not a number":
        f.write_text(_at2(GOOD[:5] + ["0.1x"] + GOOD[6:]))
        return [str(f)], "not a number"
    if kind == "at2 header pga disagrees":
        text = _at2(GOOD).replace("UNITS OF G\n", "UNITS OF G,  PGA=   .90000 G, PGV= 1 CM/SEC\n")
        f.write_text(text)
        return [str(f)], "PGA = 0.9 g"
    if kind == "csv non-uniform":
        f.write_text(_csv_with({10: "0.105,0.0"}))
        return [str(f), "--units", "g"], "non-uniform sampling"
    if kind == "csv without units":
        f.write_text(CSV)
        return [str(f)], "--units"
    if kind == "single column without dt":
        f.write_text("\n".join(v.split(",")[1] for v in CSV.splitlines()) + "\n")
        return [str(f), "--units", "g"], "--dt"
    if kind == "csv time goes back":
        rows = CSV.splitlines()
        f.write_text(_csv_with({5: rows[6], 6: rows[5]}))
        return [str(f), "--units", "g"], "does not increase"
    if kind == "csv garbage line":
        f.write_text(_csv_with({7: "oops,here"}))
        return [str(f), "--units", "g"], "line 8 is not numeric"
    if kind == "csv infinite value":
        f.write_text(_csv_with({4: "0.04,inf"}))
        return [str(f), "--units", "g"], "NaN or infinite"
    if kind == "counts without a response":
        return [str(_mseed(tmp_path, "lone", inventory=False))], "--inventory"
    if kind == "gap":
        return [str(_mseed(tmp_path, "gap", gap=True))], "gap of"
    if kind == "overlap":
        return [str(_mseed(tmp_path, "ovl", overlap=True))], "overlap of"
    if kind == "nan in float miniseed":
        return [str(_mseed(tmp_path, "nan", nan=True)), "--units", "m/s2"], "NaN or infinite"
    if kind == "truncated miniseed":
        good = _mseed(tmp_path, "full", inventory=False)
        f.write_bytes(good.read_bytes()[:3000])
        return [str(f), "--units", "m/s2"], "obspy cannot read it"
    if kind == "bad units flag":
        f.write_text(CSV)
        return [str(f), "--units", "furlongs"], "unknown units"
    if kind == "no such component":
        return [str(_mseed(tmp_path, "comp")), "--component", "Q"], "no component 'Q'"
    if kind == "unreadable stationxml":
        (tmp_path / "junk.xml").write_text("<not stationxml>")
        return [
            str(_mseed(tmp_path, "inv", inventory=False)),
            "--inventory",
            str(tmp_path / "junk.xml"),
        ], "not a readable StationXML"
    if kind == "knet header disagrees":
        text = KNET.replace("Max. Acc. (gal)   0.006", "Max. Acc. (gal)   9.000")
        f.write_text(text)
        return [str(f)], "Max. Acc. = 9 gal"
    raise AssertionError(kind)


KNET = """Origin Time       2018/01/24 19:51:00
Lat.              41.0
Long.             142.5
Depth. (km)       30
Mag.              6.2
Station Code      TST001
Station Lat.      41.5267
Station Long.     140.9244
Station Height(m) 39
Record Time       2018/01/24 19:51:43
Sampling Freq(Hz) 16Hz
Duration Time(s)  1
Dir.              E-W
Scale Factor      3920(gal)/6182761
Max. Acc. (gal)   0.006
Last Correction   2018/01/24 19:51:43
Memo.
       0       10        0      -10        0       10        0      -10
       0       10        0      -10        0       10        0      -10
"""

KINDS = [
    "missing",
    "empty",
    "directory",
    "binary junk",
    "at2 truncated",
    "at2 nan",
    "at2 zero dt",
    "at2 not a number",
    "at2 header pga disagrees",
    "csv non-uniform",
    "csv without units",
    "single column without dt",
    "csv time goes back",
    "csv garbage line",
    "csv infinite value",
    "counts without a response",
    "gap",
    "overlap",
    "nan in float miniseed",
    "truncated miniseed",
    "bad units flag",
    "no such component",
    "unreadable stationxml",
    "knet header disagrees",
]


@pytest.mark.parametrize("kind", KINDS)
def test_broken_input_is_one_line_naming_the_file(kind, tmp_path, capsys):
    argv, needle = _case(tmp_path, kind)
    with pytest.raises(SystemExit) as exit_info:
        main(["inspect", *argv])
    captured = capsys.readouterr()
    assert exit_info.value.code == 2, captured.err
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1, captured.err
    assert "Traceback" not in captured.err and captured.out == ""
    named = argv[0] if kind != "unreadable stationxml" else argv[-1]
    assert named in lines[0] or kind == "bad units flag", lines[0]
    assert needle in lines[0], lines[0]


def test_the_knet_sample_itself_reads(tmp_path):
    """The K-NET text above is valid before it is broken (so the test breaks only the header)."""
    import rockassess as ra

    f = tmp_path / "ok.EW"
    f.write_text(KNET)
    rec = ra.read_record(f)[0]
    assert rec.npts == 16 and rec.format == "KNET"
