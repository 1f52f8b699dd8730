"""Evolution: locomotion runs, selection, filter evolution, the evolved robots (coro evolve, select, filter-evolve, init)."""

from __future__ import annotations

from functools import partial
from pathlib import Path
from typing import Any

from coroboree.config import ExperimentConfig
from coroboree.errors import CoroError
from coroboree.pipeline import plan
from coroboree.pipeline.jobs import SILENT, Job, Progress, RunReport, run_jobs
from coroboree.robot.robot import Robot
from coroboree.store.store import Store


def _must_succeed(report: RunReport) -> RunReport:
    for _label, key, err in report.failed:
        raise CoroError(f"{report.desc} job {key[:12]} failed: {err}")
    return report


def run_evolve(
    cfg: ExperimentConfig, store: Store, resume: bool = False, progress: Progress = SILENT
) -> list[RunReport]:
    """Every evolve job of the config, then the final re-evaluation of each."""
    from coroboree.pipeline import evolution as evo
    from coroboree.pipeline.jobs import ordered_runner

    p = plan.evolution_plan(cfg, store)
    with ordered_runner(cfg.runner) as runner:
        evolve = partial(evo.compute_evolve, runner=runner, resume=resume, progress=progress)
        jobs = [
            Job(s, evolve, f"evolve {s.params['morphology']} run {s.params['run']}")
            for s in p.evolve
        ]
        first = _must_succeed(run_jobs(store, jobs, cfg.runner, "evolve", here=True))
        reeval = partial(evo.compute_reevaluate, runner=runner)
        jobs = [Job(s, reeval, "reevaluate") for s in p.reevaluate]
        second = _must_succeed(run_jobs(store, jobs, cfg.runner, "reevaluate", here=True))
    return [first, second]


def run_select(cfg: ExperimentConfig, store: Store) -> tuple[RunReport, list[dict[str, Any]]]:
    """Eq. 5 on every re-evaluated run; returns the selected robots."""
    from coroboree.pipeline import evolution as evo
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
        report = _must_succeed(run_jobs(store, jobs, cfg.runner, "select", here=True))
    rows = []
    for s in p.select:
        rows += store.read_table(store.record(s.kind, s.key), "selected").to_pylist()
    return report, rows


def run_filter_evolve(
    cfg: ExperimentConfig, store: Store, resume: bool = False, progress: Progress = SILENT
) -> tuple[RunReport, plan.EvolutionPlan]:
    """Filter evolution for every selected robot with a gait, then the evolved robot set."""
    from coroboree.pipeline import evolution as evo
    from coroboree.pipeline.jobs import ordered_runner

    p = plan.evolution_plan(cfg, store)
    if p.robots is None:
        raise CoroError("not every evolution run has its selection: run 'coro select' first")
    with ordered_runner(cfg.runner) as runner:
        filt = partial(evo.compute_filter, runner=runner, resume=resume, progress=progress)
        jobs = [Job(s, filt, f"filter {s.params['robot_id']}") for s in p.filters]
        report = _must_succeed(run_jobs(store, jobs, cfg.runner, "filter-evolve", here=True))
    robots = [Job(p.robots, evo.compute_robots, "robots")]
    _must_succeed(run_jobs(store, robots, cfg.runner, "robots", here=True))
    return report, p


def evolved_robots(cfg: ExperimentConfig, store: Store) -> list[Robot]:
    """This config's evolved robot set (the robots job of its plan)."""
    robots = plan.evolved_robots(cfg, store)
    if robots is None:
        raise CoroError(
            f"this config's evolved robots are not in the store {store.root} "
            "(run 'coro evolve', 'coro select' and 'coro filter-evolve', or 'coro run')"
        )
    return robots


def init_configs(folder: Path, force: bool = False) -> list[Path]:
    """Copy the built-in configs into ``folder``; refuses to overwrite a file unless ``force``."""
    from coroboree.config import packaged_configs

    sources = packaged_configs()
    if not sources:
        raise CoroError("no built-in configs are installed with this package")
    folder = Path(folder)
    targets = {folder / path.name: path for path in sources.values()}
    clash = sorted(str(t) for t in targets if t.exists())
    if clash and not force:
        raise CoroError(f"{clash[0]} exists (use --force to overwrite); nothing written")
    folder.mkdir(parents=True, exist_ok=True)
    for target, source in sorted(targets.items()):
        target.write_bytes(source.read_bytes())
    return sorted(targets)
