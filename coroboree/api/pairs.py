"""Robot sets, free runs and pair sweeps (coro record-free, coro pairs, coro learn)."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from coroboree.config import ExperimentConfig
from coroboree.errors import CoroError
from coroboree.pipeline import plan, robotsets
from coroboree.pipeline.jobs import SILENT, Job, Progress, RunReport, run_jobs
from coroboree.pipeline.social.freerun import FreeRuns, compute_free, free_runs
from coroboree.robot.robot import Robot
from coroboree.store.store import JobSpec, Store


def robot_set(cfg: ExperimentConfig, store: Store, source: str | None = None) -> list[Robot]:
    """The robots a config's sweep uses: 'legacy' (the study's 36), 'study' (its 31: the 36
    less its own foot-draggers, by its published mean inputs), 'evolved', or robot ids a,b,c."""
    return robotsets.robot_set(cfg, store, source)


def _report_dict(rep: RunReport) -> dict[str, Any]:
    """A run report as JSON: counts, and the failures as {label, key, error}."""
    failures = [{"label": a, "key": k, "error": e} for a, k, e in rep.failed + rep.skipped_failed]
    return {
        "desc": rep.desc,
        "total": rep.total,
        "already_done": rep.already_done,
        "ran": rep.ran,
        "failed": failures,
    }


@dataclass(frozen=True)
class FreeRunsResult:
    """The free runs of a robot set and what running them did. ``teachers`` and ``free``
    (the learners') are one set unless the config puts teachers on other bodies."""

    free: FreeRuns
    report: RunReport
    teachers: FreeRuns

    @property
    def kept(self) -> list[Robot]:
        return plan.kept_pair_robots(self.teachers, self.free)

    def to_dict(self) -> dict[str, Any]:
        return {
            "robots": [r.robot_id for r in self.free.robots],
            "kept": [r.robot_id for r in self.kept],
            "keys": dict(self.free.keys),
            "teacher_keys": dict(self.teachers.keys),
            "report": _report_dict(self.report),
        }


def record_free(
    cfg: ExperimentConfig, store: Store, source: str | None = None, progress: Progress = SILENT
) -> FreeRunsResult:
    """Run (or find) every robot's free run (on the teachers' bodies too, when they differ);
    draggers are flagged."""
    robots = robot_set(cfg, store, source)
    specs = plan.free_specs(cfg, robots)
    teacher_specs = plan.free_specs(cfg, robots, teachers=True) if plan.split_bodies(cfg) else {}
    jobs = [Job(specs[r.robot_id], compute_free, r.robot_id) for r in robots]
    jobs += [
        Job(teacher_specs[r.robot_id], compute_free, f"{r.robot_id} (teacher)")
        for r in robots
        if teacher_specs
    ]
    report = run_jobs(store, jobs, cfg.runner, "record-free", retry_failed=True, progress=progress)
    learners = free_runs(store, robots, specs)
    teachers = free_runs(store, robots, teacher_specs) if teacher_specs else learners
    return FreeRunsResult(learners, report, teachers)


@dataclass(frozen=True)
class SweepResult:
    """One Γ (and learned-stage variant) of ``coro pairs``: the pair jobs' report, the sweep
    key (None if incomplete) and the report of the telling pairs' trace jobs (None without a
    sweep)."""

    gamma: float
    report: RunReport
    sweep_key: str | None
    traces: RunReport | None = None
    learned_stage: str = "paper"

    def to_dict(self) -> dict[str, Any]:
        return {
            "gamma": self.gamma,
            "learned_stage": self.learned_stage,
            "sweep_key": self.sweep_key,
            "report": _report_dict(self.report),
            "traces": None if self.traces is None else _report_dict(self.traces),
        }


@dataclass(frozen=True)
class PairsResult:
    """What ``coro pairs`` did: the free runs, then per Γ the pairs and the sweep."""

    free: FreeRunsResult
    sweeps: tuple[SweepResult, ...]

    @property
    def ok(self) -> bool:
        return self.free.report.ok and all(s.report.ok for s in self.sweeps)

    def to_dict(self) -> dict[str, Any]:
        return {
            "ok": self.ok,
            "free": self.free.to_dict(),
            "sweeps": [s.to_dict() for s in self.sweeps],
        }


def with_learned_stages(cfg: ExperimentConfig, names: Sequence[str]) -> ExperimentConfig:
    """The config with its learned-stage variants replaced (``coro pairs --learned-stage``)."""
    protocol = dataclasses.replace(cfg.protocol, learned_stages=tuple(n.strip() for n in names))
    protocol.validate("protocol")
    return dataclasses.replace(cfg, protocol=protocol)


def check_gammas(gammas: tuple[float, ...]) -> None:
    for g in gammas:
        if not (g > 0 and math.isfinite(g)):
            raise CoroError(f"Γ: expected a number > 0, got {g!r}")


def run_pairs(
    cfg: ExperimentConfig,
    store: Store,
    gammas: tuple[float, ...] | None = None,
    source: str | None = None,
    resume: bool = False,
    progress: Progress = SILENT,
) -> PairsResult:
    """The all-pairs sweep for each Γ; skips done pairs, retries failed ones only with ``resume``."""
    from coroboree.pipeline.social.sweeps import run_pair_sweep

    gammas = tuple(gammas or cfg.protocol.gammas)
    check_gammas(gammas)
    free = record_free(cfg, store, source, progress)
    if len(free.kept) < 2:
        raise CoroError(
            f"fewer than two robots step (mean input > 0.5): {len(free.kept)} of {len(free.free.robots)}"
        )
    keep = plan.teacher_keep(cfg, store, free.teachers)
    info = {"config": cfg.name, "robots": source or cfg.robots.source}
    out = []
    for gamma in gammas:
        for variant in cfg.protocol.learned_stages:
            planned = plan.pair_specs(cfg, free.teachers, gamma, free.free, keep, variant)
            run = run_pair_sweep(cfg, store, gamma, planned, info, resume, progress)
            key = None if run.record is None else run.record.key
            out.append(SweepResult(gamma, run.report, key, run.traces, variant))
    return PairsResult(free, tuple(out))


@dataclass(frozen=True)
class LearnResult:
    """One pair run by ``coro learn``: its row (``schemas.PAIRS`` columns), its time series and
    its pair-job key."""

    row: dict[str, Any]
    traces: dict[str, Any]
    pair_key: str

    def to_dict(self) -> dict[str, Any]:
        """The row and the key (the time series are left out: arrays of every frame)."""
        return {"pair_key": self.pair_key, "row": dict(self.row)}


def learn_pair(
    cfg: ExperimentConfig, store: Store, teacher: str, learner: str, gamma: float
) -> LearnResult:
    """One pair in this process; its row and traces are stored (pair and pair-trace jobs)."""
    check_gammas((gamma,))
    if teacher == learner:
        raise CoroError(f"the teacher and the learner are the same robot ({teacher})")
    res = record_free(cfg, store, f"{teacher},{learner}")
    if not res.report.ok:
        label, _, err = (res.report.failed + res.report.skipped_failed)[0]
        raise CoroError(f"the free run of {label} failed: {err}")
    t_robot, l_robot = res.free.robots
    if t_robot.robot_id not in res.teachers.summaries or l_robot.robot_id not in res.free.summaries:
        raise CoroError("the free runs of the pair are not in the store")
    keys = (res.teachers.keys[t_robot.robot_id], res.free.keys[l_robot.robot_id])
    keep = plan.teacher_keep(cfg, store, res.teachers)
    job = plan.pair_job(cfg, t_robot, l_robot, keys, plan.protocol_for(cfg, gamma), keep)
    return learn_here(store, job.spec, job.label)


def learn_here(store: Store, spec: JobSpec, label: str) -> LearnResult:
    """Run one pair job and its trace job in this process, through the job runner."""
    from coroboree.pipeline.social.pairs import run_pair_here

    run = run_pair_here(store, spec, label)
    return LearnResult(run.row, run.traces, run.key)
