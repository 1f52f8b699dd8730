"""The calibration's search as a pymoo problem: the unit cube of a config's search space ↔
body overrides, and each candidate body scored on the free runs of one morphology's robots.

A point ``x`` of the unit cube maps to a value ``lo + x·(hi − lo)`` of every searched
parameter (``searched``: low < high); the others are fixed at their value. The search starts
at the default body (``start_point``).
"""

from __future__ import annotations

import json
from typing import Any

import numpy as np

from coroboree.errors import CoroError
from coroboree.method.calibration import (
    CandidateTask,
    Evaluation,
    RobotRun,
    d_free_target,
    evaluate,
    run_candidate,
)
from coroboree.method.evolution.problems import BatchProblem, Runner
from coroboree.robot.bodies.base import BodyParams
from coroboree.robot.bodies.registry import body_params, overrides_from, params_dict
from coroboree.seeds import derive_seed
from coroboree.store.store import JobSpec
from coroboree.study.legacy import StudyFreeRuns


def searched(space: dict[str, tuple[float, float]]) -> dict[str, tuple[float, float]]:
    """The parameters CMA-ES moves (low < high); the others are fixed at their value."""
    return {k: v for k, v in space.items() if v[0] < v[1]}


def start_point(morphology: str, space: dict[str, tuple[float, float]]) -> np.ndarray:
    """The default body's values in the unit cube of the searched space (clipped into it)."""
    flat = flat_params(params_dict(body_params(morphology), neutral=True))
    x = [(flat[name] - lo) / (hi - lo) for name, (lo, hi) in searched(space).items()]
    return np.clip(np.array(x, dtype=np.float64), 0.0, 1.0)


def flat_params(d: dict[str, Any], prefix: str = "") -> dict[str, float]:
    """The numbers of a ``params_dict`` under dotted names (``sensor.debounce``, ``solref.0``),
    as the calibration's ranges name them."""
    out: dict[str, float] = {}
    for k, v in d.items():
        name = f"{prefix}{k}"
        if isinstance(v, dict):
            out |= flat_params(v, name + ".")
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


def candidate_task(
    body: BodyParams,
    rows: list[dict[str, Any]],
    n_frames: int,
    drive: float,
    seed: int,
    k: int,
    decays: tuple[float, ...],
) -> CandidateTask:
    """The free runs of ``rows`` (the study's robots) on ``body``: ``k`` seeds each, derived
    from ``seed``; ``n_frames`` frames at input ``drive``; ``decays``: the learners' filters'."""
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
        runner: Runner,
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
                candidate_task(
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

    def score(self, runs: dict[str, RobotRun]) -> Evaluation:
        learners = {**runs, **self.others}
        periods = {r: max(1, run.period) for r, run in runs.items()}  # the authors' convention
        shape = d_free_target(runs, learners, self.all_decays, periods)
        return evaluate(runs, self.study, shape, self.weights)

    def __getstate__(self) -> dict[str, Any]:
        state = super().__getstate__()
        state["history"] = []
        return state


def robot_decay(row: dict[str, Any]) -> float:
    """The filter decay of a study robot's row (its filter genes decoded)."""
    from coroboree.robot.genome import decode_filter

    return decode_filter(row["morphology"], row["filter"]).decay
