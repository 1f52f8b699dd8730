"""The locomotion evaluation (METHOD §4): one task dataclass and its picklable, module-level
evaluation function (F1–F4, maximised; frames of 15 ms)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from coroboree.robot.bodies.base import BodyParams
from coroboree.robot.control.params import seconds_to_frames

WORST_LOCOMOTION = -1e6  # every objective of a genotype whose simulation failed
STAGE_SECONDS = 10.0  # one evolution stage (METHOD §0)
STAGE_FRAMES = seconds_to_frames(STAGE_SECONDS)  # 667 frames
EVOLUTION_RAMP_FRAMES = 20


@dataclass(frozen=True)
class LocomotionTask:
    """One locomotion evaluation: a CPG+body genotype, one episode per seed.

    stage_frames: frames per stage (three stages, 15 ms frames); ramp_frames:
    the joint ramp; body: the body parameters (None: the morphology's
    default); lateral: the sideways-penalty rule of ``objectives``.
    """

    morphology: str
    genes: tuple[int, ...]
    seeds: tuple[int, ...]
    stage_frames: int = STAGE_FRAMES
    ramp_frames: int = EVOLUTION_RAMP_FRAMES
    body: BodyParams | None = None
    lateral: str = "paper"


def evaluate_locomotion(task: LocomotionTask) -> np.ndarray:
    """F1–F4 (maximised) of a CPG+body genotype: the per-objective median over the task's seeds.

    Each seed runs one episode of 3·stage_frames frames with the three-stage
    drive/direction schedule of ``objectives.evaluation_schedule``, no filter.
    A simulation that goes unstable (``SimulationError``) or any non-finite
    objective in *any* of the seeds gives every objective ``WORST_LOCOMOTION``
    (−1e6): physics failure is not noise to be averaged away by the median,
    and the generation goes on.
    """
    from coroboree.method.objectives import evaluation_schedule, objectives
    from coroboree.robot.robot import assemble, genotype_robot
    from coroboree.robot.sim import episode

    if not task.seeds:
        raise ValueError("evaluate_locomotion needs at least one seed")
    worst = np.full(4, WORST_LOCOMOTION)
    ctl, body = assemble(genotype_robot(task.morphology, task.genes), task.body)
    schedule = evaluation_schedule(task.morphology, task.stage_frames)
    values = []
    for seed in task.seeds:
        try:
            traj = episode.run_episode(
                ctl,
                body,
                3 * task.stage_frames,
                seed=int(seed),
                drive=schedule.drive,
                direction=schedule.direction,
                ramp_frames=task.ramp_frames,
                label=f"{task.morphology} genotype",
            )
        except episode.SimulationError:
            return worst
        f = objectives(traj, schedule.bounds, task.lateral)
        if not np.all(np.isfinite(f)):
            return worst
        values.append(f)
    return np.median(np.array(values), axis=0)
