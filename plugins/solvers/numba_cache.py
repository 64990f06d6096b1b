"""Where numba keeps the compiled kernels: beside them (numba's default), else, in a read-only
install or under an unwritable HOME, in the rockassess cache folder or a temporary one, said
once in a note (instead of numba's "cannot cache function ...: no locator available")."""

from __future__ import annotations

import os
import tempfile
import warnings
from pathlib import Path


def _writable(folder: Path) -> bool:
    """Whether files can be created in ``folder`` (or, where it does not exist yet, its parent)."""
    target = folder if folder.exists() else folder.parent
    return os.access(target, os.W_OK | os.X_OK)


def ensure_cache_dir(kernels: Path) -> str | None:
    """Set NUMBA_CACHE_DIR where numba could not cache beside ``kernels`` (their folder) nor in
    the user-wide cache; returns the folder chosen, or None where numba's default serves."""
    if os.environ.get("NUMBA_CACHE_DIR") or _writable(kernels / "__pycache__"):
        return None
    from rockassess.plugin import Note, cache_dir

    for folder in (cache_dir() / "numba", Path(tempfile.gettempdir()) / f"rockassess-numba-{os.getuid()}"):
        try:
            folder.mkdir(mode=0o700, parents=True, exist_ok=True)
        except OSError:
            continue
        if _writable(folder):
            os.environ["NUMBA_CACHE_DIR"] = str(folder)
            try:  # numba read its configuration when imported: tell it too
                from numba.core import config

                config.CACHE_DIR = str(folder)
            except ImportError:
                pass
            warnings.warn(
                f"the solvers' folder cannot be written: compiled kernels are cached in {folder}",
                Note,
                stacklevel=2,
            )
            return str(folder)
    return None
