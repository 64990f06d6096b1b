"""Clean stops: SIGTERM raised as an exception (as SIGINT raises KeyboardInterrupt), workers
that leave the decision to their parent, and process pools stopped at once.

A command stopped by SIGINT exits 130 and one stopped by SIGTERM 143 (128 + the signal), after
writing what is finished (campaign and fragility results so far, marked partial); no worker
outlives it.
"""

from __future__ import annotations

import contextlib
import signal
import sys
import threading

#: Seconds a stopped worker has to end before it is killed.
STOP_GRACE_S = 3.0


class Terminated(BaseException):
    """SIGTERM arrived. A BaseException, like KeyboardInterrupt: no ``except Exception`` of a
    task or a plugin swallows it."""

    exit_code = 128 + signal.SIGTERM


def keep_partial(stop: BaseException, partial) -> None:
    """Attach what was finished (``partial``: the results so far, marked partial, or None) to
    the stop that ends a run, for the command to write before it exits."""
    stop.partial = partial  # type: ignore[attr-defined]  # a stop's own attribute, read by getattr


_pending: list = []  # the stop a signal asked for, until the process acts on it


def _stop(signum, frame):
    stop = Terminated if signum == signal.SIGTERM else KeyboardInterrupt
    _pending[:] = [stop]
    raise stop()


def checkpoint() -> None:
    """Raise the stop a signal asked for, if any. A signal's exception is raised wherever Python
    happens to be, and a finaliser there swallows it ("Exception ignored"); long loops call this
    between their steps (``progress.blocks_done`` does), so that no stop is ever lost."""
    if _pending:
        raise _pending[0]()


def _unraisable(previous):
    """sys.unraisablehook that stays silent about a stop swallowed where it was raised (a ctypes
    callback inside numba's compiler, a finaliser): ``checkpoint`` raises it again, so that
    Python's "Exception ignored ... Traceback" would only be noise; anything else is reported."""

    def hook(info):
        if _pending and isinstance(info.exc_value, KeyboardInterrupt | Terminated):
            return
        previous(info)

    return hook


@contextlib.contextmanager
def signals_raise():
    """While inside, SIGINT raises KeyboardInterrupt and SIGTERM raises ``Terminated`` in the
    main thread, and ``checkpoint`` raises them again where the first was swallowed, silently
    (elsewhere: no change)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    _pending.clear()
    previous = {s: signal.signal(s, _stop) for s in (signal.SIGINT, signal.SIGTERM)}
    hook, sys.unraisablehook = sys.unraisablehook, _unraisable(sys.unraisablehook)
    try:
        yield
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
        sys.unraisablehook = hook
        _pending.clear()


def worker_init() -> None:
    """Initializer of pool workers: Ctrl-C reaches the whole process group, and the parent, not
    each worker, decides what stops (it stops the workers itself); a worker's warnings arrive as
    the tool's one-line notes, as the parent's do, never Python's two-line form."""
    import warnings

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    warnings.showwarning = _one_line_warning


def _one_line_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """A worker's warning as ``rockassess: note: ...`` (a Note) or ``rockassess: warning: ...``
    on stderr, its control characters dropped; notes are silent under --quiet."""
    import os
    import sys

    from ..errors import Note

    kind = "note" if issubclass(category, Note) else "warning"
    if kind == "note" and os.environ.get("ROCKASSESS_QUIET"):
        return
    text = "".join(c if c.isprintable() else " " for c in " ".join(str(message).split()))
    with contextlib.suppress(OSError, ValueError):  # one write with its newline: workers share stderr
        sys.stderr.write(f"rockassess: {kind}: {text}\n")
        sys.stderr.flush()


def stop_pool(pool) -> None:
    """Stop a ``concurrent.futures.ProcessPoolExecutor`` now: pending tasks are cancelled, its
    worker processes terminated (killed after STOP_GRACE_S) and reaped."""
    processes = list((getattr(pool, "_processes", None) or {}).values())  # the executor's own workers
    pool.shutdown(wait=False, cancel_futures=True)
    for proc in processes:
        with contextlib.suppress(OSError, ValueError, AttributeError):
            proc.terminate()
    for proc in processes:
        with contextlib.suppress(OSError, ValueError, AttributeError, AssertionError):
            proc.join(STOP_GRACE_S)
            if proc.is_alive():
                proc.kill()
                proc.join(STOP_GRACE_S)


__all__ = ["STOP_GRACE_S", "Terminated", "checkpoint", "signals_raise", "stop_pool", "worker_init"]
