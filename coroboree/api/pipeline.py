"""The whole pipeline: its status, its graph, coro run."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from coroboree.api.pairs import FreeRunsResult
from coroboree.api.study import SweepStats, analyze
from coroboree.config import ExperimentConfig
from coroboree.pipeline import run as config_run
from coroboree.pipeline import stages as config_plan
from coroboree.pipeline.engine import GraphRun
from coroboree.pipeline.jobs import SILENT, Progress, RunReport
from coroboree.store.store import Store


def pipeline_status(
    cfg: ExperimentConfig, store: Store, verify: bool = False
) -> list[dict[str, Any]]:
    """Per stage of the config's pipeline: jobs done, missing, failed, corrupt (as far as known).

    verify: re-hash every table instead of trusting the store's state record.
    """
    rows = []
    for stage in config_plan.config_stages(cfg, store):
        states = store.statuses(stage.specs, verify)
        rows.append(
            {
                "stage": stage.name,
                "jobs": len(stage.specs),
                **{
                    state: states.count(state) for state in ("done", "missing", "failed", "corrupt")
                },
                "note": stage.note,
                "branch": stage.branch,
            }
        )
    return rows


def pipeline_dag(cfg: ExperimentConfig, store: Store) -> list[dict[str, Any]]:
    """The config's stages as a graph: per stage its jobs, their kinds, and its input edges:
    from each stage it is planned from (``Stage.after``, known from the start) and from each
    stage its jobs' inputs are in, with how many (None while its jobs are not known)."""
    stages = config_plan.config_stages(cfg, store)
    where = {spec.key: st.name for st in stages for spec in st.specs}
    rows = []
    for st in stages:
        inputs: dict[str, int | None] = dict.fromkeys(st.after)
        for spec in st.specs:
            for key in spec.inputs.values():
                name = where.get(key, "outside this config")
                if name != st.name:  # an input within the stage is no edge of the graph
                    inputs[name] = (inputs.get(name) or 0) + 1
        rows.append(
            {
                "stage": st.name,
                "jobs": len(st.specs),
                "kinds": sorted({s.kind for s in st.specs}),
                "inputs": inputs,
                "done": store.statuses(st.specs).count("done"),
                "note": st.note,
                "branch": st.branch,
            }
        )
    return rows


@dataclass(frozen=True)
class RunResult:
    """What ``coro run`` did: the engine's report per stage of the config's graph, the free
    runs (None for a config whose robots never became known), the report's path and the
    sweeps' statistics."""

    graph: GraphRun
    free: FreeRunsResult | None
    report: Path
    stats: list[SweepStats]

    def reports(self) -> tuple[RunReport, ...]:
        """Every stage's report, in the graph's order."""
        return self.graph.stages

    @property
    def ok(self) -> bool:
        """No job failed (the command's exit code 0)."""
        return self.graph.ok


def run_pipeline(
    cfg: ExperimentConfig,
    store: Store,
    resume: bool = False,
    report_dir: Path | None = None,
    progress: Progress = SILENT,
) -> RunResult:
    """The config's graph (``config_stages``, less its branches) run by the engine, skipping
    done jobs; then the statistics of every sweep and the report."""
    from coroboree.api.report import build_report

    run = config_run.run_config(cfg, store, resume, progress)
    free = None
    if run.free is not None:
        free = FreeRunsResult.of(run.free, run.free_report)
    stats = analyze(store, progress)
    path = build_report(store, report_dir or Path("report") / cfg.name, progress)
    return RunResult(run.graph, free, path, stats)


stage_line = config_run.stage_line
