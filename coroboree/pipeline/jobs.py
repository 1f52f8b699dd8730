"""Running content-addressed jobs: skip what is done, run the rest, record failures.

A :class:`Job` pairs a :class:`~coroboree.store.store.JobSpec` with a top-level
function ``compute(spec, store) -> {table: pyarrow.Table}``. :func:`run_jobs`
checks every job's status in the store and runs the missing ones — on joblib
workers (each worker writes its own result into the store, so durability
never depends on results streaming back) or, with ``here=True``, one after
the other in this process (evolution jobs, whose evaluations are the parallel
part). Progress goes to an injected :class:`Progress`.

:func:`ordered_runner` is the other half: a ``runner(fn, tasks)`` that maps
task dataclasses over the same workers, in order, for the evaluations inside
one job.
"""

from __future__ import annotations

import traceback
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

import pyarrow as pa

from coroboree.config import RunnerConfig
from coroboree.errors import CoroError
from coroboree.pipeline.backends.dask_client import (
    DASK_BACKENDS,
    DaskMap,
    dask_batch,
    dask_client,
    dask_window,
)
from coroboree.pipeline.backends.numerics import single_threaded_numerics
from coroboree.store.store import JobSpec, Store

Compute = Callable[[JobSpec, Store], dict[str, pa.Table]]


class Progress(Protocol):
    """Where running work reports itself (the CLI draws tqdm bars; the default says nothing)."""

    def begin(self, desc: str, total: int, done: int) -> None:
        """A batch of ``total`` jobs starts, ``done`` of them already done."""

    def advance(self, desc: str, failed: int) -> None:
        """One more job of the batch finished; ``failed`` so far."""

    def end(self, desc: str) -> None:
        """The batch is over."""

    def evaluations(self, label: str, done: int, total: int, best: tuple[float, ...]) -> None:
        """Inside an evolution job: evaluations done of total, best value per objective."""

    def note(self, line: str) -> None:
        """A line about what a stage did."""


class Silent:
    """A :class:`Progress` that reports nothing."""

    def begin(self, desc: str, total: int, done: int) -> None:
        pass

    def advance(self, desc: str, failed: int) -> None:
        pass

    def end(self, desc: str) -> None:
        pass

    def evaluations(self, label: str, done: int, total: int, best: tuple[float, ...]) -> None:
        pass

    def note(self, line: str) -> None:
        pass


SILENT = Silent()


@dataclass(frozen=True)
class Job:
    """One job: what it is (spec), how to compute it (``compute(spec, store)``), what to call it."""

    spec: JobSpec
    compute: Compute
    label: str = ""
    info: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class RunReport:
    """What a run of jobs did."""

    total: int
    already_done: int
    ran: int
    failed: tuple[tuple[str, str, str], ...]  # (label, key, error)
    skipped_failed: tuple[tuple[str, str, str], ...]  # failed before, not retried
    corrupt: tuple[str, ...] = ()  # folders that failed their checks and were redone
    desc: str = ""  # what ran (the stage)

    @property
    def ok(self) -> bool:
        return not self.failed and not self.skipped_failed


def must_succeed(report: RunReport) -> RunReport:
    """``report`` itself when no job failed; else a :class:`CoroError` naming the first failure
    (for jobs run in this process one after the other, where a failure ends the command)."""
    for _label, key, err in report.failed:
        raise CoroError(f"{report.desc} job {key[:12]} failed: {err}")
    return report


def execute(store_root: str, job: Job) -> tuple[str, str, str]:
    """Compute one job and write it into the store (runs on a worker). Returns (key, status, error)."""
    store = Store(store_root)
    try:
        tables = job.compute(job.spec, store)
        store.write_job(job.spec, tables, info={"label": job.label, **job.info})
        store.clear_checkpoints(job.spec.kind, job.spec.key)
        return job.spec.key, "done", ""
    except Exception as exc:  # a failing job must not stop the others
        message = f"{type(exc).__name__}: {exc}"
        store.record_failure(job.spec, message + "\n" + traceback.format_exc(limit=8))
        return job.spec.key, "failed", message


@contextmanager
def parallel(runner: RunnerConfig, n_tasks: int) -> Iterator[Any]:
    """A joblib.Parallel for ``runner``, as a context (a Dask client lives as long as it).

    loky/threading: local worker processes/threads; dask: the scheduler at
    ``runner.scheduler``, or a LocalCluster on loopback when none is given; slurm: Dask
    workers in Slurm jobs (:mod:`coroboree.pipeline.backends.slurm`); ray: ray's joblib backend.
    Sequential when there is one task or worker. On Dask the calls go to the client itself
    (:class:`~coroboree.pipeline.backends.dask_client.DaskMap`), not through joblib's Dask backend.
    """
    import joblib

    workers = max(1, min(runner.workers, n_tasks))
    if runner.backend == "sequential" or (workers == 1 and runner.backend in ("loky", "threading")):
        yield joblib.Parallel(n_jobs=1, backend="sequential", return_as="generator_unordered")
        return
    if runner.backend in DASK_BACKENDS:
        with dask_client(runner, workers) as client:
            yield DaskMap(client, dask_window(runner, workers))
        return
    if runner.backend == "ray":  # ray's joblib backend returns lists only: progress at the end
        _register_ray()
        yield joblib.Parallel(n_jobs=workers, backend="ray", return_as="list", batch_size=1)
        return
    yield joblib.Parallel(
        n_jobs=workers, backend=runner.backend, return_as="generator_unordered", batch_size=1
    )


def _register_ray() -> None:
    try:
        from ray.util.joblib import register_ray
    except ImportError:
        raise CoroError("the ray backend needs ray (pip install 'ray')") from None
    register_ray()


def run_jobs(
    store: Store,
    jobs: Sequence[Job],
    runner: RunnerConfig,
    desc: str,
    retry_failed: bool = True,
    progress: Progress = SILENT,
    here: bool = False,
) -> RunReport:
    """Run every job of ``jobs`` that is not done; see the module docstring.

    here: run the jobs one by one in this process instead of on workers.
    """
    unique: dict[str, Job] = {}
    for job in jobs:
        unique.setdefault(job.spec.key, job)
    todo: list[Job] = []
    skipped: list[tuple[str, str, str]] = []
    corrupt: list[str] = []
    redo: set[str] = set()  # keys of the corrupt jobs
    done = 0
    statuses = store.statuses(job.spec for job in unique.values())
    for job, status in zip(unique.values(), statuses, strict=True):
        if status == "done":
            done += 1
        elif status == "corrupt":
            corrupt.append(str(store.job_dir(job.spec.kind, job.spec.key)))
            redo.add(job.spec.key)
            todo.append(job)
        elif status == "failed" and not retry_failed:
            skipped.append((job.label, job.spec.key, store.failure_message(job.spec)))
        else:
            todo.append(job)
    failed: list[tuple[str, str, str]] = []
    labels = {job.spec.key: job.label for job in todo}
    progress.begin(desc, len(unique), done)
    try:
        if todo:
            root = str(Path(store.root).resolve())
            store.root.mkdir(parents=True, exist_ok=True)
            if here:
                results: Any = (execute(root, job) for job in todo)
                for key, status, err in results:
                    if status == "failed":
                        failed.append((labels[key], key, err))
                    progress.advance(desc, len(failed))
            else:
                try:
                    with single_threaded_numerics(), parallel(runner, len(todo)) as par:
                        for key, status, err in _results(par, root, todo, runner, redo):
                            if status == "failed":
                                failed.append((labels[key], key, err))
                            progress.advance(desc, len(failed))
                except Exception as exc:
                    if not worker_lost(exc):
                        raise
                    kept = sum(store.status(job.spec) == "done" for job in todo)
                    raise CoroError(
                        f"{desc}: a {runner.backend} worker was lost ({type(exc).__name__}); "
                        f"the {kept} of {len(todo)} jobs it finished are kept: run the command "
                        "again with --resume"
                    ) from None
    finally:
        progress.end(desc)
    return RunReport(
        len(unique), done, len(todo), tuple(failed), tuple(skipped), tuple(corrupt), desc
    )


#: Exceptions by which joblib, Dask and Ray say a worker process died under a task.
WORKER_LOST = (
    "TerminatedWorkerError",
    "KilledWorker",
    "ActorDiedError",
    "RayActorError",
    "WorkerCrashedError",
    "ActorUnavailableError",
    "NodeDiedError",
)


def worker_lost(exc: BaseException) -> bool:
    """Whether ``exc`` (or what it wraps) says a worker died, not that a job failed."""
    seen: set[int] = set()
    while exc is not None and id(exc) not in seen:
        if any(cls.__name__ in WORKER_LOST for cls in type(exc).__mro__):
            return True
        seen.add(id(exc))
        exc = exc.__cause__ or exc.__context__
    return False


def _delayed(root: str, job: Job):
    import joblib

    return joblib.delayed(execute)(root, job)


def _results(
    par: Any, root: str, todo: list[Job], runner: RunnerConfig, redo: set[str]
) -> Iterator[tuple[str, str, str]]:
    """(key, status, error) of each job of ``todo`` as it finishes on ``par``'s workers; on
    Dask, ``dask_batch`` jobs per task."""
    size = dask_batch(len(todo), runner) if runner.backend in DASK_BACKENDS else 1
    if size == 1:
        yield from par(_delayed(root, job) for job in todo)
        return
    import joblib

    batches = (todo[i : i + size] for i in range(0, len(todo), size))
    calls = (
        joblib.delayed(execute_batch)(root, b, {j.spec.key for j in b} & redo) for b in batches
    )
    for results in par(calls):
        yield from results


def execute_batch(
    store_root: str, jobs: Sequence[Job], redo: set[str]
) -> list[tuple[str, str, str]]:
    """:func:`execute` of each job in turn (runs on a worker). When Dask runs a batch again
    because its worker was lost, the jobs it had already written are not computed again: a job
    whose done.json exists is taken as done unless its key is in ``redo`` (it was corrupt when
    the run was planned); the store's write keeps whichever copy arrived first in any case."""
    out = []
    store = Store(store_root)
    for job in jobs:
        folder = store.job_dir(job.spec.kind, job.spec.key)
        if job.spec.key not in redo and (folder / "done.json").exists():
            out.append((job.spec.key, "done", ""))
        else:
            out.append(execute(store_root, job))
    return out


@contextmanager
def ordered_runner(
    runner: RunnerConfig,
) -> Iterator[Callable[[Callable[[Any], Any], Sequence[Any]], list[Any]]]:
    """A ``runner(fn, tasks) -> [fn(task) ...]`` in order, for the evaluations inside one job.

    loky keeps its worker processes (and their compiled models) alive between
    calls; with the dask and slurm backends one client (and its workers) serves every call.
    """
    import joblib

    if runner.backend == "sequential" or (
        runner.workers == 1 and runner.backend in ("loky", "threading")
    ):
        yield lambda fn, tasks: [fn(t) for t in tasks]
        return
    if runner.backend in DASK_BACKENDS:
        with dask_client(runner, runner.workers) as client:
            yield lambda fn, tasks: client.gather(client.map(fn, list(tasks), pure=False))
        return
    if runner.backend == "ray":
        _register_ray()
    par = joblib.Parallel(n_jobs=runner.workers, backend=runner.backend, return_as="list")
    with single_threaded_numerics():
        yield lambda fn, tasks: list(par(joblib.delayed(fn)(t) for t in tasks))
