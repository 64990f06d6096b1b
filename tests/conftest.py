"""Shared fixtures: where the shared reference material lives."""

import os
from pathlib import Path

import pytest

SHARED = Path(os.environ.get("ROCKASSESS_SHARED", Path(__file__).resolve().parents[2] / "shared"))


@pytest.fixture(scope="session")
def shared_dir():
    if not SHARED.is_dir():
        pytest.skip(f"shared reference folder {SHARED} is absent (set ROCKASSESS_SHARED)")
    return SHARED
