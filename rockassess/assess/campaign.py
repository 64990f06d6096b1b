"""Campaigns: many records against one scene, one task per record, local processes or Dask
(its files are written by ``report.campaign``).

Each task reads one record file, evaluates every block of the scene on each horizontal
component, and returns plain data (or the error that stopped it: a failed record is reported
and the campaign goes on). Results carry no timestamps, so they are identical whichever
executor ran them.
"""

from __future__ import annotations

import datetime
import functools
from dataclasses import dataclass

from .._version import __version__
from ..constants import SCHEMA_VERSION
from ..errors import RockassessError
from ..jsondata import plain
from ..model.codec import encode
from ..model.fields import given
from ..model.report import Report
from ..run import interrupts
from ..run.executors import WORKER_TIMEOUT_S, dask_client, local_pool, run_pooled
from .gates import campaign_condition, campaign_decide

EXECUTORS = ("local", "dask")


@dataclass
class TaskResult:
    """One record's task: its typed report, or the error that stopped it (a failed record is
    reported and the campaign goes on), or why it was skipped (it holds only verticals)."""

    record: str
    ok: bool
    error: str | None = None
    report: Report | None = None
    skipped: str | None = None

    def as_dict(self) -> dict:
        """campaign.json's entry of the record (its report as report.json's data)."""
        return {
            "record": self.record,
            "ok": self.ok,
            "error": self.error,
            **({} if self.skipped is None else {"skipped": self.skipped}),
            "report": None if self.report is None else plain(encode(self.report)),
        }


def run_task(path: str, scene_path: str, options: dict) -> TaskResult:
    """One record against the scene (``options``: read, checks and evaluate keywords); never
    raises (errors come back as data)."""
    from ..io.checks import assessable
    from ..io.reading import read_record
    from ..io.records import VerticalOnlyError
    from .pipeline import evaluate
    from .scenes import load_scene

    read, checks, asked = ({**options.get(k, {})} for k in ("read", "checks", "evaluate"))
    try:
        recs = assessable(read_record(path, **read), **checks)
        report = evaluate(recs, scene=load_scene(scene_path), stamp=False, **asked)
        return TaskResult(str(path), True, report=report.report)
    except VerticalOnlyError as exc:  # nothing to rock: skipped with a note, not a failure
        return TaskResult(str(path), False, skipped=exc.problem)
    except RockassessError as exc:
        return TaskResult(str(path), False, error=str(exc))
    except Exception as exc:  # noqa: BLE001 - one bad record must not stop a campaign
        return TaskResult(str(path), False, error=f"{type(exc).__name__}: {exc}")


def _run_local(paths, scene_path, options, workers):
    task = functools.partial(run_task, scene_path=scene_path, options=options)
    yield from run_pooled(local_pool(workers), task, paths)


def _run_dask(paths, scene_path, options, workers, scheduler, timeout_s=WORKER_TIMEOUT_S):
    """Every task on Dask, yielding (index, result) as each finishes; when no live worker gives
    a result for timeout_s (none started, or the last one died), the tasks without a result come
    back as failed, so the campaign writes what it has instead of hanging. A signal closes the
    client and its cluster (``dask_client``) before it propagates."""
    with dask_client(workers, scheduler, timeout_s) as client:  # says which extra is missing
        from dask.distributed import TimeoutError as DaskTimeout
        from dask.distributed import as_completed as dask_completed

        futures = client.map(run_task, paths, scene_path=scene_path, options=options, pure=False)
        index = {f.key: i for i, f in enumerate(futures)}
        left = set(index.values())
        try:
            for future in dask_completed(futures, timeout=timeout_s):
                left.discard(index[future.key])
                yield index[future.key], future.result()
        except (DaskTimeout, TimeoutError):
            pass
        lost = (
            f"no result: no live Dask worker returned one within {timeout_s:g} s (--worker-timeout); "
            "the other records' results are kept"
        )
        for i in sorted(left):
            yield i, TaskResult(paths[i], False, error=lost)


def summary_rows(results: list[TaskResult]) -> list[dict]:
    """One row per record: governing component, blocks overturned, the smallest margin."""
    rows = []
    for res in results:
        row: dict = {"record": res.record, "ok": res.ok, "error": res.error}
        if res.skipped:
            row.update(skipped=res.skipped)
        if res.ok and res.report is not None:
            blocks = [b for c in res.report.components for b in (c.blocks or [])]
            margins = [m for b in blocks if (m := b.margin) is not None and given(m)]
            row.update(
                governing=res.report.governing.component,
                overturned=sorted({b.name for b in blocks if b.overturned}),
                min_margin=min(margins) if margins else None,
            )
        rows.append(row)
    return rows


def run_campaign(
    paths,
    scene_path,
    executor: str = "local",
    scheduler: str | None = None,
    workers: int = 2,
    options: dict | None = None,
    fail_on: str | None = None,
    worker_timeout_s: float = WORKER_TIMEOUT_S,
    progress=None,
) -> dict:
    """Run every record as a task and combine the results (plain data, ready for JSON).
    fail_on: 'overturn' (a scene block overturns under some record), stated in ``fail_on``
    with the blocks that tripped it; worker_timeout_s bounds a Dask run's wait for results;
    progress: optional callable(done, total) called as records finish."""
    if executor not in EXECUTORS:
        raise RockassessError(f"--executor must be one of {', '.join(EXECUTORS)}, got {executor!r}")
    if not paths:
        raise RockassessError("a campaign needs at least one record file")
    if workers < 1:
        raise RockassessError(f"--workers must be at least 1, got {workers}")
    from .scenes import load_scene

    condition = campaign_condition(fail_on)
    if not worker_timeout_s > 0:
        raise RockassessError(f"--worker-timeout must be positive seconds, got {worker_timeout_s!r}")
    load_scene(scene_path)  # a bad scene fails the campaign at once, not once per record
    paths = [str(p) for p in paths]
    options = options or {}
    if executor == "local":
        running = _run_local(paths, str(scene_path), options, workers)
    else:
        running = _run_dask(paths, str(scene_path), options, workers, scheduler, worker_timeout_s)
    finished: dict[int, TaskResult] = {}
    try:
        for i, result in running:
            finished[i] = result
            if progress is not None:
                progress(len(finished), len(paths))
    except (KeyboardInterrupt, interrupts.Terminated) as exc:  # what is finished, marked partial
        interrupts.keep_partial(
            exc, _combine(paths, finished, scene_path, executor, condition, stopped_by=exc)
        )
        raise
    return _combine(paths, finished, scene_path, executor, condition)


def _combine(paths, finished: dict, scene_path, executor, fail_on, stopped_by=None) -> dict:
    """The campaign's data from the finished results (in the records' order); a campaign stopped
    by a signal says so in ``partial`` and lists the records it did not finish."""
    results = [finished[i] for i in sorted(finished)]
    rows = summary_rows(results)
    out = {
        "schema_version": SCHEMA_VERSION,
        "tool": {"name": "rockassess", "version": __version__},
        "created": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        "scene": str(scene_path),
        "executor": executor,
        "records": [r.as_dict() for r in results],
        "summary": rows,
        "failed": [r.record for r in results if not r.ok and not r.skipped],
        "skipped": [r.record for r in results if r.skipped],
    }
    if stopped_by is not None:
        signal = "SIGTERM" if isinstance(stopped_by, interrupts.Terminated) else "SIGINT"
        out.update(
            partial={
                "stopped_by": signal,
                "finished": len(results),
                "of": len(paths),
                "not_finished": [p for i, p in enumerate(paths) if i not in finished],
            }
        )
    if fail_on is not None:
        out.update(fail_on=campaign_decide(rows, fail_on))
    return out


__all__ = ["EXECUTORS", "WORKER_TIMEOUT_S", "TaskResult", "run_campaign", "run_task", "summary_rows"]
