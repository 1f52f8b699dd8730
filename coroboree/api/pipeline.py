"""The whole pipeline: its status, its graph, coro run."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from coroboree.api.pairs import PairsResult, run_pairs
from coroboree.api.study import SweepStats, analyze, import_legacy
from coroboree.config import ExperimentConfig
from coroboree.pipeline import evolution_run
from coroboree.pipeline import stages as config_plan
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
            }
        )
    return rows


def pipeline_dag(cfg: ExperimentConfig, store: Store) -> list[dict[str, Any]]:
    """The config's stages as a graph: per stage its jobs, their kinds, and how many input
    edges come from each earlier stage (as far as the plan is known)."""
    stages = config_plan.config_stages(cfg, store)
    where = {spec.key: st.name for st in stages for spec in st.specs}
    rows = []
    for st in stages:
        inputs: dict[str, int] = {}
        for spec in st.specs:
            for key in spec.inputs.values():
                name = where.get(key, "outside this config")
                inputs[name] = inputs.get(name, 0) + 1
        rows.append(
            {
                "stage": st.name,
                "jobs": len(st.specs),
                "kinds": sorted({s.kind for s in st.specs}),
                "inputs": inputs,
                "done": store.statuses(st.specs).count("done"),
                "note": st.note,
            }
        )
    return rows


@dataclass(frozen=True)
class RunResult:
    """What ``coro run`` did: one line per stage (already handed to the progress's ``note``),
    the pairs (free runs, sweeps), the report's path and the sweeps' statistics."""

    stages: tuple[str, ...]
    pairs: PairsResult
    report: Path
    stats: list[SweepStats]

    def reports(self) -> tuple[tuple[str, RunReport], ...]:
        """Every run of parallel jobs whose failures the command reports, in order, each with
        what its jobs are: ("free run", …), then per Γ ("pair", …) and ("trace", …)."""
        out = [("free run", self.pairs.free.report)]
        for s in self.pairs.sweeps:
            out.append(("pair", s.report))
            if s.traces is not None:
                out.append(("trace", s.traces))
        return tuple(out)

    @property
    def ok(self) -> bool:
        """No job of :meth:`reports` failed (the command's exit code 0)."""
        return all(rep.ok for _, rep in self.reports())


def run_pipeline(
    cfg: ExperimentConfig,
    store: Store,
    resume: bool = False,
    report_dir: Path | None = None,
    progress: Progress = SILENT,
) -> RunResult:
    """evolve → select → filter-evolve → record-free → pairs → analyze → report, skipping done jobs."""
    from coroboree.api.report import build_report

    lines: list[str] = []

    def say(line: str) -> None:
        lines.append(line)
        progress.note(line)

    legacy = cfg.robots.legacy_folder()
    if legacy.is_dir():  # the study's published sweeps, for the report's comparison
        imp = import_legacy(legacy, store)
        say(f"import-legacy: {len(imp.written)} written, {len(imp.skipped)} already done")
    if cfg.robots.source == "evolved":
        lines += evolution_run.run_evolution_stages(cfg, store, resume, progress)
    pairs = run_pairs(cfg, store, resume=resume, progress=progress)
    for s in pairs.sweeps:
        rep = s.report
        say(
            f"pairs Γ={s.gamma:g}: {rep.ran} run, {rep.already_done} already done, {len(rep.failed)} failed"
        )
        if s.traces is not None:
            say(
                f"traces Γ={s.gamma:g}: {s.traces.total} telling pairs, {s.traces.ran} run, "
                f"{s.traces.already_done} already done, {len(s.traces.failed)} failed"
            )
    stats = analyze(store, progress)
    path = build_report(store, report_dir or Path("report") / cfg.name, progress)
    return RunResult(tuple(lines), pairs, path, stats)
