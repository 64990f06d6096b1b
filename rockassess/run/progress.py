"""Progress inside long computations: a solver says how many blocks are done between its kernel
calls (``blocks_done``); whoever shows progress (the CLI's spinner) listens (``reporting``).
Nobody listening costs nothing, and the library prints nothing itself."""

from __future__ import annotations

import contextlib
import contextvars

from .interrupts import checkpoint

_listener: contextvars.ContextVar = contextvars.ContextVar("rockassess_progress", default=None)


def blocks_done(done: int, total: int) -> None:
    """A solver has finished ``done`` of the ``total`` blocks of its current batch. It is also
    where a stop asked for by a signal is raised (``interrupts.checkpoint``).

    Parameters
    ----------
    done : int
        Blocks finished so far in the batch.
    total : int
        Blocks in the batch.

    Returns
    -------
    None
    """
    checkpoint()
    listener = _listener.get()
    if listener is not None:
        listener(done, total)


@contextlib.contextmanager
def reporting(listener):
    """While inside, ``listener(done, total)`` hears each ``blocks_done``."""
    token = _listener.set(listener)
    try:
        yield
    finally:
        _listener.reset(token)


__all__ = ["blocks_done", "reporting"]
