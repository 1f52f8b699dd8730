"""Calibrating a body to the study's free-run data: the measures of a candidate body and its loss.

One *evaluation* of a candidate body (and step sensor) of one morphology runs
that morphology's 18 study robots freely (60 s, drive 0.5, forward) and
compares what they did with what the study published about the same robots'
free runs — and nothing else (``legacy.CALIBRATION_STEMS``): the outcomes of
the learning stages are the held-out test and are never read.

The loss is a weighted sum of terms, each 0 when the body matches:

- ``input_rank``: (1 − ρ)/2, ρ the Spearman correlation of the robots' mean
  input as teachers (ours vs the study's);
- ``input_scale``: |ln(median ours / median study)| over the study's non-draggers;
- ``draggers``: (Σ over the study's draggers of how far our mean input is above
  0.25, in units of 0.25 and at most 1, + robots we make drag that it did not) / 5:
  a study dragger counts as found only well inside the rule, since the rule's
  0.5 is a knife edge;
- ``periods``: the share of the study's non-draggers whose free period (the
  authors' convention) is not within 2 frames of the study's, or of twice or
  half of it (the estimator may pick either);
- ``walking``: the share of the study's non-draggers that fall or get less than
  ``MIN_TRAVEL`` away from where they started: the sanity term, robots must
  still walk (forward travel is reported beside it; some of the study's
  quadrupeds walk backwards on our bodies, whatever the body parameters);
- ``shape``: per teacher the median over learners of d(x_F, z_T), the distance
  of a learner's free gait from the teacher's signal before any learning:
  (1 − ρ)/2 of ours vs the study's plus half |ln(median ratio)|;
- ``height``: (1 − ρ)/2 of the free heights (the study's units differ: ranks only);
- ``dragger_set`` (optional, off unless a config weights it): how many robots are on the
  wrong side of the study's own rule (mean input ≤ 0.5): a study dragger that walks or a study
  walker that drags, each counting 1. With a large weight (``calibration.weights.dragger_set``,
  e.g. 4, several times a whole loss) it makes the study's robot set a near-hard constraint:
  a candidate that changes who drags is heavily penalised (not infeasible, so that CMA-ES
  still sees a gradient towards the set from where it starts).

d(x_F, z_T) couples the morphologies (the learners of a teacher are of both
kinds): the calibration of one morphology holds the other's body fixed, and
``pipeline.calibration`` alternates between them.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.stats import spearmanr

from coroboree.method import metrics
from coroboree.robot.bodies.base import BodyParams
from coroboree.study.paper import FOOT_DRAGGER_INPUT

MIN_TRAVEL = 0.5  # m from the start after a 60 s free run: less is not walking
PERIOD_TOLERANCE = 2  # frames

DEFAULT_WEIGHTS: dict[str, float] = {
    "input_rank": 2.0,
    "input_scale": 1.0,
    "draggers": 1.0,
    "periods": 1.0,
    "walking": 2.0,
    "shape": 0.5,
    "height": 0.25,
}
# Terms a config may weight that are left out of the loss (and of its record) otherwise, so
# that a calibration not asking for them keeps its job key and tables.
OPTIONAL_TERMS = ("dragger_set",)
TERMS = tuple(DEFAULT_WEIGHTS) + OPTIONAL_TERMS


@dataclass(frozen=True)
class RobotRun:
    """What one robot did in a free run on a candidate body (means over the seeds).

    mean_input: mean of z_raw low-passed with each learner's γ, averaged over
    the study's learners (as the study's row means); period: frames, the
    authors' convention (median over seeds); height: mean normalised height;
    forward: m along the start heading; travel: m from the start; fell: any
    seed fell; z_raw, events_lpf_own: the first seed's teacher signal and its
    own step train low-passed with its own γ (for d(x_F, z_T)).
    """

    robot_id: str
    mean_input: float
    period: int
    height: float
    forward: float
    travel: float
    fell: bool
    steps_per_cycle: float
    z_raw: np.ndarray
    events_lpf_own: np.ndarray


def wrong_side(draggers: set[str], study_draggers: set[str], robots: set[str]) -> int:
    """Robots of ``robots`` on the wrong side of the study's dragger rule: a study dragger that
    steps here or a study walker that drags (``draggers``: ours)."""
    return len((draggers ^ study_draggers) & robots)


def spearman(a: list[float], b: list[float]) -> float:
    """Spearman's ρ, 0 when either side is constant or too short."""
    if len(a) < 3 or np.ptp(a) == 0 or np.ptp(b) == 0:
        return 0.0
    rho = spearmanr(a, b).statistic
    return 0.0 if not np.isfinite(rho) else float(rho)


def period_ok(ours: int, study_s: float) -> bool:
    """Within 2 frames of the study's period, or of twice or half of it (both in frames)."""
    target = study_s / metrics.FRAME_SECONDS
    return ours > 0 and any(abs(ours - k * target) <= PERIOD_TOLERANCE for k in (0.5, 1.0, 2.0))


def d_free_target(
    teachers: Mapping[str, RobotRun],
    learners: Mapping[str, RobotRun],
    decays: Mapping[str, float],
    teacher_period: Mapping[str, int],
    window: metrics.DWindow = metrics.PUBLISHED_WINDOW,
) -> dict[str, float]:
    """Per teacher the median over learners (≠ teacher) of d(x_F, z_T).

    z_T = the teacher's z_raw low-passed with the learner's γ; x_F = the
    learner's own free step train; the lag range follows the teacher's period
    (frames). The default window is the one the study's tables were made with.
    """
    out = {}
    for t, tr in teachers.items():
        ds = []
        for learner, lr in learners.items():
            if learner == t:
                continue
            z_t = metrics.lowpass(tr.z_raw, metrics.frame_decay(decays[learner]))
            ds.append(metrics.d_metric(lr.events_lpf_own, z_t, max(1, teacher_period[t]), window))
        out[t] = float(np.median(ds)) if ds else float("nan")
    return out


@dataclass(frozen=True)
class Evaluation:
    """A candidate's loss, its weighted terms and the target measures it reached."""

    loss: float
    terms: dict[str, float]
    targets: dict[str, Any]


def evaluate(
    runs: Mapping[str, RobotRun],
    study: Any,
    shape: dict[str, float] | None,
    weights: Mapping[str, float] = DEFAULT_WEIGHTS,
) -> Evaluation:
    """The loss of one morphology's runs against the study's free-run data (``StudyFreeRuns``).

    shape: our per-teacher medians of d(x_F, z_T) (``d_free_target``), or None to leave the
    term out.
    """
    ids = sorted(runs)
    draggers = set(study.draggers)
    walkers = [r for r in ids if r not in draggers]
    ours_in = [runs[r].mean_input for r in ids]
    study_in = [study.mean_input[r] for r in ids]
    rho = spearman(ours_in, study_in)
    med_ours = float(np.median([runs[r].mean_input for r in walkers]))
    med_study = float(np.median([study.mean_input[r] for r in walkers]))
    ratio = med_ours / med_study if med_study > 0 else float("nan")
    our_draggers = {r for r in ids if runs[r].mean_input <= FOOT_DRAGGER_INPUT}
    missed = len(draggers & set(ids) - our_draggers)
    extra = len(our_draggers - draggers)
    periods_ok = [r for r in walkers if period_ok(runs[r].period, study.free_period_s[r])]
    walking = [r for r in walkers if not runs[r].fell and runs[r].travel >= MIN_TRAVEL]
    forward = [runs[r].forward for r in walkers]
    rho_h = spearman([runs[r].height for r in ids], [study.free_height[r] for r in ids])
    soft_missed = sum(
        min(1.0, max(0.0, runs[r].mean_input - FOOT_DRAGGER_INPUT / 2) / (FOOT_DRAGGER_INPUT / 2))
        for r in draggers & set(ids)
    )
    raw = {
        "input_rank": (1.0 - rho) / 2.0,
        "input_scale": abs(math.log(ratio)) if ratio > 0 else 5.0,
        "draggers": (soft_missed + extra) / 5.0,
        "periods": 1.0 - len(periods_ok) / len(walkers),
        "walking": 1.0 - len(walking) / len(walkers),
        "height": (1.0 - rho_h) / 2.0,
        "shape": 0.0,
    }
    if "dragger_set" in weights:
        raw["dragger_set"] = float(wrong_side(our_draggers, draggers, set(ids)))
    targets: dict[str, Any] = {
        "input_spearman": rho,
        "input_median_ours": med_ours,
        "input_median_study": med_study,
        "input_median_ratio": ratio,
        "draggers_found": len(draggers & set(ids)) - missed,
        "draggers_study": len(draggers & set(ids)),
        "draggers_extra": extra,
        "periods_within": len(periods_ok),
        "walkers": len(walkers),
        "walking": len(walking),
        "forward_median": float(np.median(forward)),
        "forward_positive": sum(f > 0 for f in forward),
        "height_spearman": rho_h,
    }
    if shape is not None:
        teachers = [t for t in ids if np.isfinite(shape.get(t, np.nan))]
        study_shape = _study_shape(study, teachers)
        rho_s = spearman([shape[t] for t in teachers], [study_shape[t] for t in teachers])
        med = float(np.median([shape[t] for t in teachers]))
        med_st = float(np.median([study_shape[t] for t in teachers]))
        raw["shape"] = (1.0 - rho_s) / 2.0 + 0.5 * abs(math.log(med / med_st))
        targets |= {"shape_spearman": rho_s, "shape_median_ours": med, "shape_median_study": med_st}
    terms = {k: float(weights.get(k, 0.0)) * v for k, v in raw.items()}
    return Evaluation(float(sum(terms.values())), terms, targets)


def _study_shape(study: Any, teachers: list[str]) -> dict[str, float]:
    out = {}
    for t in teachers:
        ds = [v for (tt, _learner), v in study.d_free_target.items() if tt == t]
        out[t] = float(np.median(ds)) if ds else float("nan")
    return out


@dataclass(frozen=True)
class CandidateTask:
    """The free runs of one candidate body: robots (id, morphology, CPG+body genes, filter
    genes), one episode per seed per robot (``seeds[robot_id]``), of ``n_frames`` at ``drive``;
    decays: the study's learners' filter γ, for the teachers' mean input."""

    body: BodyParams
    robots: tuple[tuple[str, str, tuple[int, ...], tuple[int, ...]], ...]
    seeds: Mapping[str, tuple[int, ...]]
    n_frames: int
    drive: float
    decays: tuple[float, ...]


def run_candidate(task: CandidateTask) -> dict[str, RobotRun]:
    """Every robot of the task freely on its body, its seeds combined (``combine``); a robot
    whose physics fails counts as fallen."""
    from coroboree.robot.robot import Robot, assemble
    from coroboree.robot.sim.episode import SimulationError, run_episode

    out = {}
    for rid, morph, cpg_body, filt in task.robots:
        robot = Robot(rid, morph, cpg_body, filt, "legacy")
        ctl, body = assemble(robot, task.body)
        own = robot.spec().filter.decay
        runs, failed = [], False
        for seed in task.seeds[rid]:
            try:
                traj = run_episode(ctl, body, task.n_frames, seed=int(seed), drive=task.drive)
            except SimulationError:
                failed = True
                continue
            travel = float(np.hypot(traj.x[-1] - traj.x[0], traj.y[-1] - traj.y[0]))
            runs.append(
                robot_run(
                    rid,
                    traj.impulses(),
                    traj.motor,
                    traj.height,
                    traj.travel()[0],
                    travel,
                    own,
                    task.decays,
                    traj.events,
                )
            )
        out[rid] = combine(rid, runs, failed, task.n_frames)
    return out


def combine(robot_id: str, runs: list[RobotRun], failed: bool, n_frames: int) -> RobotRun:
    """One robot's runs over its seeds as one: means (the period: the median), fell if any
    fell or failed, the first run's signals."""
    if not runs:
        zeros = np.zeros(n_frames)
        return RobotRun(robot_id, 0.0, 0, 0.0, 0.0, 0.0, True, 0.0, zeros, zeros)
    return RobotRun(
        robot_id,
        float(np.mean([r.mean_input for r in runs])),
        int(np.median([r.period for r in runs])),
        float(np.mean([r.height for r in runs])),
        float(np.mean([r.forward for r in runs])),
        float(np.mean([r.travel for r in runs])),
        failed or any(r.fell for r in runs),
        float(np.mean([r.steps_per_cycle for r in runs])),
        runs[0].z_raw,
        runs[0].events_lpf_own,
    )


def robot_run(
    robot_id: str,
    z_raw: np.ndarray,
    motor: np.ndarray,
    height: np.ndarray,
    forward: float,
    travel: float,
    own_decay: float,
    learner_decays: tuple[float, ...],
    events: np.ndarray,
) -> RobotRun:
    """The measures of one free run (a candidate's seed, or a stored record-free job).

    own_decay, learner_decays: filter γ of the robot and of the study's learners.
    """
    n = len(z_raw)
    start = metrics.analysis_start(n)
    inputs = [np.mean(metrics.lowpass(z_raw, metrics.frame_decay(g))) for g in learner_decays]
    per = metrics.periodicity(motor.T, start=start, convention="authors")
    cycles = (n - start) / per.period if per.period > 0 else 0.0
    spc = float(np.median(events[start:].sum(axis=0))) / cycles if cycles else 0.0
    return RobotRun(
        robot_id,
        float(np.mean(inputs)),
        per.period,
        float(np.mean(height)),
        forward,
        travel,
        bool(np.min(height[start:]) < 0.5),
        spc,
        z_raw,
        metrics.lowpass(z_raw, metrics.frame_decay(own_decay)),
    )
