"""pair-learn jobs: one teacher–learner pair through the protocol, and the sweep over all pairs.

A pair job's inputs are the teacher's and the learner's record-free jobs; the
learner restarts from its own free-run seed in every stage, so its free stage
is read from its record-free job. A sweep job (one per Γ) gathers the pair
rows into one table with the ``schemas.PAIRS`` schema, which ``coro analyze``
reads alongside the study's published sweeps.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np
import pyarrow as pa

from coroboree import metrics, schemas
from coroboree.bodies.registry import make_body
from coroboree.control.controller import Controller
from coroboree.control.params import FRAME_SECONDS
from coroboree.episode import Trajectory
from coroboree.freerun import FreeRun, load_free
from coroboree.robots import robot_from_genes
from coroboree.social import PairRun, ProtocolParams, StageResult, run_pair
from coroboree.store import JobSpec, Store

KIND = "pair"
SWEEP_KIND = "pair-sweep"
TRACE_KIND = "pair-trace"
VERSION = 1

PAIR_TRACE = pa.schema(
    [
        pa.field("frame", pa.int32(), nullable=False),
        pa.field("z_teacher", pa.float64(), nullable=False),  # z_T
        pa.field("x_free", pa.float64(), nullable=False),  # x_F
        pa.field("x_sync", pa.float64(), nullable=False),  # x_S
        pa.field("x_learned", pa.float64()),  # x_L (null when feedback did not run)
        pa.field("z_learned", pa.float64()),  # z_L in the self-sync stage
        pa.field("weights", pa.list_(pa.float64())),  # w_i during weight learning
        pa.field("threshold", pa.float64()),  # b(t) in the self-sync stage
        pa.field("speed_free", pa.float64(), nullable=False),  # m/s
        pa.field("speed_learned", pa.float64()),
        pa.field("turning_free", pa.float64(), nullable=False),  # rad/s
        pa.field("turning_learned", pa.float64()),
    ]
)


def protocol_params_dict(p: ProtocolParams) -> dict[str, Any]:
    return dataclasses.asdict(p)


def pair_spec(
    teacher_id: str,
    teacher_key: str,
    learner_id: str,
    learner_key: str,
    protocol: ProtocolParams,
    d_window: str,
) -> JobSpec:
    """The pair-learn job of one teacher–learner pair."""
    return JobSpec(
        KIND,
        {
            "teacher_id": teacher_id,
            "learner_id": learner_id,
            "protocol": protocol_params_dict(protocol),
            "d_window": d_window,
        },
        inputs={"teacher": teacher_key, "learner": learner_key},
        version=VERSION,
    )


def sweep_spec(gamma: float, pair_keys: list[str], settings: dict[str, Any]) -> JobSpec:
    """The sweep job gathering the pair rows of one Γ."""
    return JobSpec(
        SWEEP_KIND,
        {"gamma": gamma, **settings},
        inputs={f"pair{i:05d}": k for i, k in enumerate(pair_keys)},
        version=VERSION,
    )


def learned_signal(traj: Trajectory, decay: float) -> np.ndarray:
    """A learner's own step train, low-passed like its input: x = LPF(50 × step events)."""
    return metrics.lowpass(traj.impulses(), metrics.frame_decay(decay))


def _stage_measures(prefix: str, traj: Trajectory) -> dict[str, float]:
    n = traj.n_frames
    start = metrics.analysis_start(n)
    per = metrics.periodicity(traj.motor.T, start=start)
    return {
        f"{prefix}_height": float(np.mean(traj.height[start:])),
        f"{prefix}_period": per.period * FRAME_SECONDS,
        f"{prefix}_stability": per.stability,
    }


def pair_measures(
    run: PairRun, teacher: FreeRun, learner_decay: float, d_window: str, gamma: float
) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """The pair's row (schemas.PAIRS columns) and its traces."""
    window = metrics.D_WINDOWS[d_window]
    t_t = max(1, teacher.period_frames)
    z_t = run.z_teacher
    free, sync = run.free.trajectory, run.sync.trajectory
    x_f = learned_signal(free, learner_decay)
    x_s = learned_signal(sync, learner_decay)
    n = free.n_frames
    start = metrics.analysis_start(n)
    row: dict[str, Any] = {
        "gamma": gamma,
        "mean_input": float(np.mean(z_t)),
        **_stage_measures("free", free),
        **_stage_measures("sync", sync),
        "d_free_target": metrics.d_metric(x_f, z_t, t_t, window),
        "d_sync_target": metrics.d_metric(x_s, z_t, t_t, window),
        "d_sync_free": metrics.d_metric(x_s, x_f, t_t, window),
        "free_speed": float(np.mean(free.speed()[start:])),
        "free_turning": float(np.mean(free.turning()[start:])),
        "status": "no_delays",
    }
    traces: dict[str, np.ndarray] = {
        "z_teacher": z_t,
        "x_free": x_f,
        "x_sync": x_s,
        "speed_free": free.speed(),
        "turning_free": free.turning(),
    }
    if run.delays is not None:
        learned = run.selfsync.trajectory
        fb = run.selfsync.feedback
        x_l = learned_signal(learned, learner_decay)
        z_l = fb.zsub[0::2]
        row.update(
            {
                "status": "learned",
                **_stage_measures("learn", learned),
                "mean_feedback": float(np.mean(z_l)),
                "d_learn_target": metrics.d_metric(x_l, z_t, t_t, window),
                "d_learn_free": metrics.d_metric(x_l, x_f, t_t, window),
                "d_learn_sync": metrics.d_metric(x_l, x_s, t_t, window),
                "d_feedback_target": metrics.d_metric(z_l, z_t, t_t, window),
                "learn_speed": float(np.mean(learned.speed()[start:])),
                "learn_turning": float(np.mean(learned.turning()[start:])),
                "final_threshold": fb.b,
                "delays_s": [[lag * FRAME_SECONDS for lag in lags] for lags in run.delays.lags],
                "thresholds": list(run.delays.thresholds),
                "weights": run.learning.feedback.w.tolist(),
            }
        )
        traces.update(
            {
                "x_learned": x_l,
                "z_learned": z_l,
                "weights": run.learning.feedback.weights,
                "threshold": fb.threshold,
                "speed_learned": learned.speed(),
                "turning_learned": learned.turning(),
            }
        )
    return row, traces


def simulate_pair(
    store: Store, spec: JobSpec, bodies: dict[str, Any] | None
) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """Run one pair from its job spec; returns the row and the traces."""
    teacher_rec = store.record("record-free", spec.inputs["teacher"])
    learner_rec = store.record("record-free", spec.inputs["learner"])
    if teacher_rec is None or learner_rec is None:
        raise RuntimeError("the pair's record-free inputs are not in the store")
    teacher = load_free(store, teacher_rec)
    learner_free = load_free(store, learner_rec)
    lp = learner_rec.params
    rp = lp["robot"]
    robot = robot_from_genes(lp["robot_id"], rp["morphology"], rp["cpg_body"], rp["filter"], "job")
    spec_c = robot.spec()
    if spec_c.filter is None:
        raise ValueError(f"learner {robot.robot_id} has no filter genotype")
    protocol = ProtocolParams(**spec.params["protocol"])
    if protocol.n_frames != lp["n_frames"] or protocol.n_frames != teacher_rec.params["n_frames"]:
        raise ValueError("the protocol's stage length differs from the free runs'")
    body = make_body(robot.morphology, (bodies or {}).get(robot.morphology))
    run = run_pair(
        Controller(spec_c),
        body,
        teacher.z_raw,
        learner_free.summary["seed"],
        protocol,
        direction=lp["direction"],
        free=StageResult(learner_free.as_trajectory()),
        label=f"{spec.params['teacher_id']} -> {robot.robot_id}",
    )
    row, traces = pair_measures(
        run, teacher, spec_c.filter.decay, spec.params["d_window"], protocol.gamma
    )
    row.update(
        {
            "teacher": spec.params["teacher_id"],
            "learner": robot.robot_id,
            "teacher_morphology": teacher_rec.params["robot"]["morphology"],
            "learner_morphology": robot.morphology,
        }
    )
    return row, traces


def compute_pair(
    store_root: str, spec: JobSpec, bodies: dict[str, Any] | None
) -> dict[str, pa.Table]:
    """The pair job: one row of the PAIRS schema."""
    row, _ = simulate_pair(Store(store_root), spec, bodies)
    return {"pair": schemas.table_from_rows([row], schemas.PAIRS)}


def trace_table(traces: dict[str, np.ndarray]) -> pa.Table:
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
            **{f.name: col(f.name) for f in PAIR_TRACE if f.name != "frame"},
        },
        schema=PAIR_TRACE,
    )


def compute_sweep(store_root: str, spec: JobSpec) -> dict[str, pa.Table]:
    """Gather the pair rows of a sweep (every input pair job must be done)."""
    store = Store(store_root)
    tables = []
    for name in sorted(spec.inputs):
        rec = store.record(KIND, spec.inputs[name])
        if rec is None:
            raise RuntimeError(f"pair job {spec.inputs[name][:12]} is not done")
        tables.append(store.read_table(rec, "pair", schemas.PAIRS))
    return {"pairs": pa.concat_tables(tables) if tables else schemas.PAIRS.empty_table()}
