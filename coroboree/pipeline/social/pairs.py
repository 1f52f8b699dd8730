"""pair-learn jobs: one teacher–learner pair through the protocol; the sweep; one pair's trace.

A pair job's inputs are the teacher's and the learner's record-free jobs; the
learner restarts from its own free-run seed in every stage, so its free stage
is read from its record-free job, and it runs on the body of that job. A
sweep job (one per Γ) gathers the pair rows into one table with the
``schemas.PAIRS`` schema, which ``coro analyze`` reads alongside the study's
published sweeps. A pair-trace job keeps one pair's time series for the
report's figures.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import pyarrow as pa

from coroboree.config import RunnerConfig
from coroboree.errors import CoroError
from coroboree.method.social import ProtocolParams, StageRun, pair_measures, run_pair
from coroboree.method.statistics import analysis
from coroboree.pipeline.jobs import Job, RunReport, run_jobs
from coroboree.pipeline.social.freerun import job_body, job_robot, load_free
from coroboree.pipeline.social.teachers import FREE, Teacher, learned_signal_table, load_teacher
from coroboree.robot.robot import assemble
from coroboree.seeds import key_seed
from coroboree.store import schemas
from coroboree.store.store import JobRecord, JobSpec, Store, job_spec


def pair_spec(
    teacher_id: str,
    teacher_key: str,
    learner_id: str,
    learner_key: str,
    protocol: ProtocolParams,
    d_window: str,
    stage_seed: int | None = None,
    teacher_signal: dict[str, Any] | None = None,
    teacher_source: str = FREE,
    keep_learned: bool = False,
) -> JobSpec:
    """The pair-learn job of one teacher–learner pair.

    stage_seed: the seed of the three stages after the free one (None: the
    learner's own seed); teacher_signal: {"rule": "as-recorded"} or
    {"rule": "thinned", "keep": p} (each of the teacher's step events kept
    with probability p, drawn from a generator seeded by the teacher's
    record-free key, so that every learner hears the same thinned signal);
    teacher_source: the kind of job ``teacher_key`` names (``pipeline.teachers``);
    keep_learned: also store the learned gait (table ``learned_signal``) so that it
    can teach. Both enter the key only when not the default, so the keys of
    ordinary pairs do not change.
    """
    params: dict[str, Any] = {
        "teacher_id": teacher_id,
        "learner_id": learner_id,
        "protocol": protocol.key_params(),
        "d_window": d_window,
        "stage_seed": stage_seed,
        "teacher_signal": teacher_signal or {"rule": "as-recorded"},
    }
    if teacher_source != FREE:
        params["teacher_source"] = teacher_source
    if keep_learned:
        params["keep_learned"] = True
    return job_spec(schemas.PAIR, params, inputs={"teacher": teacher_key, "learner": learner_key})


def sweep_spec(gamma: float, pair_keys: list[str], settings: dict[str, Any]) -> JobSpec:
    """The sweep job gathering the pair rows of one Γ."""
    return job_spec(
        schemas.PAIR_SWEEP,
        {"gamma": gamma, **settings},
        inputs={f"pair{i:05d}": k for i, k in enumerate(pair_keys)},
    )


def trace_spec(pair_key: str) -> JobSpec:
    """The pair-trace job of the pair job ``pair_key``."""
    return job_spec(schemas.PAIR_TRACE_KIND, {"pair": pair_key}, inputs={"pair": pair_key})


def heard_events(teacher: Teacher, teacher_key: str, rule: dict[str, Any]) -> np.ndarray:
    """The teacher's step events (N, channels) as the learner hears them: all, or thinned."""
    if rule["rule"] == "as-recorded":
        return teacher.events
    if rule["rule"] == "thinned":
        rng = np.random.default_rng(key_seed(teacher_key, "thinned"))
        return teacher.events & (rng.random(teacher.events.shape) < rule["keep"])
    raise ValueError(f"unknown teacher-signal rule {rule['rule']!r}")


def teacher_signal(
    teacher: Teacher, teacher_key: str, rule: dict[str, Any], impulse: float
) -> np.ndarray:
    """z_raw of the teacher as the learner hears it: as recorded, or thinned (``impulse`` per
    kept step event)."""
    if rule["rule"] == "as-recorded":
        return teacher.z_raw
    kept = heard_events(teacher, teacher_key, rule)
    return impulse * kept.sum(axis=1).astype(np.float64)


def simulate_pair(spec: JobSpec, store: Store) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """Run one pair from its job spec; returns the row and the traces."""
    learner_rec = store.record(schemas.RECORD_FREE.name, spec.inputs["learner"])
    if learner_rec is None:
        raise RuntimeError("the pair's learner (its record-free job) is not in the store")
    teacher = load_teacher(store, spec.params, spec.inputs["teacher"])
    learner_free = load_free(store, learner_rec)
    lp = learner_rec.params
    robot = job_robot(lp)
    spec_c = robot.spec()
    if spec_c.filter is None:
        raise ValueError(f"learner {robot.robot_id} has no filter genotype")
    protocol = ProtocolParams(**spec.params["protocol"])
    if protocol.n_frames != lp["n_frames"] or protocol.n_frames != teacher.n_frames:
        raise ValueError("the protocol's stage length differs from the free runs'")
    ctl, body = assemble(robot, job_body(lp))
    z_raw = teacher_signal(
        teacher, spec.inputs["teacher"], spec.params["teacher_signal"], protocol.impulse
    )
    run = run_pair(
        ctl,
        body,
        z_raw,
        learner_free.summary["seed"],
        protocol,
        direction=lp["direction"],
        free=StageRun(learner_free.as_trajectory()),
        label=f"{spec.params['teacher_id']} -> {robot.robot_id}",
        stage_seed=spec.params["stage_seed"],
    )
    teacher_period = teacher.period(protocol.period)
    row, traces = pair_measures(
        run,
        teacher_period,
        spec_c.filter.decay,
        spec.params["d_window"],
        protocol.gamma,
        protocol.period,
    )
    row.update(
        {
            "teacher": spec.params["teacher_id"],
            "learner": robot.robot_id,
            "teacher_morphology": teacher.morphology,
            "learner_morphology": robot.morphology,
        }
    )
    if run.selfsync is not None:  # the learned gait, for keep_learned
        traces["learned_gait"] = run.selfsync.trajectory
    traces["free_gait"] = run.free.trajectory  # the stages' step events, for coro sonify
    traces["sync_gait"] = run.sync.trajectory
    return row, traces


def pair_tables(
    spec: JobSpec, row: dict[str, Any], traces: dict[str, np.ndarray]
) -> dict[str, pa.Table]:
    """A pair job's tables from its simulated row and traces: one row of the PAIRS schema (and,
    with ``keep_learned``, the learned gait when the feedback stage ran)."""
    tables = {"pair": schemas.table_from_rows([row], schemas.PAIRS)}
    if spec.params.get("keep_learned") and "learned_gait" in traces:
        protocol = ProtocolParams(**spec.params["protocol"])
        tables["learned_signal"] = learned_signal_table(
            traces["learned_gait"], traces["x_learned"], protocol.impulse
        )
    return tables


def compute_pair(spec: JobSpec, store: Store) -> dict[str, pa.Table]:
    """The pair job: :func:`pair_tables` of the simulated pair."""
    row, traces = simulate_pair(spec, store)
    return pair_tables(spec, row, traces)


def pair_trace_table(traces: dict[str, np.ndarray]) -> pa.Table:
    """One pair's time series (``schemas.PAIR_TRACE``); series that were not made are null."""
    n = len(traces["z_teacher"])

    def col(name: str) -> list[Any]:
        v = traces.get(name)
        if v is None:
            return [None] * n
        if v.ndim == 2:
            return [None if np.isnan(r).all() else r.tolist() for r in v]
        return [None if np.isnan(x) else float(x) for x in v]

    return pa.Table.from_pydict(
        {
            "frame": np.arange(n, dtype=np.int32),
            **{f.name: col(f.name) for f in schemas.PAIR_TRACE if f.name != "frame"},
        },
        schema=schemas.PAIR_TRACE,
    )


def compute_sweep(spec: JobSpec, store: Store) -> dict[str, pa.Table]:
    """Gather the pair rows of a sweep (every input pair job must be done)."""
    tables = []
    for name in sorted(spec.inputs):
        rec = store.record(schemas.PAIR.name, spec.inputs[name])
        if rec is None:
            raise RuntimeError(f"pair job {spec.inputs[name][:12]} is not done")
        tables.append(store.read_table(rec, "pair"))
    return {"pairs": pa.concat_tables(tables) if tables else schemas.PAIRS.empty_table()}


def recorded_spec(rec: JobRecord) -> JobSpec:
    """The spec of a done job, rebuilt from its key ingredients (its key is checked)."""
    ing = rec.ingredients
    spec = JobSpec(ing["kind"], ing["params"], ing["inputs"], version=ing["code_version"])
    if spec.key != rec.key:
        raise RuntimeError(f"the ingredients of {rec.path} do not give its key")
    return spec


def compute_trace(spec: JobSpec, store: Store) -> dict[str, pa.Table]:
    """The pair-trace job: the input pair run again, its time series; the rerun must give the
    pair's stored row (the same key gives the same numbers)."""
    rec = store.record(schemas.PAIR.name, spec.inputs["pair"])
    if rec is None:
        raise RuntimeError(f"pair job {spec.inputs['pair'][:12]} is not done")
    row, traces = simulate_pair(recorded_spec(rec), store)
    stored = store.read_table(rec, "pair").to_pylist()[0]
    rerun = schemas.table_from_rows([row], schemas.PAIRS).to_pylist()[0]
    differ = [k for k in stored if stored[k] != rerun[k] and not _both_nan(stored[k], rerun[k])]
    if differ:
        raise RuntimeError(f"the pair's rerun differs from its stored row in {differ}")
    return {"trace": pair_trace_table(traces)}


def _both_nan(a: Any, b: Any) -> bool:
    return isinstance(a, float) and isinstance(b, float) and np.isnan(a) and np.isnan(b)


def sweep_pair_keys(store: Store, sweep: JobRecord) -> dict[tuple[str, str], str]:
    """(teacher, learner) → pair-job key, for the pairs of one of our sweep jobs."""
    out = {}
    for key in sweep.ingredients.get("inputs", {}).values():
        rec = store.record(schemas.PAIR.name, key)
        if rec is not None:
            out[(str(rec.params["teacher_id"]), str(rec.params["learner_id"]))] = key
    return out


def telling_trace_jobs(store: Store, sweep: JobRecord) -> list[Job]:
    """The pair-trace jobs of a sweep's telling pairs (``analysis.TELLING_RULE``)."""
    pairs = store.read_table(sweep, "pairs").to_pandas()
    keys = sweep_pair_keys(store, sweep)
    jobs = []
    for pick in analysis.telling_pairs(pairs).itertuples():
        key = keys.get((pick.teacher, pick.learner))
        if key is not None:
            jobs.append(
                Job(trace_spec(key), compute_trace, f"trace {pick.teacher}->{pick.learner}")
            )
    return jobs


@dataclass(frozen=True)
class PairRun:
    """One pair run in this process: its row and time series, and its pair-job key."""

    row: dict[str, Any]
    traces: dict[str, np.ndarray]
    key: str


class _Simulated:
    """Compute functions for one pair's pair and pair-trace jobs that keep what they simulated
    (so that a pair is simulated once, even when both jobs run)."""

    def __init__(self, spec: JobSpec) -> None:
        self.spec = spec
        self.run: tuple[dict[str, Any], dict[str, np.ndarray]] | None = None

    def simulated(self, store: Store) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
        if self.run is None:
            self.run = simulate_pair(self.spec, store)
        return self.run

    def pair(self, spec: JobSpec, store: Store) -> dict[str, pa.Table]:
        return pair_tables(spec, *self.simulated(store))

    def trace(self, spec: JobSpec, store: Store) -> dict[str, pa.Table]:
        return {"trace": pair_trace_table(self.simulated(store)[1])}


def _must_succeed(report: RunReport) -> None:
    if not report.ok:
        label, key, err = (report.failed + report.skipped_failed)[0]
        raise CoroError(f"the pair job {label} ({key[:12]}) failed: {err}")


def run_pair_here(store: Store, spec: JobSpec, label: str) -> PairRun:
    """``coro learn``: one pair job and its pair-trace job through :func:`run_jobs`, in this
    process (a failure leaves its failed record); the pair is simulated once, also when both
    jobs are done (its row and traces are what the command shows)."""
    sim = _Simulated(spec)
    here = RunnerConfig(backend="sequential")
    _must_succeed(run_jobs(store, [Job(spec, sim.pair, label)], here, "learn", here=True))
    trace = Job(trace_spec(spec.key), sim.trace, f"trace {label}")
    _must_succeed(run_jobs(store, [trace], here, "learn trace", here=True))
    row, traces = sim.simulated(store)
    return PairRun(row, traces, spec.key)
