"""Executors, written once for campaign and fragility: a local process pool whose workers leave
Ctrl-C to the parent, the loop that yields each result as it finishes (and stops the pool at
once on a signal or an error), and a Dask client on a scheduler or a LocalCluster.
"""

from __future__ import annotations

import contextlib
import multiprocessing
from concurrent.futures import ProcessPoolExecutor, as_completed

from ..errors import RockassessError
from . import interrupts

#: Seconds a Dask run waits for a live worker (to start, and for the next result).
WORKER_TIMEOUT_S = 120.0


def local_pool(workers: int) -> ProcessPoolExecutor:
    """A process pool whose workers leave Ctrl-C to the parent (``interrupts.worker_init``).
    Spawn, not fork: numba's thread pool in the parent does not survive a fork."""
    return ProcessPoolExecutor(
        max_workers=workers,
        mp_context=multiprocessing.get_context("spawn"),
        initializer=interrupts.worker_init,
    )


def run_pooled(pool: ProcessPoolExecutor, fn, items):
    """Yield (index, fn(item)) as each finishes; on a signal or any error the pool's workers are
    stopped at once (``interrupts.stop_pool``) before it propagates."""
    try:
        futures = {pool.submit(fn, item): i for i, item in enumerate(items)}
        for future in as_completed(futures):
            yield futures[future], future.result()
    except BaseException:
        interrupts.stop_pool(pool)
        raise
    pool.shutdown(wait=True)


@contextlib.contextmanager
def dask_client(workers: int, scheduler: str | None = None, timeout_s: float = WORKER_TIMEOUT_S):
    """A Dask client on the given scheduler, else on a LocalCluster of ``workers`` processes
    (closed on exit). A scheduler that does not answer within timeout_s is a clear error."""
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError:
        raise RockassessError("--executor dask needs dask: pip install 'rockassess[dask]'") from None
    if scheduler:
        try:
            client, cluster = Client(scheduler, timeout=f"{timeout_s}s"), None
        except (OSError, TimeoutError) as exc:
            raise RockassessError(
                f"--scheduler {scheduler}: no Dask scheduler answered within "
                f"{timeout_s:g} s (--worker-timeout): {exc}"
            ) from None
    else:
        cluster = LocalCluster(
            n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None
        )
        client = Client(cluster)
    try:
        yield client
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


__all__ = ["WORKER_TIMEOUT_S", "dask_client", "local_pool", "run_pooled"]
