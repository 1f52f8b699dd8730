"""The legacy-import jobs: the study's published robots and pair sweeps, as store tables.

``coroboree.study.legacy`` parses the files; this module turns them into one
``legacy-robots`` job and one ``legacy-pairs`` job per Γ. Every table is built
before any is written, so a failure leaves the store as it was.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from coroboree.store import schemas
from coroboree.store.store import JobSpec, Store, job_spec
from coroboree.study.legacy import LegacyRobot, LegacySweep, load_robots, load_sweeps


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


def import_legacy(path: Path, store: Store) -> ImportResult:
    """Import the study's published robots and pair sweeps; does no work when already done."""
    robots, digests = load_robots(path)
    sweeps = load_sweeps(path, robots)
    robots_spec = legacy_robots_spec(digests)
    jobs: list[tuple[JobSpec, Any]] = [
        (robots_spec, lambda: schemas.table_from_rows(_robot_rows(robots), schemas.ROBOTS))
    ]
    morph = {r.robot_id: r.morphology for r in robots}
    sweep_keys = []
    for sweep in sweeps:
        spec = legacy_pairs_spec(sweep, robots_spec.key)
        sweep_keys.append((sweep.gamma, spec.key))
        jobs.append(
            (spec, lambda s=sweep: schemas.table_from_rows(_pair_rows(s, morph), schemas.PAIRS))
        )
    # Build every table before writing any, so a failure leaves the store as it was.
    todo = [(spec, build) for spec, build in jobs if store.status(spec) != "done"]
    built = [(spec, build()) for spec, build in todo]
    written = []
    for spec, table in built:
        name = "robots" if spec.kind == schemas.LEGACY_ROBOTS.name else "pairs"
        store.write_job(spec, {name: table}, info={"source": str(path)})
        written.append(spec.key)
    skipped = tuple(spec.key for spec, _ in jobs if spec.key not in written)
    return ImportResult(robots_spec.key, len(robots), tuple(sweep_keys), tuple(written), skipped)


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


def study_pairs(store: Store, gamma: float = 10.0) -> Any:
    """The study's published pair table at Γ (a DataFrame), or None when it is not imported."""
    for rec in store.iter_records(schemas.LEGACY_PAIRS.name):
        if rec.params.get("gamma") == gamma:
            return store.read_table(rec, "pairs").to_pandas()
    return None


def study_robot_ids(store: Store) -> list[str] | None:
    """The study's kept robots (mean input as a teacher > 0.5 in its own published table)."""
    from coroboree.method.analysis import kept_robots

    df = study_pairs(store)
    return None if df is None else kept_robots(df)


def study_teacher_inputs(store: Store) -> dict[str, float] | None:
    """Each robot's published mean input as a teacher (mean over its learners)."""
    df = study_pairs(store)
    if df is None:
        return None
    return {str(k): float(v) for k, v in df.groupby("teacher")["mean_input"].mean().items()}
