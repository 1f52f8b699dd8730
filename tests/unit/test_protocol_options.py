"""The authors' choices as options: stage seeds, the period convention, thinned teacher signals."""

from __future__ import annotations

import numpy as np
import pytest

from coroboree.method import metrics
from coroboree.method.social import ProtocolParams, learned_signal, run_pair
from coroboree.pipeline import plan
from coroboree.pipeline.social.freerun import FreeRun
from coroboree.pipeline.social.pairs import teacher_signal
from coroboree.robot.bodies.standin import StandInBody
from coroboree.robot.control.controller import Controller
from coroboree.robot.genome import decode_controller
from coroboree.robot.robot import Robot
from tests.conftest import random_genotypes


def test_the_authors_period_convention_is_one_frame_less():
    t = np.arange(3000)
    rows = np.array([np.exp(2j * np.pi * t / 23.0), np.exp(2j * np.pi * (t + 5) / 23.0)])
    ours = metrics.periodicity(rows, start=500)
    authors = metrics.periodicity(rows, start=500, convention="authors")
    assert ours.period == 23 and authors.period == 22
    assert authors.stability == ours.stability
    # the authors' own routine (reference/README.md), searched from one lag later
    lag, _ = metrics.published_autocorr_peak(rows.real, 500, min_lag=7)
    assert lag == authors.period
    with pytest.raises(ValueError, match="period convention"):
        metrics.periodicity(rows, convention="theirs")


def test_the_authors_search_starts_one_lag_later():
    t = np.arange(2000)
    rows = np.array([np.exp(2j * np.pi * t / 8.0)])
    # a peak on the first searched lag is no peak: ours searches from lag 7, theirs from 8
    assert metrics.periodicity(rows).period == 8
    assert metrics.periodicity(rows, convention="authors").period == 0


def _silent_learner(morph: str = "quad"):
    """A random robot whose filter has no input weight: the teacher cannot move it."""
    cb, f = random_genotypes(morph, 21)
    f = list(f)
    f[-8:-2] = [5] * 6  # input weights −1 + 2·0.5 = 0
    spec = decode_controller(morph, cb, f)
    assert all(w == 0 for w in spec.filter.input_weights)
    return spec


def test_pair_stage_seeds_start_the_sync_stage_elsewhere():
    spec = _silent_learner()
    z_raw = np.where(np.arange(600) % 20 == 0, 50.0, 0.0)
    params = ProtocolParams(n_frames=600)
    decay = spec.filter.decay
    d = {}
    for name, stage_seed in (("learner", None), ("same", 3), ("pair", 333 + 36 * 1 + 2 * 20)):
        run = run_pair(Controller(spec), StandInBody(spec), z_raw, 3, params, stage_seed=stage_seed)
        x_f = learned_signal(run.free.trajectory, decay)
        x_s = learned_signal(run.sync.trajectory, decay)
        d[name] = metrics.d_metric(x_s, x_f, 20, metrics.PAPER_WINDOW)
    assert d["learner"] == 0.0 and d["same"] == 0.0  # a silent filter: sync is the free run
    assert d["pair"] > 0.0  # the sync stage starts from another initial state
    with pytest.raises(ValueError, match="stage_seeds"):
        ProtocolParams(stage_seeds="teacher")


def test_the_authors_pair_seed_for_study_robots():
    from coroboree.config import ExperimentConfig, ProtocolConfig

    cfg = ExperimentConfig(protocol=ProtocolConfig(stage_seeds="pair"))
    quad_02 = Robot("quad_02", "quad", (5,) * 32, None, "legacy")
    hex_05 = Robot("hex_05", "hex", (5,) * 37, None, "legacy")
    other = Robot("quad_r1_o2", "quad", (5,) * 32, None, "evolved")
    assert plan.stage_seed(cfg, quad_02, hex_05, ("a", "b")) == 333 + 36 * 2 + 2 * 23
    assert plan.stage_seed(cfg, hex_05, quad_02, ("a", "b")) == 333 + 36 * 23 + 2 * 2
    s1 = plan.stage_seed(cfg, other, quad_02, ("a", "b"))
    assert (
        s1
        == plan.stage_seed(cfg, other, quad_02, ("a", "b"))
        != plan.stage_seed(cfg, other, quad_02, ("a", "c"))
    )
    assert plan.stage_seed(ExperimentConfig(), quad_02, hex_05, ("a", "b")) is None


def _free(events: np.ndarray) -> FreeRun:
    n = len(events)
    z = 50.0 * events.sum(axis=1)
    return FreeRun({}, z, events, np.zeros((n, 4), complex), *(np.zeros(n) for _ in range(4)))


def test_thinned_teacher_signals_keep_a_seeded_share_of_the_events():
    rng = np.random.default_rng(0)
    events = rng.random((4000, 4)) < 0.05
    free = _free(events)
    assert np.array_equal(teacher_signal(free, "k1", {"rule": "as-recorded"}, 50.0), free.z_raw)
    full = teacher_signal(free, "k1", {"rule": "thinned", "keep": 1.0}, 50.0)
    assert np.array_equal(full, free.z_raw)
    a = teacher_signal(free, "k1", {"rule": "thinned", "keep": 0.25}, 50.0)
    b = teacher_signal(free, "k1", {"rule": "thinned", "keep": 0.25}, 50.0)
    c = teacher_signal(free, "k2", {"rule": "thinned", "keep": 0.25}, 50.0)
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    assert np.all(a <= free.z_raw)  # only events the teacher made, fewer of them
    assert abs(a.sum() / free.z_raw.sum() - 0.25) < 0.05
