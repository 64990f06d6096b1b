"""Campaigns: many records against one scene, one task per record, local processes or Dask.

Each task reads one record file, evaluates every block of the scene on each horizontal
component, and returns plain data (or the error that stopped it: a failed record is reported
and the campaign goes on). Results carry no timestamps, so they are identical whichever
executor ran them.
"""

from __future__ import annotations

import contextlib
import datetime
import multiprocessing
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from ._version import __version__
from .errors import RockassessError

EXECUTORS = ("local", "dask")


def run_task(path: str, scene_path: str, options: dict) -> dict:
    """One record against the scene; never raises (errors come back as data)."""
    from .assess import evaluate
    from .records import read_record
    from .reports import report_json
    from .scenes import load_scene

    try:
        recs = read_record(path, **options.get("read", {}))
        report = evaluate(recs, load_scene(scene_path), stamp=False, **options.get("evaluate", {}))
        return {"record": str(path), "ok": True, "error": None, "report": report_json(report)}
    except RockassessError as exc:
        return {"record": str(path), "ok": False, "error": str(exc), "report": None}
    except Exception as exc:  # noqa: BLE001 - one bad record must not stop a campaign
        return {"record": str(path), "ok": False, "error": f"{type(exc).__name__}: {exc}", "report": None}


def _run_local(paths, scene_path, options, workers):
    # spawn, not fork: numba's thread pool in the parent does not survive a fork
    with ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn")) as pool:
        return list(pool.map(run_task, paths, [scene_path] * len(paths), [options] * len(paths)))


@contextlib.contextmanager
def dask_client(workers: int, scheduler: str | None = None):
    """A Dask client on the given scheduler, else on a LocalCluster of ``workers`` processes
    (closed on exit)."""
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError:
        raise RockassessError("--executor dask needs dask: pip install 'rockassess[dask]'") from None
    if scheduler:
        client, cluster = Client(scheduler), None
    else:
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        client = Client(cluster)
    try:
        yield client
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def _run_dask(paths, scene_path, options, workers, scheduler):
    with dask_client(workers, scheduler) as client:
        futures = client.map(run_task, paths, scene_path=scene_path, options=options, pure=False)
        return client.gather(futures)


def summary_rows(results: list[dict]) -> list[dict]:
    """One row per record: governing component, blocks overturned, the smallest margin."""
    rows = []
    for res in results:
        row = {"record": res["record"], "ok": res["ok"], "error": res["error"]}
        if res["ok"]:
            rep = res["report"]
            blocks = [b for c in rep["components"] for b in (c["blocks"] or [])]
            margins = [b["margin"] for b in blocks if b.get("margin") is not None]
            row.update(governing=rep["governing"]["component"],
                       overturned=sorted({b["name"] for b in blocks if b.get("overturned")}),
                       min_margin=min(margins) if margins else None)
        rows.append(row)
    return rows


def run_campaign(paths, scene_path, executor: str = "local", scheduler: str | None = None,
                 workers: int = 2, options: dict | None = None) -> dict:
    """Run every record as a task and combine the results (plain data, ready for JSON)."""
    if executor not in EXECUTORS:
        raise RockassessError(f"--executor must be one of {', '.join(EXECUTORS)}, got {executor!r}")
    if not paths:
        raise RockassessError("a campaign needs at least one record file")
    if workers < 1:
        raise RockassessError(f"--workers must be at least 1, got {workers}")
    from .scenes import load_scene

    load_scene(scene_path)  # a bad scene fails the campaign at once, not once per record
    paths = [str(p) for p in paths]
    options = options or {}
    if executor == "local":
        results = _run_local(paths, str(scene_path), options, workers)
    else:
        results = _run_dask(paths, str(scene_path), options, workers, scheduler)
    return {"schema_version": 1, "tool": {"name": "rockassess", "version": __version__},
            "created": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
            "scene": str(scene_path), "executor": executor, "records": results,
            "summary": summary_rows(results),
            "failed": [r["record"] for r in results if not r["ok"]]}


def markdown(campaign: dict) -> str:
    """campaign.md: one row per record."""
    lines = ["# rockassess campaign", "", f"Scene: `{campaign['scene']}`; executor: {campaign['executor']}; "
             f"{len(campaign['records'])} record(s), {len(campaign['failed'])} failed.", "",
             "| record | governing | overturned blocks | smallest margin | error |", "|---|---|---|---|---|"]
    for row in campaign["summary"]:
        margin = "-" if row.get("min_margin") is None else f"{row['min_margin']:.3g}"
        lines.append(f"| {Path(row['record']).name} | {row.get('governing', '-')} | "
                     f"{', '.join(row.get('overturned', [])) or '-'} | {margin} | {row['error'] or ''} |")
    return "\n".join(lines) + "\n"


def write(campaign: dict, out_dir) -> list[Path]:
    """campaign.json and campaign.md in out_dir, each written through a temporary name."""
    from .cache import write_atomically
    from .reports import dumps, plain

    out = Path(out_dir)
    return [write_atomically(out / "campaign.json", dumps(plain(campaign), indent=1) + "\n"),
            write_atomically(out / "campaign.md", markdown(campaign))]


__all__ = ["EXECUTORS", "markdown", "run_campaign", "run_task", "summary_rows", "write"]
