"""The legacy-import jobs: the study's published robots and pair sweeps, as store tables.

``coroboree.study.legacy`` parses the files; this module turns them into one
``legacy-robots`` job and one ``legacy-pairs`` job per Γ. Every table is built
before any is written, so a failure leaves the store as it was.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pyarrow as pa

from coroboree.store import schemas
from coroboree.store.store import JobSpec, Store, job_spec
from coroboree.study.legacy import LegacyRobot, LegacySweep, load_robots, load_sweeps
from coroboree.study.paper import PAPER_GAMMA


@dataclass(frozen=True)
class ImportResult:
    """Which jobs an import wrote and which it found done already."""

    robots_key: str
    n_robots: int
    sweeps: tuple[tuple[float, str], ...]
    written: tuple[str, ...]
    skipped: tuple[str, ...]


def _robot_rows(robots: list[LegacyRobot]) -> list[dict[str, Any]]:
    return [
        {
            "robot_id": r.robot_id,
            "morphology": r.morphology,
            "origin": "legacy",
            "source": r.source,
            "run": r.run,
            "objective": None,
            "cpg_body": list(r.cpg_body),
            "filter": list(r.filter),
            "base_period": r.base_period,
            "base_period_unit": r.base_period_unit,
        }
        for r in robots
    ]


def _pair_rows(sweep: LegacySweep, morph: dict[str, str]) -> list[dict[str, Any]]:
    rows = []
    ids = sweep.robot_ids
    for ti, teacher in enumerate(ids):
        for li, learner in enumerate(ids):
            if ti == li:
                continue
            row: dict[str, Any] = {
                "teacher": teacher,
                "learner": learner,
                "teacher_morphology": morph[teacher],
                "learner_morphology": morph[learner],
                "gamma": sweep.gamma,
            }
            for column, matrix in sweep.matrices.items():
                row[column] = matrix[ti][li]
            row["status"] = "learned" if row.get("d_learn_free") is not None else "no_delays"
            rows.append(row)
    return rows


def legacy_robots_spec(digests: dict[str, str]) -> JobSpec:
    return job_spec(schemas.LEGACY_ROBOTS, {"files": dict(sorted(digests.items()))})


def legacy_pairs_spec(sweep: LegacySweep, robots_key: str) -> JobSpec:
    return job_spec(
        schemas.LEGACY_PAIRS,
        {
            "gamma": sweep.gamma,
            "sweep": sweep.sweep_number,
            "files": dict(sorted(sweep.digests.items())),
        },
        inputs={"robots": robots_key},
    )


@dataclass(frozen=True)
class ImportJob:
    """One job of an import: its spec, its table's name and how to build the table."""

    spec: JobSpec
    table: str
    build: Callable[[], pa.Table]
    rows: int  # the table's rows (robots, or pairs)


def import_jobs(path: Path) -> list[ImportJob]:
    """The jobs importing the study's folder ``path``: its robots, then one per sweep (keys
    from the files' digests, so they are known before anything is written)."""
    robots, digests = load_robots(path)
    sweeps = load_sweeps(path, robots)
    robots_spec = legacy_robots_spec(digests)
    jobs = [
        ImportJob(
            robots_spec,
            "robots",
            lambda: schemas.table_from_rows(_robot_rows(robots), schemas.ROBOTS),
            len(robots),
        )
    ]
    morph = {r.robot_id: r.morphology for r in robots}
    for sweep in sweeps:
        jobs.append(
            ImportJob(
                legacy_pairs_spec(sweep, robots_spec.key),
                "pairs",
                lambda s=sweep: schemas.table_from_rows(_pair_rows(s, morph), schemas.PAIRS),
                len(sweep.robot_ids) * (len(sweep.robot_ids) - 1),
            )
        )
    return jobs


def import_specs(path: Path) -> list[JobSpec]:
    """The specs of :func:`import_jobs` (what ``coro status`` lists for an import)."""
    return [job.spec for job in import_jobs(path)]


def compute_import(spec: JobSpec, store: Store, *, path: Path) -> dict[str, pa.Table]:
    """One import job (``legacy-robots`` or ``legacy-pairs``) from the study's folder ``path``."""
    for job in import_jobs(path):
        if job.spec.key == spec.key:
            return {job.table: job.build()}
    raise RuntimeError(f"the study's folder {path} no longer gives the job {spec.key[:12]}")


def import_legacy(path: Path, store: Store) -> ImportResult:
    """Import the study's published robots and pair sweeps; does no work when already done."""
    jobs = import_jobs(path)
    # Build every table before writing any, so a failure leaves the store as it was.
    built = [(job, job.build()) for job in jobs if store.status(job.spec) != "done"]
    written = []
    for job, table in built:
        store.write_job(job.spec, {job.table: table}, info={"source": str(path)})
        written.append(job.spec.key)
    skipped = tuple(job.spec.key for job in jobs if job.spec.key not in written)
    sweeps = tuple((job.spec.params["gamma"], job.spec.key) for job in jobs[1:])
    return ImportResult(jobs[0].spec.key, jobs[0].rows, sweeps, tuple(written), skipped)


def import_robots(path: Path, store: Store) -> str:
    """Import only the study's 36 robots (their genotype files; no pair table is read).

    Returns the legacy-robots job key (the same job ``import_legacy`` writes).
    """
    robots, digests = load_robots(path)
    spec = legacy_robots_spec(digests)
    if store.status(spec) != "done":
        table = schemas.table_from_rows(_robot_rows(robots), schemas.ROBOTS)
        store.write_job(spec, {"robots": table}, info={"source": str(path)})
    return spec.key


def study_pairs(store: Store, gamma: float = PAPER_GAMMA) -> Any:
    """The study's published pair table at Γ (a DataFrame), or None when it is not imported."""
    for rec in store.iter_records(schemas.LEGACY_PAIRS.name):
        if rec.params.get("gamma") == gamma:
            return store.read_table(rec, "pairs").to_pandas()
    return None


def study_robot_ids(store: Store) -> list[str] | None:
    """The study's kept robots (mean input as a teacher > FOOT_DRAGGER_INPUT in its own published table)."""
    from coroboree.method.statistics.analysis import kept_robots

    df = study_pairs(store)
    return None if df is None else kept_robots(df)


def study_teacher_inputs(store: Store) -> dict[str, float] | None:
    """Each robot's published mean input as a teacher (mean over its learners)."""
    df = study_pairs(store)
    if df is None:
        return None
    return {str(k): float(v) for k, v in df.groupby("teacher")["mean_input"].mean().items()}
