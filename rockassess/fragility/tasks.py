"""A fragility analysis's work: tasks (one record, some levels, some blocks) run in this process,
on a local process pool or on Dask, each cached by content so that an interrupted analysis
resumes where it stopped; a failing task is reported, never raised."""

from __future__ import annotations

import numpy as np

from .. import cache as caches
from ..errors import RockassessError
from ..model.block import Blocks


def run_task(task: dict) -> dict:
    """One (record, level chunk, block chunk): overturned and theta_max/theta_c per level x block."""
    from ..dynamics.simulate import simulate

    rec, blocks = task["record"], Blocks(task["theta_c"], task["p"], task["r"])
    scales = np.asarray(task["scales"], float)  # levels x blocks
    nl, nb = scales.shape
    batch = Blocks(np.tile(blocks.theta_c, nl), np.tile(blocks.p, nl), np.tile(blocks.r, nl))
    res = simulate(batch, rec, task["solver"], amplitude_scale=scales.ravel())
    if not np.all(res.success):
        raise RockassessError(f"{rec.source}: the {task['solver']} solver failed: {res.message}")
    return {
        "overturned": np.asarray(res.overturned, bool).reshape(nl, nb),
        "theta_max_ratio": np.asarray(res.theta_max_ratio, float).reshape(nl, nb),
    }


def _task_key(task: dict) -> str:
    rec = task["record"]
    return caches.make_key(
        "fragility-task",
        rec.acc_g,
        rec.dt,
        np.asarray(task["scales"]),
        task["theta_c"],
        task["p"],
        task["r"],
        task["solver"],
        plugins=[("solver", task["solver"])],
    )


def _decode_task(payload: bytes, shape: tuple) -> dict:
    import io

    with np.load(io.BytesIO(payload), allow_pickle=False) as data:
        if data["overturned"].shape != shape:
            raise ValueError("a task of another shape")
        return {"overturned": data["overturned"].astype(bool), "theta_max_ratio": data["theta_max_ratio"]}


def _cached_run(task: dict) -> tuple[dict, bool]:
    """A task's outcomes, from the cache where they are there, and whether they were."""
    ran: list[bool] = []

    def compute() -> dict:
        ran.append(True)
        return run_task(task)

    out = caches.cached(
        "fragility",
        _task_key(task),
        "npz",
        compute,
        lambda o: caches.npz_bytes(**o),
        lambda payload: _decode_task(payload, np.shape(task["scales"])),
    )
    return out, not ran


def execute(tasks: list[dict], executor: str, workers: int, scheduler, progress):
    """Run the tasks (serial, local process pool or Dask); yields (index, result, cached, error)."""
    if executor == "serial" or len(tasks) <= 1:
        for i, task in enumerate(tasks):
            yield i, *_guarded(task)
            progress()
        return
    if executor == "local":  # as each finishes; a signal stops the workers at once
        from ..run.executors import local_pool, run_pooled

        for i, out in run_pooled(local_pool(workers), _guarded, tasks):
            yield i, *out
            progress()
        return
    if executor == "dask":
        from ..run.executors import dask_client

        with dask_client(workers, scheduler) as client:
            futures = client.map(_guarded, tasks, pure=False)
            for i, fut in enumerate(futures):
                yield i, *fut.result()
                progress()
        return
    raise RockassessError(f"--executor must be serial, local or dask, got {executor!r}")


def _guarded(task: dict):
    try:
        out, cached = _cached_run(task)
        return out, cached, None
    except Exception as exc:  # noqa: BLE001 - one failing record must not stop the analysis
        return None, False, f"{type(exc).__name__}: {exc}"


__all__ = ["execute", "run_task"]
