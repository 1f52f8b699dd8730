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
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa

from coroboree.errors import CoroError
from coroboree.method.calibration import (
    DEFAULT_WEIGHTS,
    CandidateTask,
    RobotRun,
    d_free_target,
    evaluate,
    run_candidate,
)
from coroboree.method.evolution.problems import BatchProblem
from coroboree.robot.bodies.registry import body_from_key, body_params, overrides_from, params_dict
from coroboree.robot.control.params import seconds_to_frames
from coroboree.seeds import derive_seed
from coroboree.store import schemas
from coroboree.store.store import JobSpec, Store, job_spec
from coroboree.study.legacy import StudyFreeRuns

MORPHS = ("quad", "hex")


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


def searched(space: dict[str, tuple[float, float]]) -> dict[str, tuple[float, float]]:
    """The parameters CMA-ES moves (low < high); the others are fixed at their value."""
    return {k: v for k, v in space.items() if v[0] < v[1]}


def start_point(morphology: str, space: dict[str, tuple[float, float]]) -> np.ndarray:
    """The default body's values in the unit cube of the searched space (clipped into it)."""
    flat = _flat(params_dict(body_params(morphology)))
    x = [(flat[name] - lo) / (hi - lo) for name, (lo, hi) in searched(space).items()]
    return np.clip(np.array(x, dtype=np.float64), 0.0, 1.0)


def _flat(d: dict[str, Any], prefix: str = "") -> dict[str, float]:
    out: dict[str, float] = {}
    for k, v in d.items():
        name = f"{prefix}{k}"
        if isinstance(v, dict):
            out |= _flat(v, name + ".")
        elif isinstance(v, list):
            out |= {f"{name}.{i}": float(x) for i, x in enumerate(v)}
        elif isinstance(v, int | float) and not isinstance(v, bool):
            out[name] = float(v)
    return out


def decode(morphology: str, space: dict[str, tuple[float, float]], x: np.ndarray) -> dict[str, Any]:
    """The body overrides of a point of the unit cube of the searched space (fixed values too)."""
    values = {name: lo for name, (lo, hi) in space.items() if lo == hi}
    values |= {
        name: lo + float(np.clip(v, 0.0, 1.0)) * (hi - lo)
        for (name, (lo, hi)), v in zip(searched(space).items(), x, strict=True)
    }
    return overrides_from(morphology, values)


def calibrate_spec(
    cfg: Any,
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


def _task(
    body: Any,
    rows: list[dict[str, Any]],
    n_frames: int,
    drive: float,
    seed: int,
    k: int,
    decays: tuple[float, ...],
) -> CandidateTask:
    return CandidateTask(
        body=body,
        robots=tuple(
            (r["robot_id"], r["morphology"], tuple(r["cpg_body"]), tuple(r["filter"])) for r in rows
        ),
        seeds={
            r["robot_id"]: tuple(derive_seed(seed, "free", r["robot_id"], i) for i in range(k))
            for r in rows
        },
        n_frames=n_frames,
        drive=drive,
        decays=decays,
    )


class CalibrationProblem(BatchProblem):
    """CMA-ES's problem: a point of the unit cube → −loss (objectives are maximised).

    Every evaluated candidate is kept in ``history`` (generation, x, overrides,
    loss, terms, targets) for the job's candidates table.
    """

    task_fn = staticmethod(run_candidate)

    def __init__(
        self,
        spec: JobSpec,
        study: StudyFreeRuns,
        rows: list[dict[str, Any]],
        others: dict[str, RobotRun],
        runner: Any,
    ) -> None:
        p = spec.params
        self.space = {k: (float(v[0]), float(v[1])) for k, v in p["space"].items()}
        if not searched(self.space):
            raise CoroError(f"calibration.{p['morphology']}: no parameter has a range to search")
        super().__init__(
            len(searched(self.space)),
            1,
            base_seed=p["seed"],
            runner=runner,
            bounds=(0.0, 1.0),
            vtype=float,
        )
        self.morphology = p["morphology"]
        self.study = study
        self.weights = p["weights"]
        self.n_frames, self.drive, self.k = p["n_frames"], p["drive"], p["evaluations"]
        self.rows = [r for r in rows if r["morphology"] == self.morphology]
        self.decays = tuple(
            float(robot_decay(r)) for r in rows if r["robot_id"] in study.mean_input
        )
        self.all_decays = {r["robot_id"]: robot_decay(r) for r in rows}
        self.others = others
        self.history: list[dict[str, Any]] = []

    def tasks(self, X: np.ndarray, generation: int) -> list[CandidateTask]:
        out = []
        for x in X:
            body = body_params(self.morphology, decode(self.morphology, self.space, x))
            out.append(
                _task(
                    body, self.rows, self.n_frames, self.drive, self.base_seed, self.k, self.decays
                )
            )
        return out

    def objectives_batch(self, X: np.ndarray, generation: int, on_chunk: Any = None) -> np.ndarray:
        tasks = self.tasks(np.asarray(X), generation)
        results = self.runner(run_candidate, tasks)
        F = []
        for i, (x, runs) in enumerate(zip(X, results, strict=True)):
            ev = self.score(runs)
            self.history.append(
                {
                    "generation": generation,
                    "index": i,
                    "x": [float(v) for v in x],
                    "overrides": json.dumps(decode(self.morphology, self.space, x), sort_keys=True),
                    "loss": ev.loss,
                    "terms": json.dumps(ev.terms, sort_keys=True),
                    "targets": json.dumps(ev.targets, sort_keys=True),
                }
            )
            F.append([-ev.loss])
            if on_chunk is not None:
                on_chunk(len(F), np.array(F))
        return np.array(F, dtype=np.float64)

    def score(self, runs: dict[str, RobotRun]) -> Any:
        learners = {**runs, **self.others}
        periods = {r: max(1, run.period) for r, run in runs.items()}  # the authors' convention
        shape = d_free_target(runs, learners, self.all_decays, periods)
        return evaluate(runs, self.study, shape, self.weights)

    def __getstate__(self) -> dict[str, Any]:
        state = super().__getstate__()
        state["history"] = []
        return state


def robot_decay(row: dict[str, Any]) -> float:
    from coroboree.robot.genome import decode_filter

    return decode_filter(row["morphology"], row["filter"]).decay


def compute_calibrate(
    spec: JobSpec, store: Store, *, runner: Any, resume: bool, progress: Any
) -> dict[str, pa.Table]:
    """A calibrate job: CMA-ES over the space, checkpointed after every generation."""
    import io

    import pyarrow.parquet as pq
    from pymoo.algorithms.soo.nonconvex.cmaes import SimpleCMAES

    from coroboree.method.evolution.driver import EvolutionRun
    from coroboree.method.evolution.operators import generation_termination

    p = spec.params
    morph = p["morphology"]
    other = next(m for m in MORPHS if m != morph)
    study = load_study_targets(store, spec.inputs["study"])
    rows = [r for r in _robots(store, spec.inputs["robots"]) if r["robot_id"] in study.mean_input]
    decays = tuple(robot_decay(r) for r in rows)
    other_rows = [r for r in rows if r["morphology"] == other]
    other_body = body_from_key(other, p["other_body"])
    (others,) = runner(
        run_candidate,
        [_task(other_body, other_rows, p["n_frames"], p["drive"], p["seed"], 1, decays)],
    )
    problem = CalibrationProblem(spec, study, rows, others, runner)
    folder = store.checkpoint_dir(spec.kind, spec.key)
    state = folder / "state.pkl"
    label = f"calibrate {morph} round {p['round']}"

    def on_generation(gen: int, data: bytes, X: np.ndarray, F: np.ndarray) -> None:
        buf = io.BytesIO()
        pq.write_table(pa.Table.from_pylist(problem.history, schema=schemas.CANDIDATES), buf)
        problem.history.clear()
        store.write_checkpoint(spec.kind, spec.key, f"gen_{gen:05d}.parquet", buf.getvalue())
        store.write_checkpoint(spec.kind, spec.key, "state.pkl", data)

    def on_progress(done: int, total: int, best: tuple[float, ...]) -> None:
        progress.evaluations(label, done, total, tuple(-b for b in best))

    if resume and state.exists():
        run = EvolutionRun.from_checkpoint(
            state.read_bytes(), problem, on_generation=on_generation, on_progress=on_progress
        )
    else:
        store.clear_checkpoints(spec.kind, spec.key)
        space = problem.space
        algorithm = SimpleCMAES(
            sigma=p["sigma"],
            opts={"popsize": p["population"], "verbose": -9},
            x0=start_point(morph, space),
        )
        run = EvolutionRun(
            problem,
            algorithm,
            generation_termination(p["generations"]),
            p["seed"],
            on_generation=on_generation,
            on_progress=on_progress,
        )
    result = run.run()
    candidates = pa.concat_tables(
        [pq.read_table(folder / f"gen_{g:05d}.parquet") for g in range(1, result.generations + 1)]
    )
    best_i = int(np.argmin(candidates["loss"].to_numpy()))
    best = candidates.slice(best_i, 1).to_pylist()[0]
    body = body_params(morph, json.loads(best["overrides"]))
    logbook = pa.Table.from_pylist(
        [
            {k: e[k] for k in ("generation", "evaluations", "min", "median", "max")}
            for e in result.logbook
        ],
        schema=schemas.LOGBOOK,
    )
    best_table = schemas.table_from_rows(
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
    return {"candidates": candidates, "logbook": logbook, "best": best_table}


# --- the chain, and the calibrated config --------------------------------------------------


def calibration_chain(
    cfg: Any, store: Store, robots_key: str, study_key: str, only: str | None = None
) -> list[JobSpec]:
    """The calibrate jobs of a config in order, as far as the store lets them be known.

    only: calibrate just that morphology (the other keeps its default body).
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


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list | tuple):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise TypeError(f"no TOML form for {v!r}")


def calibrated_toml(overrides: dict[str, dict[str, Any]], header: list[str]) -> str:
    """A config fragment with ``[bodies.<m>]`` (and ``[bodies.<m>.sensor]``) tables."""
    lines = [f"# {h}" if h else "#" for h in header]
    for morph in MORPHS:
        if morph not in overrides:
            continue
        o = dict(overrides[morph])
        sensor = o.pop("sensor", None)
        lines += ["", f"[bodies.{morph}]"]
        lines += [f"{k} = {_toml_value(v)}" for k, v in sorted(o.items())]
        if sensor:
            lines += ["", f"[bodies.{morph}.sensor]"]
            lines += [f"{k} = {_toml_value(v)}" for k, v in sorted(sensor.items())]
    return "\n".join(lines) + "\n"
