"""Content-keyed caches that cannot lie or wedge, and the one atomic file writer.

Fits, similarity tables, exact maps and fragility tasks are cached under ``cache_dir()/<kind>/``. Every
entry is keyed by everything that changes it (the caller's content and options, plus the
rockassess version and the versions of the plugins involved) and is written as one JSON
header line (format, kind, key, payload size and SHA-256) followed by the payload. An entry
is verified on every read; one that fails (truncated, corrupted, written for another key)
is deleted, announced once as a ``CacheWarning`` and recomputed by the caller.

``bypass()`` turns every cache off for a block of code (``--no-cache``); ``info()`` and
``clear()`` back ``rockassess cache info|clear``. Entries are written with
``files.write_atomically`` (a temporary name beside it, renamed into place), so a reader never
sees half a file.

The cache trusts nobody but its user. A checksum shows damage, not who wrote an entry, so a
cache folder that another user could write (group- or world-writable, or owned by someone
else), as ssh refuses such key files, is not used: one ``CacheWarning`` says so and the run
goes on without a cache. Folders are created 0700; temporary files are created exclusively
(``tempfile.mkstemp``: never through a planted symlink). ``clear()`` deletes only files that
carry the cache's header, and a folder only when it is left empty.
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import json
import os
import stat
import warnings
from pathlib import Path

from ._version import __version__
from .files import write_atomically

FORMAT = "rockassess-cache/1"
KINDS = ("fits", "tables", "maps", "fragility", "spectra", "figures")
_enabled = [True]


class CacheWarning(UserWarning):
    """A cache entry failed verification and was deleted (it is recomputed)."""


def cache_dir() -> Path:
    """The cache folder: ROCKASSESS_CACHE, else $XDG_CACHE_HOME/rockassess (~/.cache/rockassess).

    Returns
    -------
    pathlib.Path
        The folder (not created here).
    """
    base = os.environ.get("ROCKASSESS_CACHE") or os.path.join(
        os.environ.get("XDG_CACHE_HOME", os.path.expanduser("~/.cache")), "rockassess"
    )
    return Path(base)


def enabled() -> bool:
    """False inside ``bypass()``, with ROCKASSESS_NO_CACHE set, or when the cache folder is not
    the user's own (``untrusted``: said once in a CacheWarning)."""
    if not _enabled[-1] or os.environ.get("ROCKASSESS_NO_CACHE"):
        return False
    why = untrusted(cache_dir())
    if why and why not in _refused:
        _refused.add(why)
        warnings.warn(
            f"the cache folder {cache_dir()} {why}; it is not used (chmod go-w it, or set "
            "ROCKASSESS_CACHE to a folder of your own)",
            CacheWarning,
            stacklevel=2,
        )
    return why is None


_refused: set = set()


def untrusted(folder: Path) -> str | None:
    """Why another user could plant or forge entries in ``folder`` or the kind folders in it
    (one phrase), or None where only the user can write them (or they do not exist yet)."""
    for path in [folder, *(folder / k for k in KINDS)]:
        try:
            st = path.lstat()
        except FileNotFoundError:
            continue
        except OSError as exc:
            return f"cannot be checked ({exc.strerror})"
        if stat.S_ISLNK(st.st_mode):
            try:
                st = path.stat()
            except OSError:
                return f"has a dangling link at {path.name}"
        if not stat.S_ISDIR(st.st_mode):
            return f"has {path.name}, which is not a folder"
        which = "is" if path == folder else f"holds {path.name}, which is"
        if hasattr(os, "geteuid") and st.st_uid != os.geteuid():
            return f"{which} owned by another user"
        if st.st_mode & (stat.S_IWGRP | stat.S_IWOTH):
            return f"{which} group- or world-writable"
    return None


@contextlib.contextmanager
def bypass(active: bool = True):
    """Within the block, no cache is read or written (``--no-cache``), in this process and in
    the worker processes it starts (through ROCKASSESS_NO_CACHE, restored on exit)."""
    _enabled.append(not active and _enabled[-1])
    saved = os.environ.get("ROCKASSESS_NO_CACHE")
    if active:
        os.environ["ROCKASSESS_NO_CACHE"] = "1"
    try:
        yield
    finally:
        _enabled.pop()
        if active:
            if saved is None:
                os.environ.pop("ROCKASSESS_NO_CACHE", None)
            else:
                os.environ["ROCKASSESS_NO_CACHE"] = saved


def make_key(*parts, plugins=()) -> str:
    """A hex key over the parts (bytes, arrays or anything with a stable repr), the package
    version and the (kind, name) plugins' package versions."""
    from . import registry

    h = hashlib.sha256()
    for part in parts:
        if hasattr(part, "tobytes"):
            h.update(part.tobytes())
        elif isinstance(part, bytes):
            h.update(part)
        else:
            h.update(repr(part).encode())
        h.update(b"\0")
    h.update(repr((__version__, [registry.fingerprint(kind, name) for kind, name in plugins])).encode())
    return h.hexdigest()[:32]


def _path(kind: str, key: str, suffix: str) -> Path:
    return cache_dir() / kind / f"{key}.{suffix}"


def _discard(path: Path, why: str) -> None:
    with contextlib.suppress(OSError):
        path.unlink()
    warnings.warn(f"cache entry {path} {why}; it was deleted and is recomputed", CacheWarning, stacklevel=3)


def load(kind: str, key: str, suffix: str, decode):
    """The verified payload of an entry decoded by ``decode(bytes)``, or None (absent, off or
    damaged: a damaged entry is deleted with a CacheWarning). ``decode`` may raise ValueError,
    KeyError or TypeError for a payload of the wrong shape, which counts as damage."""
    if not enabled():
        return None
    path = _path(kind, key, suffix)
    try:
        raw = path.read_bytes()
    except FileNotFoundError:
        return None
    except OSError as exc:
        _discard(path, f"cannot be read ({exc.strerror})")
        return None
    head, sep, payload = raw.partition(b"\n")
    try:
        header = json.loads(head) if sep else {}
    except ValueError:
        header = {}
    if header.get("format") != FORMAT or header.get("kind") != kind:
        _discard(path, "has no valid header")
        return None
    if header.get("key") != key:
        _discard(path, "was written for another key")
        return None
    if header.get("size") != len(payload) or header.get("sha256") != hashlib.sha256(payload).hexdigest():
        _discard(path, "is truncated or corrupted (checksum mismatch)")
        return None
    try:
        return decode(payload)
    except (ValueError, KeyError, TypeError, OSError) as exc:
        _discard(path, f"holds a payload of the wrong shape ({type(exc).__name__})")
        return None


def save(kind: str, key: str, suffix: str, payload: bytes) -> None:
    """Write an entry (header + payload) atomically; a failure to write is ignored (caching is
    an optimisation)."""
    if not enabled():
        return
    header = {
        "format": FORMAT,
        "kind": kind,
        "key": key,
        "size": len(payload),
        "sha256": hashlib.sha256(payload).hexdigest(),
        "rockassess": __version__,
    }
    path = _path(kind, key, suffix)
    with contextlib.suppress(OSError):
        cache_dir().mkdir(mode=0o700, parents=True, exist_ok=True)
        path.parent.mkdir(mode=0o700, exist_ok=True)
        write_atomically(path, json.dumps(header).encode() + b"\n" + payload, mode=0o600)


def cached(kind: str, key: str, suffix: str, compute, encode, decode, use: bool = True):
    """``compute()`` once per content key: the entry's ``decode(bytes)`` where the cache holds a
    valid one, else the computed value, stored as ``encode(value)`` (bytes). ``use`` False (a
    caller's ``cache=False``) computes and stores nothing. The one shape of every cached result
    (fits, tables, maps, spectra, pulse-likeness, fragility tasks, the rocking equivalent)."""
    if use:
        hit = load(kind, key, suffix, decode)
        if hit is not None:
            return hit
    value = compute()
    if use:
        save(kind, key, suffix, encode(value))
    return value


def npz_bytes(**arrays) -> bytes:
    """Arrays as the bytes of an .npz archive (for ``save``)."""
    import numpy as np

    buf = io.BytesIO()
    np.savez(buf, **arrays)
    return buf.getvalue()


def info() -> dict:
    """Folder, and per kind the number of entries and their bytes."""
    root = cache_dir()
    kinds = {}
    for kind in KINDS:
        files = [f for f in (root / kind).glob("*") if f.is_file()] if (root / kind).is_dir() else []
        kinds[kind] = {"entries": len(files), "bytes": sum(f.stat().st_size for f in files)}
    return {"folder": str(root), "kinds": kinds}


def is_entry(path: Path) -> bool:
    """Whether ``path`` is a regular file (not a link) that starts with the cache's header."""
    try:
        if not stat.S_ISREG(path.lstat().st_mode):
            return False
        with open(path, "rb") as fh:
            head = fh.readline(4096)
        return json.loads(head).get("format") == FORMAT
    except (OSError, ValueError, AttributeError):
        return False


def clear(kind: str | None = None) -> int:
    """Delete the entries (files with the cache's header) of every kind or of one; a kind's
    folder goes only when nothing else is left in it. Returns how many entries were deleted."""
    from .errors import RockassessError

    if kind is not None and kind not in KINDS:
        raise RockassessError(f"unknown cache kind {kind!r}; kinds are {', '.join(KINDS)}")
    count = 0
    for k in [kind] if kind else KINDS:
        folder = cache_dir() / k
        if not folder.is_dir() or folder.is_symlink():
            continue
        for f in folder.iterdir():
            if is_entry(f):
                with contextlib.suppress(OSError):
                    f.unlink()
                    count += 1
        with contextlib.suppress(OSError):
            folder.rmdir()  # only when empty: anything of the user's stays
    return count


__all__ = [
    "cached",
    "CacheWarning",
    "bypass",
    "cache_dir",
    "clear",
    "enabled",
    "info",
    "is_entry",
    "load",
    "make_key",
    "npz_bytes",
    "save",
    "untrusted",
]
