"""The sweep driver: tasks to Ray (a local Ray started on demand, or a cluster at
``address``), results to the store as each task finishes, a progress bar, the summary.

Ray does the scheduling and the retries: each task is a ``ray.remote`` call of
``episodes.run_task`` with ``max_retries`` (a worker process that dies has its task run
again elsewhere); at most ``workers`` tasks are in flight. ``run_serial`` runs the same
tasks in this process, one after another (what a sweep must equal, wall-time aside).
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pyarrow as pa

from se2sim.sweep.episodes import run_task
from se2sim.sweep.spec import SweepSpec
from se2sim.sweep.store import ResultStore, rows_table
from se2sim.sweep.summary import summary_figure
from se2sim.sweep.tasks import Task, tasks

__all__ = ["MAX_RETRIES", "SweepError", "SweepResult", "SweepStopped", "run_serial",
           "run_sweep"]

MAX_RETRIES = 3  # Ray's retries of a task whose worker died


class SweepError(RuntimeError):
    """A sweep that could not finish (a task raised, or its worker died every retry)."""


class SweepStopped(RuntimeError):
    """Raised by ``run_sweep(stop_after=N)`` after N task files (a driver crash, for tests)."""


@dataclass(frozen=True)
class SweepResult:
    """What ``run_sweep`` did: ``table`` (every row, sorted by cell and episode), ``ran``
    (tasks run now), ``skipped`` (tasks already in ``out``), ``summary`` (the PNG),
    ``ray_start_s`` (wall time to start or join Ray [s], 0 if it was running),
    ``run_s`` (from the first task submitted to the last file written [s]) and ``wall_s``
    (the whole call [s], the summary figure included)."""

    table: pa.Table
    ran: int
    skipped: int
    summary: Path
    ray_start_s: float
    run_s: float
    wall_s: float


def run_serial(spec: SweepSpec, only: list[Task] | None = None,
               record_dir: str | Path | None = None) -> pa.Table:
    """Every task of ``spec`` (or ``only`` those) run here, in order: the table, sorted by
    ``(cell, episode)``; each episode recorded under ``record_dir`` too if given."""
    where = None if record_dir is None else str(Path(record_dir).absolute())
    parts = [rows_table(spec, run_task(spec, t, record_dir=where))
             for t in (only or tasks(spec))]
    return pa.concat_tables(parts).sort_by([("cell", "ascending"), ("episode", "ascending")])


def _start_ray(address: str | None, workers: int | None) -> tuple[Any, bool, float]:
    """``(ray, whether this call started or joined it, seconds it took)``."""
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
    try:
        import ray
    except ImportError:
        raise SweepError("ray is not installed: pip install 'se2sim[scale]'") from None
    if ray.is_initialized():
        return ray, False, 0.0
    start = time.perf_counter()
    import logging

    kwargs: dict[str, Any] = {"include_dashboard": False, "log_to_driver": False,
                              "logging_level": logging.WARNING}
    if address is None:
        kwargs["num_cpus"] = workers or os.cpu_count() or 1
    try:
        ray.init(address=address, **kwargs)
    except (ConnectionError, ValueError, RuntimeError) as err:
        raise SweepError(f"cannot start or reach Ray at {address or 'local'}: "
                         f"{str(err).splitlines()[0] if str(err) else type(err).__name__}"
                         ) from None
    return ray, True, time.perf_counter() - start


def run_sweep(spec: SweepSpec, out: str | Path, *, address: str | None = None,
              workers: int | None = None, resume: bool = False, record: bool = False,
              progress: bool = True, max_retries: int = MAX_RETRIES,
              crash_marker: str | None = None, stop_after: int | None = None,
              notice: Callable[[str], None] | None = None) -> SweepResult:
    """Run ``spec``'s tasks on Ray, writing each task's rows to ``out`` as it finishes.

    ``address``: a Ray cluster (default: the running Ray of this process, else a local one
    started here with ``workers`` CPUs and shut down after); ``workers``: the most tasks in
    flight (default: the cluster's CPUs); ``resume``: run only the tasks whose file is not
    in ``out`` yet; ``record``: each episode run now is also recorded, to
    ``out / tasks.recording_name(cell, episode)`` (the workers write them: on a cluster,
    ``out`` must be a folder every node sees). Test hooks: ``crash_marker`` (see
    ``episodes.run_task``) and ``stop_after`` (raise ``SweepStopped`` after writing that
    many task files). ``notice`` is called with one line for each damaged task file that
    ``resume`` moved aside (default: none). ``StoreError`` for an ``out`` that cannot hold
    the sweep; ``SweepError`` if a task fails for good.
    """
    began = time.perf_counter()
    store = ResultStore(out, spec, resume=resume)
    for damaged, aside in store.set_aside:
        if notice is not None:
            notice(f"{damaged} is damaged (not its task's rows): moved to {aside}, its "
                   "task runs again")
    all_tasks = tasks(spec)
    done = store.done()
    todo = [t for t in all_tasks if t.key not in done]
    ray_start = run_s = 0.0
    if todo:
        ray, started, ray_start = _start_ray(address, workers)
        try:
            start = time.perf_counter()
            record_dir = str(store.out.absolute()) if record else None
            _run_on_ray(ray, spec, store, todo, workers, progress, max_retries,
                        crash_marker, stop_after, record_dir)
            run_s = time.perf_counter() - start
        finally:
            if started:
                ray.shutdown()
    table = store.table()
    summary = summary_figure(spec, table, store.out / "summary.png")
    return SweepResult(table, len(todo), len(all_tasks) - len(todo), summary, ray_start,
                       run_s, time.perf_counter() - began)


def _run_on_ray(ray: Any, spec: SweepSpec, store: ResultStore, todo: list[Task],
                workers: int | None, progress: bool, max_retries: int,
                crash_marker: str | None, stop_after: int | None,
                record_dir: str | None) -> None:
    from ray.exceptions import RayError, RayTaskError
    from tqdm import tqdm

    remote = ray.remote(num_cpus=1, max_retries=max_retries)(run_task)
    cap = workers or max(1, int(ray.cluster_resources().get("CPU", 1)))
    spec_ref = ray.put(spec)
    pending = list(reversed(todo))
    in_flight: dict[Any, Task] = {}
    total = spec.episodes * len(spec.cells())
    bar = tqdm(total=total, initial=total - sum(t.count for t in todo), unit="episode",
               disable=not progress, desc="sweep", dynamic_ncols=True)
    written = 0
    try:
        while pending or in_flight:
            while pending and len(in_flight) < cap:
                task = pending.pop()
                in_flight[remote.remote(spec_ref, task, crash_marker, record_dir)] = task
            ready, _ = ray.wait(list(in_flight), num_returns=1)
            for ref in ready:
                task = in_flight.pop(ref)
                try:
                    rows = ray.get(ref)
                except RayTaskError as err:
                    cause = err.cause if err.cause is not None else err
                    raise SweepError(f"cell {task.cell.index} {task.cell.params}: "
                                     f"{type(cause).__name__}: {cause}") from None
                except RayError as err:
                    raise SweepError(f"cell {task.cell.index} chunk {task.chunk} failed "
                                     f"after {max_retries} retries: "
                                     f"{str(err).splitlines()[0]}") from None
                store.write(task, rows)
                written += 1
                bar.update(task.count)
                if stop_after is not None and written >= stop_after:
                    raise SweepStopped(f"stopped after {written} task files (stop_after)")
    finally:
        # the tasks still in flight are not cancelled: a cancel (forced or not) that
        # races the task's completion has Ray complete it twice, a failed RAY_CHECK that
        # ends the driver (exit 1, a C++ stack trace on stderr) instead of the one line
        # for Ctrl-C. A local Ray started here is shut down next (its workers with it); on
        # a cluster or a Ray of the caller's, at most ``cap`` tasks run on to their end and
        # their rows are dropped (a task's file is only written here)
        bar.close()
