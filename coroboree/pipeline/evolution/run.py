"""The evolution stages on their own (coro evolve, select, filter-evolve): the engine run over
the evolution part of the graph (``stages.evolution_stages``) and only the named stages of it.

Each stage's runs proceed side by side (:mod:`coroboree.pipeline.engine`), their evaluations
on one pool of the config's workers; a failed job ends the command with a
:class:`~coroboree.errors.CoroError` (``must_succeed``).
"""

from __future__ import annotations

from typing import Any

from coroboree.config import ExperimentConfig
from coroboree.errors import CoroError
from coroboree.pipeline import engine, plan, stages
from coroboree.pipeline.jobs import SILENT, Progress, RunReport, must_succeed
from coroboree.store.store import Store


def run_stages(
    cfg: ExperimentConfig,
    store: Store,
    names: tuple[str, ...],
    resume: bool = False,
    progress: Progress = SILENT,
) -> list[RunReport]:
    """The engine over the evolution stages ``names``; their reports in that order."""
    graph = engine.run_graph(
        cfg, store, stages.evolution_stages, resume, progress, only=lambda s: s.name in names
    )
    return [must_succeed(graph.report(name)) for name in names]


def run_evolve(
    cfg: ExperimentConfig, store: Store, resume: bool = False, progress: Progress = SILENT
) -> list[RunReport]:
    """Every evolve job of the config, then the final re-evaluation of each."""
    return run_stages(cfg, store, ("evolve", "reevaluate"), resume, progress)


def run_select(cfg: ExperimentConfig, store: Store) -> tuple[RunReport, list[dict[str, Any]]]:
    """Eq. 5 on every re-evaluated run; returns the report and the selected robots' rows."""
    p = plan.evolution_plan(cfg, store)
    missing = [s for s in p.reevaluate if store.status(s) != "done"]
    if missing:
        raise CoroError(
            f"{len(missing)} of {len(p.reevaluate)} evolution runs are not done: run 'coro evolve' first"
        )
    (report,) = run_stages(cfg, store, ("select",))
    rows = []
    for s in p.select:
        rows += store.read_table(store.record(s.kind, s.key), "selected").to_pylist()
    return report, rows


def run_filter_evolve(
    cfg: ExperimentConfig, store: Store, resume: bool = False, progress: Progress = SILENT
) -> tuple[RunReport, plan.EvolutionPlan]:
    """Filter evolution for every selected robot with a gait, then the evolved robot set."""
    if plan.evolution_plan(cfg, store).robots is None:
        raise CoroError("not every evolution run has its selection: run 'coro select' first")
    report, _ = run_stages(cfg, store, ("filter-evolve", "robots"), resume, progress)
    return report, plan.evolution_plan(cfg, store)
