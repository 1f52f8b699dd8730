"""The evolution stages as content-addressed jobs: evolve → reevaluate → select → filter-evolve → robots.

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

Evolution runs in the calling process, its evaluations on the runner's
workers; the jobs are written to the store like every other job.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import pyarrow as pa

from coroboree import schemas
from coroboree.bodies.registry import body_params, params_dict
from coroboree.control.params import FRAME_SECONDS
from coroboree.errors import CoroError
from coroboree.store import JobRecord, JobSpec, Store

EVOLVE, REEVALUATE, SELECT, FILTER, ROBOTS = (
    "evolve",
    "reevaluate",
    "select",
    "filter-evolve",
    "robots",
)
MORPHS = ("quad", "hex")

POPULATION = pa.schema(
    [
        pa.field("generation", pa.int32(), nullable=False),
        pa.field("index", pa.int32(), nullable=False),
        pa.field("genes", pa.list_(pa.int8()), nullable=False),
        pa.field("objectives", pa.list_(pa.float64()), nullable=False),  # maximised
    ]
)
LOGBOOK = pa.schema(
    [
        pa.field("generation", pa.int32(), nullable=False),
        pa.field("evaluations", pa.int32(), nullable=False),
        pa.field("min", pa.list_(pa.float64()), nullable=False),
        pa.field("median", pa.list_(pa.float64()), nullable=False),
        pa.field("max", pa.list_(pa.float64()), nullable=False),
    ]
)
FINAL = pa.schema(
    [
        pa.field("index", pa.int32(), nullable=False),
        pa.field("genes", pa.list_(pa.int8()), nullable=False),
        pa.field("objectives", pa.list_(pa.float64()), nullable=False),  # F1..F4, median of k
    ]
)
SELECTED = pa.schema(
    [
        pa.field("robot_id", pa.string(), nullable=False),
        pa.field("morphology", pa.string(), nullable=False),
        pa.field("run", pa.int32(), nullable=False),
        pa.field("objective", pa.int32(), nullable=False),  # the m of Eq. 5 it weights (1..4)
        pa.field("index", pa.int32(), nullable=False),  # in the final population
        pa.field("cpg_body", pa.list_(pa.int8()), nullable=False),
        pa.field("objectives", pa.list_(pa.float64()), nullable=False),
        pa.field("z", pa.int32(), nullable=False),  # the Eq. 5 weight that separated the argmaxes
        pa.field("free_period_s", pa.float64(), nullable=False),  # 0: no periodic gait
    ]
)
CHOSEN = pa.schema(
    [
        pa.field("filter", pa.list_(pa.int8()), nullable=False),
        pa.field("scores", pa.list_(pa.float64()), nullable=False),  # one per stimulus ratio
        pa.field("mean_score", pa.float64(), nullable=False),
    ]
)

Progress = Callable[[str, int, int, tuple[float, ...]], None]


def _seed(cfg: Any, *parts: Any) -> int:
    from coroboree.evolve import derive_seed

    return derive_seed(cfg.seed, *parts)


def evolve_spec(cfg: Any, morphology: str, run: int) -> JobSpec:
    return JobSpec(
        EVOLVE,
        {
            "morphology": morphology,
            "run": run,
            "seed": _seed(cfg, "evolve", morphology, run),
            "evolution": dataclasses.asdict(cfg.evolution),
            "body": params_dict(body_params(morphology, cfg.bodies.get(morphology))),
        },
    )


def reevaluate_spec(cfg: Any, evolve: JobSpec) -> JobSpec:
    return JobSpec(
        REEVALUATE, {"evaluations": cfg.evolution.final_evaluations}, inputs={"evolve": evolve.key}
    )


def select_spec(cfg: Any, reevaluate: JobSpec) -> JobSpec:
    return JobSpec(
        SELECT,
        {"z_max": 100, "free_seconds": cfg.protocol.seconds, "drive": cfg.protocol.drive},
        inputs={"reevaluate": reevaluate.key},
    )


def filter_spec(cfg: Any, select: JobSpec, row: dict[str, Any]) -> JobSpec:
    morph = row["morphology"]
    return JobSpec(
        FILTER,
        {
            "robot_id": row["robot_id"],
            "morphology": morph,
            "cpg_body": list(row["cpg_body"]),
            "free_period_s": row["free_period_s"],
            "seed": _seed(cfg, "filter", row["robot_id"]),
            "filter_evolution": dataclasses.asdict(cfg.filter_evolution),
            "drive": cfg.protocol.drive,
            "body": params_dict(body_params(morph, cfg.bodies.get(morph))),
        },
        inputs={"select": select.key},
    )


def robots_spec(select_keys: list[str], filter_keys: dict[str, str]) -> JobSpec:
    inputs = {f"select{i:03d}": k for i, k in enumerate(select_keys)}
    inputs.update({f"filter:{rid}": k for rid, k in sorted(filter_keys.items())})
    return JobSpec(ROBOTS, {}, inputs=inputs)


# --- the chain, as far as the store lets it be known ----------------------------------


@dataclass(frozen=True)
class Chain:
    """The evolution jobs of a config; later stages only where their inputs are done."""

    evolve: tuple[JobSpec, ...]
    reevaluate: tuple[JobSpec, ...]
    select: tuple[JobSpec, ...]
    filters: tuple[JobSpec, ...]
    robots: JobSpec | None
    excluded: tuple[str, ...]  # selected robots without a free gait (no filter evolved)


def chain(cfg: Any, store: Store) -> Chain:
    evolve = [evolve_spec(cfg, m, r) for m in MORPHS for r in range(1, cfg.evolution.runs + 1)]
    reeval = [reevaluate_spec(cfg, e) for e in evolve]
    select = [select_spec(cfg, r) for r in reeval]
    filters, excluded, all_selected = [], [], True
    for s in select:
        rec = store.record(SELECT, s.key)
        if rec is None:
            all_selected = False
            continue
        for row in store.read_table(rec, "selected", SELECTED).to_pylist():
            if row["free_period_s"] > 0:
                filters.append(filter_spec(cfg, s, row))
            else:
                excluded.append(row["robot_id"])
    robots = None
    if all_selected:
        robots = robots_spec(
            [s.key for s in select], {f.params["robot_id"]: f.key for f in filters}
        )
    return Chain(
        tuple(evolve), tuple(reeval), tuple(select), tuple(filters), robots, tuple(excluded)
    )


# --- computing ------------------------------------------------------------------------


def _population_rows(gen: int, X: np.ndarray, F: np.ndarray) -> pa.Table:
    return pa.Table.from_pydict(
        {
            "generation": np.full(len(X), gen, dtype=np.int32),
            "index": np.arange(len(X), dtype=np.int32),
            "genes": [list(map(int, x)) for x in X],
            "objectives": [list(map(float, f)) for f in F],
        },
        schema=POPULATION,
    )


def _logbook_table(logbook: tuple[dict[str, Any], ...] | list[dict[str, Any]]) -> pa.Table:
    return pa.Table.from_pylist(
        [{k: e[k] for k in ("generation", "evaluations", "min", "median", "max")} for e in logbook],
        schema=LOGBOOK,
    )


def run_evolution(
    store: Store,
    spec: JobSpec,
    problem: Any,
    algorithm: Any,
    generations: int,
    seed: int,
    resume: bool,
    progress: Progress | None,
    label: str,
) -> dict[str, pa.Table]:
    """Drive one NSGA-III run with a checkpoint after every generation; returns its tables."""
    import pyarrow.parquet as pq

    from coroboree.evolve import EvolutionRun, generation_termination

    folder = store.checkpoint_dir(spec.kind, spec.key)
    state = folder / "state.pkl"

    def on_generation(gen: int, data: bytes, X: np.ndarray, F: np.ndarray) -> None:
        import io

        buf = io.BytesIO()
        pq.write_table(_population_rows(gen, X, F), buf)
        store.write_checkpoint(spec.kind, spec.key, f"gen_{gen:05d}.parquet", buf.getvalue())
        store.write_checkpoint(
            spec.kind, spec.key, "state.pkl", data
        )  # last: the state names the whole generation

    def on_progress(done: int, total: int, best: tuple[float, ...]) -> None:
        if progress is not None:
            progress(label, done, total, best)

    if resume and state.exists():
        run = EvolutionRun.from_checkpoint(
            state.read_bytes(), problem, on_generation=on_generation, on_progress=on_progress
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
    final = pa.Table.from_pydict(
        {
            "index": np.arange(len(result.X), dtype=np.int32),
            "genes": [list(map(int, x)) for x in result.X],
            "objectives": [list(map(float, f)) for f in result.objectives],
        },
        schema=FINAL,
    )
    return {
        "population": pa.concat_tables(pops),
        "logbook": _logbook_table(result.logbook),
        "final": final,
    }


def compute_evolve(
    store: Store, spec: JobSpec, bodies: dict, runner: Any, resume: bool, progress: Progress | None
):
    from coroboree.config import EvolutionConfig
    from coroboree.evolve import locomotion_algorithm, locomotion_problem

    p = spec.params
    evo = EvolutionConfig(**_tuples(p["evolution"]))
    problem = locomotion_problem(
        p["morphology"], evo, p["seed"], bodies=bodies, lateral=evo.lateral, runner=runner
    )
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


def _tuples(d: dict[str, Any]) -> dict[str, Any]:
    return {k: tuple(v) if isinstance(v, list) else v for k, v in d.items()}


def _final_of(
    store: Store, kind: str, key: str, table: str, schema: pa.Schema
) -> tuple[JobRecord, list[dict]]:
    rec = store.record(kind, key)
    if rec is None:
        raise CoroError(
            f"the {kind} job {key[:12]} is not in the store (run the earlier stage first)"
        )
    return rec, store.read_table(rec, table, schema).to_pylist()


def compute_reevaluate(
    store: Store, spec: JobSpec, bodies: dict, runner: Any
) -> dict[str, pa.Table]:
    from coroboree.config import EvolutionConfig
    from coroboree.evolve import locomotion_problem, reevaluate_locomotion

    evo_rec, rows = _final_of(store, EVOLVE, spec.inputs["evolve"], "final", FINAL)
    p = evo_rec.params
    evo = EvolutionConfig(**_tuples(p["evolution"]))
    problem = locomotion_problem(
        p["morphology"], evo, p["seed"], bodies=bodies, lateral=evo.lateral, runner=runner
    )
    X = np.array([r["genes"] for r in rows], dtype=np.int64)
    F = reevaluate_locomotion(problem, X, spec.params["evaluations"])
    table = pa.Table.from_pydict(
        {
            "index": np.arange(len(X), dtype=np.int32),
            "genes": [list(map(int, x)) for x in X],
            "objectives": [list(map(float, f)) for f in F],
        },
        schema=FINAL,
    )
    return {"final": table}


def compute_select(store: Store, spec: JobSpec, bodies: dict, runner: Any) -> dict[str, pa.Table]:
    from coroboree.entrainment import free_period
    from coroboree.evolve import derive_seed
    from coroboree.selection import select_eq5_details

    re_rec, rows = _final_of(store, REEVALUATE, spec.inputs["reevaluate"], "final", FINAL)
    evo_rec = store.record(EVOLVE, re_rec.ingredients["inputs"]["evolve"])
    if evo_rec is None:
        raise CoroError("the evolve job behind this re-evaluation is missing")
    morph, run = evo_rec.params["morphology"], evo_rec.params["run"]
    F = np.array([r["objectives"] for r in rows])
    sel = select_eq5_details(F, spec.params["z_max"])
    n_frames = int(round(spec.params["free_seconds"] / FRAME_SECONDS))
    out = []
    tasks = []
    for index, m in sel.picks:
        rid = f"{morph}_r{run}_o{m}"
        tasks.append(
            (
                morph,
                rows[index]["genes"],
                n_frames,
                derive_seed(evo_rec.params["seed"], "free", rid),
                spec.params["drive"],
                None,
                50,
                bodies,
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
    return {"selected": schemas.table_from_rows(out, SELECTED)}


def compute_filter(
    store: Store, spec: JobSpec, bodies: dict, runner: Any, resume: bool, progress: Progress | None
) -> dict[str, pa.Table]:
    from coroboree.config import FilterEvolutionConfig
    from coroboree.evolve import entrainment_problem, filter_algorithm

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
        bodies=bodies,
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
        schema=CHOSEN,
    )
    return {**tables, "chosen": chosen}


def compute_robots(store: Store, spec: JobSpec) -> dict[str, pa.Table]:
    """The evolved robot set: every selected robot with an evolved filter."""
    filters = {k.split(":", 1)[1]: v for k, v in spec.inputs.items() if k.startswith("filter:")}
    rows = []
    for name in sorted(k for k in spec.inputs if k.startswith("select")):
        _, selected = _final_of(store, SELECT, spec.inputs[name], "selected", SELECTED)
        for s in selected:
            if s["robot_id"] not in filters:
                continue
            _, chosen = _final_of(store, FILTER, filters[s["robot_id"]], "chosen", CHOSEN)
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
