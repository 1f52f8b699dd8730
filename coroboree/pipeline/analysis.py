"""analysis jobs: METHOD §7's statistics of one pair sweep and its per-robot aggregates.

One job per sweep (ours or the study's published one) and bootstrap setting; its input is
the sweep's key, so a new sweep gets a new analysis and a change of the analysis code (a
version bump of ``schemas.ANALYSIS``) reruns the analyses only. Besides the statistics and the
per-robot aggregates it holds the finding decomposed, the crossed bootstrap's intervals and the
crossed random-effects model (``method.inference``; tables ``decomposition``, ``bootstrap``,
``intervals``, ``mixed_model``); the bootstrap's draws and seed are parameters, so another
``coro analyze --draws/--seed`` is another job. ``coro analyze``, ``coro report`` and
``coro sql`` read its tables.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import pyarrow as pa

from coroboree.config import RunnerConfig
from coroboree.method.statistics import analysis, inference
from coroboree.pipeline.jobs import SILENT, Job, Progress, RunReport, run_jobs
from coroboree.store import schemas
from coroboree.store.store import JobRecord, JobSpec, Store, StoreError, job_spec

#: The inference tables of the analysis job (``inference.TABLES``) and their schemas.
INFERENCE_TABLES = {
    "decomposition": schemas.SWEEP_DECOMPOSITION,
    "bootstrap": schemas.SWEEP_BOOTSTRAP,
    "intervals": schemas.SWEEP_INTERVALS,
    "mixed_model": schemas.SWEEP_MIXED_MODEL,
}


def analysis_spec(sweep: JobRecord, draws: int = inference.DEFAULT_DRAWS, seed: int = 0) -> JobSpec:
    """The analysis job of a sweep job (``pair-sweep`` or ``legacy-pairs``) with ``draws``
    crossed-bootstrap replicates drawn from ``seed``."""
    return job_spec(
        schemas.ANALYSIS,
        {
            "sweep_kind": sweep.kind,
            "foot_dragger_input": analysis.FOOT_DRAGGER_INPUT,
            "bootstrap_draws": int(draws),
            "bootstrap_seed": int(seed),
        },
        inputs={"sweep": sweep.key},
    )


def compute_analysis(spec: JobSpec, store: Store) -> dict[str, pa.Table]:
    """The statistics row, the per-robot aggregates and the inference tables of the input
    sweep. A sweep table the inference cannot read as one sweep gets a decomposition row with
    the reason and empty inference tables, not a failed job."""
    kind = spec.params["sweep_kind"]
    rec = store.record(kind, spec.inputs["sweep"])
    if rec is None:
        raise RuntimeError(f"the {kind} job {spec.inputs['sweep'][:12]} is not done")
    pairs = store.read_table(rec, "pairs").to_pandas()
    threshold = float(spec.params["foot_dragger_input"])
    stats = analysis.sweep_statistics(pairs, threshold)
    sweep = {"sweep_kind": kind, "sweep_key": rec.key}
    robots = analysis.robot_aggregates(pairs, threshold)
    try:
        summary = inference.inference_summary(
            pairs,
            seed=int(spec.params["bootstrap_seed"]),
            draws=int(spec.params["bootstrap_draws"]),
            threshold=threshold,
        )
    except inference.InferenceError as exc:
        summary = inference.not_computed(str(exc))
    rows = inference.summary_rows(summary)
    return {
        "statistics": schemas.table_from_rows([{**sweep, **stats}], schemas.SWEEP_STATISTICS),
        "robots": schemas.table_from_rows(
            robots.astype(object).where(robots.notna(), None).to_dict("records"),
            schemas.ROBOT_AGGREGATES,
        ),
        **{
            table: schemas.table_from_rows([{**sweep, **r} for r in rows[table]], schema)
            for table, schema in INFERENCE_TABLES.items()
        },
    }


def run_analyses(
    store: Store,
    sweeps: Iterable[JobRecord],
    progress: Progress = SILENT,
    draws: int = inference.DEFAULT_DRAWS,
    seed: int = 0,
) -> RunReport:
    """Run the analysis job (``draws``, ``seed``) of every sweep that has none yet (in this
    process: they are cheap, about a second for a 930-pair sweep)."""
    jobs = [
        Job(analysis_spec(rec, draws, seed), compute_analysis, f"{rec.kind} {rec.key[:12]}")
        for rec in sweeps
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


def inference_summary(
    store: Store, sweep: JobRecord, draws: int = inference.DEFAULT_DRAWS, seed: int = 0
) -> dict[str, Any] | None:
    """The stored inference of a sweep (``inference.summary_from_rows``: the shape of
    ``inference.inference_summary``, wall times None), None when its analysis job with these
    ``draws`` and ``seed`` is not done or unreadable."""
    rec = store.record(schemas.ANALYSIS.name, analysis_spec(sweep, draws, seed).key)
    if rec is None:
        return None
    try:
        rows = {t: store.read_table(rec, t).to_pylist() for t in INFERENCE_TABLES}
        return inference.summary_from_rows(rows)
    except (StoreError, KeyError, ValueError):
        return None


def failure(
    store: Store, sweep: JobRecord, draws: int = inference.DEFAULT_DRAWS, seed: int = 0
) -> str:
    """The recorded error of a sweep's analysis job ('' if none)."""
    return store.failure_message(analysis_spec(sweep, draws, seed))


def inference_or_reason(
    store: Store, sweep: JobRecord, draws: int = inference.DEFAULT_DRAWS, seed: int = 0
) -> dict[str, Any]:
    """:func:`inference_summary`, or ``inference.not_computed`` with the reason: the first line
    of its analysis job's recorded error, else that the job is not readable."""
    found = inference_summary(store, sweep, draws, seed)
    if found is not None:
        return found
    why = failure(store, sweep, draws, seed).splitlines()
    return inference.not_computed(
        f"its analysis job failed: {why[0]}" if why else "its analysis job is not readable"
    )
