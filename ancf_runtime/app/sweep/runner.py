"""Parameter sweeps: one base scene, many cases, in a local process pool or on a Dask cluster.

    ancf sweep scenes/sweeps/paper_pendulum_E.toml --out out/sweep_E
    ancf sweep study.toml --out DIR --scheduler tcp://scheduler:8786

A sweep file (docs/sweep-format.md) names a base scene, the parameters to vary (grids, zipped
lists, seeded random samples) and the scalars to collect. Every case is the base scene with
`--set` overrides (scene.apply_override), keyed by the sha256 of its scene after the overrides.
A finished case writes DIR/records/<hash>.json atomically (after its result folder
DIR/cases/<hash>/), so an interrupted sweep loses no finished case and a rerun skips them;
DIR/sweep.csv (and sweep.parquet with pyarrow) is assembled from the records.
"""

from __future__ import annotations

import copy
import os
import sys
import time
from collections.abc import Callable, Iterator
from concurrent.futures import Future, ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from multiprocessing import get_context
from pathlib import Path
from typing import Any, TextIO

from ..pipeline import announce_compiles
from ..progress import SweepProgress
from ..scene import Scene, scene_from_data
from .cases import CaseOutcome, CaseTask, init_local_worker, run_case, warm_key, warm_up_here
from .records import claim_folder, done_record, save_case, table_rows, write_table
from .spec import Case, SweepSpec, expand, load_sweep
from .values import SweepError


# ---------------------------------------------------------------------------- running the cases
def _local_workers(requested: int | None, tasks: int) -> int:
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    return max(1, min(requested or cores or 1, tasks))


class _LocalPool:
    """The cases in a spawn-safe process pool sized to the cores.

    A worker that dies (a crash, the out-of-memory killer) breaks the whole pool and every
    unfinished future with it, although only one case killed it. The unfinished cases are then
    run again one by one, each in a fresh single-worker pool: a case that kills its worker again
    is failed with that message, the others complete.
    """

    def __init__(self, tasks: list[CaseTask], workers: int | None) -> None:
        count = _local_workers(workers, len(tasks))
        self.where = f"{count} local process{'es' * (count != 1)}"
        self.pool = _pool(count)
        self.futures = {self.pool.submit(run_case, task): task for task in tasks}

    def finished(self) -> Iterator[tuple[CaseTask, Future]]:
        done: set[str] = set()
        try:
            for future in as_completed(self.futures):
                if isinstance(future.exception(), BrokenProcessPool):
                    break
                done.add(self.futures[future].digest)
                yield self.futures[future], future
            else:
                return
        except BrokenProcessPool:
            pass
        self.pool.shutdown(wait=True, cancel_futures=True)
        for task in (t for t in self.futures.values() if t.digest not in done):
            yield task, _alone(task)

    def close(self) -> None:
        """Cancel what has not started; wait for running cases (Ctrl-C stops them too)."""
        self.pool.shutdown(wait=True, cancel_futures=True)


def _pool(count: int) -> ProcessPoolExecutor:
    return ProcessPoolExecutor(
        count, mp_context=get_context("spawn"), initializer=init_local_worker
    )


def _alone(task: CaseTask, function: Callable[[CaseTask], CaseOutcome] = run_case) -> Future:
    """Run one case in a pool of its own; a worker death becomes the case's failed outcome."""
    pool = _pool(1)
    try:
        future = pool.submit(function, task)
        future.exception()  # wait
        if not isinstance(future.exception(), BrokenProcessPool):
            return future
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
    died: Future = Future()
    died.set_result(
        CaseOutcome(
            {
                "status": "failed",
                "message": "the worker process died while running this case (a crash, or the "
                "out-of-memory killer); its results are lost",
                "wall_time": None,
                "has_results": False,
            }
        )
    )
    return died


def _keep(out: Path, case: Case, outcome: CaseOutcome) -> dict[str, Any]:
    """Save a finished case. If its result folder cannot be written (a full disk, a name too
    long), a failed record says so, so that a rerun does not retry it forever; if not even the
    record can be written, the case stays pending."""
    try:
        return save_case(out, case, outcome)
    except OSError as error:
        failed = CaseOutcome(
            {
                "status": "failed",
                "message": f"writing the case's results failed: {error.strerror or error}",
                "wall_time": outcome.record.get("wall_time"),
                "has_results": False,
            }
        )
        try:
            return save_case(out, case, failed)
        except OSError:
            return {"status": "pending", "message": f"cannot write its record: {error}"}


def _distributed(file: Path) -> Any:
    """dask.distributed, imported lazily (the dask extra); SweepError if it is missing."""
    try:
        import distributed
    except ImportError:
        raise SweepError(
            file,
            "--scheduler",
            "needs dask.distributed, which is not installed: pip install 'ancf[dask]'",
        ) from None
    return distributed


class _DaskCluster:
    """The cases as tasks on a Dask distributed cluster."""

    def __init__(self, tasks: list[CaseTask], address: str, file: Path) -> None:
        distributed = _distributed(file)
        try:
            self.client = distributed.Client(address)
        except (OSError, TimeoutError, ValueError) as error:
            raise SweepError(
                file, "--scheduler", f"cannot connect to the Dask scheduler at {address}: {error}"
            ) from None
        self.as_completed = distributed.as_completed
        self.where = f"the Dask cluster at {address}"
        self.futures = {
            self.client.submit(run_case, t, key=f"ancf-case-{t.digest[:16]}", pure=False): t
            for t in tasks
        }

    def finished(self) -> Iterator[tuple[CaseTask, Any]]:
        for future in self.as_completed(self.futures):
            yield self.futures[future], future

    def close(self) -> None:
        self.client.cancel(list(self.futures))
        self.client.close()


@dataclass(frozen=True)
class SweepReport:
    """What a sweep did."""

    cases: int
    ok: int
    failed: int
    pending: int
    skipped: int
    seconds: float
    where: str
    tables: tuple[Path, ...]
    failures: tuple[tuple[int, str], ...]  # (case, message) of the failed rows
    interrupted: bool = False


def _known_records(
    out: Path, spec: SweepSpec, unique: dict[str, Case], summary_only: bool
) -> tuple[dict[str, dict[str, Any]], int]:
    """The records of cases an earlier run finished (and how many), plus refused values."""
    records = {}
    for digest, case in unique.items():
        record = done_record(out, case, spec.collectors, summary_only)
        if record is not None:
            records[digest] = record
    skipped = len(records)
    for digest, case in unique.items():  # a value the scene refuses: failed without a worker
        if case.error and digest not in records:
            refused = {"status": "failed", "message": case.error, "wall_time": None}
            records[digest] = save_case(out, case, CaseOutcome({**refused, "has_results": False}))
    return records, skipped


def run_sweep(
    path: str | Path,
    out: str | Path,
    *,
    scheduler: str | None = None,
    workers: int | None = None,
    summary_only: bool = False,
    progress: bool = True,
    stream: TextIO = sys.stderr,
    progress_mode: str = "auto",
) -> SweepReport:
    """Run a sweep into `out`, skipping the cases an earlier run finished; returns a report.

    progress_mode: "auto", "bar", "log" or "none" (app.progress); progress=False is "none"."""
    started = time.perf_counter()
    spec = load_sweep(path)
    if scheduler is not None:
        _distributed(spec.path)
    out = Path(out)
    cases = expand(spec)
    claim_folder(out, spec.path)
    unique = {}  # scene hash -> its first case: equal scenes run once
    for case in cases:
        unique.setdefault(case.digest, case)
    records, skipped = _known_records(out, spec, unique, summary_only)
    tasks = [
        CaseTask(
            digest, case.data, str(spec.base), case.overrides, spec.collectors, not summary_only
        )
        for digest, case in unique.items()
        if digest not in records
    ]
    bar = SweepProgress(stream, len(unique), enabled=progress, mode=progress_mode)

    def update() -> None:
        bar.update(len(records), sum(r["status"] == "failed" for r in records.values()))

    update()
    where, interrupted = "", False
    runner: _LocalPool | _DaskCluster | None = None
    try:
        if tasks and scheduler is None:
            # compile into the cache once, here, before the workers load from it
            with announce_compiles(bar.note):
                warm_up_here({warm_key(s): s for s in map(_scene_of, tasks)}.values())
            runner = _LocalPool(tasks, workers)
        elif tasks:
            runner = _DaskCluster(tasks, scheduler, spec.path)
        for task, future in runner.finished() if runner else ():
            case = unique[task.digest]
            try:
                outcome = future.result()
            except Exception:  # a lost Dask worker: the case stays pending, a rerun runs it
                continue
            if outcome.interrupted:  # a worker saw Ctrl-C (this process may not: SIG_IGN)
                interrupted = True
            else:
                records[case.digest] = _keep(out, case, outcome)
            update()
    except KeyboardInterrupt:
        interrupted = True
    finally:
        if runner is not None:
            where = runner.where
            runner.close()
        bar.close()
        columns, rows = table_rows(spec, cases, records)
        tables = write_table(out, columns, rows)
    status, message = columns.index("status"), columns.index("message")
    statuses = [row[status] for row in rows]
    return SweepReport(
        cases=len(cases),
        ok=statuses.count("ok"),
        failed=statuses.count("failed"),
        pending=statuses.count("pending"),
        skipped=skipped,
        seconds=time.perf_counter() - started,
        where=where,
        tables=tuple(tables),
        failures=tuple((row[0], row[message]) for row in rows if row[status] == "failed"),
        interrupted=interrupted,
    )


def _scene_of(task: CaseTask) -> Scene:
    return scene_from_data(copy.deepcopy(task.data), task.file)
