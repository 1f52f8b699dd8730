"""record-free jobs: each robot's 60 s free run, its teacher signal and its summary (METHOD §6).

The free run uses the robot's own seed, derived from this job's key; the
learning protocol restarts the learner from the same seed in every stage, so
a learner's free stage *is* its record-free run and is not simulated again.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import pyarrow as pa

from coroboree.method.gaits import summarise
from coroboree.robot.bodies.base import BodyParams
from coroboree.robot.bodies.registry import body_from_key, params_dict
from coroboree.robot.control.params import BURN_IN_SUBSTEPS, FRAME_SECONDS, seconds_to_frames
from coroboree.robot.robot import Robot, assemble, robot_from_genes
from coroboree.robot.sim.episode import Trajectory, run_episode
from coroboree.store import schemas
from coroboree.store.store import JobRecord, JobSpec, Store, job_spec
from coroboree.study.paper import FOOT_DRAGGER_INPUT


@dataclass(frozen=True)
class FreeRunSettings:
    """How free runs are made: seconds, drive, ramp (frames)."""

    seconds: float = 60.0
    drive: float = 0.5
    ramp_frames: int = 50

    @property
    def n_frames(self) -> int:
        return seconds_to_frames(self.seconds)


def free_spec(
    robot: Robot, settings: FreeRunSettings, body: BodyParams, replicate: int = 0
) -> JobSpec:
    """The record-free job of one robot on the body ``body`` (QuadrupedParams / HexapodParams).

    replicate: 0 is the robot's free run; k > 0 the same run with other seeds (its key, and so
    its seeds, differ by the replicate number; ``coro bench gaits`` averages over them)."""
    params = {
        "robot_id": robot.robot_id,
        "robot": robot.key_params(),
        "body": params_dict(body),
        "n_frames": settings.n_frames,
        "drive": settings.drive,
        "direction": robot.spec().layout.default_direction,
        "ramp_frames": settings.ramp_frames,
        "burn_in": BURN_IN_SUBSTEPS,
    }
    if replicate:
        params["replicate"] = replicate
    return job_spec(schemas.RECORD_FREE, params)


def job_robot(params: dict[str, Any]) -> Robot:
    """The robot a record-free job ran (from its parameters)."""
    rp = params["robot"]
    return robot_from_genes(
        params["robot_id"], rp["morphology"], rp["cpg_body"], rp["filter"], "job"
    )


def job_body(params: dict[str, Any]) -> Any:
    """The body parameters a record-free job ran on (from its parameters)."""
    return body_from_key(params["robot"]["morphology"], params["body"])


def free_episode(params: dict[str, Any], seed: int) -> tuple[Robot, Trajectory]:
    """The robot and free trajectory a record-free job's ``params`` describe, run with ``seed``."""
    robot = job_robot(params)
    ctl, body = assemble(robot, job_body(params))
    traj = run_episode(
        ctl,
        body,
        params["n_frames"],
        seed=seed,
        drive=params["drive"],
        direction=params["direction"],
        ramp_frames=params["ramp_frames"],
        burn_in=params["burn_in"],
        label=robot.robot_id,
        stage="free run",
    )
    return robot, traj


def compute_free(spec: JobSpec, store: Store | None = None) -> dict[str, pa.Table]:
    """Run the free episode of a record-free job; tables ``summary`` and ``trace``."""
    seed = spec.seed("cpg")
    robot, traj = free_episode(dict(spec.params), seed)
    spec_c = robot.spec()
    decay = spec_c.filter.decay if spec_c.filter is not None else 0.0
    s = summarise(robot, traj, decay)
    row = {
        **s.as_dict(),
        "morphology": robot.morphology,
        "seed": seed,
        "dragger": s.mean_input <= FOOT_DRAGGER_INPUT,
    }
    row.pop("seconds")
    summary = schemas.table_from_rows([row], schemas.FREE_SUMMARY)
    return {"summary": summary, "trace": free_trace_table(traj)}


def free_trace_table(traj: Trajectory) -> pa.Table:
    """A free run's trace: z_raw, step events, motor signals, height and pose per frame."""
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
        schema=schemas.FREE_TRACE,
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
    summary = store.read_table(rec, "summary").to_pylist()[0]
    trace = store.read_table(rec, "trace")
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


@dataclass(frozen=True)
class FreeRuns:
    """The free runs of a robot set: the robots, their record-free job keys, and the summaries
    of those that are done (by robot id)."""

    robots: tuple[Robot, ...]
    keys: dict[str, str]
    summaries: dict[str, dict[str, Any]]

    @property
    def complete(self) -> bool:
        return all(r.robot_id in self.summaries for r in self.robots)

    @property
    def stepping(self) -> list[Robot]:
        """The robots that step (mean input > FOOT_DRAGGER_INPUT), in robot-set order."""
        return [
            r
            for r in self.robots
            if r.robot_id in self.summaries and not self.summaries[r.robot_id]["dragger"]
        ]

    @property
    def draggers(self) -> list[Robot]:
        return [
            r
            for r in self.robots
            if r.robot_id in self.summaries and self.summaries[r.robot_id]["dragger"]
        ]


def free_runs(store: Store, robots: list[Robot], specs: dict[str, JobSpec]) -> FreeRuns:
    """The free runs of ``robots`` (specs by robot id) as far as the store holds them."""
    summaries = {}
    for r in robots:
        rec = store.record(specs[r.robot_id].kind, specs[r.robot_id].key)
        if rec is not None:
            summaries[r.robot_id] = load_free(store, rec).summary
    return FreeRuns(tuple(robots), {k: s.key for k, s in specs.items()}, summaries)
