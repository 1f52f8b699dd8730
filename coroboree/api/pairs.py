"""Robot sets, free runs and pair sweeps (coro record-free, coro pairs, coro learn)."""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from coroboree.config import ExperimentConfig
from coroboree.pipeline import plan
from coroboree.pipeline.jobs import SILENT, Progress, RunReport
from coroboree.pipeline.social import run as social
from coroboree.pipeline.social.freerun import FreeRuns
from coroboree.pipeline.social.pairs import PairRun
from coroboree.pipeline.stages import FreeRunPlan
from coroboree.robot.robot import Robot
from coroboree.store.store import Store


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

    @classmethod
    def of(cls, free: FreeRunPlan, report: RunReport) -> FreeRunsResult:
        """The free runs a pipeline run planned (``stages.FreeRunPlan``) and their report."""
        return cls(free.learners, report, free.teachers)

    @property
    def stepping(self) -> list[Robot]:
        return plan.sweep_robots(self.teachers, self.free)

    def to_dict(self) -> dict[str, Any]:
        return {
            "robots": [r.robot_id for r in self.free.robots],
            "stepping": [r.robot_id for r in self.stepping],
            "keys": dict(self.free.keys),
            "teacher_keys": dict(self.teachers.keys),
            "report": _report_dict(self.report),
        }


def record_free(
    cfg: ExperimentConfig, store: Store, source: str | None = None, progress: Progress = SILENT
) -> FreeRunsResult:
    """Run (or find) every robot's free run (on the teachers' bodies too, when they differ);
    draggers are flagged."""
    run = social.record_free(cfg, store, source, progress)
    return FreeRunsResult.of(run.free, run.free_report)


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
    replicate: int = 0

    def to_dict(self) -> dict[str, Any]:
        return {
            "gamma": self.gamma,
            "learned_stage": self.learned_stage,
            "replicate": self.replicate,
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


def run_pairs(
    cfg: ExperimentConfig,
    store: Store,
    gammas: tuple[float, ...] | None = None,
    source: str | None = None,
    resume: bool = False,
    progress: Progress = SILENT,
    replicates: int | None = None,
) -> PairsResult:
    """The all-pairs sweep for each Γ (``replicates`` times: default the config's); skips done
    pairs, retries failed ones only with ``resume``."""
    run = social.run_pairs(cfg, store, gammas, source, resume, progress, replicates)
    sweeps = tuple(
        SweepResult(s.gamma, s.report, s.sweep_key, s.traces, s.learned_stage, s.replicate)
        for s in run.sweeps
    )
    return PairsResult(FreeRunsResult.of(run.free, run.free_report), sweeps)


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
    return learn_result(social.learn_pair(cfg, store, teacher, learner, gamma))


def learn_result(run: PairRun) -> LearnResult:
    """A pair run in this process as ``coro learn`` shows it."""
    return LearnResult(run.row, run.traces, run.key)
