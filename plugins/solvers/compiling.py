"""Compiling a kernel on every core. numba compiles one function at a time, so the first run
waits for each callee of a kernel in turn. A kernel module lists its largest callees in
``compile_groups()`` (groups of about equal compile time, with the argument types the kernel
calls them with) and its entry in ``compile_entry()``: helper processes compile the later groups
into numba's cache while this process compiles the first; the entry, compiled last, links them
from the cache. Nothing changes but the time: the same functions are compiled, and a helper that
fails or a signature that no longer matches only costs the time saved (the first call compiles
what the cache lacks)."""

from __future__ import annotations

import contextlib
import importlib
import os
import subprocess
import sys

#: The longest a helper may take (s) before it is stopped and the kernel compiles without it.
HELPER_TIMEOUT_S = 300.0


def compile_group(module_name: str, group: int) -> None:
    """Compile one group of a kernel module's ``compile_groups()``, or with group -1 its
    ``compile_entry()`` (into numba's cache)."""
    module = importlib.import_module(module_name)
    for dispatcher, signature in [module.compile_entry()] if group < 0 else module.compile_groups()[group]:
        dispatcher.compile(signature)


def _helper(module_name: str, group: int) -> subprocess.Popen | None:
    """A helper process compiling one group (None where no process can be started)."""
    try:
        return subprocess.Popen(
            [sys.executable, "-m", __name__, module_name, str(group)],
            stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            env=dict(os.environ),  # NUMBA_CACHE_DIR where ensure_cache_dir chose one
        )
    except OSError:  # no process to spare: the first call compiles the rest, as before
        return None


def _finish(helper: subprocess.Popen | None) -> None:
    """Wait for a helper (at most HELPER_TIMEOUT_S), else stop it."""
    if helper is None:
        return
    try:
        helper.wait(timeout=HELPER_TIMEOUT_S)
    except subprocess.TimeoutExpired:
        helper.kill()
        helper.wait()


def compile_kernel(module_name: str, cores: int) -> None:
    """Compile the groups of ``module_name`` on up to ``cores`` processes (this one and helpers),
    then its entry here, which links them."""
    module = importlib.import_module(module_name)
    groups = getattr(module, "compile_groups", lambda: ((),))()
    helpers = [_helper(module_name, group) for group in range(1, min(len(groups), max(1, cores)))]
    with contextlib.suppress(Exception):  # a signature that no longer matches: the first call compiles
        compile_group(module_name, 0)
    for helper in helpers:
        _finish(helper)
    if hasattr(module, "compile_entry"):
        with contextlib.suppress(Exception):
            compile_group(module_name, -1)


if __name__ == "__main__":  # a helper: python -m ...compiling MODULE GROUP
    compile_group(sys.argv[1], int(sys.argv[2]))
