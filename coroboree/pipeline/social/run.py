"""The social family run: a robot set's free runs and its pair sweeps through the engine
(``coro record-free``, ``coro pairs``), and one pair in this process (``coro learn``)."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

from coroboree.config import ExperimentConfig
from coroboree.errors import CoroError
from coroboree.pipeline import engine, plan, robotsets, stages
from coroboree.pipeline.jobs import SILENT, Progress, RunReport
from coroboree.pipeline.social.pairs import PairRun, run_pair_here
from coroboree.robot.robot import Robot
from coroboree.store.store import Store
from coroboree.study.paper import FOOT_DRAGGER_INPUT


def check_gammas(gammas: tuple[float, ...]) -> None:
    for g in gammas:
        if not (g > 0 and math.isfinite(g)):
            raise CoroError(f"Γ: expected a number > 0, got {g!r}")


@dataclass(frozen=True)
class SweepRun:
    """One Γ, learned-stage variant and replicate of a sweep run: its pair jobs' report, its
    sweep key (None while a pair is missing) and its trace jobs' report (None without a sweep)."""

    gamma: float
    learned_stage: str
    report: RunReport
    sweep_key: str | None
    traces: RunReport | None
    replicate: int = 0


@dataclass(frozen=True)
class SocialRun:
    """What the engine did for a robot set: its free runs (and their report), then its sweeps."""

    free: stages.FreeRunPlan
    free_report: RunReport
    sweeps: tuple[SweepRun, ...]


def _social(
    cfg: ExperimentConfig,
    store: Store,
    robots: list[Robot],
    resume: bool,
    progress: Progress,
    only_free: bool = False,
) -> SocialRun:
    """The engine over :func:`stages.social_stages` of ``robots`` (only the free runs with
    ``only_free``); what it did, per stage."""

    def planner(c: ExperimentConfig, s: Store) -> list[plan.Stage]:
        out = stages.social_stages(c, s, robots)
        return out[:1] if only_free else out

    graph = engine.run_graph(cfg, store, planner, resume, progress)
    free = stages.free_run_plan(cfg, store, robots)
    empty = RunReport(0, 0, 0, (), (), (), "record-free")
    out = []
    if not only_free and free.complete:
        for gamma in cfg.protocol.gammas:
            for variant in cfg.protocol.learned_stages:
                for k in plan.replicates(cfg):
                    at = plan.sweep_label(cfg, gamma, variant, k)
                    key = graph.done_key(f"pair-sweep {at}")
                    traces = graph.report(f"pair-traces {at}") if key else None
                    pairs = graph.report(f"pairs {at}")
                    out.append(SweepRun(gamma, variant, pairs, key, traces, k))
    return SocialRun(free, graph.report("record-free") or empty, tuple(out))


def with_config_sweeps(
    cfg: ExperimentConfig,
    gammas: tuple[float, ...] | None,
    source: str | None,
    replicates: int | None = None,
) -> ExperimentConfig:
    """The config with the Γ values, the robot source and the replicates a command gives
    (``--gamma``, ``--robots``, ``--replicates``): its sweep jobs note that source."""
    protocol = dataclasses.replace(
        cfg.protocol,
        gammas=tuple(gammas or cfg.protocol.gammas),
        replicates=replicates or cfg.protocol.replicates,
    )
    protocol.validate("protocol")
    robots = dataclasses.replace(cfg.robots, source=source or cfg.robots.source)
    return dataclasses.replace(cfg, protocol=protocol, robots=robots)


def record_free(
    cfg: ExperimentConfig, store: Store, source: str | None = None, progress: Progress = SILENT
) -> SocialRun:
    """Run (or find) every robot's free run (on the teachers' bodies too, when they differ);
    draggers are flagged."""
    robots = robotsets.robot_set(cfg, store, source)
    return _social(cfg, store, robots, resume=True, progress=progress, only_free=True)


def run_pairs(
    cfg: ExperimentConfig,
    store: Store,
    gammas: tuple[float, ...] | None = None,
    source: str | None = None,
    resume: bool = False,
    progress: Progress = SILENT,
    replicates: int | None = None,
) -> SocialRun:
    """The free runs, then the all-pairs sweep of each Γ, learned-stage variant and replicate,
    from one pool; skips done pairs, retries failed ones only with ``resume``."""
    gammas = tuple(gammas or cfg.protocol.gammas)
    check_gammas(gammas)
    robots = robotsets.robot_set(cfg, store, source)
    cfg = with_config_sweeps(cfg, gammas, source, replicates)
    run = _social(cfg, store, robots, resume, progress)
    check_stepping(run.free, len(robots))
    return run


def check_stepping(free: stages.FreeRunPlan, n_robots: int) -> None:
    """Once every free run of a robot set is done, at least two of its robots must step (a
    sweep needs a teacher and a learner); else one error line."""
    if free.complete and len(free.stepping) < 2:
        raise CoroError(
            f"fewer than two robots step (mean input > {FOOT_DRAGGER_INPUT}): "
            f"{len(free.stepping)} of {n_robots}"
        )


def learn_pair(
    cfg: ExperimentConfig, store: Store, teacher: str, learner: str, gamma: float
) -> PairRun:
    """One pair in this process; its row and traces are stored (pair and pair-trace jobs)."""
    check_gammas((gamma,))
    if teacher == learner:
        raise CoroError(f"the teacher and the learner are the same robot ({teacher})")
    res = record_free(cfg, store, f"{teacher},{learner}")
    if not res.free_report.ok:
        label, _, err = (res.free_report.failed + res.free_report.skipped_failed)[0]
        raise CoroError(f"the free run of {label} failed: {err}")
    learners, teachers = res.free.learners, res.free.teachers
    t_robot, l_robot = learners.robots
    if t_robot.robot_id not in teachers.summaries or l_robot.robot_id not in learners.summaries:
        raise CoroError("the free runs of the pair are not in the store")
    keys = (teachers.keys[t_robot.robot_id], learners.keys[l_robot.robot_id])
    thinning = plan.teacher_thinning(cfg, store, teachers)
    job = plan.pair_job(cfg, t_robot, l_robot, keys, plan.protocol_for(cfg, gamma), thinning)
    return run_pair_here(store, job.spec, job.label)
