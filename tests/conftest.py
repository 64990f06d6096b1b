"""Shared fixtures: where the shared reference material lives."""

import os
import shutil
import sys
import tempfile
from pathlib import Path

import pytest
from hypothesis import settings

# No example database: every venv and CI run checks the same cases (derandomize), so a result
# never depends on what an earlier run happened to store.
settings.register_profile("rockassess", database=None, derandomize=True)
settings.load_profile("rockassess")

# Content-keyed caches (fits, tables) go to a fresh folder per test session, never to ~/.cache.
os.environ.setdefault("ROCKASSESS_CACHE", tempfile.mkdtemp(prefix="rockassess-cache-"))

SHARED = Path(os.environ.get("ROCKASSESS_SHARED", Path(__file__).resolve().parents[2] / "shared"))


@pytest.fixture(scope="session")
def shared_dir():
    if not SHARED.is_dir():
        pytest.skip(f"shared reference folder {SHARED} is absent (set ROCKASSESS_SHARED)")
    return SHARED


KEY_PACKAGES = (
    "numpy",
    "scipy",
    "numba",
    "llvmlite",
    "obspy",
    "onnxruntime",
    "torch",
    "pytest",
    "hypothesis",
    "matplotlib",
    "rich",
    "typer",
)


def pytest_sessionstart(session):
    """The resolved versions of the key packages, first (with -q too), so a failure can be tied
    to a version: CI installs the newest that pyproject.toml's ranges allow."""
    from importlib.metadata import PackageNotFoundError, version

    def found(name):
        try:
            return version(name)
        except PackageNotFoundError:
            return "absent"

    reporter = session.config.pluginmanager.get_plugin("terminalreporter")
    if reporter is not None:
        reporter.write_line("versions: " + ", ".join(f"{n} {found(n)}" for n in KEY_PACKAGES))


def script(name: str) -> str | None:
    """The console script ``name`` of the environment running the tests (beside its python, so a
    virtual environment need not be activated), else the one on PATH, else None."""
    beside = Path(sys.executable).parent / name
    return str(beside) if beside.is_file() else shutil.which(name)


_MEASURED = (
    "import resource, subprocess, sys, time; t = time.monotonic(); "
    "rc = subprocess.run(sys.argv[1:]).returncode; took = time.monotonic() - t; "
    "peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss; "
    "print(f'{rc} {took} {peak}', file=sys.stderr)"
)


def measured(argv: list[str], **options) -> tuple[int, str, float, float]:
    """Run ``argv`` under a fresh parent, so that its peak memory is its own: (exit code, its
    stderr, seconds, peak resident MB)."""
    import subprocess

    proc = subprocess.run([sys.executable, "-c", _MEASURED, *argv], capture_output=True, text=True, **options)
    *lines, last = proc.stderr.rstrip("\n").split("\n")
    rc, took, peak_kb = last.split()
    return int(rc), "\n".join(lines), float(took), float(peak_kb) / 1024
