"""Pair sweeps: the one gathering of every sweep in a store (with its analysis job run and its
robot set in words), and the one "run the pair jobs, then the job that gathers them, then look
it up" that ``coro pairs``, ``coro pairs --teachers-wav`` and the benches share.

``coro analyze`` and ``coro report`` both read :func:`store_sweeps`; the report draws what it
is handed and runs no job.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import pandas as pd

from coroboree.config import RunnerConfig
from coroboree.method.statistics import analysis
from coroboree.method.statistics.replicates import replicate_summary
from coroboree.pipeline import analysis as analysis_jobs
from coroboree.pipeline.jobs import SILENT, Job, Progress, RunReport, run_jobs
from coroboree.pipeline.social.pairs import (
    compute_pair,
    compute_sweep,
    sweep_pair_keys,
    telling_trace_jobs,
)
from coroboree.store import schemas
from coroboree.store.store import JobRecord, Store, StoreError
from coroboree.store.sweep import Sweep, replicate_sets, study_minimum
from coroboree.study.paper import PAPER_GAMMA

if TYPE_CHECKING:
    from coroboree.config import ExperimentConfig
    from coroboree.pipeline.plan import PairJobSpec

SWEEP_KINDS = tuple(k.name for k in schemas.SWEEP_KINDS)


# --- the robots of a sweep, in words -----------------------------------------------------------


def robot_ids(pairs: pd.DataFrame) -> set[str]:
    """Every robot of a sweep's table, as a teacher or a learner."""
    return set(pairs["teacher"].astype(str)) | set(pairs["learner"].astype(str))


def robot_set_label(pairs: pd.DataFrame, study_ids: Sequence[str] | None) -> str:
    """Which robots a sweep used, in words."""
    ids = robot_ids(pairs)
    kept = set(analysis.kept_robots(pairs)) if "mean_input" in pairs else ids
    if study_ids and ids <= set(study_ids):
        extra = (
            f", {len(ids) - len(kept)} of them foot-draggers here" if len(kept) < len(ids) else ""
        )
        return f"the study's robots ({len(ids)} of its {len(study_ids)}{extra})"
    if all(i.startswith(("quad_", "hex_")) and i.split("_")[1].isdigit() for i in ids):
        return f"{len(ids)} of the study's 36 robots, {len(kept)} kept"
    return f"{len(ids)} robots of this project ({', '.join(sorted(ids)[:3])}, …)"


def over_study_robots(pairs: pd.DataFrame, study_ids: Sequence[str] | None) -> bool:
    """Whether a sweep's robots are the study's own (at least two thirds of its kept robots)."""
    if not study_ids:
        return False
    ids = robot_ids(pairs)
    return ids <= set(study_ids) and len(ids) >= study_minimum(len(study_ids))


def study_subset(pairs: pd.DataFrame, study_ids: Sequence[str] | None) -> bool:
    """Whether a sweep's robots are some of the study's own, too few to be compared with it."""
    return (
        bool(study_ids)
        and robot_ids(pairs) <= set(study_ids or ())
        and not over_study_robots(pairs, study_ids)
    )


# --- gathering the sweeps of a store -----------------------------------------------------------


def sweep_gamma(rec: JobRecord, pairs: pd.DataFrame) -> float:
    """A sweep's Γ (1/s): the first in its table, else its job parameter (NaN if neither)."""
    gammas = pairs["gamma"].dropna().unique() if len(pairs) else []
    return float(gammas[0]) if len(gammas) else float(rec.params.get("gamma", np.nan))


def read_sweeps(
    store: Store, skip_unreadable: bool = True
) -> tuple[list[tuple[JobRecord, pd.DataFrame]], list[str]]:
    """Every pair sweep table in the store (the study's first, then ours), with its record;
    with ``skip_unreadable`` an unreadable table costs only its sweep (a note says so), else
    its ``StoreError`` is raised."""
    sweeps, notes = [], []
    for kind in SWEEP_KINDS:
        for rec in store.iter_records(kind):
            try:
                sweeps.append((rec, store.read_table(rec, "pairs").to_pandas()))
            except StoreError as exc:
                if not skip_unreadable:
                    raise
                notes.append(f"{kind} {rec.key[:12]} left out: {exc}")
    return sweeps, notes


def study_robot_ids(sweeps: Sequence[tuple[JobRecord, pd.DataFrame]]) -> list[str] | None:
    """The study's kept robots, from its published Γ = 10 sweep (the first by key), or None."""
    published = sorted(
        (
            (rec.key, df)
            for rec, df in sweeps
            if rec.kind == schemas.LEGACY_PAIRS.name
            and np.isclose(sweep_gamma(rec, df), PAPER_GAMMA)
        ),
        key=lambda kd: kd[0],
    )
    return analysis.kept_robots(published[0][1]) if published else None


def store_sweeps(
    store: Store, skip_unreadable: bool = True, progress: Progress = SILENT
) -> tuple[list[Sweep], list[str]]:
    """Every pair sweep of the store in the store's order, its analysis job run where it has
    none (in this process), its robot set labelled; and notes on the sweeps left out."""
    read, notes = read_sweeps(store, skip_unreadable)
    if read:
        analysis_jobs.run_analyses(store, [rec for rec, _ in read], progress)
    study_ids = study_robot_ids(read)
    out = []
    for rec, df in read:
        stats = analysis_jobs.statistics(store, rec)
        error = analysis_jobs.failure(store, rec) if stats is None else ""
        legacy = rec.kind == schemas.LEGACY_PAIRS.name
        label = robot_set_label(df, study_ids)
        study = legacy or over_study_robots(df, study_ids)
        subset = not legacy and study_subset(df, study_ids)
        found = analysis_jobs.inference_or_reason(store, rec)
        gamma = sweep_gamma(rec, df)
        n_study = len(study_ids or ())
        sweep = Sweep(rec, df, gamma, stats, error, label, study, found)
        out.append(dataclasses.replace(sweep, study_subset=subset, n_study=n_study))
    return out, notes


def pair_keys_by_sweep(
    store: Store, sweeps: Sequence[Sweep]
) -> dict[str, dict[tuple[str, str], str]]:
    """Per sweep of ours (by key): (teacher, learner) → pair-job key (where the report finds
    the pairs' traces)."""
    return {s.rec.key: sweep_pair_keys(store, s.rec) for s in sweeps if not s.legacy}


# --- run the pairs, then the sweep -------------------------------------------------------------


@dataclass(frozen=True)
class SweepRun:
    """Pair jobs and the job gathering them: the pairs' report, and the gathering job's
    record (None while a pair is missing or when it failed)."""

    report: RunReport
    record: JobRecord | None


def run_gathering(store: Store, runner: RunnerConfig, job: Job, desc: str) -> JobRecord | None:
    """Run the job gathering done pair jobs (a sweep, a sound sweep, a round) unless it is done;
    its record, None when it failed."""
    run_jobs(store, [job], runner, desc)
    return store.record(job.spec.kind, job.spec.key)


def run_pairs_then_gather(
    store: Store,
    runner: RunnerConfig,
    pairs: Sequence[Job],
    gathering: Callable[[], Job],
    desc: str,
    gathering_desc: str = "sweep",
    retry_failed: bool = True,
    progress: Progress = SILENT,
) -> SweepRun:
    """Run the pair jobs, then (when every one is done) the job ``gathering()`` makes, then look
    it up."""
    rep = run_jobs(store, pairs, runner, desc, retry_failed=retry_failed, progress=progress)
    if not rep.ok:
        return SweepRun(rep, None)
    return SweepRun(rep, run_gathering(store, runner, gathering(), gathering_desc))


@dataclass(frozen=True)
class PairSweepRun:
    """One Γ of ``coro pairs``: the pair jobs' report, the sweep's record (None if incomplete)
    and the report of its telling pairs' trace jobs (None without a sweep)."""

    gamma: float
    report: RunReport
    record: JobRecord | None
    traces: RunReport | None


def run_pair_sweep(
    cfg: ExperimentConfig,
    store: Store,
    gamma: float,
    planned: list[PairJobSpec],
    info: dict[str, Any],
    resume: bool = False,
    progress: Progress = SILENT,
) -> PairSweepRun:
    """The planned pair jobs of one Γ (and learned-stage variant), the sweep job gathering them
    (``info``: what its done-record notes) and the trace jobs of its telling pairs."""
    from coroboree.pipeline import plan

    variant = planned[0].spec.params["protocol"].get("learned_stage", "paper") if planned else ""
    at = plan.sweep_label(cfg, gamma, variant)

    def sweep() -> Job:
        return Job(plan.sweep_for(cfg, gamma, planned), compute_sweep, f"sweep {at}", info)

    jobs = [Job(p.spec, compute_pair, p.label) for p in planned]
    run = run_pairs_then_gather(
        store, cfg.runner, jobs, sweep, f"pairs {at}", "sweep", resume, progress
    )
    traces = None
    if run.record is not None:
        jobs = telling_trace_jobs(store, run.record)
        traces = run_jobs(store, jobs, cfg.runner, f"traces {at}", progress=progress)
    return PairSweepRun(gamma, run.report, run.record, traces)


# --- replicates ----------------------------------------------------------------------------


def replicate_summaries(
    found: Sequence[Sweep], inference: Callable[[Sweep], dict[str, Any] | None]
) -> dict[str, dict[str, Any]]:
    """Per set of replicates among ``found`` (``store.sweep.replicate_sets``), by the key of
    its replicate 0: ``replicates.replicate_summary`` of the inference each sweep is given and
    of their tables, with the keys of its replicates (``keys``)."""
    out = {}
    for group in replicate_sets(list(found)):
        summary = replicate_summary([inference(s) for s in group], [s.pairs for s in group])
        out[group[0].rec.key] = {**summary, "keys": [s.rec.key for s in group]}
    return out
