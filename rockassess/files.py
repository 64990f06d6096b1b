"""One checked way to read a user's file (regular files only, a size bound per kind, one clear
refusal) and one way to write a file (atomically, never through a symlink).

Every file the tool reads on a user's behalf (a record, a scene, a StationXML, a sidecar, a
plugin's data; fragility models and hazard curves have their bounds here for the readers to
come) goes through ``read_bytes``, ``read_text`` or, for a record's first bytes, ``read_head``:
a FIFO would block forever and ``/dev/zero`` would fill the memory, so special files are refused
before they are opened, and a file larger than its kind's bound is refused before it is read.
The refusal is a ``FileRefused`` (exit code 2) that starts with the path.
"""

from __future__ import annotations

import contextlib
import os
import stat
import tempfile
from pathlib import Path

from .errors import RockassessError

MiB = 1 << 20
#: The largest file of each kind that is read whole (bytes): far above any real one, far below
#: what would exhaust the memory. Records are not here: only their first 4 KiB is read first.
LIMITS_BYTES = {
    "scene": 64 * MiB,
    "StationXML": 256 * MiB,
    "fragility model": 64 * MiB,
    "hazard curve": 64 * MiB,
    "sidecar": 4 * MiB,
    "plugin data": 512 * MiB,
    "record": 2048 * MiB,
}


class FileRefused(RockassessError):
    """A file that is not read: missing, special, too large or unreadable; the message starts
    with the path."""

    def __init__(self, path, problem: str):
        super().__init__(f"{path}: {problem}")
        self.path = str(path)
        self.problem = problem


def _kind_of_special(mode: int) -> str:
    if stat.S_ISFIFO(mode):
        return "a FIFO"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "not a regular file"


def check_regular(path, kind: str) -> int:
    """The size in bytes of a regular file of ``kind``; refuse a missing, special or oversized one.

    Parameters
    ----------
    path : str or Path
        The file.
    kind : str
        What it should be (a key of ``LIMITS_BYTES``, used in the message).

    Returns
    -------
    int
        Its size in bytes.
    """
    path = Path(path)
    try:
        st = path.stat()
    except FileNotFoundError:
        raise FileRefused(path, f"no such file (a {kind} was expected here)") from None
    except OSError as exc:
        raise FileRefused(path, f"cannot be opened ({exc.strerror or exc})") from None
    if stat.S_ISDIR(st.st_mode):
        raise FileRefused(path, f"is a directory, not a {kind} file")
    if not stat.S_ISREG(st.st_mode):
        raise FileRefused(path, f"is {_kind_of_special(st.st_mode)}, not a {kind} file")
    limit = LIMITS_BYTES.get(kind)
    if limit is not None and st.st_size > limit:
        raise FileRefused(
            path, f"is {st.st_size / MiB:.0f} MiB, larger than any {kind} file ({limit // MiB} MiB at most)"
        )
    return st.st_size


def _read_checked(path: Path, kind: str, size: int) -> bytes:
    """At most ``size`` bytes of a regular file, opened without blocking and checked again once
    open, so that a file swapped for a FIFO between the check and the open is refused too."""
    check_regular(path, kind)
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except OSError as exc:
        raise FileRefused(path, f"cannot be opened ({exc.strerror or exc})") from None
    with os.fdopen(fd, "rb") as fh:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            raise FileRefused(path, f"is not a regular {kind} file")
        try:
            return fh.read(size)
        except OSError as exc:
            raise FileRefused(path, f"cannot be read ({exc.strerror or exc})") from None


def read_head(path, kind: str, size: int = 4096) -> bytes:
    """The first ``size`` bytes of a regular file of ``kind`` (what a format is sniffed from)."""
    return _read_checked(Path(path), kind, size)


def read_bytes(path, kind: str) -> bytes:
    """A regular file's bytes, within its kind's bound (``check_regular``); never blocks on a FIFO.

    Parameters
    ----------
    path : str or Path
        The file.
    kind : str
        What it should be (a key of ``LIMITS_BYTES``: its size bound, and the message's word).

    Returns
    -------
    bytes
        The file's content; a ``FileRefused`` (exit code 2) where it cannot be had.
    """
    path = Path(path)
    limit = LIMITS_BYTES.get(kind)
    data = _read_checked(path, kind, limit + 1 if limit is not None else -1)
    if limit is not None and len(data) > limit:
        raise FileRefused(path, f"grew past {limit // MiB} MiB while it was read: not a {kind} file")
    return data


def read_text(path, kind: str, encoding: str = "utf-8") -> str:
    """A regular file's text (``read_bytes``), refused in one line where it is not ``encoding``.

    Parameters
    ----------
    path : str or Path
        The file.
    kind : str
        What it should be (a key of ``LIMITS_BYTES``).
    encoding : str
        Its text encoding.

    Returns
    -------
    str
        The decoded text.
    """
    data = read_bytes(path, kind)
    try:
        return data.decode(encoding)
    except UnicodeDecodeError as exc:
        raise FileRefused(path, f"is not {encoding} text (byte {exc.start}): not a {kind} file") from None


@contextlib.contextmanager
def nesting_refused(path, kind: str):
    """Turn a parser's RecursionError (TOML or JSON nested thousands deep) into a refusal of the file."""
    try:
        yield
    except RecursionError:
        raise FileRefused(path, f"nests too deeply to be a {kind} file") from None


# -- writing ------------------------------------------------------------------------------


def current_umask() -> int:
    """The process umask (read by setting and restoring it)."""
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def write_atomically(path, data, mode: int | None = None) -> Path:
    """Write ``data`` (bytes, str, or a callable taking a binary file) to path, atomically: to a
    temporary file created exclusively beside it (never through a symlink), then renamed into
    place. The file gets ``mode`` (default: 0666 less the umask, as ``open`` would give)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        os.fchmod(fd, 0o666 & ~current_umask() if mode is None else mode)
        with open(fd, "wb", closefd=True) as fh:
            if callable(data):
                data(fh)
            else:
                fh.write(data.encode() if isinstance(data, str) else data)
        os.replace(tmp, path)
    finally:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
    return path


__all__ = [
    "LIMITS_BYTES",
    "FileRefused",
    "check_regular",
    "current_umask",
    "nesting_refused",
    "read_bytes",
    "read_head",
    "read_text",
    "write_atomically",
]
