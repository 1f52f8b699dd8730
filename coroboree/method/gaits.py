"""What a free run measured: travel, speed, height, period, stability, mean input, steps."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from coroboree.method import metrics
from coroboree.robot.control.params import FRAME_SECONDS
from coroboree.robot.robot import Robot
from coroboree.robot.sim.episode import Trajectory


@dataclass(frozen=True)
class FreeRunSummary:
    """What a free run measured (units in the names)."""

    robot_id: str
    seconds: float
    forward_m: float
    sideways_m: float
    speed_m_s: float
    mean_height: float
    period_s: float
    fundamental_s: float
    stability: float
    mean_input: float
    steps_per_foot: tuple[int, ...]
    steps_per_period: tuple[float, ...]

    def as_dict(self) -> dict[str, Any]:
        return {k: list(v) if isinstance(v, tuple) else v for k, v in self.__dict__.items()}


def summarise(robot: Robot, traj: Trajectory, filter_decay: float) -> FreeRunSummary:
    """Distance, speed, height, period, stability, mean input and steps of a run."""
    n = traj.n_frames
    start = metrics.analysis_start(n)
    per = metrics.periodicity(traj.motor.T, start=start)
    fwd, side = traj.travel()
    steps = traj.events.sum(axis=0)
    cycles = (n - start) / per.period if per.period > 0 else 0.0
    late = traj.events[start:].sum(axis=0)
    z = (
        metrics.lowpass(traj.impulses(), metrics.frame_decay(filter_decay))
        if filter_decay > 0
        else np.zeros(n)
    )
    return FreeRunSummary(
        robot_id=robot.robot_id,
        seconds=n * FRAME_SECONDS,
        forward_m=fwd,
        sideways_m=side,
        speed_m_s=float(
            np.hypot(traj.x[-1] - traj.x[0], traj.y[-1] - traj.y[0]) / (n * FRAME_SECONDS)
        ),
        mean_height=float(np.mean(traj.height)),
        period_s=per.period * FRAME_SECONDS,
        fundamental_s=per.fundamental * FRAME_SECONDS,
        stability=per.stability,
        mean_input=float(np.mean(z)),
        steps_per_foot=tuple(int(s) for s in steps),
        steps_per_period=tuple(float(s / cycles) if cycles else 0.0 for s in late),
    )


def period_by(traj: Trajectory, convention: str) -> float:
    """A run's period (s) under a period convention (``metrics.PERIOD_CONVENTIONS``: "ours",
    the true lag, as :func:`summarise` reports it; "authors", the authors' routine, as a
    config with ``protocol.period = "authors"`` reports the periods of its pairs)."""
    start = metrics.analysis_start(traj.n_frames)
    return (
        metrics.periodicity(traj.motor.T, start=start, convention=convention).period * FRAME_SECONDS
    )
