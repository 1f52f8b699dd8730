"""The evolution stages as jobs: evolve → reevaluate → select → filter-evolve → robots.

- evolve (per morphology and run): NSGA-III on F1–F4; checkpointed after every
  generation under ``store/checkpoints``; ``--resume`` continues from the last
  whole generation and ends with the population an uninterrupted run gives.
- reevaluate: the final population, median of 15 evaluations (METHOD §4).
- select: Eq. 5 picks one controller per objective (3 or 4 per run), with the
  free gait period of each (no filter, no input).
- filter-evolve (per selected robot with a gait): NSGA-III on the filter genes
  for entrainment (METHOD §5); the filter kept is the final population's
  member with the highest mean score.
- robots: the evolved robot set (ROBOTS schema) that the learning sweep uses.

Evolution jobs run in the calling process (``run_jobs(..., here=True)``), their
evaluations on the runner's workers; the compute functions take the runner,
``resume`` and the progress reporter besides ``(spec, store)``.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np
import pyarrow as pa

from coroboree.config import ExperimentConfig
from coroboree.errors import CoroError
from coroboree.method.evolution.problems import Runner
from coroboree.pipeline.jobs import Progress
from coroboree.robot.bodies.registry import body_from_key, params_dict
from coroboree.robot.control.params import FRAME_SECONDS, seconds_to_frames
from coroboree.robot.morphology import MORPHOLOGY_NAMES
from coroboree.seeds import derive_seed
from coroboree.store import schemas
from coroboree.store.store import JobRecord, JobSpec, Store, job_spec

MORPHS = MORPHOLOGY_NAMES
Z_MAX = 100
SELECT_RAMP_FRAMES = 50


# --- specs --------------------------------------------------------------------------------


def evolve_spec(cfg: ExperimentConfig, morphology: str, run: int) -> JobSpec:
    return job_spec(
        schemas.EVOLVE,
        {
            "morphology": morphology,
            "run": run,
            "seed": derive_seed(cfg.seed, "evolve", morphology, run),
            "evolution": dataclasses.asdict(cfg.evolution),
            "body": params_dict(cfg.body(morphology)),
        },
    )


def reevaluate_spec(cfg: ExperimentConfig, evolve: JobSpec) -> JobSpec:
    return job_spec(
        schemas.REEVALUATE,
        {"evaluations": cfg.evolution.final_evaluations},
        inputs={"evolve": evolve.key},
    )


def select_spec(cfg: ExperimentConfig, reevaluate: JobSpec) -> JobSpec:
    return job_spec(
        schemas.SELECT,
        {"z_max": Z_MAX, "free_seconds": cfg.protocol.seconds, "drive": cfg.protocol.drive},
        inputs={"reevaluate": reevaluate.key},
    )


def filter_spec(cfg: ExperimentConfig, select: JobSpec, row: dict[str, Any]) -> JobSpec:
    morph = row["morphology"]
    return job_spec(
        schemas.FILTER_EVOLVE,
        {
            "robot_id": row["robot_id"],
            "morphology": morph,
            "cpg_body": list(row["cpg_body"]),
            "free_period_s": row["free_period_s"],
            "seed": derive_seed(cfg.seed, "filter", row["robot_id"]),
            "filter_evolution": dataclasses.asdict(cfg.filter_evolution),
            "drive": cfg.protocol.drive,
            "body": params_dict(cfg.body(morph)),
        },
        inputs={"select": select.key},
    )


def robots_spec(select_keys: list[str], filter_keys: dict[str, str]) -> JobSpec:
    inputs = {f"select{i:03d}": k for i, k in enumerate(select_keys)}
    inputs.update({f"filter:{rid}": k for rid, k in sorted(filter_keys.items())})
    return job_spec(schemas.EVOLVED_ROBOTS, {}, inputs=inputs)


# --- computing ----------------------------------------------------------------------------


def _population_rows(gen: int, X: np.ndarray, F: np.ndarray) -> pa.Table:
    return pa.Table.from_pydict(
        {
            "generation": np.full(len(X), gen, dtype=np.int32),
            "index": np.arange(len(X), dtype=np.int32),
            "genes": [list(map(int, x)) for x in X],
            "objectives": [list(map(float, f)) for f in F],
        },
        schema=schemas.POPULATION,
    )


def _final_table(X: np.ndarray, F: np.ndarray) -> pa.Table:
    return pa.Table.from_pydict(
        {
            "index": np.arange(len(X), dtype=np.int32),
            "genes": [list(map(int, x)) for x in X],
            "objectives": [list(map(float, f)) for f in F],
        },
        schema=schemas.FINAL,
    )


def _logbook_table(logbook: tuple[dict[str, Any], ...] | list[dict[str, Any]]) -> pa.Table:
    return pa.Table.from_pylist(
        [{k: e[k] for k in ("generation", "evaluations", "min", "median", "max")} for e in logbook],
        schema=schemas.LOGBOOK,
    )


def run_evolution(
    store: Store,
    spec: JobSpec,
    problem: Any,
    algorithm: Any,
    generations: int,
    seed: int,
    resume: bool,
    progress: Progress,
    label: str,
) -> dict[str, pa.Table]:
    """Drive one NSGA-III run with a checkpoint after every generation; returns its tables."""
    import io

    import pyarrow.parquet as pq

    from coroboree.method.evolution.driver import EvolutionRun
    from coroboree.method.evolution.operators import generation_termination

    folder = store.checkpoint_dir(spec.kind, spec.key)
    state = folder / "state.pkl"

    def on_generation(gen: int, data: bytes, X: np.ndarray, F: np.ndarray) -> None:
        buf = io.BytesIO()
        pq.write_table(_population_rows(gen, X, F), buf)
        store.write_checkpoint(spec.kind, spec.key, f"gen_{gen:05d}.parquet", buf.getvalue())
        # last: the state names the whole generation
        store.write_checkpoint(spec.kind, spec.key, "state.pkl", data)

    def on_progress(done: int, total: int, best: tuple[float, ...]) -> None:
        progress.evaluations(label, done, total, best)

    if resume and state.exists():
        run = EvolutionRun.from_checkpoint(
            state, problem, on_generation=on_generation, on_progress=on_progress
        )
    else:
        store.clear_checkpoints(spec.kind, spec.key)
        run = EvolutionRun(
            problem,
            algorithm,
            generation_termination(generations),
            seed,
            on_generation=on_generation,
            on_progress=on_progress,
        )
    result = run.run()
    pops = [
        pq.read_table(folder / f"gen_{g:05d}.parquet") for g in range(1, result.generations + 1)
    ]
    return {
        "population": pa.concat_tables(pops),
        "logbook": _logbook_table(result.logbook),
        "final": _final_table(result.X, result.objectives),
    }


def _tuples(d: dict[str, Any]) -> dict[str, Any]:
    return {k: tuple(v) if isinstance(v, list) else v for k, v in d.items()}


def _input(store: Store, kind: schemas.JobKind, key: str, table: str) -> tuple[JobRecord, list]:
    rec = store.record(kind.name, key)
    if rec is None:
        raise CoroError(
            f"the {kind.name} job {key[:12]} is not in the store (run the earlier stage first)"
        )
    return rec, store.read_table(rec, table).to_pylist()


def _locomotion_problem(evolve_params: dict[str, Any], runner: Runner) -> Any:
    from coroboree.config import EvolutionConfig
    from coroboree.method.evolution.problems import locomotion_problem

    p = evolve_params
    evo = EvolutionConfig(**_tuples(p["evolution"]))
    body = body_from_key(p["morphology"], p["body"])
    return evo, locomotion_problem(p["morphology"], evo, p["seed"], body=body, runner=runner)


def compute_evolve(
    spec: JobSpec, store: Store, *, runner: Runner, resume: bool, progress: Progress
) -> dict[str, pa.Table]:
    """An evolve job: the NSGA-III locomotion run of its parameters."""
    from coroboree.method.evolution.operators import locomotion_algorithm

    p = spec.params
    evo, problem = _locomotion_problem(dict(p), runner)
    return run_evolution(
        store,
        spec,
        problem,
        locomotion_algorithm(evo),
        evo.generations,
        p["seed"],
        resume,
        progress,
        f"evolve {p['morphology']} run {p['run']}",
    )


def compute_reevaluate(spec: JobSpec, store: Store, *, runner: Runner) -> dict[str, pa.Table]:
    """A reevaluate job: its evolve job's final population, median of k evaluations."""
    from coroboree.method.evolution.problems import reevaluate_locomotion

    evo_rec, rows = _input(store, schemas.EVOLVE, spec.inputs["evolve"], "final")
    _, problem = _locomotion_problem(evo_rec.params, runner)
    X = np.array([r["genes"] for r in rows], dtype=np.int64)
    F = reevaluate_locomotion(problem, X, spec.params["evaluations"])
    return {"final": _final_table(X, F)}


def compute_select(spec: JobSpec, store: Store, *, runner: Runner) -> dict[str, pa.Table]:
    """A select job: Eq. 5 on the re-evaluated population, and each pick's free period."""
    from coroboree.method.entrainment import FreePeriodTask, free_period
    from coroboree.method.selection import select_eq5_details

    re_rec, rows = _input(store, schemas.REEVALUATE, spec.inputs["reevaluate"], "final")
    evo_rec = store.record(schemas.EVOLVE.name, re_rec.ingredients["inputs"]["evolve"])
    if evo_rec is None:
        raise CoroError("the evolve job behind this re-evaluation is missing")
    ep = evo_rec.params
    morph, run = ep["morphology"], ep["run"]
    body = body_from_key(morph, ep["body"])
    F = np.array([r["objectives"] for r in rows])
    sel = select_eq5_details(F, spec.params["z_max"])
    n_frames = seconds_to_frames(spec.params["free_seconds"])
    out = []
    tasks = []
    for index, m in sel.picks:
        rid = f"{morph}_r{run}_o{m}"
        tasks.append(
            FreePeriodTask(
                morphology=morph,
                cpg_body=tuple(rows[index]["genes"]),
                n_frames=n_frames,
                seed=derive_seed(ep["seed"], "free", rid),
                drive=spec.params["drive"],
                direction=None,
                ramp_frames=SELECT_RAMP_FRAMES,
                body=body,
            )
        )
        out.append(
            {
                "robot_id": rid,
                "morphology": morph,
                "run": run,
                "objective": m,
                "index": index,
                "cpg_body": rows[index]["genes"],
                "objectives": rows[index]["objectives"],
                "z": sel.z,
            }
        )
    periods = runner(free_period, tasks)
    for row, per in zip(out, periods, strict=True):
        row["free_period_s"] = per * FRAME_SECONDS
    return {"selected": schemas.table_from_rows(out, schemas.SELECTED)}


def compute_filter(
    spec: JobSpec, store: Store, *, runner: Runner, resume: bool, progress: Progress
) -> dict[str, pa.Table]:
    """A filter-evolve job: NSGA-III on the filter genes of one selected robot."""
    from coroboree.config import FilterEvolutionConfig
    from coroboree.method.evolution.operators import filter_algorithm
    from coroboree.method.evolution.problems import entrainment_problem

    p = spec.params
    fcfg = FilterEvolutionConfig(**_tuples(p["filter_evolution"]))
    period = p["free_period_s"] / FRAME_SECONDS
    problem = entrainment_problem(
        p["morphology"],
        p["cpg_body"],
        period,
        fcfg,
        p["seed"],
        drive=p["drive"],
        body=body_from_key(p["morphology"], p["body"]),
        runner=runner,
    )
    tables = run_evolution(
        store,
        spec,
        problem,
        filter_algorithm(fcfg),
        fcfg.generations,
        p["seed"],
        resume,
        progress,
        f"filter {p['robot_id']}",
    )
    final = tables["final"].to_pylist()
    best = max(final, key=lambda r: (float(np.mean(r["objectives"])), -r["index"]))
    chosen = pa.Table.from_pylist(
        [
            {
                "filter": best["genes"],
                "scores": best["objectives"],
                "mean_score": float(np.mean(best["objectives"])),
            }
        ],
        schema=schemas.CHOSEN,
    )
    return {**tables, "chosen": chosen}


def compute_robots(spec: JobSpec, store: Store) -> dict[str, pa.Table]:
    """The evolved robot set: every selected robot with an evolved filter."""
    filters = {k.split(":", 1)[1]: v for k, v in spec.inputs.items() if k.startswith("filter:")}
    rows = []
    for name in sorted(k for k in spec.inputs if k.startswith("select")):
        _, selected = _input(store, schemas.SELECT, spec.inputs[name], "selected")
        for s in selected:
            if s["robot_id"] not in filters:
                continue
            _, chosen = _input(store, schemas.FILTER_EVOLVE, filters[s["robot_id"]], "chosen")
            rows.append(
                {
                    "robot_id": s["robot_id"],
                    "morphology": s["morphology"],
                    "origin": "evolved",
                    "source": filters[s["robot_id"]],
                    "run": s["run"],
                    "objective": s["objective"],
                    "cpg_body": s["cpg_body"],
                    "filter": chosen[0]["filter"],
                    "base_period": s["free_period_s"],
                    "base_period_unit": "s",
                }
            )
    return {"robots": schemas.table_from_rows(rows, schemas.ROBOTS)}
