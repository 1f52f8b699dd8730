"""The calibration jobs: the study's free-run data imported, and one CMA-ES fit per morphology.

- study-free-runs: the study's published free-run measures of its 36 robots
  (``legacy.load_study_free_runs``, which reads ``legacy.CALIBRATION_STEMS`` and
  nothing else), as two tables;
- calibrate (per morphology and round): CMA-ES (pymoo's ``SimpleCMAES`` on the
  ``cma`` package) over the config's search space in the unit cube, each
  candidate scored by ``calibration.evaluate`` on the free runs of that
  morphology's 18 robots, the other morphology's body held at its latest
  calibrated (or default) value; checkpointed after every generation and
  resumed bit for bit like evolution.

The order ``calibration.order`` × ``rounds`` is a chain: each job's input is
the previous one, whose best body it holds fixed as the other morphology's.

The search's problem (unit cube ↔ body overrides, the candidates' scores) is in
``calibration_problem``; ``coro calibrate``'s loop, ``--check`` and the calibrated
config it writes are in ``calibration_run``.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa

from coroboree.config import ExperimentConfig
from coroboree.errors import CoroError
from coroboree.method.calibration import DEFAULT_WEIGHTS, run_candidate
from coroboree.method.evolution.problems import Runner
from coroboree.pipeline.calibration.problem import (
    CalibrationProblem,
    candidate_task,
    robot_decay,
    start_point,
)
from coroboree.pipeline.jobs import Progress
from coroboree.robot.bodies.registry import body_from_key, body_params, params_dict
from coroboree.robot.control.params import seconds_to_frames
from coroboree.robot.morphology import MORPHOLOGY_NAMES
from coroboree.seeds import derive_seed
from coroboree.store import schemas
from coroboree.store.store import JobSpec, Store, job_spec
from coroboree.study.legacy import StudyFreeRuns

MORPHS = MORPHOLOGY_NAMES


# --- the study's free-run data ------------------------------------------------------------


def study_free_spec(digests: dict[str, str]) -> JobSpec:
    return job_spec(schemas.STUDY_FREE_RUNS, {"files": dict(sorted(digests.items()))})


def import_study_free_runs(path: Path, store: Store) -> JobSpec:
    """Import the study's free-run measures (a pure import: nothing is simulated)."""
    from coroboree.study.legacy import load_study_free_runs

    study = load_study_free_runs(Path(path))
    spec = study_free_spec(study.digests)
    if store.status(spec) != "done":
        rows = [
            {
                "robot_id": r,
                "morphology": r.split("_")[0],
                "mean_input": study.mean_input[r],
                "free_period_s": study.free_period_s[r],
                "free_height": study.free_height[r],
            }
            for r in study.robot_ids
        ]
        pairs = [
            {"teacher": t, "learner": lr, "d_free_target": v}
            for (t, lr), v in sorted(study.d_free_target.items())
        ]
        store.write_job(
            spec,
            {
                "robots": schemas.table_from_rows(rows, schemas.STUDY_FREE),
                "free_target": schemas.table_from_rows(pairs, schemas.STUDY_FREE_TARGET),
            },
            info={"source": str(path)},
        )
    return spec


def load_study_targets(store: Store, key: str) -> StudyFreeRuns:
    """The study's free-run measures from their imported job (``legacy.StudyFreeRuns``)."""
    rec = store.record(schemas.STUDY_FREE_RUNS.name, key)
    if rec is None:
        raise CoroError(f"the study's free-run data ({key[:12]}) is not in the store")
    rows = store.read_table(rec, "robots").to_pylist()
    pairs = store.read_table(rec, "free_target").to_pylist()
    return StudyFreeRuns(
        tuple(r["robot_id"] for r in rows),
        {r["robot_id"]: r["mean_input"] for r in rows},
        {r["robot_id"]: r["free_period_s"] for r in rows},
        {r["robot_id"]: r["free_height"] for r in rows},
        {(p["teacher"], p["learner"]): p["d_free_target"] for p in pairs},
        dict(rec.params["files"]),
    )


# --- specs --------------------------------------------------------------------------------


def calibrate_spec(
    cfg: ExperimentConfig,
    morphology: str,
    round_: int,
    robots_key: str,
    study_key: str,
    other_body: dict[str, Any],
    previous: str | None,
) -> JobSpec:
    c = cfg.calibration
    space = c.space(morphology)
    if not space:
        raise CoroError(f"calibration.{morphology}: the search space is empty")
    inputs = {"robots": robots_key, "study": study_key}
    if previous is not None:
        inputs["previous"] = previous
    return job_spec(
        schemas.CALIBRATE,
        {
            "morphology": morphology,
            "round": round_,
            "space": {k: list(v) for k, v in space.items()},
            "weights": {**DEFAULT_WEIGHTS, **{k: float(v) for k, v in c.weights.items()}},
            "population": c.population,
            "generations": c.generations,
            "sigma": c.sigma,
            "n_frames": seconds_to_frames(c.seconds),
            "drive": cfg.protocol.drive,
            "evaluations": c.evaluations,
            "seed": derive_seed(cfg.seed, "calibrate", morphology, round_),
            "other_body": other_body,
        },
        inputs=inputs,
    )


def best_of(store: Store, spec: JobSpec) -> dict[str, Any] | None:
    """The best row of a done calibrate job, or None."""
    rec = store.record(spec.kind, spec.key)
    if rec is None:
        return None
    return store.read_table(rec, "best").to_pylist()[0]


# --- computing ----------------------------------------------------------------------------


def _robots(store: Store, key: str) -> list[dict[str, Any]]:
    rec = store.record(schemas.LEGACY_ROBOTS.name, key)
    if rec is None:
        raise CoroError(f"the study's robots ({key[:12]}) are not in the store")
    return store.read_table(rec, "robots").to_pylist()


def _other_runs(spec: JobSpec, store: Store, runner: Runner) -> tuple[Any, ...]:
    """The study's targets, its robots' rows, and the other morphology's free runs on its
    body held fixed (``other_body``): what every candidate of ``spec`` is scored with."""
    p = spec.params
    other = next(m for m in MORPHS if m != p["morphology"])
    study = load_study_targets(store, spec.inputs["study"])
    rows = [r for r in _robots(store, spec.inputs["robots"]) if r["robot_id"] in study.mean_input]
    decays = tuple(robot_decay(r) for r in rows)
    other_rows = [r for r in rows if r["morphology"] == other]
    other_body = body_from_key(other, p["other_body"])
    task = candidate_task(other_body, other_rows, p["n_frames"], p["drive"], p["seed"], 1, decays)
    (others,) = runner(run_candidate, [task])
    return study, rows, others


def _cmaes_run(
    spec: JobSpec, store: Store, problem: CalibrationProblem, resume: bool, progress: Progress
) -> Any:
    """The job's CMA-ES run (``EvolutionRun``), resumed from its checkpoint with ``resume``;
    it writes each generation's candidates and its state as checkpoints."""
    import io

    import pyarrow.parquet as pq
    from pymoo.algorithms.soo.nonconvex.cmaes import SimpleCMAES

    from coroboree.method.evolution.driver import EvolutionRun
    from coroboree.method.evolution.operators import generation_termination

    p = spec.params
    state = store.checkpoint_dir(spec.kind, spec.key) / "state.pkl"
    label = f"calibrate {p['morphology']} round {p['round']}"

    def on_generation(gen: int, data: bytes, X: np.ndarray, F: np.ndarray) -> None:
        buf = io.BytesIO()
        pq.write_table(pa.Table.from_pylist(problem.history, schema=schemas.CANDIDATES), buf)
        problem.history.clear()
        store.write_checkpoint(spec.kind, spec.key, f"gen_{gen:05d}.parquet", buf.getvalue())
        store.write_checkpoint(spec.kind, spec.key, "state.pkl", data)

    def on_progress(done: int, total: int, best: tuple[float, ...]) -> None:
        progress.evaluations(label, done, total, tuple(-b for b in best))

    if resume and state.exists():
        return EvolutionRun.from_checkpoint(
            state, problem, on_generation=on_generation, on_progress=on_progress
        )
    store.clear_checkpoints(spec.kind, spec.key)
    algorithm = SimpleCMAES(
        sigma=p["sigma"],
        opts={"popsize": p["population"], "verbose": -9},
        x0=start_point(p["morphology"], problem.space),
    )
    return EvolutionRun(
        problem,
        algorithm,
        generation_termination(p["generations"]),
        p["seed"],
        on_generation=on_generation,
        on_progress=on_progress,
    )


def _best_table(morph: str, candidates: pa.Table) -> pa.Table:
    """The candidate with the least loss as the job's ``best`` table (its whole body too)."""
    best_i = int(np.argmin(candidates["loss"].to_numpy()))
    best = candidates.slice(best_i, 1).to_pylist()[0]
    body = body_params(morph, json.loads(best["overrides"]))
    return schemas.table_from_rows(
        [
            {
                "morphology": morph,
                "overrides": best["overrides"],
                "body": json.dumps(params_dict(body), sort_keys=True),
                "loss": best["loss"],
                "terms": best["terms"],
                "targets": best["targets"],
                "evaluations": candidates.num_rows,
            }
        ],
        schemas.CALIBRATED,
    )


def compute_calibrate(
    spec: JobSpec, store: Store, *, runner: Runner, resume: bool, progress: Progress
) -> dict[str, pa.Table]:
    """A calibrate job: CMA-ES over the space, checkpointed after every generation."""
    import pyarrow.parquet as pq

    study, rows, others = _other_runs(spec, store, runner)
    problem = CalibrationProblem(spec, study, rows, others, runner)
    result = _cmaes_run(spec, store, problem, resume, progress).run()
    folder = store.checkpoint_dir(spec.kind, spec.key)
    candidates = pa.concat_tables(
        [pq.read_table(folder / f"gen_{g:05d}.parquet") for g in range(1, result.generations + 1)]
    )
    logbook = pa.Table.from_pylist(
        [
            {k: e[k] for k in ("generation", "evaluations", "min", "median", "max")}
            for e in result.logbook
        ],
        schema=schemas.LOGBOOK,
    )
    best = _best_table(spec.params["morphology"], candidates)
    return {"candidates": candidates, "logbook": logbook, "best": best}


# --- the chain -----------------------------------------------------------------------------


def calibration_chain(
    cfg: ExperimentConfig, store: Store, robots_key: str, study_key: str, only: str | None = None
) -> list[JobSpec]:
    """The calibrate jobs of a config in order, as far as the store lets them be known.

    only: calibrate just that morphology (the other keeps its default body in the fit).
    """
    c = cfg.calibration
    order = (only,) if only else c.order
    bodies = {m: params_dict(body_params(m)) for m in MORPHS}
    out: list[JobSpec] = []
    previous = None
    for round_ in range(1, c.rounds + 1):
        for morph in order:
            other = next(m for m in MORPHS if m != morph)
            spec = calibrate_spec(
                cfg, morph, round_, robots_key, study_key, bodies[other], previous
            )
            out.append(spec)
            best = best_of(store, spec)
            if best is None:
                return out
            bodies[morph] = json.loads(best["body"])
            previous = spec.key
    return out


def calibrated_overrides(store: Store, chain: list[JobSpec]) -> dict[str, dict[str, Any]]:
    """Per morphology the overrides of its latest done calibrate job of the chain."""
    out = {}
    for spec in chain:
        best = best_of(store, spec)
        if best is not None:
            out[spec.params["morphology"]] = json.loads(best["overrides"])
    return out
