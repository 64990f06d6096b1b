"""Every failure a user can cause is one line on stderr naming the file or the option, with the
documented exit code, no traceback, in bounded time, and nothing half-written (the cases the
edges review found, each kept as a test)."""

import os
import shutil
import time
from pathlib import Path

import numpy as np
import pytest
from conftest import script

import rockassess as ra
from rockassess.cli import main

REPO = Path(ra.__file__).resolve().parents[1]
SCENE = str(REPO / "records" / "scene_example.toml")
PULSE = ["--pulse", "sine", "--alpha-c", "0.2", "--p", "2"]


@pytest.fixture()
def here(tmp_path, monkeypatch):
    """A folder with the example record, a file, a FIFO and small CSV records."""
    for suffix in ("mseed", "xml", "json"):
        shutil.copy(REPO / "records" / f"synthetic_ricker.{suffix}", tmp_path)
    (tmp_path / "afile").write_text("x")
    os.mkfifo(tmp_path / "fifo")
    np.savetxt(tmp_path / "ok.csv", 0.1 * np.sin(np.linspace(0, 20, 2000)))
    np.savetxt(tmp_path / "huge.csv", np.r_[np.zeros(10), 1e300, np.zeros(10)])
    (tmp_path / "three.csv").write_text("0.00,0.01\n0.01,0.02\n0.02,0.0\n")
    monkeypatch.chdir(tmp_path)
    return tmp_path


FOUND = [
    (
        "band-pass on a 3-sample record",
        ["inspect", "three.csv", "--units", "g", "--process", "bandpass=0.1:10"],
        2,
        "too few for a band-pass",
    ),
    (
        "--plot to an unwritable path (inspect)",
        ["inspect", "synthetic_ricker.mseed", "--plot", "afile/x.png"],
        2,
        "cannot write there",
    ),
    (
        "--plot to an unwritable path (fit)",
        ["fit", "synthetic_ricker.mseed", "--plot", "afile/x.png"],
        2,
        "cannot write there",
    ),
    (
        "--plot to an unwritable path (spectrum)",
        ["spectrum", *PULSE, "--plot", "afile/x.png"],
        2,
        "cannot write there",
    ),
    ("dt tiny", ["inspect", "ok.csv", "--units", "g", "--dt", "1e-300"], 2, "dt = 1e-300 s is outside"),
    ("dt huge", ["inspect", "ok.csv", "--units", "g", "--dt", "1e300"], 2, "dt = 1e+300 s is outside"),
    (
        "values of 1e300 g assessed",
        ["evaluate", "huge.csv", "--units", "g", "--dt", "0.01", "--grid-size", "4"],
        2,
        "not a ground acceleration",
    ),
    (
        "--p 1e-300",
        [
            "simulate",
            "--pulse",
            "sine",
            "--amplitude",
            "0.3",
            "--frequency",
            "1",
            "--alpha-c",
            "0.2",
            "--p",
            "1e-300",
        ],
        2,
        "p must lie in",
    ),
    (
        "a huge --shape half_periods",
        [
            "simulate",
            "--pulse",
            "ricker",
            "--amplitude",
            "0.3",
            "--frequency",
            "1",
            "--alpha-c",
            "0.2",
            "--p",
            "2",
            "--shape",
            "half_periods=1e9",
        ],
        2,
        "forcing segments",
    ),
    (
        "an --h-over-b range of 1e15 cells",
        ["evaluate", "synthetic_ricker.mseed", "--h-over-b", "1:1e15:1"],
        2,
        "at most 100,000",
    ),
    (
        "campaign --out naming a file",
        ["campaign", "synthetic_ricker.mseed", "--scene", SCENE, "--out", "afile"],
        2,
        "is not a folder",
    ),
    (
        "evaluate --out naming a file",
        ["evaluate", "synthetic_ricker.mseed", "--out", "afile"],
        2,
        "is not a folder",
    ),
    ("reading a FIFO", ["inspect", "fifo"], 2, "is a FIFO"),
    ("reading /dev/zero", ["inspect", "/dev/zero"], 2, "is a device"),
    ("reading /dev/urandom", ["inspect", "/dev/urandom"], 2, "is a device"),
    ("--n-scan 1e8", ["spectrum", *PULSE, "--n-scan", "100000000"], 2, "--n-scan"),
    (
        "an --omega-ratio list of 1e6 values",
        ["spectrum", *PULSE, "--omega-ratio", "0.001:1000:0.001"],
        2,
        "at most 100,000",
    ),
    (
        "a 10001 x 91 map",
        ["evaluate", "synthetic_ricker.mseed", "--h-over-b", "2:12:0.001", "--inv-p", "0.1:1:0.01"],
        2,
        "exceeds the limit of 250,000",
    ),
    (
        "--fail-on probability without a scene",
        ["evaluate", "synthetic_ricker.mseed", "--fail-on", "probability>0.5"],
        2,
        "map-share",
    ),
    (
        "a Dask scheduler that does not answer",
        [
            "campaign",
            "synthetic_ricker.mseed",
            "--scene",
            SCENE,
            "--executor",
            "dask",
            "--scheduler",
            "tcp://127.0.0.1:9",
            "--worker-timeout",
            "2",
        ],
        2,
        "no Dask scheduler answered within 2 s",
    ),
    (
        "a vertical below -1 g",
        [
            "simulate",
            "--pulse",
            "sine",
            "--amplitude",
            "0.3",
            "--frequency",
            "1",
            "--alpha-c",
            "0.2",
            "--p",
            "2",
            "--vertical",
            "-1.5",
        ],
        2,
        "-1 g or below",
    ),
]


@pytest.mark.filterwarnings("ignore::rockassess.io.records.DroppedComponentWarning")
@pytest.mark.parametrize("what, argv, code, needle", FOUND, ids=[f[0] for f in FOUND])
def test_found(what, argv, code, needle, here, capsys):
    before = {p.name for p in here.iterdir()}
    t0 = time.perf_counter()
    with pytest.raises(SystemExit) as exit_info:
        main(argv)
    assert time.perf_counter() - t0 < 30, what
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if line.strip() and "note:" not in line]
    assert exit_info.value.code == code, err
    assert len(lines) == 1 and needle in lines[0] and "Traceback" not in err, err
    assert {p.name for p in here.iterdir()} == before, "something was written"


@pytest.mark.parametrize("argv", [[], ["--version"], ["-h"], ["--help"]])
def test_conventions_exit_0(argv, capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(argv)
    assert exit_info.value.code == 0 and capsys.readouterr().out.strip()


def _stderr_on_a_terminal(argv, until: str, timeout_s: float):
    """Run the console script with stderr on a pseudo-terminal (so its progress line shows, as a
    user sees it) until ``until`` appears there. Returns the process and the text read so far."""
    import pty
    import select
    import signal
    import subprocess

    def interruptible():  # Ctrl-C as at a shell prompt, whatever a library did to this process's SIGINT
        signal.signal(signal.SIGINT, signal.SIG_DFL)

    leader, follower = pty.openpty()
    wide = {**os.environ, "COLUMNS": "250", "LINES": "50"}  # one message, one line: no wrapping
    proc = subprocess.Popen(
        [script("rockassess"), *argv],
        stdout=subprocess.DEVNULL,
        stderr=follower,
        stdin=subprocess.DEVNULL,
        env=wide,
        preexec_fn=interruptible,
    )
    os.close(follower)
    seen, deadline = b"", time.monotonic() + timeout_s
    while until.encode() not in seen and time.monotonic() < deadline and proc.poll() is None:
        if select.select([leader], [], [], 0.2)[0]:
            try:
                seen += os.read(leader, 65536)
            except OSError:  # the process closed the terminal
                break
    return proc, leader, seen


def _drain(proc, leader, seen: bytes, timeout_s: float) -> str:
    """The rest of what the process writes on the terminal, until it exits."""
    import select

    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if select.select([leader], [], [], 0.2)[0]:
            try:
                chunk = os.read(leader, 65536)
            except OSError:
                break
            if not chunk:
                break
            seen += chunk
        elif proc.poll() is not None:
            break
    proc.wait(timeout=max(1.0, deadline - time.monotonic()))
    os.close(leader)
    return seen.decode(errors="replace")


def test_ctrl_c_inside_a_kernel_is_exit_130_and_one_line(tmp_path):
    """SIGINT while the exact map integrates (a numba kernel, which Python interrupts when it
    returns): exit 130, one line, no traceback, no report folder. The signal goes when the
    progress line says the exact map has started (a condition, not a clock: a loaded machine
    only makes the wait longer)."""
    import re
    import signal

    argv = [
        "evaluate",
        str(REPO / "records" / "synthetic_ricker.mseed"),
        "--no-cache",
        "--grid-size",
        "400",
        "--out",
        str(tmp_path / "r"),
    ]  # 400 x 400: long enough to interrupt
    proc, leader, seen = _stderr_on_a_terminal(argv, until="exact map 400 x 400", timeout_s=120)
    try:
        assert b"exact map 400 x 400" in seen and proc.poll() is None, seen.decode(errors="replace")[-2000:]
        proc.send_signal(signal.SIGINT)
        text = _drain(proc, leader, seen, timeout_s=120)
    finally:
        proc.kill()  # never left running, whatever failed
    lines = [re.sub(r"\x1b\[[0-9;?]*[A-Za-z]", "", line) for line in text.replace("\r", "\n").splitlines()]
    spinner = re.compile(r"\d+:\d\d:\d\d\s*$")  # the transient progress line ends in the time elapsed
    said = [
        line
        for line in lines
        if line.strip() and not spinner.search(line) and "note:" not in line and "compil" not in line
    ]
    assert proc.returncode == 130, text[-2000:]
    assert "Traceback" not in text, text[-2000:]
    assert len(said) == 1 and "interrupt" in said[0].lower(), said
    assert not (tmp_path / "r").exists()


def test_a_stop_swallowed_in_a_ctypes_callback_is_silent_and_raised_at_the_next_checkpoint(monkeypatch):
    """Ctrl-C while numba loads or compiles a kernel lands in a ctypes callback of LLVM's, where
    Python can only print "Exception ignored ... Traceback": inside ``signals_raise`` that stop
    is kept quiet and raised at the next checkpoint, so the command still exits 130 in one line."""
    import ctypes
    import os
    import signal
    import sys

    from rockassess.run import interrupts

    reported = []  # what Python would print as "Exception ignored"
    monkeypatch.setattr(sys, "unraisablehook", reported.append)
    callback = ctypes.CFUNCTYPE(None)(lambda: os.kill(os.getpid(), signal.SIGINT))
    with pytest.raises(KeyboardInterrupt), interrupts.signals_raise():
        callback()  # the handler's KeyboardInterrupt is swallowed by ctypes
        interrupts.checkpoint()
    assert reported == []
