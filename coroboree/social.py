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

import math
from dataclasses import dataclass

import numpy as np

from coroboree import metrics
from coroboree.bodies.base import Body
from coroboree.control.controller import Controller
from coroboree.control.params import FRAME_SECONDS, NEURON_DT
from coroboree.episode import Trajectory, run_episode

HOMEOSTASIS_RULES = ("paper", "published")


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
    fraction of the learner period.
    """

    n_frames: int = 4000
    gamma: float = 10.0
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

    def __post_init__(self) -> None:
        if self.gamma <= 0:
            raise ValueError(f"the LIF decay Γ must be positive, got {self.gamma}")
        if self.homeostasis not in HOMEOSTASIS_RULES:
            raise ValueError(
                f"homeostasis must be one of {HOMEOSTASIS_RULES}, got {self.homeostasis!r}"
            )
        if self.n_frames <= self.feedback_start + self.window + 1:
            raise ValueError(f"a stage of {self.n_frames} frames is too short for the protocol")

    @property
    def trace_frames(self) -> int:
        """T = round(2/(Γ·Δt)): frames of the weight-learning trace."""
        return int(round(2.0 / (self.gamma * FRAME_SECONDS)))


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


class LIFFeedback:
    """The delayed-impulse feedback of stages 3 and 4, as an episode callback.

    With ``teacher`` given (weight learning) the filter hears z_T and the
    weights learn; without it (self-sync) the filter hears z_L, the weights
    are fixed and the threshold is homeostatic around E = ``teacher_mean``.
    Records per frame: S (N, m), weights (N, m; NaN before learning), zsub
    (2N) the feedback at substep resolution, threshold (N; NaN before
    homeostasis). ``__call__`` is the readable reference; the compiled episode
    loop runs the same arithmetic on the same arrays (``episode_compiled``).
    """

    def __init__(
        self,
        delays: Delays,
        weights: np.ndarray,
        learner_decay: float,
        params: ProtocolParams,
        teacher: np.ndarray | None = None,
        teacher_mean: float | None = None,
    ) -> None:
        n = params.n_frames
        m = len(delays.lags)
        self.p = params
        self.m = m
        self.learning = teacher is not None
        if not self.learning and teacher_mean is None:
            raise ValueError("self-sync needs the teacher's mean input")
        self.teacher = np.asarray(teacher if teacher is not None else np.zeros(n), dtype=np.float64)
        self.teacher_mean = float(teacher_mean) if teacher_mean is not None else 0.0
        self.w = np.array(weights, dtype=np.float64)
        self.state = np.array([0.0, 1.0, 0.0])  # V, b, z_L
        self.gamma_dt = learner_decay * NEURON_DT
        self.out = params.impulse * learner_decay * NEURON_DT  # I_out = 50·γ·dt
        self.leak = 1.0 - params.gamma * FRAME_SECONDS
        self.coef = params.rate / m
        self.kernel = np.array(
            [math.exp(-params.gamma * FRAME_SECONDS * t2) for t2 in range(params.trace_frames)]
        )
        self.theta = np.array([max(1, th) for th in delays.thresholds], dtype=np.int64)
        # Offsets o = τ − j (j ∈ {−1, 0, 1}) so that count_i(t) = Σ_o s_i(t − o).
        offsets = [sorted(tau - j for tau in lags for j in (-1, 0, 1)) for lags in delays.lags]
        self.offsets = np.array([o for limb in offsets for o in limb], dtype=np.int64)
        self.offset_start = np.cumsum([0] + [len(limb) for limb in offsets]).astype(np.int64)
        self.steps = np.zeros((n, m), dtype=np.bool_)
        self.S = np.zeros((n, m), dtype=np.int8)
        self.weights = np.full((n, m), np.nan)
        self.zsub = np.zeros(2 * n)
        self.threshold = np.full(n, np.nan)

    @property
    def b(self) -> float:
        """The LIF threshold now."""
        return float(self.state[1])

    def consts(self) -> np.ndarray:
        """The scalar constants in the order the compiled loop reads them."""
        p = self.p
        return np.array(
            [
                self.out,
                self.leak,
                self.coef,
                self.gamma_dt,
                p.w_max,
                p.feedback_start,
                p.window,
                p.k,
                p.eta,
                self.teacher_mean,
                1.0 if p.homeostasis == "published" else 0.0,
                1.0 if self.learning else 0.0,
            ]
        )

    def __call__(self, t: int, events: np.ndarray) -> tuple[float, float]:
        p = self.p
        n = p.n_frames
        st = self.state
        self.steps[t] = events
        active = p.feedback_start < t < n - 1
        if active:
            for i in range(self.m):
                count = 0
                for q in range(self.offset_start[i], self.offset_start[i + 1]):
                    o = self.offsets[q]
                    if 0 <= o <= t and self.steps[t - o, i]:
                        count += 1
                if count >= self.theta[i]:
                    self.S[t, i] = 1
                    st[0] += max(0.0, self.w[i])
            if st[0] > st[1]:
                st[2] += self.out
                st[0] = 0.0
            else:
                st[0] *= self.leak
            for k in (0, 1):
                self.zsub[2 * t + k] = st[2]
                st[2] *= 1.0 - self.gamma_dt
            if not self.learning and t > p.feedback_start + p.window:
                self._homeostasis(t)
        if self.learning:
            zt = self.teacher[t]
            if active:
                e = zt - self.zsub[2 * t]
                for j in range(self.m):
                    for t2 in range(len(self.kernel)):
                        if t - t2 >= 0 and self.S[t - t2, j]:
                            self.w[j] += e * self.coef * self.kernel[t2]
                    self.w[j] = min(self.w[j], p.w_max)
                self.weights[t] = self.w
            return zt, zt * (1.0 - self.gamma_dt)
        if t > p.feedback_start:
            return self.zsub[2 * t], self.zsub[2 * t + 1]
        return 0.0, 0.0

    def _homeostasis(self, t: int) -> None:
        p = self.p
        total = 0.0
        for q in range(t - p.window + 1, t + 1):  # a plain running sum, as the compiled loop does
            total += self.zsub[2 * q]
        mean_z = total / p.window
        e = self.teacher_mean
        st = self.state
        if mean_z > p.k * e:
            st[1] += p.eta * (mean_z - p.k * e)
        elif mean_z < e / p.k:
            if p.homeostasis == "published":
                st[1] += p.eta * (mean_z - e / p.k)
            else:
                st[1] += p.eta * (mean_z - e) / p.k
        self.threshold[t] = st[1]


@dataclass(frozen=True)
class StageResult:
    """One stage: its trajectory, and for the feedback stages the LIF record."""

    trajectory: Trajectory
    feedback: LIFFeedback | None = None


@dataclass(frozen=True)
class PairRun:
    """Everything one teacher–learner run produced (stages 3–4 None when delays were not found)."""

    z_teacher: np.ndarray
    free: StageResult
    sync: StageResult
    sync_period: int
    delays: Delays | None
    learning: StageResult | None
    selfsync: StageResult | None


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
    free: StageResult | None = None,
    label: str = "learner",
) -> PairRun:
    """Run the four stages for one learner hearing ``z_raw`` (the teacher's impulses).

    sync_period overrides the learner's measured sync-stage period (frames),
    as the golden test does; ``free`` reuses an already simulated free stage
    (it depends only on the learner and the seed).
    """
    n = params.n_frames
    if len(z_raw) != n:
        raise ValueError(f"the teacher signal has {len(z_raw)} frames, the stages {n}")
    decay = learner.p.f_decay
    z_t = teacher_input(np.asarray(z_raw, dtype=np.float64), decay)
    kw = dict(seed=seed, drive=params.drive, direction=direction, ramp_frames=params.ramp_frames)
    if free is None:
        free = StageResult(run_episode(learner, body, n, label=f"{label} free", **kw))
    sync = StageResult(run_episode(learner, body, n, inputs=z_t, label=f"{label} sync", **kw))
    if sync_period is None:
        sync_period = metrics.periodicity(sync.trajectory.motor.T, start=n // 2).period
    delays = learn_delays(z_t, sensors_of(sync.trajectory), sync_period, params)
    if delays is None:
        return PairRun(z_t, free, sync, sync_period, None, None, None)
    m = learner.n_limbs
    wl = LIFFeedback(delays, np.zeros(m), decay, params, teacher=z_t)
    learning = StageResult(
        run_episode(learner, body, n, feedback=wl, label=f"{label} weight learning", **kw), wl
    )
    ss = LIFFeedback(delays, wl.w.copy(), decay, params, teacher_mean=float(np.mean(z_t)))
    selfsync = StageResult(
        run_episode(learner, body, n, feedback=ss, label=f"{label} self-sync", **kw), ss
    )
    return PairRun(z_t, free, sync, sync_period, delays, learning, selfsync)
