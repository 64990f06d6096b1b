"""Campaigns: many records against one scene, one task per record, local processes or Dask.

Each task reads one record file, evaluates every block of the scene on each horizontal
component, and returns plain data (or the error that stopped it: a failed record is reported
and the campaign goes on). Results carry no timestamps, so they are identical whichever
executor ran them.
"""

from __future__ import annotations

import datetime
import functools
from pathlib import Path

from .._version import __version__
from ..assess.gates import campaign_condition, campaign_decide
from ..constants import SCHEMA_VERSION
from ..errors import RockassessError
from ..report.fields import given
from ..report.fragility_model import Campaign
from ..report.terminal import md
from ..run import interrupts
from ..run.executors import WORKER_TIMEOUT_S, dask_client, local_pool, run_pooled

EXECUTORS = ("local", "dask")


def run_task(path: str, scene_path: str, options: dict) -> dict:
    """One record against the scene; never raises (errors come back as data)."""
    from ..assess.pipeline import evaluate
    from ..assess.scenes import load_scene
    from ..io.checks import assessable
    from ..io.reading import read_record
    from ..io.records import VerticalOnlyError
    from ..report.writers import report_json

    try:
        recs = assessable(read_record(path, **options.get("read", {})), **options.get("checks", {}))
        report = evaluate(recs, load_scene(scene_path), stamp=False, **options.get("evaluate", {}))
        return {"record": str(path), "ok": True, "error": None, "report": report_json(report)}
    except VerticalOnlyError as exc:  # nothing to rock: skipped with a note, not a failure
        return {"record": str(path), "ok": False, "error": None, "skipped": exc.problem, "report": None}
    except RockassessError as exc:
        return {"record": str(path), "ok": False, "error": str(exc), "report": None}
    except Exception as exc:  # noqa: BLE001 - one bad record must not stop a campaign
        return {"record": str(path), "ok": False, "error": f"{type(exc).__name__}: {exc}", "report": None}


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
            yield i, {"record": paths[i], "ok": False, "error": lost, "report": None}


def summary_rows(results: list[dict]) -> list[dict]:
    """One row per record: governing component, blocks overturned, the smallest margin."""
    rows = []
    for res in results:
        row = {"record": res["record"], "ok": res["ok"], "error": res["error"]}
        if res.get("skipped"):
            row["skipped"] = res["skipped"]
        if res["ok"]:
            rep = res["report"]
            blocks = [b for c in rep["components"] for b in (c["blocks"] or [])]
            margins = [b["margin"] for b in blocks if b.get("margin") is not None]
            row.update(
                governing=rep["governing"]["component"],
                overturned=sorted({b["name"] for b in blocks if b.get("overturned")}),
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
    from ..assess.scenes import load_scene

    fail_on = campaign_condition(fail_on)
    if not worker_timeout_s > 0:
        raise RockassessError(f"--worker-timeout must be positive seconds, got {worker_timeout_s!r}")
    load_scene(scene_path)  # a bad scene fails the campaign at once, not once per record
    paths = [str(p) for p in paths]
    options = options or {}
    if executor == "local":
        running = _run_local(paths, str(scene_path), options, workers)
    else:
        running = _run_dask(paths, str(scene_path), options, workers, scheduler, worker_timeout_s)
    finished: dict[int, dict] = {}
    try:
        for i, result in running:
            finished[i] = result
            if progress is not None:
                progress(len(finished), len(paths))
    except (KeyboardInterrupt, interrupts.Terminated) as exc:  # what is finished, marked partial
        exc.partial = _combine(paths, finished, scene_path, executor, fail_on, stopped_by=exc)
        raise
    return _combine(paths, finished, scene_path, executor, fail_on)


def _combine(paths, finished: dict, scene_path, executor, fail_on, stopped_by=None) -> dict:
    """The campaign's data from the finished results (in the records' order); a campaign stopped
    by a signal says so in ``partial`` and lists the records it did not finish."""
    results = [finished[i] for i in sorted(finished)]
    out = {
        "schema_version": SCHEMA_VERSION,
        "tool": {"name": "rockassess", "version": __version__},
        "created": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        "scene": str(scene_path),
        "executor": executor,
        "records": results,
        "summary": summary_rows(results),
        "failed": [r["record"] for r in results if not r["ok"] and not r.get("skipped")],
        "skipped": [r["record"] for r in results if r.get("skipped")],
    }
    if stopped_by is not None:
        signal = "SIGTERM" if isinstance(stopped_by, interrupts.Terminated) else "SIGINT"
        out["partial"] = {
            "stopped_by": signal,
            "finished": len(results),
            "of": len(paths),
            "not_finished": [p for i, p in enumerate(paths) if i not in finished],
        }
    if fail_on is not None:
        out["fail_on"] = campaign_decide(out["summary"], fail_on)
    return out


def junit(campaign: Campaign) -> str:
    """junit.xml of a campaign: a test case per record and scene block (each component); a
    case fails exactly when it trips --fail-on (none fail without it), and a record that could
    not be assessed is an error case (one that holds only vertical components: a skipped one)."""
    from ..report.writers import junit_document, xml_attr

    gate = bool(campaign.fail_on and campaign.fail_on.met)
    cases, failures, errors = [], 0, 0
    for res in campaign.records:
        rec = Path(res.record).name
        if res.skipped:
            cases.append(
                f'  <testcase classname="rockassess.campaign" name={xml_attr(rec)}>'
                f"<skipped message={xml_attr(res.skipped)}/></testcase>"
            )
            continue
        if not res.ok or res.report is None:
            errors += 1
            cases.append(
                f'  <testcase classname="rockassess.campaign" name={xml_attr(rec)}>'
                f"<error message={xml_attr(res.error or 'failed')}/></testcase>"
            )
            continue
        for c in res.report.components:
            for b in c.blocks or []:
                name = xml_attr(f"{rec} {c.name}: {b.name}")
                cls = xml_attr(f"rockassess.campaign.{c.name}")
                if gate and b.overturned:
                    failures += 1
                    cases.append(
                        f"  <testcase classname={cls} name={name}><failure message="
                        f"{xml_attr('overturns (mode ' + str(b.mode) + ')')}/></testcase>"
                    )
                else:
                    cases.append(f"  <testcase classname={cls} name={name}/>")
    return junit_document("rockassess campaign", cases, failures, errors)


#: The columns of the campaign's summary (campaign.md and the terminal).
SUMMARY_COLUMNS = ("record", "governing", "overturned blocks", "smallest margin", "error")


def summary_table(campaign: Campaign) -> list[tuple[str, ...]]:
    """The campaign's summary as text, a row per record (SUMMARY_COLUMNS): its file name (a long
    path would be cut), the governing component, the blocks that overturn, the least margin."""
    return [
        (
            Path(row.record).name,
            row.governing or "-",
            ", ".join(row.overturned) or "-",
            f"{row.min_margin:.3g}" if given(row.min_margin) else "-",
            row.error or (f"skipped: {row.skipped}" if row.skipped else ""),
        )
        for row in campaign.summary
    ]


def typed(campaign: dict) -> Campaign:
    """The typed campaign (``report.fragility_model.Campaign``) of run_campaign's data."""
    from ..report.codec import decode
    from ..report.writers import plain

    return decode(Campaign, plain(campaign))


def markdown(campaign: Campaign) -> str:
    """campaign.md: one row per record."""
    skipped = len(campaign.skipped)
    lines = [
        "# rockassess campaign",
        "",
        f"Scene: {md(campaign.scene)}; executor: {campaign.executor}; "
        f"{len(campaign.records)} record(s), {len(campaign.failed)} failed"
        f"{f', {skipped} skipped (vertical components only)' if skipped else ''}.",
        "",
        "| " + " | ".join(SUMMARY_COLUMNS) + " |",
        "|---|---|---|---|---|",
    ]
    gate = campaign.fail_on
    if gate:
        verdict = "met by " + ", ".join(gate.tripped_by) if gate.met else "not met"
        lines[4:4] = [f"--fail-on {gate.condition}: {verdict}.", ""]
    lines += ["| " + " | ".join(md(cell) for cell in row) + " |" for row in summary_table(campaign)]
    return "\n".join(lines) + "\n"


def write(campaign: dict, out_dir, parquet: bool = False) -> list[Path]:
    """campaign.json, campaign.md, campaign.csv (one row per record, component and scene block;
    also Parquet with ``parquet``) and junit.xml in out_dir, updated in place together
    (``folders.write_folder``: a kill leaves the old set or the new one)."""
    from ..report import tables
    from ..report.codec import decode, encode
    from ..report.folders import write_folder
    from ..report.writers import dumps, plain

    data = plain(campaign)
    model = decode(Campaign, data)  # the writers below read the typed model (as ``typed``)

    def fill(tmp: Path) -> None:
        (tmp / "campaign.json").write_text(dumps(encode(model), indent=1) + "\n")
        tables.write(tmp, "campaign", tables.campaign_rows(model), tables.CAMPAIGN_COLUMNS, parquet)
        (tmp / "campaign.md").write_text(markdown(model))
        (tmp / "junit.xml").write_text(junit(model))

    return write_folder(out_dir, fill)


__all__ = [
    "EXECUTORS",
    "SUMMARY_COLUMNS",
    "WORKER_TIMEOUT_S",
    "junit",
    "markdown",
    "run_campaign",
    "run_task",
    "summary_rows",
    "summary_table",
    "typed",
    "write",
]
