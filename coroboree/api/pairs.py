"""Robot sets, free runs and pair sweeps (coro record-free, coro pairs, coro learn)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from coroboree.api.study import import_legacy
from coroboree.config import ExperimentConfig
from coroboree.errors import CoroError
from coroboree.pipeline import plan
from coroboree.pipeline.freerun import FreeRuns, compute_free, free_runs
from coroboree.pipeline.jobs import SILENT, Job, Progress, RunReport, run_jobs
from coroboree.robot.robot import Robot
from coroboree.store import schemas
from coroboree.store.store import Store


def robot_set(cfg: ExperimentConfig, store: Store, source: str | None = None) -> list[Robot]:
    """The robots a config's sweep uses: 'legacy' (the study's 36), 'study' (its 31: the 36
    less its own foot-draggers, by its published mean inputs), 'evolved', or robot ids a,b,c."""
    from coroboree.pipeline.legacy_import import study_robot_ids
    from coroboree.robot.robot import find_robot, robots_in_store

    legacy_kind = (schemas.LEGACY_ROBOTS.name,)
    source = source or cfg.robots.source
    if source in ("legacy", "study"):
        robots = robots_in_store(store, legacy_kind)
        if not robots:
            import_legacy(Path(cfg.robots.legacy_path), store)
            robots = robots_in_store(store, legacy_kind)
        if source == "study":
            kept = set(study_robot_ids(store) or ())
            if not kept:
                raise CoroError(
                    f"the study's published pair table is not in the store {store.root} "
                    "(run 'coro import-legacy')"
                )
            robots = [r for r in robots if r.robot_id in kept]
        return robots
    if source == "evolved":
        robots = robots_in_store(store, (schemas.EVOLVED_ROBOTS.name,))
        if not robots:
            raise CoroError(
                f"no evolved robots in the store {store.root} (run 'coro evolve', 'coro select' and 'coro filter-evolve')"
            )
        return robots
    ids = [s.strip() for s in source.split(",") if s.strip()]
    if len(ids) < 2:
        raise CoroError(
            f"--robots needs 'legacy', 'study', 'evolved' or at least two robot ids, got {source!r}"
        )
    if len(set(ids)) != len(ids):
        raise CoroError(f"--robots lists a robot twice: {source!r}")
    legacy = Path(cfg.robots.legacy_path)
    if not robots_in_store(store, legacy_kind) and legacy.is_dir():
        import_legacy(legacy, store)  # the study's robots are a pure import: make them available
    return [find_robot(store, i) for i in ids]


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
    """One Γ of ``coro pairs``: the pair jobs' report, the sweep key (None if incomplete) and
    the report of the telling pairs' trace jobs (None without a sweep)."""

    gamma: float
    report: RunReport
    sweep_key: str | None
    traces: RunReport | None = None


@dataclass(frozen=True)
class PairsResult:
    """What ``coro pairs`` did: the free runs, then per Γ the pairs and the sweep."""

    free: FreeRunsResult
    sweeps: tuple[SweepResult, ...]

    @property
    def ok(self) -> bool:
        return self.free.report.ok and all(s.report.ok for s in self.sweeps)


def check_gammas(gammas: tuple[float, ...]) -> None:
    for g in gammas:
        if not (g > 0 and math.isfinite(g)):
            raise CoroError(f"Γ must be a positive finite number, got {g}")


def run_pairs(
    cfg: ExperimentConfig,
    store: Store,
    gammas: tuple[float, ...] | None = None,
    source: str | None = None,
    resume: bool = False,
    progress: Progress = SILENT,
) -> PairsResult:
    """The all-pairs sweep for each Γ; skips done pairs, retries failed ones only with ``resume``."""
    from coroboree.pipeline.pairs import compute_pair, compute_sweep, telling_trace_jobs

    gammas = tuple(gammas or cfg.protocol.gammas)
    check_gammas(gammas)
    free = record_free(cfg, store, source, progress)
    if len(free.kept) < 2:
        raise CoroError(
            f"fewer than two robots step (mean input > 0.5): {len(free.kept)} of {len(free.free.robots)}"
        )
    keep = plan.teacher_keep(cfg, store, free.teachers)
    out = []
    for gamma in gammas:
        planned = plan.pair_specs(cfg, free.teachers, gamma, free.free, keep)
        jobs = [Job(p.spec, compute_pair, p.label) for p in planned]
        desc = f"pairs Γ={gamma:g}"
        rep = run_jobs(store, jobs, cfg.runner, desc, retry_failed=resume, progress=progress)
        sweep_key = None
        traces = None
        if rep.ok:
            spec = plan.sweep_for(cfg, gamma, planned)
            info = {"config": cfg.name, "robots": source or cfg.robots.source}
            job = Job(spec, compute_sweep, f"sweep Γ={gamma:g}", info)
            run_jobs(store, [job], cfg.runner, "sweep")
            sweep_rec = store.record(spec.kind, spec.key)
            if sweep_rec is not None:
                sweep_key = spec.key
                jobs = telling_trace_jobs(store, sweep_rec)
                traces = run_jobs(store, jobs, cfg.runner, f"traces Γ={gamma:g}", progress=progress)
        out.append(SweepResult(gamma, rep, sweep_key, traces))
    return PairsResult(free, tuple(out))


@dataclass(frozen=True)
class LearnResult:
    row: dict[str, Any]
    traces: dict[str, Any]
    pair_key: str


def learn_pair(
    cfg: ExperimentConfig, store: Store, teacher: str, learner: str, gamma: float
) -> LearnResult:
    """One pair in this process; its row and traces are stored (pair and pair-trace jobs)."""
    from coroboree.pipeline.pairs import pair_spec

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
    t_id, l_id = t_robot.robot_id, l_robot.robot_id
    spec = pair_spec(
        t_id,
        keys[0],
        l_id,
        keys[1],
        plan.protocol_for(cfg, gamma),
        cfg.protocol.d_window,
        stage_seed=plan.stage_seed(cfg, t_robot, l_robot, keys),
        teacher_signal=None
        if keep is None
        else {"rule": "thinned", "keep": keep[t_robot.morphology]},
    )
    return _learn_here(store, spec, f"{t_id}->{l_id}")


def _learn_here(store: Store, spec: Any, label: str) -> LearnResult:
    """Run one pair job in this process; store its row and its trace unless they are done."""
    from coroboree.pipeline.pairs import pair_trace_table, simulate_pair, trace_spec

    row, traces = simulate_pair(spec, store)
    if store.status(spec) != "done":
        store.write_job(
            spec, {"pair": schemas.table_from_rows([row], schemas.PAIRS)}, info={"label": label}
        )
    tspec = trace_spec(spec.key)
    if store.status(tspec) != "done":
        store.write_job(tspec, {"trace": pair_trace_table(traces)})
    return LearnResult(row, traces, spec.key)
