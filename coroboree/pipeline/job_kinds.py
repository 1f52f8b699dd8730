"""How the engine runs each kind of job: its compute function and label, in this process or on
the pool, and when a failed job is tried again; the context the jobs of a run share."""

from __future__ import annotations

import threading
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from functools import partial
from typing import Any

from coroboree.config import ExperimentConfig
from coroboree.pipeline.backends.pool import Pool
from coroboree.pipeline.jobs import Job, Progress
from coroboree.robot.morphology import MORPHOLOGY_NAMES
from coroboree.store import schemas
from coroboree.store.store import JobSpec, Store


class Stopped(BaseException):
    """The run was interrupted: a job cut short by it is neither done nor failed."""


class LockedProgress:
    """A :class:`Progress` that threads may call at once (one call at a time)."""

    def __init__(self, inner: Progress) -> None:
        self.inner = inner
        self.lock = threading.Lock()

    def begin(self, desc: str, total: int, done: int) -> None:
        with self.lock:
            self.inner.begin(desc, total, done)

    def advance(self, desc: str, failed: int) -> None:
        with self.lock:
            self.inner.advance(desc, failed)

    def end(self, desc: str) -> None:
        with self.lock:
            self.inner.end(desc)

    def evaluations(self, label: str, done: int, total: int, best: tuple[float, ...]) -> None:
        with self.lock:
            self.inner.evaluations(label, done, total, best)

    def note(self, line: str) -> None:
        with self.lock:
            self.inner.note(line)


# --- how each kind of job runs ---------------------------------------------------------------


@dataclass(frozen=True)
class Context:
    """What the jobs of one run share: the config, the store, the pool, ``resume``, progress
    and the stop flag."""

    cfg: ExperimentConfig
    store: Store
    pool: Pool
    resume: bool
    progress: Progress
    stop: threading.Event = field(default_factory=threading.Event)

    def evaluations(self, fn: Callable[[Any], Any], tasks: Sequence[Any]) -> list[Any]:
        """The evaluation runner an evolution job maps its generations over (the pool's)."""
        if self.stop.is_set():
            raise Stopped
        return self.pool.map(fn, tasks)


#: Kinds computed in a thread of this process (their evaluations are the pool's work).
HERE_KINDS = frozenset(
    k.name
    for k in (
        schemas.EVOLVE,
        schemas.REEVALUATE,
        schemas.SELECT,
        schemas.FILTER_EVOLVE,
        schemas.EVOLVED_ROBOTS,
        schemas.LEGACY_ROBOTS,
        schemas.LEGACY_PAIRS,
        schemas.PAIR_SWEEP,
        schemas.ANALYSIS,
    )
)
#: Kinds whose failed jobs are retried only with ``resume``.
RETRY_ON_RESUME = frozenset({schemas.PAIR.name})


def job_for(spec: JobSpec, ctx: Context) -> Job:
    """The job that computes ``spec`` in this run: its compute function and label."""
    from coroboree.pipeline import analysis, legacy_import
    from coroboree.pipeline.evolution import jobs as evo
    from coroboree.pipeline.social import freerun, pairs

    p, kind = spec.params, spec.kind
    warm = {"resume": ctx.resume, "progress": ctx.progress}
    if kind == schemas.EVOLVE.name:
        compute = partial(evo.compute_evolve, runner=ctx.evaluations, **warm)
        return Job(spec, compute, f"evolve {p['morphology']} run {p['run']}")
    if kind == schemas.REEVALUATE.name:
        return Job(spec, partial(evo.compute_reevaluate, runner=ctx.evaluations), "reevaluate")
    if kind == schemas.SELECT.name:
        return Job(spec, partial(evo.compute_select, runner=ctx.evaluations), "select")
    if kind == schemas.FILTER_EVOLVE.name:
        compute = partial(evo.compute_filter, runner=ctx.evaluations, **warm)
        return Job(spec, compute, f"filter {p['robot_id']}")
    if kind == schemas.EVOLVED_ROBOTS.name:
        return Job(spec, evo.compute_robots, "robots")
    if kind in (schemas.LEGACY_ROBOTS.name, schemas.LEGACY_PAIRS.name):
        path = ctx.cfg.robots.legacy_folder()
        compute = partial(legacy_import.compute_import, path=path)
        return Job(spec, compute, f"import {kind}", {"source": str(path)})
    if kind == schemas.RECORD_FREE.name:
        return Job(spec, freerun.compute_free, p["robot_id"])
    if kind == schemas.PAIR.name:
        return Job(spec, pairs.compute_pair, f"{p['teacher_id']}->{p['learner_id']}")
    if kind == schemas.PAIR_SWEEP.name:
        info = {"config": ctx.cfg.name, "robots": ctx.cfg.robots.source}
        info["bodies"] = bodies_info(ctx.cfg)
        return Job(spec, pairs.compute_sweep, f"sweep Γ={p['gamma']:g}", info)
    if kind == schemas.PAIR_TRACE_KIND.name:
        return Job(spec, pairs.compute_trace, f"trace {p['pair'][:12]}")
    if kind == schemas.ANALYSIS.name:
        return Job(spec, analysis.compute_analysis, f"analysis {spec.inputs['sweep'][:12]}")
    raise ValueError(f"the engine does not run {kind} jobs")


def bodies_info(cfg: ExperimentConfig) -> dict[str, Any]:
    """What a sweep's done-record says of its bodies (the report names them): the file they
    came from ("default": the built-in bodies) and each morphology's physics step (s)."""
    out: dict[str, Any] = {
        "from": cfg.bodies_from or ("the config's [bodies]" if cfg.bodies else "default"),
        "timestep": {m: float(cfg.body(m).timestep) for m in MORPHOLOGY_NAMES},
    }
    if cfg.teacher_bodies_from:
        out["teachers_from"] = cfg.teacher_bodies_from
    return out
