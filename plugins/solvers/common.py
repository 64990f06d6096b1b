"""What the built-in solvers share on the Python side (as scipy keeps ``_ivp/common.py``):
option checks with the reason in the message, and running a batch kernel into the one
result layout of ``_common_kernel.BLOCK_OUTPUTS``."""

from __future__ import annotations

import numpy as np

from rockassess.plugin import Forcing, RockassessError, Vertical, blocks_done, on_common_nodes


def _kernel_at_rest(self) -> dict:
    from ._common_kernel import AT_REST  # numba: imported where used

    return AT_REST


#: ``Solver.at_rest`` of the kernel solvers: every declared output's value for a block that
#: never lifts, from ``_common_kernel.BLOCK_OUTPUTS``.
KERNEL_AT_REST = property(_kernel_at_rest)


def check_tolerances(name: str, rtol: float, atol: float, rest_tol: float, max_steps: int):
    """Shared checks of accuracy options, with the reason in the message."""
    if not (1e-14 <= rtol <= 1e-2):
        raise RockassessError(f"{name}: rtol must lie in [1e-14, 1e-2], got {rtol!r}")
    if not (0 < atol <= 1e-2):
        raise RockassessError(f"{name}: atol must lie in (0, 1e-2], got {atol!r}")
    if not (0 <= rest_tol < 1e-2):
        raise RockassessError(f"{name}: rest_tol must lie in [0, 1e-2), got {rest_tol!r}")
    if int(max_steps) < 1:
        raise RockassessError(f"{name}: max_steps must be at least 1, got {max_steps!r}")


def kernel_cached(kernel) -> bool:
    """Whether numba's on-disk cache already holds a compiled ``kernel`` (its index file)."""
    import os

    try:
        return os.path.exists(kernel._cache._cache_file._index_path)
    except AttributeError:  # another numba layout: assume compiled rather than cry wolf
        return True


def vertical_arrays(forcing: Forcing, vertical: Vertical | None, piecewise_constant: bool = False):
    """The forcing and the kernel's vertical arguments (coefficients on the same segments,
    their suffix and per-segment bounds of |a_v|, a_v after the last node); arrays without
    rows where there is no vertical. piecewise_constant: one value per segment, its middle (the
    linearised kernel's model)."""
    if vertical is None:
        # no rows: no vertical (one compiled kernel with and without, its branches at run time)
        return forcing, (np.empty((0, 2)), np.empty(0), np.empty(0), 0.0)
    forcing, v, after_g = on_common_nodes(forcing, vertical)
    if piecewise_constant:
        mid = 0.5 * (v.t[:-1] + v.t[1:])
        v = Forcing(v.t, np.column_stack([v(mid), np.zeros(mid.size)]))
    return forcing, (v.c, v.peak, v.bound, float(after_g))


def threads() -> int:
    """Threads a kernel call runs on: NUMBA_NUM_THREADS, else the cores (read from numba's
    configuration: asking numba.get_num_threads would start its own, unused, thread pool)."""
    from numba.core import config

    return max(1, int(config.NUMBA_NUM_THREADS))


def compile_on_cores(kernel: str) -> None:
    """``Solver.compile`` of the kernel solvers: the kernel module ``kernel`` (beside this one)
    compiled on every core the kernel calls run on (``compiling.compile_kernel``)."""
    from .compiling import compile_kernel

    compile_kernel(f"{__package__}.{kernel}", threads())


def interleaved(m: int) -> np.ndarray:
    """An order of m blocks that deals them out to the threads in turn (0, T, 2T, ..., 1,
    T + 1, ...): each thread takes one contiguous share of it, and neighbouring blocks of a
    map cost alike, so each thread gets a sample of the whole map (25 % faster on 2 threads)."""
    n = threads()
    return np.concatenate([np.arange(j, m, n) for j in range(n)])


def _plain(a) -> np.ndarray:
    """A float64, C-contiguous, writable array (a copy only where ``a`` is not one): a read-only
    or an integer array would compile another specialization of the kernel."""
    return np.require(a, np.float64, ["C", "W"])


_POOL: list = []


def _pool():
    """The threads kernel calls share (created on first use): the kernels release the GIL."""
    if not _POOL:
        from concurrent.futures import ThreadPoolExecutor

        _POOL.append(
            ThreadPoolExecutor(max_workers=max(1, threads() - 1), thread_name_prefix="rockassess-kernel")
        )
    return _POOL[0]


def _shared(kernel, order: np.ndarray, arrays: tuple, rest: tuple, outputs: tuple) -> None:
    """``kernel`` on the blocks ``order`` (their per-block ``arrays``, then ``rest``, then the
    outputs), each of threads() contiguous shares of ``order`` on a thread of its own (the
    first on the calling thread, the others on the pool's)."""
    n = min(threads(), order.size)
    cuts = np.linspace(0, order.size, n + 1).astype(np.int64)

    def run(a: int, b: int) -> None:
        kernel(*(x[order[a:b]] for x in arrays), *rest, *(y[a:b] for y in outputs))

    if n <= 1:
        run(0, order.size)
        return
    pool = _pool()
    others = [pool.submit(run, int(a), int(b)) for a, b in zip(cuts[1:-1], cuts[2:], strict=True)]
    run(0, int(cuts[1]))  # the first share on this thread: one hand-off fewer
    for done in others:
        done.result()


CHUNK_BLOCKS = 1024
"""Blocks per kernel call. Between calls Python runs again, so Ctrl-C and SIGTERM stop a long
map within one chunk (about 0.1 s on a record) instead of at its end."""


def run_kernel(
    kernel, blocks, forcing, scale, t_eval, *settings, vertical=None, piecewise_constant_vertical=False
) -> dict:
    """Call a batch kernel (blocks, forcing, vertical, settings, output times, result rows) and
    return the solver contract's dict of arrays (blocks in their order: each block's result
    is independent of the order they run in). A large batch runs as strided chunks of about
    ``CHUNK_BLOCKS`` blocks, each a sample of the whole map, so that each costs alike."""
    from ._common_kernel import block_outputs, new_outputs  # numba: imported where used

    t_out = np.empty(0) if t_eval is None else _plain(t_eval)
    forcing, v_args = vertical_arrays(forcing, vertical, piecewise_constant_vertical)
    m = len(blocks)
    scale = np.broadcast_to(np.asarray(scale, float), (m,))
    rows, theta, omega = new_outputs(m, t_out.size)
    chunks = max(1, -(-m // CHUNK_BLOCKS))
    for k in range(chunks):
        part = np.arange(k, m, chunks)
        order = part[interleaved(part.size)]
        r, th, om = new_outputs(order.size, t_out.size)
        arrays = (forcing.t, forcing.c, forcing.peak, forcing.bound, *v_args[:3])
        rest = (*map(_plain, arrays), v_args[3], *settings, t_out)
        _shared(kernel, order, (blocks.theta_c, blocks.p, blocks.r, scale), rest, (r, th, om))
        rows[order], theta[order], omega[order] = r, th, om
        if chunks > 1:  # shown on a terminal while a long map runs; where a signal's stop is raised
            blocks_done(min(m, (k + 1) * CHUNK_BLOCKS), m)
    return block_outputs(blocks, rows, theta, omega, t_eval)
