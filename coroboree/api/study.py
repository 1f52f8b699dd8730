"""The study's published data and the statistics of every pair sweep (coro import-legacy, coro analyze)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from coroboree.errors import CoroError
from coroboree.method import analysis
from coroboree.pipeline.jobs import SILENT, Progress
from coroboree.pipeline.legacy_import import ImportResult
from coroboree.store import schemas
from coroboree.store.store import JobRecord, Store


def import_legacy(path: Path, store: Store) -> ImportResult:
    """Import the study's published robots and pair sweeps; does no work when already done."""
    from coroboree.pipeline.legacy_import import import_legacy as run_import

    return run_import(Path(path), store)


# --- analysis ---------------------------------------------------------------------------


def pair_sweeps(store: Store) -> list[tuple[JobRecord, pd.DataFrame]]:
    """Every pair sweep table in the store (the study's and ours), with its job record."""
    out = []
    for kind in schemas.SWEEP_KINDS:
        for rec in store.iter_records(kind.name):
            out.append((rec, store.read_table(rec, "pairs").to_pandas()))
    return out


@dataclass(frozen=True)
class SweepStats:
    """The statistics of one sweep, the job they came from, the config that made it (ours)
    and which robots it used (in words; ``study_robots``: over the study's own)."""

    kind: str
    key: str
    stats: dict[str, Any]
    config: str = ""
    robots: str = ""
    study_robots: bool = False


def analyze(store: Store, progress: Progress = SILENT) -> list[SweepStats]:
    """METHOD §7's statistics for every pair sweep in the store, ordered by kind, config and Γ.

    Read from each sweep's analysis job; a sweep without one gets it (run once, stored).
    """
    from coroboree.pipeline import analysis as analysis_jobs
    from coroboree.report.replication import over_study_robots, robot_set_label

    sweeps = pair_sweeps(store)
    if not sweeps:
        raise CoroError(
            f"no pair sweeps in the store {store.root} (run 'coro import-legacy' or 'coro pairs')"
        )
    analysis_jobs.run_analyses(store, [rec for rec, _ in sweeps], progress)
    legacy = [df for rec, df in sweeps if rec.kind == schemas.LEGACY_PAIRS.name]
    study_ids = analysis.kept_robots(legacy[0]) if legacy else None
    results = []
    for rec, df in sweeps:
        stats = analysis_jobs.statistics(store, rec)
        if stats is None:
            why = analysis_jobs.failure(store, rec) or "its analysis job is not readable"
            raise CoroError(f"the analysis of {rec.kind} {rec.key[:12]} failed: {why}")
        is_legacy = rec.kind == schemas.LEGACY_PAIRS.name
        results.append(
            SweepStats(
                rec.kind,
                rec.key,
                stats,
                str(rec.done.get("info", {}).get("config", "")),
                robot_set_label(df, study_ids),
                is_legacy or over_study_robots(df, study_ids),
            )
        )
    return sorted(results, key=lambda r: (r.kind, r.config, r.stats["gamma"], r.key))
