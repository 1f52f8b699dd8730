"""record-free: each robot's 60 s free run, its teacher signal and its summary (METHOD §6).

The free run uses the robot's own seed, derived from this job's key; the
learning protocol restarts the learner from the same seed in every stage, so
a learner's free stage *is* its record-free run and is not simulated again.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import pyarrow as pa

from coroboree import schemas
from coroboree.bodies.registry import body_params, make_body, params_dict
from coroboree.control.controller import Controller
from coroboree.control.params import BURN_IN_SUBSTEPS, FRAME_SECONDS
from coroboree.episode import Trajectory, run_episode
from coroboree.robots import Robot
from coroboree.simulate import summarise
from coroboree.store import JobRecord, JobSpec, Store

KIND = "record-free"
VERSION = 1
DRAGGER_INPUT = 0.5

FREE_SUMMARY = pa.schema(
    [
        pa.field("robot_id", pa.string(), nullable=False),
        pa.field("morphology", pa.string(), nullable=False),
        pa.field("seed", pa.int64(), nullable=False),
        pa.field("mean_input", pa.float64()),  # mean of z_raw low-passed with the robot's own γ
        pa.field("period_s", pa.float64()),
        pa.field("fundamental_s", pa.float64()),
        pa.field("stability", pa.float64()),
        pa.field("mean_height", pa.float64()),
        pa.field("forward_m", pa.float64()),
        pa.field("sideways_m", pa.float64()),
        pa.field("speed_m_s", pa.float64()),
        pa.field("steps_per_foot", pa.list_(pa.int32())),
        pa.field("steps_per_period", pa.list_(pa.float64())),
        pa.field("dragger", pa.bool_(), nullable=False),
    ]
)

TRACE = pa.schema(
    [
        pa.field("frame", pa.int32(), nullable=False),
        pa.field("z_raw", pa.float64(), nullable=False),  # 50 × feet with a step event
        pa.field("events", pa.list_(pa.bool_()), nullable=False),  # per foot, body order
        pa.field("motor_re", pa.list_(pa.float64()), nullable=False),  # relu(A) per limb
        pa.field("motor_im", pa.list_(pa.float64()), nullable=False),  # relu(B) per limb
        pa.field("height", pa.float64(), nullable=False),  # normalised
        pa.field("x", pa.float64(), nullable=False),
        pa.field("y", pa.float64(), nullable=False),
        pa.field("heading", pa.float64(), nullable=False),
    ]
)


@dataclass(frozen=True)
class FreeRunSettings:
    """How free runs are made: seconds, drive, ramp; bodies are the config's overrides."""

    seconds: float = 60.0
    drive: float = 0.5
    ramp_frames: int = 50

    @property
    def n_frames(self) -> int:
        return int(round(self.seconds / FRAME_SECONDS))


def free_spec(robot: Robot, settings: FreeRunSettings, bodies: dict[str, Any] | None) -> JobSpec:
    """The record-free job of one robot."""
    params = {
        "robot_id": robot.robot_id,
        "robot": robot.key_params(),
        "body": params_dict(body_params(robot.morphology, (bodies or {}).get(robot.morphology))),
        "n_frames": settings.n_frames,
        "drive": settings.drive,
        "direction": robot.spec().layout.default_direction,
        "ramp_frames": settings.ramp_frames,
        "burn_in": BURN_IN_SUBSTEPS,
    }
    return JobSpec(KIND, params, version=VERSION)


def _run(
    spec_params: dict[str, Any], seed: int, bodies: dict[str, Any] | None
) -> tuple[Robot, Trajectory]:
    from coroboree.robots import robot_from_genes

    rp = spec_params["robot"]
    robot = robot_from_genes(
        spec_params["robot_id"], rp["morphology"], rp["cpg_body"], rp["filter"], "job"
    )
    body = make_body(robot.morphology, (bodies or {}).get(robot.morphology))
    ctl = Controller(robot.spec())
    traj = run_episode(
        ctl,
        body,
        spec_params["n_frames"],
        seed=seed,
        drive=spec_params["drive"],
        direction=spec_params["direction"],
        ramp_frames=spec_params["ramp_frames"],
        burn_in=spec_params["burn_in"],
        label=robot.robot_id,
    )
    return robot, traj


def compute_free(spec: JobSpec, bodies: dict[str, Any] | None) -> dict[str, pa.Table]:
    """Run the free episode of a record-free job; tables ``summary`` and ``trace``."""
    seed = spec.seed("cpg")
    robot, traj = _run(dict(spec.params), seed, bodies)
    spec_c = robot.spec()
    decay = spec_c.filter.decay if spec_c.filter is not None else 0.0
    s = summarise(robot, traj, decay)
    row = {
        **s.as_dict(),
        "morphology": robot.morphology,
        "seed": seed,
        "dragger": s.mean_input <= DRAGGER_INPUT,
    }
    row.pop("seconds")
    summary = schemas.table_from_rows([row], FREE_SUMMARY)
    return {"summary": summary, "trace": trace_table(traj)}


def trace_table(traj: Trajectory) -> pa.Table:
    n = traj.n_frames
    return pa.Table.from_pydict(
        {
            "frame": np.arange(n, dtype=np.int32),
            "z_raw": traj.impulses(),
            "events": traj.events.tolist(),
            "motor_re": traj.motor.real.tolist(),
            "motor_im": traj.motor.imag.tolist(),
            "height": traj.height,
            "x": traj.x,
            "y": traj.y,
            "heading": traj.heading,
        },
        schema=TRACE,
    )


@dataclass(frozen=True)
class FreeRun:
    """A stored free run, as the pair jobs read it."""

    summary: dict[str, Any]
    z_raw: np.ndarray
    events: np.ndarray
    motor: np.ndarray
    height: np.ndarray
    x: np.ndarray
    y: np.ndarray
    heading: np.ndarray

    @property
    def period_frames(self) -> int:
        return int(round(self.summary["period_s"] / FRAME_SECONDS))

    def as_trajectory(self) -> Trajectory:
        """The parts of the free trajectory the protocol's measures need."""
        n, m = self.events.shape
        zeros = np.zeros(n)
        return Trajectory(
            events=self.events,
            contacts=self.events,
            motor=self.motor,
            filter_out=np.zeros((n, m)),
            filter_input=np.zeros((n, 2)),
            actions=np.zeros((n, 3 * m)),
            height=self.height,
            side_tilt=zeros,
            front_tilt=zeros,
            heading=self.heading,
            x=self.x,
            y=self.y,
        )


def load_free(store: Store, rec: JobRecord) -> FreeRun:
    """Read a record-free job's summary and trace (checksums verified)."""
    summary = store.read_table(rec, "summary", FREE_SUMMARY).to_pylist()[0]
    trace = store.read_table(rec, "trace", TRACE)
    motor = np.array(trace["motor_re"].to_pylist()) + 1j * np.array(trace["motor_im"].to_pylist())
    return FreeRun(
        summary=summary,
        z_raw=trace["z_raw"].to_numpy(),
        events=np.array(trace["events"].to_pylist(), dtype=bool),
        motor=motor,
        height=trace["height"].to_numpy(),
        x=trace["x"].to_numpy(),
        y=trace["y"].to_numpy(),
        heading=trace["heading"].to_numpy(),
    )
