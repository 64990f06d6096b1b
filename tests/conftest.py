"""Shared fixtures: where the shared reference material lives."""

import os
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
