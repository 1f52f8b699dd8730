"""The evolution stages run in order (coro evolve, select, filter-evolve, and coro run's start).

Each stage's jobs run in this process (``run_jobs(..., here=True)``) with their evaluations
on one :func:`~coroboree.pipeline.jobs.ordered_runner` over the config's workers; a failed
job ends the stage with a :class:`~coroboree.errors.CoroError` (``must_succeed``).
"""

from __future__ import annotations

from functools import partial
from typing import Any

from coroboree.config import ExperimentConfig
from coroboree.errors import CoroError
from coroboree.pipeline import evolution as evo
from coroboree.pipeline import plan
from coroboree.pipeline.jobs import SILENT, Job, Progress, RunReport, must_succeed, run_jobs
from coroboree.store.store import Store


def run_evolve(
    cfg: ExperimentConfig, store: Store, resume: bool = False, progress: Progress = SILENT
) -> list[RunReport]:
    """Every evolve job of the config, then the final re-evaluation of each."""
    from coroboree.pipeline.jobs import ordered_runner

    p = plan.evolution_plan(cfg, store)
    with ordered_runner(cfg.runner) as runner:
        evolve = partial(evo.compute_evolve, runner=runner, resume=resume, progress=progress)
        jobs = [
            Job(s, evolve, f"evolve {s.params['morphology']} run {s.params['run']}")
            for s in p.evolve
        ]
        first = must_succeed(run_jobs(store, jobs, cfg.runner, "evolve", here=True))
        reeval = partial(evo.compute_reevaluate, runner=runner)
        jobs = [Job(s, reeval, "reevaluate") for s in p.reevaluate]
        second = must_succeed(run_jobs(store, jobs, cfg.runner, "reevaluate", here=True))
    return [first, second]


def run_select(cfg: ExperimentConfig, store: Store) -> tuple[RunReport, list[dict[str, Any]]]:
    """Eq. 5 on every re-evaluated run; returns the report and the selected robots' rows."""
    from coroboree.pipeline.jobs import ordered_runner

    p = plan.evolution_plan(cfg, store)
    missing = [s for s in p.reevaluate if store.status(s) != "done"]
    if missing:
        raise CoroError(
            f"{len(missing)} of {len(p.reevaluate)} evolution runs are not done: run 'coro evolve' first"
        )
    with ordered_runner(cfg.runner) as runner:
        select = partial(evo.compute_select, runner=runner)
        jobs = [Job(s, select, "select") for s in p.select]
        report = must_succeed(run_jobs(store, jobs, cfg.runner, "select", here=True))
    rows = []
    for s in p.select:
        rows += store.read_table(store.record(s.kind, s.key), "selected").to_pylist()
    return report, rows


def run_filter_evolve(
    cfg: ExperimentConfig, store: Store, resume: bool = False, progress: Progress = SILENT
) -> tuple[RunReport, plan.EvolutionPlan]:
    """Filter evolution for every selected robot with a gait, then the evolved robot set."""
    from coroboree.pipeline.jobs import ordered_runner

    p = plan.evolution_plan(cfg, store)
    if p.robots is None:
        raise CoroError("not every evolution run has its selection: run 'coro select' first")
    with ordered_runner(cfg.runner) as runner:
        filt = partial(evo.compute_filter, runner=runner, resume=resume, progress=progress)
        jobs = [Job(s, filt, f"filter {s.params['robot_id']}") for s in p.filters]
        report = must_succeed(run_jobs(store, jobs, cfg.runner, "filter-evolve", here=True))
    robots = [Job(p.robots, evo.compute_robots, "robots")]
    must_succeed(run_jobs(store, robots, cfg.runner, "robots", here=True))
    return report, p


def run_evolution_stages(
    cfg: ExperimentConfig, store: Store, resume: bool = False, progress: Progress = SILENT
) -> list[str]:
    """``coro run``'s evolution: evolve, select, filter-evolve in turn; one line per stage,
    each also handed to ``progress.note`` as its stage ends."""
    lines: list[str] = []

    def say(line: str) -> None:
        lines.append(line)
        progress.note(line)

    for r in run_evolve(cfg, store, resume, progress):
        say(f"{r.desc}: {r.ran} run, {r.already_done} already done")
    res, _ = run_select(cfg, store)
    say(f"select: {res.ran} run, {res.already_done} already done")
    res, p = run_filter_evolve(cfg, store, resume, progress)
    say(f"filter-evolve: {res.ran} run, {res.already_done} already done; {len(p.filters)} robots")
    return lines
