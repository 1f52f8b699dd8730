"""The locomotion objectives F1–F4 (paper Eqs. 1–4, METHOD §4) and their schedule.

An evaluation is three stages of equal length run as one episode:
(1) direction −, drive ramping 1 → 0.5; (2) direction +, drive 0.5;
(3) direction +, drive 0.5 → 1. Between stages the direction moves linearly
to its new value over ``transition_frames`` (the study's code: 20 frames).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from coroboree.robot.morphology import get_morphology
from coroboree.robot.sim.episode import Trajectory

X0 = float(np.sqrt(5.0))  # m, scale of the lateral-motion penalty
Y0 = 2.5  # m, the stage-2 distance that maximises F2
LATERAL_RULES = ("paper", "published")


@dataclass(frozen=True)
class Schedule:
    """Per-frame drive and direction of an evaluation, and the stage boundaries (frame indices)."""

    drive: np.ndarray
    direction: np.ndarray
    bounds: tuple[int, ...]


def evaluation_schedule(
    morphology: str, stage_frames: int, transition_frames: int = 20
) -> Schedule:
    """The three-stage schedule; direction ∓0.015 rad (quadruped) or ∓1 (hexapod)."""
    mag = get_morphology(morphology).default_direction
    dirs = (-mag, mag, mag)
    drives = ((1.0, 0.5), (0.5, 0.5), (0.5, 1.0))
    n = 3 * stage_frames
    drive = np.empty(n)
    direction = np.empty(n)
    for s in range(3):
        j = np.arange(stage_frames)
        lo, hi = drives[s]
        drive[s * stage_frames : (s + 1) * stage_frames] = lo + (hi - lo) * j / stage_frames
        d = np.full(stage_frames, dirs[s])
        if s > 0 and transition_frames > 0:
            k = j < transition_frames
            d[k] = dirs[s - 1] + (dirs[s] - dirs[s - 1]) * j[k] / transition_frames
        direction[s * stage_frames : (s + 1) * stage_frames] = d
    return Schedule(drive, direction, tuple(s * stage_frames for s in range(4)))


def stage_travel(traj: Trajectory, bounds: tuple[int, ...]) -> tuple[np.ndarray, np.ndarray]:
    """(parallel y_i, perpendicular x_i) displacement per stage, m, relative to the heading at each stage's start."""
    par, perp = [], []
    last = traj.n_frames - 1
    for s in range(len(bounds) - 1):
        fwd, side = traj.travel(bounds[s], min(bounds[s + 1], last))
        par.append(fwd)
        perp.append(side)
    return np.array(par), np.array(perp)


def objectives(traj: Trajectory, bounds: tuple[int, ...], lateral: str = "paper") -> np.ndarray:
    """F1–F4 (to be maximised) of a three-stage trajectory.

    lateral: "paper" penalises the stage-1 sideways motion x_1 in F1–F3 as
    Eqs. 1–3 print it; "published" penalises each stage's own x_i, as the
    authors' code does. F4 = y0²·min(1, mean height)/(1 + rms tilt), tilt
    being the magnitude of (side, front) tilt in rad.
    """
    if lateral not in LATERAL_RULES:
        raise ValueError(f"lateral must be one of {LATERAL_RULES}, got {lateral!r}")
    y, x = stage_travel(traj, bounds)
    xs = x if lateral == "published" else np.full(3, x[0])
    pen = (xs / X0) ** 2
    f1 = -y[0] - pen[0]
    f2 = 2 * Y0 * y[1] - y[1] ** 2 - pen[1]
    f3 = y[2] - pen[2]
    height = min(1.0, float(np.mean(traj.height)))
    tilt = float(np.sqrt(np.mean(traj.side_tilt**2 + traj.front_tilt**2)))
    f4 = Y0 * Y0 * height / (1.0 + tilt)
    return np.array([f1, f2, f3, f4])
