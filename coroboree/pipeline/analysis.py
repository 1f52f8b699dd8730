"""analysis jobs: METHOD §7's statistics of one pair sweep and its per-robot aggregates.

One job per sweep (ours or the study's published one); its input is the
sweep's key, so a new sweep gets a new analysis and a change of the analysis
code (a version bump of ``schemas.ANALYSIS``) reruns the analyses only.
``coro analyze``, ``coro report`` and ``coro sql`` read its tables.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import pyarrow as pa

from coroboree.config import RunnerConfig
from coroboree.method import analysis
from coroboree.pipeline.jobs import SILENT, Job, Progress, RunReport, run_jobs
from coroboree.store import schemas
from coroboree.store.store import JobRecord, JobSpec, Store, StoreError, job_spec


def analysis_spec(sweep: JobRecord) -> JobSpec:
    """The analysis job of a sweep job (``pair-sweep`` or ``legacy-pairs``)."""
    return job_spec(
        schemas.ANALYSIS,
        {"sweep_kind": sweep.kind, "foot_dragger_input": analysis.FOOT_DRAGGER_INPUT},
        inputs={"sweep": sweep.key},
    )


def compute_analysis(spec: JobSpec, store: Store) -> dict[str, pa.Table]:
    """The statistics row and the per-robot aggregates of the input sweep."""
    kind = spec.params["sweep_kind"]
    rec = store.record(kind, spec.inputs["sweep"])
    if rec is None:
        raise RuntimeError(f"the {kind} job {spec.inputs['sweep'][:12]} is not done")
    pairs = store.read_table(rec, "pairs").to_pandas()
    threshold = float(spec.params["foot_dragger_input"])
    stats = analysis.sweep_statistics(pairs, threshold)
    row = {"sweep_kind": kind, "sweep_key": rec.key, **stats}
    robots = analysis.robot_aggregates(pairs, threshold)
    return {
        "statistics": schemas.table_from_rows([row], schemas.SWEEP_STATISTICS),
        "robots": schemas.table_from_rows(
            robots.astype(object).where(robots.notna(), None).to_dict("records"),
            schemas.ROBOT_AGGREGATES,
        ),
    }


def run_analyses(
    store: Store, sweeps: Iterable[JobRecord], progress: Progress = SILENT
) -> RunReport:
    """Run the analysis job of every sweep that has none yet (in this process: they are cheap)."""
    jobs = [
        Job(analysis_spec(rec), compute_analysis, f"{rec.kind} {rec.key[:12]}") for rec in sweeps
    ]
    return run_jobs(store, jobs, RunnerConfig(backend="sequential"), "analyze", progress=progress)


def statistics(store: Store, sweep: JobRecord) -> dict[str, Any] | None:
    """The stored statistics of a sweep (keys as ``analysis.STAT_KEYS``), None when its analysis
    job is not done or unreadable."""
    rec = store.record(schemas.ANALYSIS.name, analysis_spec(sweep).key)
    if rec is None:
        return None
    try:
        row = store.read_table(rec, "statistics").to_pylist()[0]
    except (StoreError, IndexError):
        return None
    return {k: row[k] for k in analysis.STAT_KEYS}


def failure(store: Store, sweep: JobRecord) -> str:
    """The recorded error of a sweep's analysis job ('' if none)."""
    return store.failure_message(analysis_spec(sweep))
