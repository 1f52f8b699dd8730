"""``coro run``'s jobs: the config's graph (its stages less the calibration branch) through
the engine, one line per stage, and the free runs of its robots as they ended."""

from __future__ import annotations

from dataclasses import dataclass

from coroboree.config import ExperimentConfig
from coroboree.pipeline import engine, stages
from coroboree.pipeline.jobs import SILENT, Progress, RunReport
from coroboree.pipeline.social.run import check_stepping
from coroboree.store.store import Store


@dataclass(frozen=True)
class ConfigRun:
    """What the engine did for a config (per stage), and its robots' free runs with the
    record-free stage's report (None while its robots are unknown)."""

    graph: engine.GraphRun
    free: stages.FreeRunPlan | None
    free_report: RunReport


def stage_line(rep: RunReport) -> str:
    """One stage of a run: its jobs, how many ran, were done already, failed."""
    failed = len(rep.failed) + len(rep.skipped_failed)
    return (
        f"{rep.desc}: {rep.total} jobs, {rep.ran} run, {rep.already_done} already done, "
        f"{failed} failed"
    )


def run_config(
    cfg: ExperimentConfig, store: Store, resume: bool = False, progress: Progress = SILENT
) -> ConfigRun:
    """Every job of the config's graph that is not done (``stages.config_stages`` less its
    branches), each as soon as its inputs are; a line per stage to ``progress.note``."""
    graph = engine.run_graph(
        cfg, store, stages.config_stages, resume, progress, only=lambda s: not s.branch
    )
    for rep in graph.stages:
        progress.note(stage_line(rep))
    report = graph.report("record-free") or RunReport(0, 0, 0, (), (), (), "record-free")
    robots = stages.config_robots(cfg, store)
    if robots is None:
        return ConfigRun(graph, None, report)
    free = stages.free_run_plan(cfg, store, robots)
    check_stepping(free, len(robots))
    return ConfigRun(graph, free, report)
