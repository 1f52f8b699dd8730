"""``coro fit-pairs``: issue 21's declared second stage, body parameters fitted on the study's
training split of Γ = 10 pairs (learners quad_00, quad_02, …, hex_00, hex_02, …).

CMA-ES (the ``cma`` package, its normal draws from a generator seeded by the config) moves
the parameters of ``[pair_fit.quad]`` and ``[pair_fit.hex]`` in the unit cube of their
ranges, starting from the bodies of ``pair_fit.start``. Each candidate is the start bodies with
those parameters set; it is scored by running the free runs of the fit's robots on it and the
pairs of every teacher with every training learner (ordinary record-free and pair jobs in the
store, so an interrupted fit runs again from where it stopped without simulating anything
twice), and comparing their ``agreement.side_measures`` with the study's on the same learners
(``method.pair_fit``). Generation 0 is the start bodies alone. The study's test split is never
read (``study.pair_split``); the fit's own job (``pair-fit``) keeps every candidate and the best.
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pyarrow as pa

from coroboree.config import ExperimentConfig
from coroboree.errors import CoroError
from coroboree.method import pair_fit as method
from coroboree.method.statistics.agreement import side_measures
from coroboree.pipeline import plan
from coroboree.pipeline.calibration.problem import flat_params
from coroboree.pipeline.jobs import SILENT, Job, Progress, run_jobs
from coroboree.pipeline.legacy_import import import_robots
from coroboree.pipeline.robotsets import LEGACY_KIND, robots_in_store
from coroboree.pipeline.social.freerun import compute_free, free_runs
from coroboree.pipeline.social.pairs import compute_pair
from coroboree.robot.bodies.registry import body_params, overrides_from, params_dict
from coroboree.robot.morphology import MORPHOLOGY_NAMES
from coroboree.robot.robot import Robot
from coroboree.seeds import derive_seed
from coroboree.store import schemas
from coroboree.store.store import JobSpec, Store, job_spec
from coroboree.study.legacy import load_study_free_runs
from coroboree.study.pair_split import StudyPairSplit, learner_split, load_pair_split
from coroboree.study.paper import PAPER_GAMMA

MORPHS = MORPHOLOGY_NAMES
GAMMA = PAPER_GAMMA  # the study's sweep whose pair outcomes the split is drawn from


@dataclass(frozen=True)
class Space:
    """The fit's parameters, both morphologies in one unit cube: (morphology, name, low, high)."""

    dims: tuple[tuple[str, str, float, float], ...]

    def start(self, bodies: dict[str, dict[str, Any]]) -> np.ndarray:
        """The start bodies' values in the unit cube (clipped into it)."""
        flat = {
            m: flat_params(params_dict(body_params(m, bodies.get(m)), neutral=True)) for m in MORPHS
        }
        x = [(flat[m][name] - lo) / (hi - lo) for m, name, lo, hi in self.dims]
        return np.clip(np.array(x, dtype=np.float64), 0.0, 1.0)

    def bodies(self, start: dict[str, dict[str, Any]], x: np.ndarray) -> dict[str, dict[str, Any]]:
        """The start bodies with the parameters at ``x`` set (as ``[bodies]`` takes them)."""
        out = {m: json.loads(json.dumps(start.get(m, {}))) for m in MORPHS}
        for m in MORPHS:
            values = {
                name: lo + float(np.clip(v, 0.0, 1.0)) * (hi - lo)
                for (mm, name, lo, hi), v in zip(self.dims, x, strict=True)
                if mm == m
            }
            for key, v in overrides_from(m, values).items():
                if key == "sensor":
                    out[m].setdefault("sensor", {}).update(v)
                else:
                    out[m][key] = v
        return {m: b for m, b in out.items() if b}


def fit_space(cfg: ExperimentConfig) -> Space:
    fit = cfg.pair_fit
    dims = tuple(
        (m, name, lo, hi)
        for m in MORPHS
        for name, (lo, hi) in fit.space(m, f"pair_fit.{m}").items()
    )
    if not dims:
        raise CoroError("pair_fit: no parameter to fit (give [pair_fit.quad] or [pair_fit.hex])")
    return Space(dims)


def fit_robots(cfg: ExperimentConfig, store: Store) -> list[Robot]:
    """The study's robots the fit runs its pairs on: all 36, or those ``pair_fit.robots`` names.

    Only their genotypes are imported (``import_robots``), never the study's pair tables."""
    import_robots(cfg.robots.legacy_folder(), store)
    robots, unknown = _named(cfg, robots_in_store(store, LEGACY_KIND))
    if unknown:
        raise CoroError(f"pair_fit.robots: {', '.join(unknown)} not among the study's robots")
    return robots


def _named(cfg: ExperimentConfig, robots: list[Robot]) -> tuple[list[Robot], list[str]]:
    """Of the study's ``robots``, those ``pair_fit.robots`` names (all when it names none), and
    the names that are none of them."""
    if not cfg.pair_fit.robots:
        return robots, []
    wanted = [r.strip() for r in cfg.pair_fit.robots.split(",") if r.strip()]
    by_id = {r.robot_id: r for r in robots}
    return [by_id[r] for r in wanted if r in by_id], [r for r in wanted if r not in by_id]


def fit_spec(
    cfg: ExperimentConfig, space: Space, robots: list[Robot], study: StudyPairSplit
) -> JobSpec:
    """The pair-fit job: everything that decides its candidates and their scores."""
    fit = cfg.pair_fit
    protocol = plan.protocol_for(cfg, GAMMA)
    return job_spec(
        schemas.PAIR_FIT,
        {
            "start": fit.start_bodies,
            "space": [list(d) for d in space.dims],
            "robots": [r.robot_id for r in robots],
            "split": study.split,
            "files": dict(sorted(study.files.items())),
            "population": fit.population,
            "generations": fit.generations,
            "sigma": fit.sigma,
            "weights": {**method.DEFAULT_WEIGHTS, **{k: float(v) for k, v in fit.weights.items()}},
            "seed": derive_seed(cfg.seed, "pair-fit"),
            "protocol": protocol.key_params(),
            "free_seconds": cfg.protocol.seconds,
            "d_window": cfg.protocol.d_window,
            "teacher_signal": cfg.protocol.teacher_signal,
            "stage_seeds": cfg.protocol.stage_seeds,
        },
    )


AFTER = ("import-legacy",)  # the pair-fit job is planned from the study's imported robots


def fit_stage(cfg: ExperimentConfig, store: Store) -> plan.Stage | None:
    """The config's pair-fit job as a stage (``coro status``, ``dag``, ``gc``), when it has a
    ``[pair_fit]`` space; read-only: the study's robots must already be in the store."""
    if not any(cfg.pair_fit.space(m) for m in MORPHS):
        return None
    robots, unknown = _named(cfg, robots_in_store(store, LEGACY_KIND))
    if not robots or unknown:
        note = "known once the study's robots are imported"
        return plan.Stage("pair-fit", (), note, plan.CALIBRATION, AFTER)
    folder = cfg.robots.legacy_folder()
    if not folder.is_dir():
        note = f"known once the study's data is found ({folder})"
        return plan.Stage("pair-fit", (), note, plan.CALIBRATION, AFTER)
    split = load_pair_split(folder, "train")
    spec = fit_spec(cfg, fit_space(cfg), robots, split)
    return plan.Stage("pair-fit", (spec,), branch=plan.CALIBRATION, after=AFTER)


@dataclass(frozen=True)
class Scored:
    """One candidate's score: loss, weighted terms, our and the study's measures."""

    loss: float
    terms: dict[str, float]
    targets: dict[str, Any]


def study_side(study: StudyPairSplit, robots: list[Robot]) -> dict[str, Any]:
    """The study's ``side_measures`` on the split, over the fit's robots."""
    ids = {r.robot_id for r in robots}
    t = study.table
    return side_measures(t[t["teacher"].isin(ids) & t["learner"].isin(ids)])


def score_candidate(
    cfg: ExperimentConfig,
    store: Store,
    robots: list[Robot],
    bodies: dict[str, dict[str, Any]],
    study: dict[str, Any],
    study_draggers: set[str],
    weights: dict[str, float],
    label: str,
    progress: Progress = SILENT,
) -> Scored:
    """Run (or find) the free runs of ``robots`` on ``bodies`` and the pairs of every teacher
    with every training learner, and score them against the study's ``study`` measures."""
    ccfg = dataclasses.replace(cfg, bodies=bodies, teacher_bodies_from="", teacher_bodies={})
    specs = plan.free_specs(ccfg, robots)
    jobs = [Job(specs[r.robot_id], compute_free, r.robot_id) for r in robots]
    run_jobs(store, jobs, cfg.runner, f"record-free {label}", retry_failed=True, progress=progress)
    free = free_runs(store, robots, specs)
    thinning = plan.teacher_thinning(ccfg, store, free)
    planned = [
        p
        for p in plan.pair_specs(ccfg, free, GAMMA, thinning=thinning)
        if learner_split(p.spec.params["learner_id"]) == "train"
    ]
    pairs = [Job(p.spec, compute_pair, p.label) for p in planned]
    run_jobs(store, pairs, cfg.runner, f"pairs {label}", retry_failed=True, progress=progress)
    tables = []
    for p in planned:
        rec = store.record(schemas.PAIR.name, p.spec.key)
        if rec is not None:
            tables.append(store.read_table(rec, "pair"))
    table = pa.concat_tables(tables).to_pandas() if tables else pd.DataFrame()
    ours = side_measures(table) if len(table) else {}
    # a robot whose free run failed does not step either
    draggers = {r.robot_id for r in robots if r.robot_id not in free.summaries}
    draggers |= {r.robot_id for r in free.draggers}
    wrong = method.wrong_side(draggers, study_draggers, {r.robot_id for r in robots})
    loss, terms = method.pair_fit_loss(ours, study, wrong, weights)
    targets = {
        "ours": {k: v for k, v in ours.items() if k != "draggers"},
        "study": {k: v for k, v in study.items() if k != "draggers"},
        "draggers": sorted(draggers),
        "pairs": len(planned),
        "pairs_done": len(tables),
    }
    return Scored(loss, terms, targets)


@dataclass(frozen=True)
class PairFitResult:
    """The fit's job key, its candidates (a table) and the best bodies."""

    key: str
    candidates: pd.DataFrame
    best: dict[str, dict[str, Any]]
    best_loss: float


def run_pair_fit(cfg: ExperimentConfig, store: Store, progress: Progress = SILENT) -> PairFitResult:
    """Run the pair fit of ``cfg`` (or read it, when its job is done)."""
    import cma

    fit = cfg.pair_fit
    if not fit.start_bodies and fit.start:
        raise CoroError(f"pair_fit.start: {fit.start} holds no [bodies] tables")
    space = fit_space(cfg)
    robots = fit_robots(cfg, store)
    split = load_pair_split(cfg.robots.legacy_folder(), "train")
    spec = fit_spec(cfg, space, robots, split)
    rec = store.record(spec.kind, spec.key)
    if rec is None:
        study = study_side(split, robots)
        study_draggers = set(load_study_free_runs(cfg.robots.legacy_folder()).draggers)
        weights = spec.params["weights"]
        rows: list[dict[str, Any]] = []

        def score(generation: int, index: int, x: np.ndarray, bodies: dict | None = None) -> float:
            bodies = space.bodies(fit.start_bodies, x) if bodies is None else bodies
            label = f"gen {generation} #{index}"
            s = score_candidate(
                cfg, store, robots, bodies, study, study_draggers, weights, label, progress
            )
            rows.append(
                {
                    "generation": generation,
                    "index": index,
                    "x": [float(v) for v in x],
                    "overrides": json.dumps(bodies, sort_keys=True),
                    "loss": s.loss,
                    "terms": json.dumps(s.terms, sort_keys=True),
                    "targets": json.dumps(s.targets, sort_keys=True),
                }
            )
            progress.note(f"pair fit {label}: loss {s.loss:.3f}")
            return s.loss

        x0 = space.start(fit.start_bodies)
        score(0, 0, x0, {m: b for m, b in fit.start_bodies.items() if b})  # exactly the start
        rng = np.random.default_rng(spec.params["seed"])
        es = cma.CMAEvolutionStrategy(
            x0,
            fit.sigma,
            {
                "popsize": fit.population,
                "bounds": [0.0, 1.0],
                "randn": lambda n, d: rng.standard_normal((n, d)),
                "verbose": -9,
            },
        )
        for generation in range(1, fit.generations + 1):
            X = [np.asarray(x, dtype=np.float64) for x in es.ask()]
            losses = [score(generation, i, x) for i, x in enumerate(X)]
            es.tell(X, losses)
        candidates = schemas.table_from_rows(rows, schemas.CANDIDATES)
        best_row = rows[int(np.argmin([r["loss"] for r in rows]))]
        best_bodies = json.loads(best_row["overrides"])
        best = schemas.table_from_rows(
            [
                {
                    "morphology": m,
                    "overrides": json.dumps(best_bodies.get(m, {}), sort_keys=True),
                    "body": json.dumps(
                        params_dict(body_params(m, best_bodies.get(m))), sort_keys=True
                    ),
                    "loss": best_row["loss"],
                    "terms": best_row["terms"],
                    "targets": best_row["targets"],
                    "evaluations": len(rows),
                }
                for m in MORPHS
            ],
            schemas.CALIBRATED,
        )
        store.write_job(spec, {"candidates": candidates, "best": best}, info={"config": cfg.name})
        rec = store.record(spec.kind, spec.key)
        if rec is None:
            raise CoroError(f"the pair fit {spec.key[:12]} could not be stored")
    candidates = store.read_table(rec, "candidates").to_pandas()
    best_rows = store.read_table(rec, "best").to_pylist()
    bodies = {r["morphology"]: json.loads(r["overrides"]) for r in best_rows}
    return PairFitResult(spec.key, candidates, bodies, float(best_rows[0]["loss"]))


def write_fitted(path: Path, config: str, key: str, bodies: dict[str, dict[str, Any]]) -> Path:
    """Write the fitted bodies as a config fragment to ``path`` atomically, its header naming
    ``config`` and the pair-fit job."""
    from coroboree.pipeline.calibration.run import write_bodies

    header = [
        f"Bodies fitted by 'coro fit-pairs' from {config}: the first stage's bodies with the",
        "parameters of [pair_fit] fitted to the study's Γ = 10 pairs of its training learners",
        "(quad_00, quad_02, …, hex_00, hex_02, …); the test split was not read.",
        f"Job (coro why KEY): pair-fit {key}",
    ]
    return write_bodies(path, bodies, header)
