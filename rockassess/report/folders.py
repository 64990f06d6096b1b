"""Report folders updated in place: new artefacts are written beside the old ones, then swapped in.

``write_folder`` fills a staging folder of ours inside the report folder, marks it complete
with the manifest ``.rockassess-manifest.json``, then renames each new file over the old one
(one atomic rename per file) and deletes the artefacts of ours that the new report no longer
has. The report folder itself is never replaced, so its mode, owner, group, ACLs, links and
every file of the user's stay as they were, and a symlinked folder is followed to its target.
A run killed while filling leaves the old report (its staging folder is deleted by the next
run); one killed among the renames, a window of microseconds, leaves a complete staging folder
that the next run rolls forward before it writes.
"""

from __future__ import annotations

import contextlib
import json
import os
import re
import shutil
import tempfile
from pathlib import Path

from ..errors import RockassessError
from ..files import current_umask


class FolderNotWritten(RockassessError):
    """The new report could not be written (a full disk, no permission): the folder keeps the
    previous report whole, which no error junit.xml may then replace."""


MANIFEST = ".rockassess-manifest.json"
#: Names of our artefacts in a folder written before manifests existed.
_OURS = ("report.json", "report.md", "report.html", "junit.xml", "rockassess-error.log")
_OUR_PREFIXES = ("map_", "fit_", "spectra_", "orientation_")
_STAGING = ".rockassess-"


def _ours(folder: Path) -> set[str]:
    """The names of our artefacts in ``folder``: its manifest's list; without a manifest, the
    usual names, but only where report.json is one of ours (never a user's look-alike files)."""
    try:
        return set(json.loads((folder / MANIFEST).read_text())["files"]) | {MANIFEST}
    except (OSError, ValueError, KeyError, TypeError, RecursionError):
        pass
    try:
        ours = "schema_version" in json.loads((folder / "report.json").read_text())
    except (OSError, ValueError, TypeError, RecursionError):
        ours = False
    if not ours:
        return set()
    return {
        f.name
        for f in folder.iterdir()
        if f.name in _OURS or f.name.startswith(_OUR_PREFIXES) and f.suffix == ".png"
    }


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _complete(staging: Path) -> bool:
    return (staging / MANIFEST).is_file()


def swap_in(staging: Path, out: Path) -> None:
    """Move the files of the complete ``staging`` folder into ``out``, one rename each, the
    manifest last; then delete the artefacts of the old report that the new one lacks."""
    old = _ours(out)
    new = json.loads((staging / MANIFEST).read_text())["files"]
    for name in new:
        if (staging / name).exists():  # a rolled-forward swap has moved some already
            os.replace(staging / name, out / name)
    for name in sorted(old - set(new) - {MANIFEST}):
        target = out / name
        if target.is_file() or target.is_symlink():
            with contextlib.suppress(FileNotFoundError):
                target.unlink()
    os.replace(staging / MANIFEST, out / MANIFEST)
    shutil.rmtree(staging, ignore_errors=True)


def _finish_or_drop(out: Path) -> None:
    """Staging folders of earlier runs whose process is gone: complete ones inside ``out`` are
    rolled forward (their run was killed among the renames), the others deleted."""
    inside = list(out.glob(f"{_STAGING}*")) if out.is_dir() else []
    beside = list(out.parent.glob(f".{out.name}{_STAGING}*"))
    for staging in sorted(inside + beside, key=lambda p: p.lstat().st_mtime):
        found = re.search(rf"{re.escape(_STAGING)}(\d+)-", staging.name)
        if not found or not staging.is_dir() or staging.is_symlink():
            continue
        pid = int(found.group(1))
        if pid != os.getpid() and _alive(pid):
            continue
        if staging.parent == out and _complete(staging):
            with contextlib.suppress(OSError, ValueError, KeyError, TypeError):
                swap_in(staging, out)
        shutil.rmtree(staging, ignore_errors=True)


def target(out_dir) -> Path:
    """The folder a report goes to: ``out_dir``, or the folder a symlinked ``out_dir`` names."""
    out = Path(out_dir)
    if out.is_symlink():
        if not out.exists():
            raise RockassessError(
                f"{out}: a link to {os.readlink(out)}, which does not exist; "
                "give --out a folder, or make the link's target"
            )
        out = Path(os.path.realpath(out))
    if out.exists() and not out.is_dir():
        raise RockassessError(f"{out}: exists and is not a folder; give --out a folder name")
    return out


def write_folder(out_dir, fill) -> list[Path]:
    """Write a report folder: ``fill(staging)`` writes the files into a new folder of ours, then
    they replace the old report's (``swap_in``). A folder that does not exist is made whole
    beside its place and renamed there. Returns the paths written."""
    out = target(out_dir)
    fresh = not out.exists()
    try:
        if fresh:
            out.parent.mkdir(parents=True, exist_ok=True)
        _finish_or_drop(out)
        if fresh:
            staging = Path(tempfile.mkdtemp(prefix=f".{out.name}{_STAGING}{os.getpid()}-", dir=out.parent))
        else:
            staging = Path(tempfile.mkdtemp(prefix=f"{_STAGING}{os.getpid()}-", dir=out))
    except OSError as exc:
        raise FolderNotWritten(f"{out}: cannot write there ({exc.strerror})") from None
    try:
        fill(staging)
        names = sorted(f.name for f in staging.iterdir())
        (staging / MANIFEST).write_text(json.dumps({"tool": "rockassess", "files": names}) + "\n")
        if fresh:
            os.chmod(staging, 0o777 & ~current_umask())
            os.rename(staging, out)
        else:
            swap_in(staging, out)
    except OSError as exc:
        kept = "" if fresh else "; the previous report there is kept as it was"
        raise FolderNotWritten(f"{out}: cannot write there ({exc.strerror}){kept}") from None
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    return [out / n for n in names]


def write_error(out_dir, message: str, junit_text: str) -> None:
    """After bad input, an existing report folder holds only junit.xml with the error (earlier
    artefacts of ours go, so that CI never reads a stale report); a folder that does not exist
    is not created (bad input writes nothing where there was nothing)."""
    with contextlib.suppress(OSError, RockassessError):
        out = target(out_dir)
        if out.is_dir():
            write_folder(out, lambda tmp: (tmp / "junit.xml").write_text(junit_text))


__all__ = ["MANIFEST", "FolderNotWritten", "swap_in", "target", "write_error", "write_folder"]
