"""One robot on its body (coro sim)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from coroboree.config import ExperimentConfig
from coroboree.errors import CoroError
from coroboree.robot.bodies.base import BodyParams
from coroboree.robot.robot import Robot
from coroboree.store.store import Store


@dataclass(frozen=True)
class SimResult:
    robot: Robot
    trajectory: Any
    summary: Any
    body: BodyParams

    def to_dict(self) -> dict[str, Any]:
        """The robot, its free-run summary and its body parameters (not the trajectory)."""
        import dataclasses

        body = dataclasses.asdict(self.body) if dataclasses.is_dataclass(self.body) else self.body
        return {"robot": self.robot.robot_id, "summary": self.summary.as_dict(), "body": body}


def simulate(
    cfg: ExperimentConfig,
    store: Store,
    robot_ref: str,
    seconds: float,
    drive: float,
    direction: float | None,
    seed: int,
) -> SimResult:
    """Run one robot freely (no filter input) for ``seconds`` on the config's body."""
    from coroboree.method.gaits import summarise
    from coroboree.pipeline.robotsets import robot_or_import
    from coroboree.robot.control.params import seconds_to_frames
    from coroboree.robot.robot import assemble
    from coroboree.robot.sim.episode import run_episode

    if seconds <= 0:
        raise CoroError(f"the duration must be positive, got {seconds} s")
    n = seconds_to_frames(seconds)
    if n < 2:
        raise CoroError(f"{seconds} s is shorter than two 15 ms frames")
    robot = robot_or_import(cfg, store, robot_ref)
    body_params = cfg.body(robot.morphology)
    ctl, body = assemble(robot, body_params)
    traj = run_episode(
        ctl,
        body,
        n,
        seed=seed,
        drive=drive,
        direction=direction,
        label=robot.robot_id,
        stage="free run",
    )
    spec = robot.spec()
    decay = spec.filter.decay if spec.filter is not None else 0.0
    return SimResult(robot, traj, summarise(robot, traj, decay), body_params)
