"""The engine: a config's plan run as a graph, every job as soon as its inputs are done.

``coro run`` (and ``coro evolve``, ``select``, ``filter-evolve``) hand the engine the stages of
:func:`coroboree.pipeline.stages.config_stages` — the same graph ``coro status`` and ``coro dag``
print. The engine keeps one :class:`~coroboree.pipeline.backends.pool.Pool` for the whole run and a
small loop in this process:

1. plan: the stages the store lets be known, each job's status read once;
2. submit every job that is not done and whose inputs are: worker jobs (free runs, pairs,
   traces, …) to the pool, at most its window in flight; evolution jobs (evolve, reevaluate,
   select, filter-evolve) each in a thread of this process, whose generations' evaluations go
   to the same pool — so the runs of a config proceed side by side, each its own generation
   loop, and one run's slow evaluation holds up only that run;
3. wait for a job to end; a job that no known job reads (a select, a free run, a sweep) may
   make later stages known, so the plan is read again; when nothing is in flight and a fresh
   plan has nothing ready, the run is over.

Why a loop of our own rather than a workflow engine or Dask's graph: the graph is not known in
advance (the selected robots decide the filter jobs, the free runs decide the pairs), the
backends are four (loky, Dask, Ray, Slurm) and every job already makes its own result durable
in the store, so the loop only has to decide what is ready; the store, not the engine, is the
state, which keeps ``--resume`` and kill -9 as they were. Threads for the evolution jobs
because their work is the pool's: a thread waits on its generation and costs nothing.

A job that fails is recorded and its dependents are left; the others go on. Pair jobs that
failed before are retried only with ``resume``, every other kind always (as ``coro pairs`` and
``coro evolve`` did).
"""

from __future__ import annotations

import queue
import threading
from collections.abc import Callable, Sequence
from contextlib import nullcontext
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from coroboree.config import ExperimentConfig
from coroboree.errors import CoroError, Interrupted
from coroboree.pipeline.backends.pool import Pool, open_pool
from coroboree.pipeline.job_kinds import (
    HERE_KINDS,
    RETRY_ON_RESUME,
    Context,
    LockedProgress,
    Stopped,
    job_for,
)
from coroboree.pipeline.jobs import (
    SILENT,
    Job,
    Progress,
    RunReport,
    execute,
    execute_batch,
    worker_lost,
)
from coroboree.pipeline.plan import Stage
from coroboree.store.store import JobSpec, Store

__all__ = ["Context", "GraphRun", "Stopped", "job_for", "run_graph"]

Planner = Callable[[ExperimentConfig, Store], list[Stage]]
JobFactory = Callable[[JobSpec, Context], Job]


# --- the run ----------------------------------------------------------------------------------


@dataclass(frozen=True)
class GraphRun:
    """What the engine did: per stage of the last plan (in its order) a report, and the keys
    of the jobs it ran to done."""

    stages: tuple[RunReport, ...]
    ran: frozenset[str]
    keys: dict[str, tuple[str, ...]] = field(default_factory=dict)  # per stage, its jobs' keys

    @property
    def ok(self) -> bool:
        return all(r.ok for r in self.stages)

    def report(self, name: str) -> RunReport | None:
        return next((r for r in self.stages if r.desc == name), None)

    def done_key(self, name: str) -> str | None:
        """The key of the one job of stage ``name`` when it is done (a sweep), else None."""
        rep, keys = self.report(name), self.keys.get(name, ())
        whole = rep is not None and rep.ok and rep.total == rep.ran + rep.already_done
        return keys[0] if whole and len(keys) == 1 and not rep.failed else None


class _Run:
    """The loop's bookkeeping: what the plan knows and the state of each job. Per stage a count
    of the jobs still to end, per waiting job the input it last waited for, so that a loop's
    turn costs the waiting jobs, not the whole plan."""

    def __init__(
        self,
        ctx: Context,
        planner: Planner,
        only: Callable[[Stage], bool],
        jobs: JobFactory,
        here: Callable[[JobSpec], bool],
    ) -> None:
        self.ctx, self.planner, self.only, self.jobs, self.here = ctx, planner, only, jobs, here
        self.root = str(Path(ctx.store.root).resolve())
        self.stages: list[Stage] = []
        self.first: dict[str, str] = {}  # status when first planned
        self.stage_of: dict[str, str] = {}
        self.specs: dict[str, JobSpec] = {}
        self.read: set[str] = set()  # keys some known job takes as input
        self.settled: dict[str, tuple[str, str]] = {}  # key → (status, error) in this run
        self.flying: set[str] = set()
        self.in_pool = 0  # calls on the pool in flight
        self.waiting: dict[str, JobSpec] = {}  # to run, not started, in the plan's order
        self.blocked: dict[str, str] = {}  # waiting key → the input it waits for
        self.redo: set[str] = set()  # corrupt when planned
        self.left: dict[str, int] = {}  # per stage: jobs to run or running
        self.failed: dict[str, int] = {}
        self.results: queue.Queue = queue.Queue()

    # the plan

    def plan(self) -> None:
        stages = [s for s in self.planner(self.ctx.cfg, self.ctx.store) if self.only(s)]
        new = [s for st in stages for s in st.specs if s.key not in self.first]
        for spec, status in zip(new, self.ctx.store.statuses(new), strict=True):
            self.first[spec.key] = status
            if status == "corrupt":
                self.redo.add(spec.key)
        self.waiting = {}
        for st in stages:
            for spec in st.specs:
                self.specs[spec.key] = spec
                self.stage_of.setdefault(spec.key, st.name)
                self.read.update(spec.inputs.values())
                if self._todo(spec.key):
                    self.waiting[spec.key] = spec
        had = {name for name, n in self.left.items() if n}
        self.left = dict.fromkeys((st.name for st in stages), 0)
        for key in (*self.waiting, *self.flying):
            self.left[self.stage_of[key]] += 1
        for st in stages:
            if self.left[st.name] and st.name not in had:
                done = sum(self._done(s.key) for s in st.specs)
                self.ctx.progress.begin(st.name, len(st.specs), done)
        self.stages = stages

    def _done(self, key: str) -> bool:
        if key in self.settled:
            return self.settled[key][0] == "done"
        return self.first.get(key) == "done"

    def _todo(self, key: str) -> bool:
        """Not done, and to be run in this run (a failed pair only with resume)."""
        if key in self.settled or key in self.flying or self.first[key] == "done":
            return False
        if self.first[key] == "failed":
            return self.ctx.resume or self.specs[key].kind not in RETRY_ON_RESUME
        return True

    def _waits_for(self, spec: JobSpec) -> str | None:
        """An input of ``spec`` this run still waits for (one no stage plans counts as done:
        its job says so if it is missing)."""
        last = self.blocked.get(spec.key)
        if last is not None and not self._done(last):
            return last
        for k in spec.inputs.values():
            if k in self.first and not self._done(k):
                self.blocked[spec.key] = k
                return k
        return None

    # running

    def start(self) -> bool:
        """Start every waiting job whose inputs are done (the pool's up to its window);
        whether any was ready."""
        ctx, any_ready = self.ctx, False
        ctx.store.root.mkdir(parents=True, exist_ok=True)
        batches: dict[str, list[JobSpec]] = {}
        for key, spec in list(self.waiting.items()):
            if self._waits_for(spec) is not None:
                continue
            any_ready = True
            if self.here(spec):
                self._take_up([spec])
                self._here(self._guarded(self.jobs(spec, ctx)))
            else:
                batches.setdefault(self.stage_of[key], []).append(spec)
        for specs in batches.values():
            size = ctx.pool.batch_size(len(specs))
            for i in range(0, len(specs), size):
                if self.in_pool >= ctx.pool.window:
                    return any_ready
                batch = specs[i : i + size]
                self._take_up(batch)
                self.in_pool += 1
                self._on_pool([self.jobs(s, ctx) for s in batch])
        return any_ready

    def _take_up(self, specs: list[JobSpec]) -> None:
        for spec in specs:
            self.waiting.pop(spec.key, None)
            self.flying.add(spec.key)

    def _guarded(self, job: Job) -> Job:
        """The job with its compute ending as :class:`Stopped` when the run is stopping (a pool
        closing under it is no failure of the job)."""
        stop = self.ctx.stop

        def compute(spec: JobSpec, store: Store) -> Any:
            try:
                return job.compute(spec, store)
            except Exception:
                if stop.is_set():
                    raise Stopped from None
                raise

        return Job(job.spec, compute, job.label, job.info)

    def _here(self, job: Job) -> None:
        def work() -> None:
            try:
                self.results.put((False, [execute(self.root, job)]))
            except BaseException as exc:  # handed to the loop (Stopped too: it ends the run)
                self.results.put((False, exc))

        if not self.ctx.pool.parallel:
            work()
            return
        threading.Thread(target=work, name=job.label, daemon=True).start()

    def _on_pool(self, batch: list[Job]) -> None:
        if len(batch) == 1:
            future = self.ctx.pool.submit(execute, self.root, batch[0])
        else:
            redo = {j.spec.key for j in batch} & self.redo
            future = self.ctx.pool.submit(execute_batch, self.root, batch, redo)

        def settle(f: Any) -> None:
            try:
                out = f.result()
                self.results.put((True, [out] if len(batch) == 1 else list(out)))
            except BaseException as exc:  # handed to the loop
                self.results.put((True, exc))

        future.add_done_callback(settle)

    def wait(self) -> bool:
        """Take every result that has arrived (waiting for the first); whether the plan may
        have grown (a job that no known job reads is done)."""
        grown = False
        item = self._take(block=True)
        while item is not None:
            pooled, outcome = item
            self.in_pool -= pooled
            if isinstance(outcome, BaseException):
                raise outcome
            for key, status, err in outcome:
                self.flying.discard(key)
                self.settled[key] = (status, err)
                stage = self.stage_of[key]
                self.failed[stage] = self.failed.get(stage, 0) + (status == "failed")
                self.ctx.progress.advance(stage, self.failed[stage])
                self.left[stage] -= 1
                if not self.left[stage]:
                    self.ctx.progress.end(stage)
                grown |= key not in self.read
            item = self._take(block=False)
        return grown

    def _take(self, block: bool) -> Any:
        while True:
            try:
                return self.results.get(timeout=0.2) if block else self.results.get_nowait()
            except queue.Empty:
                if not block:
                    return None

    def end_bars(self) -> None:
        for name, n in self.left.items():
            if n:
                self.ctx.progress.end(name)

    def reports(self) -> tuple[RunReport, ...]:
        out = []
        for st in self.stages:
            keys = [s.key for s in st.specs]
            ran = [k for k in keys if k in self.settled]
            failed = [(self._label(k), k, self.settled[k][1]) for k in ran if self._failed(k)]
            skipped = [
                (self._label(k), k, self.ctx.store.failure_message(self.specs[k]))
                for k in keys
                if k not in self.settled and self.first[k] == "failed"
            ]
            done = sum(1 for k in keys if k not in self.settled and self.first[k] == "done")
            corrupt = tuple(
                str(self.ctx.store.job_dir(self.specs[k].kind, k)) for k in keys if k in self.redo
            )
            out.append(
                RunReport(
                    len(keys), done, len(ran), tuple(failed), tuple(skipped), corrupt, st.name
                )
            )
        return tuple(out)

    def _failed(self, key: str) -> bool:
        return self.settled[key][0] == "failed"

    def _label(self, key: str) -> str:
        return self.jobs(self.specs[key], self.ctx).label


def run_graph(
    cfg: ExperimentConfig,
    store: Store,
    planner: Planner,
    resume: bool = False,
    progress: Progress = SILENT,
    only: Callable[[Stage], bool] = lambda stage: True,
    jobs: JobFactory = job_for,
    here: Callable[[JobSpec], bool] = lambda spec: spec.kind in HERE_KINDS,
    pool: Pool | None = None,
) -> GraphRun:
    """Run every job of ``planner``'s stages (those ``only`` keeps) that is not done, each as
    soon as its inputs are; see the module docstring. ``jobs`` makes each spec's job and
    ``here`` says which run in a thread of this process (the benches give their own);
    ``pool``: one already open (default: the config's runner's, for this run)."""
    progress = LockedProgress(progress)
    with open_pool(cfg.runner) if pool is None else nullcontext(pool) as pool:
        ctx = Context(cfg, store, pool, resume, progress)
        run = _Run(ctx, planner, only, jobs, here)
        try:
            fresh = False
            while True:
                if not fresh:
                    run.plan()
                    fresh = True
                started = run.start()
                if not run.flying:
                    if fresh and not started:
                        break
                    fresh = False
                    continue
                if run.wait():
                    fresh = False
        except BaseException as exc:
            ctx.stop.set()
            run.end_bars()
            if isinstance(exc, KeyboardInterrupt) and not isinstance(exc, Interrupted):
                raise Interrupted(kept_summary(store, run.stages)) from None
            if isinstance(exc, Exception) and worker_lost(exc):
                kept = sum(1 for s, _ in run.settled.values() if s == "done")
                raise CoroError(
                    f"a {cfg.runner.backend} worker was lost ({type(exc).__name__}); the {kept} "
                    "jobs finished in this run are kept: run the command again with --resume"
                ) from None
            raise
    done = frozenset(k for k, (s, _) in run.settled.items() if s == "done")
    keys = {st.name: tuple(s.key for s in st.specs) for st in run.stages}
    return GraphRun(run.reports(), done, keys)


def kept_summary(store: Store, stages: Sequence[Stage]) -> str:
    """What an interrupted run kept, in words: per stage with jobs, how many are done in the
    store (all of them kept; the same command goes on from there)."""
    parts = []
    for st in stages:
        if st.specs and not st.branch:
            done = sum(1 for s in st.specs if store.record(s.kind, s.key) is not None)
            parts.append(f"{st.name}: {done} of {len(st.specs)} done")
    kept = "; ".join(parts) if parts else "no job had finished"
    return (
        f"{kept}. Every done job is kept in the store {store.root}; run the same command "
        "again to continue"
    )
