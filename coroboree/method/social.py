"""The social learning protocol (paper §3.3–3.6, METHOD §6 and Appendix A).

A learner hears a teacher's step impulses, low-pass filtered with the
learner's own decay γ (z_T). Four stages, each restarting the learner from its
seeded initial state:

1. free: no input → x_F;
2. sync: z_T drives the filter → x_S; then delay learning from the
   cross-correlation of each foot's steps with z_T;
3. weight learning: z_T still drives the filter while delayed foot impulses
   feed a leaky integrate-and-fire neuron whose output z_L is matched to z_T;
4. self-sync: z_L replaces z_T, weights fixed, LIF threshold homeostatic → x_L.

The arithmetic follows Appendix A exactly, so that the reference traces in
``reference/protocol_*.npz`` are reproduced.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from coroboree.method import metrics
from coroboree.robot.bodies.base import Body
from coroboree.robot.control import learned_stage as variants
from coroboree.robot.control.controller import Controller
from coroboree.robot.control.lif import LIFFeedback
from coroboree.robot.control.params import FRAME_SECONDS
from coroboree.robot.sim.episode import Trajectory, run_episode
from coroboree.study.paper import PAPER_GAMMA

HOMEOSTASIS_RULES = ("paper", "published")
LEARNED_STAGES = variants.LEARNED_STAGES
STAGE_SEEDS = ("learner", "pair")


@dataclass(frozen=True)
class ProtocolParams:
    """Constants of the protocol (METHOD §6).

    n_frames: frames per stage (4,000 = 60 s); gamma: LIF decay Γ (1/s);
    rate: weight learning rate a; w_max: weight cap; impulse: z_raw per step
    event; feedback_start: frame after which feedback runs; window: frames of
    the homeostasis moving average; k, eta: homeostasis tolerance and step;
    homeostasis: "paper" (Eq. 11: Δb = η(z̄_L − E)/k below E/k) or
    "published" (the authors' code: Δb = η(z̄_L − E/k)); drive: brain-stem
    drive; ramp_frames: joint ramp; delay_start: fraction of the sync stage
    skipped by delay learning; peak_distance: minimal peak distance as a
    fraction of the learner period; stage_seeds: "learner" (every stage
    restarts from the learner's own seed) or "pair" (the free stage from the
    learner's seed, the others from a per-pair seed, as the authors' code);
    period: the period convention of ``metrics.periodicity`` ("ours": the true
    lag; "authors": the authors' routine, one frame less) for the learner's
    sync period P (delays, θ), the reported periods and the teacher's period
    in d(X, Y); learned_stage: the self-sync stage's variant (``robot.control.learned_stage``;
    "paper" is stage 4 as the study ran it).
    """

    n_frames: int = 4000
    gamma: float = PAPER_GAMMA
    rate: float = 0.01
    w_max: float = 1.5
    impulse: float = 50.0
    feedback_start: int = 100
    window: int = 200
    k: float = 1.5
    eta: float = 2e-4
    homeostasis: str = "paper"
    drive: float = 0.5
    ramp_frames: int = 50
    delay_start: float = 0.1
    peak_distance: float = 0.05
    stage_seeds: str = "learner"
    period: str = "ours"
    learned_stage: str = "paper"

    def __post_init__(self) -> None:
        if self.gamma <= 0:
            raise ValueError(f"the LIF decay Γ must be positive, got {self.gamma}")
        if self.homeostasis not in HOMEOSTASIS_RULES:
            raise ValueError(
                f"homeostasis must be one of {HOMEOSTASIS_RULES}, got {self.homeostasis!r}"
            )
        if self.stage_seeds not in STAGE_SEEDS:
            raise ValueError(f"stage_seeds must be one of {STAGE_SEEDS}, got {self.stage_seeds!r}")
        if self.period not in metrics.PERIOD_CONVENTIONS:
            raise ValueError(
                f"period must be one of {metrics.PERIOD_CONVENTIONS}, got {self.period!r}"
            )
        if self.learned_stage not in LEARNED_STAGES:
            raise ValueError(
                f"learned_stage must be one of {LEARNED_STAGES}, got {self.learned_stage!r}"
            )
        if self.n_frames <= self.feedback_start + self.window + 1:
            raise ValueError(f"a stage of {self.n_frames} frames is too short for the protocol")

    @property
    def trace_frames(self) -> int:
        """T = round(2/(Γ·Δt)): frames of the weight-learning trace."""
        return int(round(2.0 / (self.gamma * FRAME_SECONDS)))

    def key_params(self) -> dict[str, Any]:
        """The constants as a job key holds them: ``learned_stage`` only when it is not the
        paper's, so that the keys of the paper's jobs stay what they were."""
        out = asdict(self)
        if out["learned_stage"] == "paper":
            del out["learned_stage"]
        return out


def teacher_input(z_raw: np.ndarray, learner_decay: float) -> np.ndarray:
    """z_T: the teacher's impulses low-pass filtered with the learner's γ (f = γ·dt·2 per frame)."""
    return metrics.lowpass(z_raw, metrics.frame_decay(learner_decay))


@dataclass(frozen=True)
class Delays:
    """Delay learning result: per limb, delays (frames), mean peak height (−1: none), threshold θ."""

    lags: tuple[tuple[int, ...], ...]
    heights: tuple[float, ...]
    thresholds: tuple[int, ...]


def learn_delays(
    z_teacher: np.ndarray, sensors: np.ndarray, period: int, params: ProtocolParams
) -> Delays | None:
    """Delays and thresholds from the sync stage (Appendix A), or None when learning stops.

    sensors: (N, m) step trains, +1 at a step event, −1 otherwise; period:
    the learner's gait period in the sync stage, frames.
    """
    n = len(z_teacher)
    t0 = int(round(params.delay_start * n))
    if period <= 0 or np.std(z_teacher[t0:]) == 0:
        return None
    lags, heights, thresholds = [], [], []
    for i in range(sensors.shape[1]):
        s = sensors[t0:, i]
        found = metrics.limb_delays(z_teacher[t0:], s, period, params.peak_distance)
        lags.append(found.lags)
        heights.append(found.height)
        thresholds.append(int(round(np.count_nonzero(s > 0) * period / (n - t0))))
    if all(h < 0 for h in heights):
        return None
    return Delays(tuple(lags), tuple(heights), tuple(thresholds))


@dataclass(frozen=True)
class StageRun:
    """One stage: its trajectory, and for the feedback stages the LIF record."""

    trajectory: Trajectory
    feedback: LIFFeedback | None = None


@dataclass(frozen=True)
class PairRun:
    """Everything one teacher–learner run produced (stages 3–4 None when delays were not found)."""

    z_teacher: np.ndarray
    free: StageRun
    sync: StageRun
    sync_period: int
    delays: Delays | None
    learning: StageRun | None
    selfsync: StageRun | None


def sensors_of(traj: Trajectory) -> np.ndarray:
    """Step trains as the protocol reads them: (N, m), +1 at a step event, −1 otherwise."""
    return np.where(traj.events, 1.0, -1.0)


def run_pair(
    learner: Controller,
    body: Body,
    z_raw: np.ndarray,
    seed: int,
    params: ProtocolParams,
    direction: float | None = None,
    sync_period: int | None = None,
    free: StageRun | None = None,
    label: str = "learner",
    stage_seed: int | None = None,
) -> PairRun:
    """Run the four stages for one learner hearing ``z_raw`` (the teacher's impulses).

    The free stage starts from ``seed``, the other three from ``stage_seed``
    (default: ``seed`` too). sync_period overrides the learner's measured
    sync-stage period (frames), as the golden test does; ``free`` reuses an
    already simulated free stage (it depends only on the learner and ``seed``).
    """
    n = params.n_frames
    if len(z_raw) != n:
        raise ValueError(f"the teacher signal has {len(z_raw)} frames, the stages {n}")
    decay = learner.p.f_decay
    z_t = teacher_input(np.asarray(z_raw, dtype=np.float64), decay)
    common = dict(drive=params.drive, direction=direction, ramp_frames=params.ramp_frames)
    if free is None:
        free = StageRun(
            run_episode(learner, body, n, seed=seed, label=label, stage="free", **common)
        )
    kw = dict(seed=seed if stage_seed is None else stage_seed, **common)
    sync = StageRun(run_episode(learner, body, n, inputs=z_t, label=label, stage="sync", **kw))
    if sync_period is None:
        sync_period = metrics.periodicity(
            sync.trajectory.motor.T, start=n // 2, convention=params.period
        ).period
    delays = learn_delays(z_t, sensors_of(sync.trajectory), sync_period, params)
    if delays is None:
        return PairRun(z_t, free, sync, sync_period, None, None, None)
    m = learner.n_limbs
    omega = input_frequency(z_t) if params.learned_stage == "afo" else None
    wl = LIFFeedback(delays, np.zeros(m), decay, params, teacher=z_t, omega=omega)
    learning = StageRun(
        run_episode(learner, body, n, feedback=wl, label=label, stage="weight learning", **kw), wl
    )
    ss = LIFFeedback(
        delays,
        wl.w.copy(),
        decay,
        params,
        teacher_mean=float(np.mean(z_t)),
        **selfsync_memory(params, z_t, wl),
    )
    selfsync = StageRun(
        run_episode(learner, body, n, feedback=ss, label=label, stage="self-sync", **kw), ss
    )
    return PairRun(z_t, free, sync, sync_period, delays, learning, selfsync)


def input_period(z_t: np.ndarray) -> int:
    """The period of what the learner hears (frames; 0: none), as it measures it: the
    autocorrelation peak of z_T over its second half (``metrics.periodicity``)."""
    return metrics.periodicity(z_t[None, :], start=len(z_t) // 2).period


def input_frequency(z_t: np.ndarray) -> float:
    """The ``afo`` oscillator's starting frequency (rad per frame): 2π over the input's
    period, or over 1 s when it has none."""
    period = input_period(z_t)
    return 2.0 * np.pi / (period if period > 0 else round(1.0 / FRAME_SECONDS))


def selfsync_memory(params: ProtocolParams, z_t: np.ndarray, learning: LIFFeedback) -> dict:
    """What a learned-stage variant carries from the stages with the teacher into self-sync
    (keyword arguments of :class:`LIFFeedback`): the remembered z_T of ``rehearse`` and ``replay``
    (at the period the learner measures in z_T, ``metrics.periodicity`` over its second
    half), the ``afo`` variant's oscillator frequency at the end of weight learning."""
    if params.learned_stage in variants.REMEMBERS:
        n = params.n_frames
        return {"target": variants.rehearsal_target(z_t, input_period(z_t), n)}
    if params.learned_stage == "afo":
        return {"omega": learning.omega}
    return {}


# --- the measures of one pair (METHOD §6) -------------------------------------------------


def learned_signal(traj: Trajectory, decay: float) -> np.ndarray:
    """A learner's own step train, low-passed like its input: x = LPF(50 × step events)."""
    return metrics.lowpass(traj.impulses(), metrics.frame_decay(decay))


def _stage_measures(prefix: str, traj: Trajectory, convention: str) -> dict[str, float]:
    n = traj.n_frames
    start = metrics.analysis_start(n)
    per = metrics.periodicity(traj.motor.T, start=start, convention=convention)
    return {
        f"{prefix}_height": float(np.mean(traj.height[start:])),
        f"{prefix}_period": per.period * FRAME_SECONDS,
        f"{prefix}_stability": per.stability,
    }


def pair_measures(
    run: PairRun,
    teacher_period: int,
    learner_decay: float,
    d_window: str,
    gamma: float,
    period: str = "ours",
) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """The pair's row (``schemas.PAIRS`` measure columns) and its time series.

    teacher_period: the teacher's free period in frames (the d-window's lag
    range); d_window: a key of ``metrics.D_WINDOWS``; period: the period
    convention of the reported periods.
    """
    window = metrics.D_WINDOWS[d_window]
    t_t = max(1, teacher_period)
    z_t = run.z_teacher
    free, sync = run.free.trajectory, run.sync.trajectory
    x_f = learned_signal(free, learner_decay)
    x_s = learned_signal(sync, learner_decay)
    n = free.n_frames
    start = metrics.analysis_start(n)
    row: dict[str, Any] = {
        "gamma": gamma,
        "mean_input": float(np.mean(z_t)),
        **_stage_measures("free", free, period),
        **_stage_measures("sync", sync, period),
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
                **_stage_measures("learn", learned, period),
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
