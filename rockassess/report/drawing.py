"""Figures drawn beside the work. A helper process draws each component's figures into the
figure cache once their data exist (``Drawer.submit``, called as each component is done), on
another core while this process assesses the next component; the report's writer then finds
them there and copies them. The same code draws them from the same inputs, so every byte is
the one the writer would have drawn itself: the cache is keyed by the figure's inputs, and
whatever the helper did not draw (it failed, it was late, the inputs changed after it drew)
the writer draws as before.

On a cold run of the README's example this takes the drawing and matplotlib's import (about
1.2 s) off this process; on 2 cores the run gains 0.15-0.9 s (benchmarks/results/evaluate.md).
"""

from __future__ import annotations

import os
import pickle
import subprocess
import sys
import tempfile
import types
from pathlib import Path

from .plots import missing_figures
from .writers import component_plots

#: The longest the writer waits for the helper's figures (s) before it draws them itself.
WAIT_S = 60.0


def wanted() -> bool:
    """Whether figures may be drawn beside the work: the figure cache is in use (the helper
    hands them over through it) and ROCKASSESS_DRAW_BESIDE is not 0."""
    from .. import cache as caches

    return os.environ.get("ROCKASSESS_DRAW_BESIDE", "1") != "0" and caches.enabled()


class Drawer:
    """The helper process: started at the first component whose figures the cache lacks (a
    warm run starts none), given each such component, waited for before the report is written."""

    command = [sys.executable, "-m", __name__]

    def __init__(self) -> None:
        self._proc: subprocess.Popen | None = None
        self._sent = 0
        self._failed = False

    def _started(self) -> subprocess.Popen | None:
        if self._proc is None and not self._failed:
            try:
                self._proc = subprocess.Popen(
                    self.command,
                    stdin=subprocess.PIPE,
                    stdout=subprocess.DEVNULL,
                    stderr=subprocess.DEVNULL,
                    env=dict(os.environ),  # the cache folder the writer reads
                )
            except OSError:  # no process to spare: the writer draws everything, as before
                self._failed = True
        return self._proc

    def submit(self, entry, artefacts) -> None:
        """Draw one component's figures (its report entry and the artefacts they draw), unless
        the figure cache holds them all already."""
        if self._failed:
            return
        slim = types.SimpleNamespace(
            fit_traces=getattr(artefacts, "fit_traces", None),
            floor=getattr(artefacts, "floor", None),
            histories=getattr(artefacts, "histories", None) or [],
        )
        try:
            with tempfile.TemporaryDirectory() as folder:
                if not missing_figures(lambda: component_plots(entry, slim, Path(folder))):
                    return
        except Exception:  # noqa: BLE001 - the writer meets the same problem and says it in its words
            return
        proc = self._started()
        if proc is None or proc.stdin is None:
            return
        try:
            pickle.dump((entry, slim), proc.stdin, protocol=pickle.HIGHEST_PROTOCOL)
            proc.stdin.flush()
            self._sent += 1
        except Exception:  # noqa: BLE001 - unpicklable or a dead helper: the writer draws it
            self._failed = True
            self.close()

    def wait(self) -> None:
        """Wait (at most WAIT_S) until the helper has drawn what it was given, then end it."""
        proc = self._proc
        if proc is None or not self._sent:
            self.close()
            return
        try:
            if proc.stdin is not None:
                proc.stdin.close()  # no more work: it exits once the last figure is drawn
            proc.wait(timeout=WAIT_S)
        except (OSError, subprocess.TimeoutExpired):
            pass
        self.close()

    def close(self) -> None:
        """Stop the helper now (nothing it leaves half-drawn is used: the cache keeps whole
        figures only)."""
        proc, self._proc = self._proc, None
        if proc is not None and proc.poll() is None:
            proc.kill()
            proc.wait()


def _jobs(source, queue) -> None:
    """Read the components sent (as they come: the sender never waits on a full pipe), then None."""
    while True:
        try:
            queue.put(pickle.load(source))
        except (EOFError, OSError, pickle.UnpicklingError):
            queue.put(None)
            return


def _serve() -> None:
    """The helper: draw each component read from stdin into the figure cache."""
    import queue as queues
    import threading

    jobs: queues.Queue = queues.Queue()
    threading.Thread(target=_jobs, args=(sys.stdin.buffer, jobs), daemon=True).start()
    while (job := jobs.get()) is not None:
        entry, art = job
        with tempfile.TemporaryDirectory() as folder:
            try:
                component_plots(entry, art, Path(folder))
            except Exception:  # noqa: BLE001, S112 - the writer draws what is missing, and says why
                continue


if __name__ == "__main__":
    _serve()
