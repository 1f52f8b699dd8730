"""Filter entrainment (METHOD §5): stimulus trains, the silent-filter test and the score.

Times are in frames (Δt = 0.015 s). A candidate filter is scored per
stimulus-period ratio r: the robot (fixed CPG+body) runs on its MuJoCo body
with a low-pass-filtered impulse train of period r × its free period as the
filter input;

    score = min(1, mean height) / (1 + |round(R) − R|/0.1 + σ0/0.1),
    R = 2·T_out/T_in,   score = 0 when R = 0 or R > 4.5,

T_out the gait period (autocorrelation of the motor signals over the
analysed window), T_in the stimulus period, σ0 the filter output's standard
deviation with no input (a good filter is silent at rest).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from coroboree.method import metrics
from coroboree.robot.bodies.base import BodyParams
from coroboree.robot.control.params import NEURON_DT
from coroboree.robot.genome import ControllerSpec

MAX_RATIO = 4.5  # R above this scores 0
PERIOD_EPSILON = 0.1  # scale of |round(R) − R|
SILENT_EPSILON = 0.1  # scale of σ0
STIMULUS_AMPLITUDE = 100.0
DROP_EVERY = 4


def impulse_train(
    period_frames: float,
    ratio: float,
    n_frames: int,
    rng: np.random.Generator | None = None,
    jitter: float = 0.0,
    amplitude: float = STIMULUS_AMPLITUDE,
    drop_every: int = DROP_EVERY,
) -> np.ndarray:
    """Impulses of height ``amplitude`` at frames round(k·T + ε_k), T = ratio × period_frames.

    Impulses k = 0, drop_every, 2·drop_every, … are dropped (the study drops
    the first and every 4th after it; drop_every ≤ 0 drops none). ε_k ~
    N(0, (jitter·T)²) frames, drawn from ``rng`` for every k when jitter > 0.
    Impulses falling outside 0 … n_frames−1 are lost; two on one frame make one.
    """
    period = float(ratio) * float(period_frames)
    if period <= 0:
        raise ValueError(f"the stimulus period must be positive, got {period} frames")
    if jitter < 0:
        raise ValueError(f"jitter must be non-negative, got {jitter}")
    k = np.arange(int(np.ceil(n_frames / period)) + 1)
    times = k * period
    if jitter > 0:
        if rng is None:
            raise ValueError("a jittered stimulus needs a random generator")
        times = times + rng.normal(0.0, jitter * period, len(k))
    idx = np.rint(times).astype(np.int64)
    keep = (idx >= 0) & (idx < n_frames)
    if drop_every > 0:
        keep &= k % drop_every != 0
    z = np.zeros(n_frames)
    z[idx[keep]] = amplitude
    return z


def stimulus_lowpass(x: np.ndarray, gamma: float) -> np.ndarray:
    """The stimulus low-pass of METHOD §5 at frame resolution.

    METHOD: y[s] = Σ_j f·e^(−f(s−j))·x[j] over substeps with f = γ·dt (dt =
    0.15). With impulses on each frame's first substep and y read there,
    y[t] = Σ_k γ·dt·e^(−2γ·dt·(t−k))·x[k] per frame: ``metrics.lowpass`` with
    the per-frame decay f = 2γ·dt = ``metrics.frame_decay(γ)``, scaled by
    γ·dt/f = 1/2. ``run_episode`` gives the frame's second substep y·(1 − γ·dt)
    (≈ e^(−γ·dt), as in Appendix A). A 100 impulse then peaks at 100·γ·dt, the
    same as a teacher's step in the learning protocol (50 × 2γ·dt).
    """
    f = metrics.frame_decay(gamma)
    return (gamma * NEURON_DT / f) * metrics.lowpass(x, f)


def stimulus(
    period_frames: float,
    ratio: float,
    n_frames: int,
    rng: np.random.Generator | None = None,
    jitter: float = 0.0,
    amplitude: float = STIMULUS_AMPLITUDE,
    drop_every: int = DROP_EVERY,
    *,
    gamma: float,
) -> np.ndarray:
    """The filter input (n_frames,): ``impulse_train`` low-passed with the filter's own decay γ."""
    train = impulse_train(period_frames, ratio, n_frames, rng, jitter, amplitude, drop_every)
    return stimulus_lowpass(train, gamma)


def silent_std(
    spec: ControllerSpec, n_frames: int, seed: int, drive: float = 0.5, direction: float = 0.0
) -> float:
    """σ0: std of the filter output with zero input over the second half, mean over modules.

    The filter takes no feedback from the CPG or the body, so its output is
    that of a zero-input episode (``Trajectory.filter_out``) without running
    the physics: the controller alone is stepped with zero tilt.
    """
    from coroboree.robot.control.controller import Controller

    if spec.filter is None:
        return 0.0
    ctl = Controller(spec)
    ctl.reset(seed, drive)
    out = np.empty((n_frames, ctl.n_limbs))
    for t in range(n_frames):
        ctl.step(0.0, 0.0, 0.0, 0.0, drive, direction, 1.0, record=True)
        out[t] = ctl.fout_rec[1]
    return float(np.mean(np.std(out[n_frames // 2 :], axis=0)))


def entrainment_ratio(out_period: float, in_period: float) -> float:
    """R = 2·T_out/T_in (both in frames)."""
    return 2.0 * float(out_period) / float(in_period)


def period_score(ratio_r: float, sigma0: float) -> float:
    """1/(1 + |round(R) − R|/0.1 + σ0/0.1), or 0 when R = 0 or R > 4.5."""
    if ratio_r <= 0 or ratio_r > MAX_RATIO:
        return 0.0
    return 1.0 / (1.0 + abs(round(ratio_r) - ratio_r) / PERIOD_EPSILON + sigma0 / SILENT_EPSILON)


@dataclass(frozen=True)
class FilterScore:
    """One stimulus condition: ratio r, stimulus period T_in and gait period T_out (frames),
    R = 2·T_out/T_in, mean height (normalised), σ0, and the score (0 … 1; 0 if the physics failed)."""

    ratio: float
    in_period: float
    out_period: int
    r: float
    height: float
    sigma0: float
    score: float
    failed: bool = False


@dataclass(frozen=True)
class EntrainmentTask:
    """One filter genotype scored for each stimulus ratio (METHOD §5).

    free_period: the robot's free gait period, frames; seeds: one episode
    seed per ratio; one generator ``default_rng(jitter_seed)`` draws the
    jitter of all ratios in turn; σ0 comes from one silent run with
    ``silent_seed``; direction None: the morphology's forward value (the
    study's filter runs used 0); body: the body parameters (None: default).
    """

    morphology: str
    cpg_body: tuple[int, ...]
    filter_genes: tuple[int, ...]
    free_period: float
    ratios: tuple[float, ...]
    n_frames: int
    seeds: tuple[int, ...]
    jitter_seed: int
    silent_seed: int
    jitter: float = 0.0
    drive: float = 0.5
    direction: float | None = None
    ramp_frames: int = 20
    body: BodyParams | None = None


def _score_one(
    ctl,
    body,
    task: EntrainmentTask,
    ratio: float,
    seed: int,
    rng: np.random.Generator,
    sigma0: float,
    direction: float,
) -> FilterScore:
    from coroboree.robot.sim.episode import SimulationError, run_episode

    spec: ControllerSpec = ctl.spec
    assert spec.filter is not None
    n_frames = task.n_frames
    t_in = ratio * task.free_period
    z = stimulus(task.free_period, ratio, n_frames, rng, task.jitter, gamma=spec.filter.decay)
    try:
        traj = run_episode(
            ctl,
            body,
            n_frames,
            seed=seed,
            drive=task.drive,
            direction=direction,
            ramp_frames=task.ramp_frames,
            inputs=z,
            label=f"{spec.morphology} filter",
        )
    except SimulationError:
        return FilterScore(ratio, t_in, 0, 0.0, 0.0, sigma0, 0.0, failed=True)
    height = float(np.mean(traj.height))
    per = metrics.periodicity(traj.motor.T, start=metrics.analysis_start(n_frames))
    r = entrainment_ratio(per.period, t_in)
    score = min(1.0, height) * period_score(r, sigma0)
    if not np.isfinite(score):
        return FilterScore(ratio, t_in, per.period, r, height, sigma0, 0.0, failed=True)
    return FilterScore(ratio, t_in, per.period, r, height, sigma0, float(score))


def filter_scores(task: EntrainmentTask) -> list[FilterScore]:
    """Score the task's filter for each ratio (episode seed ``seeds[k]`` for ratio k)."""
    from coroboree.robot.robot import assemble, genotype_robot

    if len(task.seeds) != len(task.ratios):
        raise ValueError(f"{len(task.ratios)} ratios need as many seeds, got {len(task.seeds)}")
    robot = genotype_robot(task.morphology, task.cpg_body, task.filter_genes)
    ctl, body = assemble(robot, task.body)
    spec = ctl.spec
    dirn = spec.layout.default_direction if task.direction is None else float(task.direction)
    sigma0 = silent_std(spec, task.n_frames, task.silent_seed, task.drive, dirn)
    rng = np.random.default_rng(task.jitter_seed)
    return [
        _score_one(ctl, body, task, r, int(s), rng, sigma0, dirn)
        for r, s in zip(task.ratios, task.seeds, strict=True)
    ]


def evaluate_entrainment(task: EntrainmentTask) -> np.ndarray:
    """The objectives (maximised) of a filter genotype: one score per ratio, (len(ratios),)."""
    return np.array([s.score for s in filter_scores(task)])


@dataclass(frozen=True)
class FreePeriodTask:
    """One free run of a CPG+body genotype (no filter, no input), for its gait period."""

    morphology: str
    cpg_body: tuple[int, ...]
    n_frames: int
    seed: int
    drive: float = 0.5
    direction: float | None = None
    ramp_frames: int = 20
    body: BodyParams | None = None


def free_period(task: FreePeriodTask) -> int:
    """The robot's free gait period in frames (0: no periodic gait).

    ``metrics.periodicity`` of the motor signals over ``metrics.analysis_start`` on.
    """
    from coroboree.robot.robot import assemble, genotype_robot
    from coroboree.robot.sim.episode import run_episode

    ctl, body = assemble(genotype_robot(task.morphology, task.cpg_body), task.body)
    traj = run_episode(
        ctl,
        body,
        task.n_frames,
        seed=task.seed,
        drive=task.drive,
        direction=task.direction,
        ramp_frames=task.ramp_frames,
        label=f"{task.morphology} free run",
    )
    return metrics.periodicity(traj.motor.T, start=metrics.analysis_start(task.n_frames)).period
