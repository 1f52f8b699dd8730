"""The whole pipeline: its status, its graph, garbage collection, a job's story, coro run."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from coroboree.api.evolution import run_evolve, run_filter_evolve, run_select
from coroboree.api.pairs import PairsResult, run_pairs
from coroboree.api.study import SweepStats, analyze, import_legacy
from coroboree.config import ExperimentConfig
from coroboree.errors import CoroError
from coroboree.pipeline import plan
from coroboree.pipeline.jobs import SILENT, Progress
from coroboree.store.gc import GcPlan, apply_gc, plan_gc
from coroboree.store.store import Store


def pipeline_status(
    cfg: ExperimentConfig, store: Store, verify: bool = False
) -> list[dict[str, Any]]:
    """Per stage of the config's pipeline: jobs done, missing, failed, corrupt (as far as known).

    verify: re-hash every table instead of trusting the store's state record.
    """
    rows = []
    for stage in plan.stages(cfg, store):
        states = [store.status(s, verify) for s in stage.specs]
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
    stages = plan.stages(cfg, store)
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
                "done": sum(store.status(s) == "done" for s in st.specs),
                "note": st.note,
            }
        )
    return rows


def collect_garbage(
    store: Store, cfgs: list[ExperimentConfig], include_quarantine: bool, delete: bool
) -> tuple[GcPlan, int | None]:
    """``coro gc``: what the store no longer needs (see ``housekeeping``), keeping whatever the
    configs' jobs own; freed only with ``delete``. Returns the plan and the bytes freed."""
    if not store.root.is_dir():
        raise CoroError(f"the store {store.root} does not exist")
    keep = frozenset(s.key for cfg in cfgs for st in plan.stages(cfg, store) for s in st.specs)
    found = plan_gc(store, include_quarantine, keep)
    return found, apply_gc(found) if delete else None


def explain(store: Store, key: str) -> list[dict[str, Any]]:
    """Everything the store knows about jobs whose key starts with ``key``."""
    if len(key) < 4:
        raise CoroError("give at least 4 characters of the key")
    out = store.explain(key)
    if not out:
        raise CoroError(f"no job with a key starting {key!r} in the store {store.root}")
    return out


@dataclass(frozen=True)
class RunResult:
    stages: tuple[str, ...]
    pairs: PairsResult
    report: Path
    stats: list[SweepStats]


def run_pipeline(
    cfg: ExperimentConfig,
    store: Store,
    resume: bool = False,
    report_dir: Path | None = None,
    progress: Progress = SILENT,
) -> RunResult:
    """evolve → select → filter-evolve → record-free → pairs → analyze → report, skipping done jobs."""
    from coroboree.report.build import build_report

    lines = []

    def say(line: str) -> None:
        lines.append(line)
        progress.note(line)

    legacy = Path(cfg.robots.legacy_path)
    if legacy.is_dir():  # the study's published sweeps, for the report's comparison
        imp = import_legacy(legacy, store)
        say(f"import-legacy: {len(imp.written)} written, {len(imp.skipped)} already done")
    if cfg.robots.source == "evolved":
        for r in run_evolve(cfg, store, resume, progress):
            say(f"{r.desc}: {r.ran} run, {r.already_done} already done")
        res, _ = run_select(cfg, store)
        say(f"select: {res.ran} run, {res.already_done} already done")
        res, p = run_filter_evolve(cfg, store, resume, progress)
        say(
            f"filter-evolve: {res.ran} run, {res.already_done} already done; {len(p.filters)} robots"
        )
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
    path = build_report(store, report_dir or Path("report") / cfg.name)
    return RunResult(tuple(lines), pairs, path, stats)
