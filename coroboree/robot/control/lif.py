"""The delayed-impulse feedback of the protocol's stages 3 and 4 (METHOD §6, Appendix A, step 2–3).

:class:`LIFFeedback` is the readable reference, an episode callback; the
numba kernel :func:`lif_frame` runs the same arithmetic in the same order on
the same arrays (:class:`LIFArrays`, :class:`LIFConstants`) inside the
compiled episode loop. ``tests/unit/test_bodies.py`` holds the two equal.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple, Protocol

import numpy as np
from numba import njit

from coroboree.robot.control import learned_stage as ls
from coroboree.robot.control.learned_stage import AFO, FLOOR, afo_step
from coroboree.robot.control.params import FRAME_SECONDS, NEURON_DT


class LIFSettings(Protocol):
    """The protocol constants the feedback reads (``social.ProtocolParams`` has them all)."""

    n_frames: int
    gamma: float
    rate: float
    w_max: float
    impulse: float
    feedback_start: int
    window: int
    k: float
    eta: float
    homeostasis: str
    learned_stage: str

    @property
    def trace_frames(self) -> int: ...


class LIFConstants(NamedTuple):
    """Scalars of one feedback stage: I_out = impulse·γ·dt added per spike, the LIF leak
    (1 − Γ·Δt), the weight rate a/m, γ·dt, the weight cap, the first feedback frame, the
    homeostasis window (frames), k, η, the teacher's mean input E, whether homeostasis
    follows the published code, whether the weights learn (stage 3; in self-sync only for
    the ``rehearse`` variant), the learned-stage variant (``learned_stage.code``), the
    threshold's floor (``floor`` variant; −inf otherwise), the oscillator's phase and
    frequency gains α, β (``afo``), whether the filter hears the teacher (stage 3) and whether the threshold is
    homeostatic (stage 4)."""

    out: float
    leak: float
    coef: float
    gamma_dt: float
    w_max: float
    start: int
    window: int
    k: float
    eta: float
    e_mean: float
    published: bool
    learning: bool
    variant: int
    floor: float
    afo_alpha: float
    afo_beta: float
    hears_teacher: bool
    homeostatic: bool


class LIFArrays(NamedTuple):
    """Arrays of one feedback stage (N frames, m limbs).

    steps (N, m) bool: step events seen so far; S (N, m) int8: Eq. 6's S_i(t);
    offsets, offset_start: per limb the frame offsets o = τ − j whose events
    count (limb i's are offsets[offset_start[i]:offset_start[i+1]]); theta (m,)
    int64 thresholds; w (m,) weights (updated); kernel (T,) exp(−Γ·Δt·t2);
    zsub (2N) the feedback per substep; weights (N, m) recorded weights (NaN
    before learning); threshold (N,) recorded b (NaN before homeostasis);
    state [V, b, z_L, φ, ω, last drive] (the last three: the ``afo`` variant's oscillator); teacher (N,) the
    weights' target: z_T in stage 3, the remembered z_T of the ``rehearse`` variant in
    stage 4, else zeros.
    """

    steps: np.ndarray
    S: np.ndarray
    offsets: np.ndarray
    offset_start: np.ndarray
    theta: np.ndarray
    w: np.ndarray
    kernel: np.ndarray
    zsub: np.ndarray
    weights: np.ndarray
    threshold: np.ndarray
    state: np.ndarray
    teacher: np.ndarray


def delay_offsets(lags: Sequence[Sequence[int]]) -> tuple[np.ndarray, np.ndarray]:
    """Per limb the offsets o = τ − j (τ a delay, j ∈ {−1, 0, 1}), so count_i(t) = Σ_o s_i(t − o).

    Returns the flat sorted offsets of all limbs and each limb's start index (m + 1,).
    """
    per_limb = [sorted(tau - j for tau in limb for j in (-1, 0, 1)) for limb in lags]
    flat = np.array([o for limb in per_limb for o in limb], dtype=np.int64)
    start = np.cumsum([0] + [len(limb) for limb in per_limb]).astype(np.int64)
    return flat, start


class LIFFeedback:
    """The feedback of stages 3 and 4, as an episode callback ``(t, events) → (u0, u1)``.

    With ``teacher`` given (weight learning) the filter hears z_T and the
    weights learn; without it (self-sync) the filter hears z_L, the weights
    are fixed and the threshold is homeostatic around E = ``teacher_mean``.
    ``delays`` has per limb ``lags`` (frames) and ``thresholds`` (θ_i).
    Records per frame: S (N, m), weights (N, m; NaN before learning), zsub
    (2N) the feedback at substep resolution, threshold (N; NaN before
    homeostasis). ``__call__`` is the readable reference of :func:`lif_frame`.

    The learned-stage variants (``params.learned_stage``, :mod:`learned_stage`): in
    self-sync, ``target`` (``rehearse``) is what the weights keep learning towards;
    ``omega`` (``afo``) is the oscillator's frequency at the stage's start, rad per frame.

    The neuron, weight learning and homeostasis run for 100 < t < N−1
    (Appendix A; the authors' ``t < nframes − k2`` guarded their s(t+1) look-up,
    which this count treats as no event anyway). z_L itself is recorded, and
    decays, at every frame after ``feedback_start`` up to the last: the authors'
    code left the last frame of its preallocated trace at 0, so z_L dropped to 0
    there and, in self-sync, the filter heard 0 in the stage's last frame.
    """

    def __init__(
        self,
        delays,
        weights: np.ndarray,
        learner_decay: float,
        params: LIFSettings,
        teacher: np.ndarray | None = None,
        teacher_mean: float | None = None,
        target: np.ndarray | None = None,
        omega: float | None = None,
    ) -> None:
        n = params.n_frames
        m = len(delays.lags)
        self.p = params
        self.m = m
        self.variant = ls.code(params.learned_stage)
        if teacher is None and teacher_mean is None:
            raise ValueError("self-sync needs the teacher's mean input")
        remembers = self.variant in (ls.REHEARSE, ls.REPLAY)
        if target is not None and (teacher is not None or not remembers):
            raise ValueError("a remembered target belongs to the self-sync of rehearse or replay")
        if remembers and teacher is None and target is None:
            raise ValueError(f"the {params.learned_stage} variant's self-sync needs its memory")
        if self.variant == ls.AFO and omega is None:
            raise ValueError("the afo variant needs the oscillator's starting frequency")
        replay = self.variant == ls.REPLAY and target is not None
        # the filter hears the teacher in weight learning, and replay's memory in its self-sync
        self.hears_teacher = teacher is not None or replay
        self.learning = teacher is not None or (target is not None and not replay)
        series = teacher if teacher is not None else target
        self.teacher = np.asarray(series if series is not None else np.zeros(n), dtype=np.float64)
        if teacher_mean is None:  # stage 3: the mean of what the learner hears
            teacher_mean = float(np.mean(self.teacher))
        self.teacher_mean = float(teacher_mean)
        self.w = np.array(weights, dtype=np.float64)
        # V, b, z_L, then the afo variant's phase φ, frequency ω and last drive
        w0 = 0.0 if omega is None else float(omega)
        self.state = np.array([0.0, 1.0, 0.0, 0.0, w0, 0.0])
        self.gamma_dt = learner_decay * NEURON_DT
        self.out = params.impulse * learner_decay * NEURON_DT  # I_out = 50·γ·dt
        self.leak = 1.0 - params.gamma * FRAME_SECONDS
        self.coef = params.rate / m
        self.eta = params.eta * (ls.SLOW_FACTOR if self.variant == ls.SLOW else 1.0)
        self.floor = ls.THRESHOLD_FLOOR if self.variant == ls.FLOOR else -math.inf
        afo = self.variant == ls.AFO
        self.afo_alpha = ls.AFO_PHASE_GAIN if afo else 0.0
        self.afo_beta = ls.AFO_FREQUENCY_GAIN if afo else 0.0
        self.kernel = np.array(
            [math.exp(-params.gamma * FRAME_SECONDS * t2) for t2 in range(params.trace_frames)]
        )
        self.theta = np.array([max(1, th) for th in delays.thresholds], dtype=np.int64)
        self.offsets, self.offset_start = delay_offsets(delays.lags)
        self.steps = np.zeros((n, m), dtype=np.bool_)
        self.S = np.zeros((n, m), dtype=np.int8)
        self.weights = np.full((n, m), np.nan)
        self.zsub = np.zeros(2 * n)
        self.threshold = np.full(n, np.nan)

    @property
    def b(self) -> float:
        """The LIF threshold now."""
        return float(self.state[1])

    @property
    def omega(self) -> float:
        """The ``afo`` variant's oscillator frequency now, rad per frame (0 for the others)."""
        return float(self.state[4])

    def arrays(self) -> LIFArrays:
        """The arrays :func:`lif_frame` works on (the same objects this callback uses)."""
        return LIFArrays(
            self.steps,
            self.S,
            self.offsets,
            self.offset_start,
            self.theta,
            self.w,
            self.kernel,
            self.zsub,
            self.weights,
            self.threshold,
            self.state,
            self.teacher,
        )

    def constants(self) -> LIFConstants:
        """The scalars :func:`lif_frame` reads."""
        p = self.p
        return LIFConstants(
            float(self.out),
            float(self.leak),
            float(self.coef),
            float(self.gamma_dt),
            float(p.w_max),
            int(p.feedback_start),
            int(p.window),
            float(p.k),
            float(self.eta),
            self.teacher_mean,
            p.homeostasis == "published",
            self.learning,
            self.variant,
            float(self.floor),
            float(self.afo_alpha),
            float(self.afo_beta),
            self.hears_teacher,
            not self.hears_teacher,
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
            if self.variant == ls.AFO:
                drive = self.teacher[t] if self.hears_teacher else st[2]
                if afo_step(st, drive, self.teacher_mean, self.afo_alpha, self.afo_beta):
                    st[2] += self.out
        if t > p.feedback_start:  # z_L is recorded and decays through the last frame too
            for k in (0, 1):
                self.zsub[2 * t + k] = st[2]
                st[2] *= 1.0 - self.gamma_dt
        if active and not self.hears_teacher and t > p.feedback_start + p.window:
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
        if self.hears_teacher:
            zt = self.teacher[t]
            return zt, zt * (1.0 - self.gamma_dt)
        if t > p.feedback_start:
            return self.zsub[2 * t], self.zsub[2 * t + 1]
        return 0.0, 0.0

    def _homeostasis(self, t: int) -> None:
        p = self.p
        total = 0.0
        for q in range(t - p.window + 1, t + 1):  # a plain running sum, as the kernel does
            total += self.zsub[2 * q]
        mean_z = total / p.window
        e = self.teacher_mean
        st = self.state
        if mean_z > p.k * e:
            st[1] += self.eta * (mean_z - p.k * e)
        elif mean_z < e / p.k:
            if p.homeostasis == "published":
                st[1] += self.eta * (mean_z - e / p.k)
            else:
                st[1] += self.eta * (mean_z - e) / p.k
        if self.variant == ls.FLOOR:
            st[1] = max(st[1], self.floor)
        self.threshold[t] = st[1]


def idle_arrays(m: int) -> tuple[LIFArrays, LIFConstants]:
    """Placeholder arrays for an episode without feedback (the kernel is not called)."""
    arrays = LIFArrays(
        np.zeros((1, m), dtype=np.bool_),
        np.zeros((1, m), dtype=np.int8),
        np.zeros(1, dtype=np.int64),
        np.zeros(m + 1, dtype=np.int64),
        np.ones(m, dtype=np.int64),
        np.zeros(m),
        np.zeros(1),
        np.zeros(2),
        np.zeros((1, m)),
        np.zeros(1),
        np.zeros(6),
        np.zeros(1),
    )
    constants = LIFConstants(
        0.0, 0.0, 0.0, 0.0, 0.0, 0, 0, 0.0, 0.0, 0.0, False, False, 0, 0.0, 0.0, 0.0, False, False
    )
    return arrays, constants


@njit(cache=True)
def lif_frame(t, n, events, a, c, u):
    """One frame of :meth:`LIFFeedback.__call__` on ``a`` (LIFArrays) with constants ``c``
    (LIFConstants); writes the frame's two filter inputs to u[0], u[1]."""
    m = a.w.shape[0]
    st = a.state
    for i in range(m):
        a.steps[t, i] = events[i]
    active = c.start < t < n - 1
    if active:
        for i in range(m):
            count = 0
            for q in range(a.offset_start[i], a.offset_start[i + 1]):
                o = a.offsets[q]
                if 0 <= o <= t and a.steps[t - o, i]:
                    count += 1
            if count >= a.theta[i]:
                a.S[t, i] = 1
                st[0] += max(0.0, a.w[i])
        if st[0] > st[1]:
            st[2] += c.out
            st[0] = 0.0
        else:
            st[0] *= c.leak
        if c.variant == AFO:
            drive = a.teacher[t] if c.hears_teacher else st[2]
            if afo_step(st, drive, c.e_mean, c.afo_alpha, c.afo_beta):
                st[2] += c.out
    if t > c.start:
        for kk in range(2):
            a.zsub[2 * t + kk] = st[2]
            st[2] *= 1.0 - c.gamma_dt
    if active and c.homeostatic and t > c.start + c.window:
        total = 0.0
        for q in range(t - c.window + 1, t + 1):
            total += a.zsub[2 * q]
        mean_z = total / c.window
        if mean_z > c.k * c.e_mean:
            st[1] += c.eta * (mean_z - c.k * c.e_mean)
        elif mean_z < c.e_mean / c.k:
            if c.published:
                st[1] += c.eta * (mean_z - c.e_mean / c.k)
            else:
                st[1] += c.eta * (mean_z - c.e_mean) / c.k
        if c.variant == FLOOR:
            st[1] = max(st[1], c.floor)
        a.threshold[t] = st[1]
    if c.learning:
        zt = a.teacher[t]
        if active:
            e = zt - a.zsub[2 * t]
            for j in range(m):
                for t2 in range(a.kernel.shape[0]):
                    if t - t2 >= 0 and a.S[t - t2, j]:
                        a.w[j] += e * c.coef * a.kernel[t2]
                a.w[j] = min(a.w[j], c.w_max)
            for j in range(m):
                a.weights[t, j] = a.w[j]
    if c.hears_teacher:
        zt = a.teacher[t]
        u[0] = zt
        u[1] = zt * (1.0 - c.gamma_dt)
    elif t > c.start:
        u[0] = a.zsub[2 * t]
        u[1] = a.zsub[2 * t + 1]
    else:
        u[0] = 0.0
        u[1] = 0.0
