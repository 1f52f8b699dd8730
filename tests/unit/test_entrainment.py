"""Filter entrainment: stimulus, low-pass, silent-filter σ0 and the score (short physics only)."""

from __future__ import annotations

import numpy as np
import pytest

from coroboree.method import metrics
from coroboree.method.entrainment import (
    EntrainmentTask,
    evaluate_entrainment,
    filter_scores,
    impulse_train,
    period_score,
    silent_std,
    stimulus,
    stimulus_lowpass,
)
from coroboree.robot.control.controller import Controller
from coroboree.robot.control.params import NEURON_DT
from coroboree.robot.genome import decode_controller
from tests.conftest import random_genotypes


def test_impulse_train_drops_every_fourth() -> None:
    z = impulse_train(10, 1.0, 100, amplitude=100.0)
    assert list(np.flatnonzero(z)) == [10, 20, 30, 50, 60, 70, 90]
    assert set(z[z > 0]) == {100.0}
    assert list(np.flatnonzero(impulse_train(10, 1.0, 40, drop_every=0))) == [0, 10, 20, 30]
    # the period is ratio × period, kept fractional (no accumulated rounding)
    assert list(np.flatnonzero(impulse_train(10, 1.618, 70))) == [16, 32, 49]


def test_jitter_is_seeded_and_scaled() -> None:
    a = impulse_train(40, 1.0, 4000, np.random.default_rng(3), jitter=0.02)
    b = impulse_train(40, 1.0, 4000, np.random.default_rng(3), jitter=0.02)
    assert np.array_equal(a, b)
    t = np.flatnonzero(a)
    k = np.rint(t / 40.0)
    dev = t - 40.0 * k
    assert 0.3 < dev.std() < 1.3  # s.d. 0.8 frames, rounded to frames
    assert np.all(k % 4 != 0)
    with pytest.raises(ValueError, match="generator"):
        impulse_train(40, 1.0, 100, None, jitter=0.02)


def test_lowpass_is_the_substep_kernel_at_frame_resolution() -> None:
    gamma = 0.3
    x = impulse_train(12, 1.0, 300)
    sub = np.zeros(600)
    sub[::2] = x  # impulses on each frame's first substep
    want = metrics.lowpass(sub, gamma * NEURON_DT)[::2]
    assert np.allclose(stimulus_lowpass(x, gamma), want, rtol=1e-12, atol=1e-12)
    s = stimulus(12, 1.0, 300, gamma=gamma)
    assert np.array_equal(s, stimulus_lowpass(x, gamma))
    lone = stimulus(1000, 1.0, 500, drop_every=0, gamma=gamma)  # one impulse, at frame 0
    assert lone[0] == pytest.approx(100 * gamma * NEURON_DT)
    assert lone[1] == pytest.approx(lone[0] * np.exp(-2 * gamma * NEURON_DT))


def test_period_score() -> None:
    assert period_score(2.0, 0.0) == 1.0
    assert period_score(1.0, 0.1) == pytest.approx(0.5)
    assert period_score(2.05, 0.0) == pytest.approx(1 / 1.5)
    assert period_score(2.5, 0.0) == pytest.approx(1 / 6)
    assert period_score(0.0, 0.0) == 0.0
    assert period_score(4.6, 0.0) == 0.0
    assert period_score(4.5, 0.0) == pytest.approx(1 / 6)


def test_silent_std_matches_a_zero_input_episode() -> None:
    from coroboree.robot.bodies.mujoco_body import MujocoBody
    from coroboree.robot.sim.episode import run_episode

    cpg_body, filt = random_genotypes("quad", 5)
    spec = decode_controller("quad", cpg_body, filt)
    traj = run_episode(Controller(spec), MujocoBody("quad"), 240, seed=9, drive=0.5)
    want = float(np.mean(np.std(traj.filter_out[120:], axis=0)))
    assert silent_std(spec, 240, 9, 0.5, 0.015) == pytest.approx(want, rel=1e-12, abs=1e-12)
    assert silent_std(decode_controller("quad", cpg_body, None), 240, 9) == 0.0


def test_filter_score_is_deterministic_and_bounded() -> None:
    cpg_body, filt = random_genotypes("quad", 2)

    def task(ratios, seeds):
        return EntrainmentTask(
            "quad", tuple(cpg_body), tuple(filt), 30.0, ratios, 300, seeds, 5, 4, 0.02
        )

    (a,) = filter_scores(task((1.0,), (4,)))
    (b,) = filter_scores(task((1.0,), (4,)))
    assert a == b
    assert 0.0 <= a.score <= 1.0 and a.in_period == 30.0 and a.sigma0 >= 0.0
    assert a.r == pytest.approx(2 * a.out_period / 30.0)
    scores = evaluate_entrainment(task((0.618, 1.0), (4, 4)))
    assert scores.shape == (2,) and scores[1] == a.score
