"""Where content-keyed results live, and the one way files are written atomically.

Fits, similarity tables and exact maps are cached by content under ``cache_dir()``;
``write_atomically`` writes any file through a temporary name beside it and renames it into
place, so a reader never sees half a file.
"""

from __future__ import annotations

import os
from pathlib import Path


def cache_dir() -> Path:
    """The cache folder: ROCKASSESS_CACHE, else $XDG_CACHE_HOME/rockassess (~/.cache/rockassess)."""
    base = os.environ.get("ROCKASSESS_CACHE") or os.path.join(
        os.environ.get("XDG_CACHE_HOME", os.path.expanduser("~/.cache")), "rockassess")
    return Path(base)


def write_atomically(path, data) -> Path:
    """Write ``data`` (bytes, str, or a callable taking a binary file) to path, atomically."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    try:
        with open(tmp, "wb") as fh:
            if callable(data):
                data(fh)
            else:
                fh.write(data.encode() if isinstance(data, str) else data)
        tmp.replace(path)
    finally:
        if tmp.exists():
            tmp.unlink()
    return path


def store(path, data) -> None:
    """Write a cache entry; caching is an optimisation, so a failure to write is ignored."""
    try:
        write_atomically(path, data)
    except OSError:
        pass


__all__ = ["cache_dir", "store", "write_atomically"]
