"""Variants of the protocol's self-synchronised ("learned") stage: the mechanisms and constants.

The paper's rule (METHOD §6, stage 4) is ``"paper"``; the others change one thing each and use
only what the learner knows online: its own signals, and what it kept from the stages in
which it heard the teacher (its weights, the teacher's mean input E, its own sync period,
a one-period memory of the teacher's input). None reads the teacher's signal during
self-sync. The equations are in ``docs/keeping.md``.

- ``floor``: Eq. 11's threshold cannot fall below ``THRESHOLD_FLOOR`` (half of b(0) = 1,
  the threshold the weights were learned at), so the neuron cannot fire every frame;
- ``slow``: Eq. 11 with η × ``SLOW_FACTOR``: homeostasis on a ten times slower time scale;
- ``rehearse``: Eq. 10 goes on during self-sync, its target the learner's memory of z_T
  (``rehearsal_target``: the mean of the teacher's input over its last
  ``REHEARSAL_PERIODS`` periods, repeated at that period from the stage's first frame);
- ``afo``: an adaptive-frequency oscillator in the LIF path (after Righetti, Buchli &
  Ijspeert 2006, whose frequency is a state variable with its own plasticity rule):
  ``afo_step`` corrects its phase and frequency at each onset of its input (z_T in weight
  learning, z_L in self-sync) and adds the neuron's impulse to z_L once per cycle; its
  frequency starts at the period the learner measures in z_T and is kept from weight
  learning to self-sync, like the weights;
- ``replay``: a reference, not a learning rule: in self-sync the filter hears the remembered
  period of z_T (``rehearse``'s memory) instead of z_L, open loop. It says how stable and how
  close to the teacher a learned gait could be if the learner could replay what it heard.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

LEARNED_STAGES = ("paper", "floor", "slow", "rehearse", "afo", "replay")
PAPER, FLOOR, SLOW, REHEARSE, AFO, REPLAY = range(len(LEARNED_STAGES))
#: The variants that keep the remembered period of z_T (``rehearsal_target``) for self-sync.
REMEMBERS = ("rehearse", "replay")

THRESHOLD_FLOOR = 0.5
SLOW_FACTOR = 0.1
REHEARSAL_PERIODS = 8
AFO_PHASE_GAIN = 0.3
AFO_FREQUENCY_GAIN = 0.01
AFO_PERIODS = (6, 400)  # frames: the oscillator's period stays within 0.09 … 6 s
TWO_PI = 2.0 * math.pi


def code(name: str) -> int:
    """The kernel's integer code of a learned-stage variant."""
    if name not in LEARNED_STAGES:
        raise ValueError(f"learned_stage must be one of {LEARNED_STAGES}, got {name!r}")
    return LEARNED_STAGES.index(name)


def rehearsal_target(z_teacher: np.ndarray, period: int, n_frames: int) -> np.ndarray:
    """The learner's memory of the teacher's input, replayed for a stage of ``n_frames``.

    period: the teacher input's period in frames, as the learner measured it. The memory is
    the mean of z_T over its last ``REHEARSAL_PERIODS`` whole periods (fewer when the series
    is shorter), aligned on the series' end; frame t of the replay is the memory at phase
    t mod period, phase 0 falling where the series' own frames ≡ 0 (mod period) do.
    """
    z = np.asarray(z_teacher, dtype=np.float64)
    n = len(z)
    if period <= 0 or period > n:
        return np.full(n_frames, float(np.mean(z)) if n else 0.0)
    k = max(1, min(REHEARSAL_PERIODS, n // period))
    tail = z[n - k * period :].reshape(k, period).mean(axis=0)
    phase0 = (n - k * period) % period  # the series' frame of the tail's first value, mod period
    memory = np.roll(tail, phase0)  # memory[p] = the mean at frames ≡ p (mod period)
    return memory[np.arange(n_frames) % period]


@njit(cache=True)
def afo_step(state, drive, e_mean, alpha, beta):
    """One frame of the adaptive-frequency oscillator; returns whether it completed a cycle.

    state[3] the phase φ (rad), state[4] the frequency ω (rad per frame), state[5] the
    drive of the frame before. φ advances by ω; when the drive rises through the teacher's
    mean input E (an onset of what the learner hears), the phase error e = φ wrapped to
    [−π, π) corrects the phase, φ ← φ − α·e, and the frequency, ω ← ω − β·e (the
    plasticity rule), ω kept to periods of ``AFO_PERIODS`` frames.
    """
    phase = state[3] + state[4]
    if drive > e_mean >= state[5]:
        err = (phase + math.pi) % TWO_PI - math.pi
        phase -= alpha * err
        state[4] = min(max(state[4] - beta * err, TWO_PI / AFO_PERIODS[1]), TWO_PI / AFO_PERIODS[0])
    state[5] = drive
    if phase >= TWO_PI:
        state[3] = phase - TWO_PI
        return True
    state[3] = phase + TWO_PI if phase < 0.0 else phase
    return False
