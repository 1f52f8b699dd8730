"""The teacher analysis: per-teacher outcomes, the properties of a free run's step events,
and the rank correlations with their teacher-resampling intervals."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from coroboree.method.statistics import teaching


def test_a_metronome_is_regular_clustered_and_steps_once_a_period():
    events = np.zeros((400, 4), dtype=bool)
    events[::20, 0] = True
    props = teaching.event_properties(events, 20.0)
    assert props["step_cv"] == pytest.approx(0.0)
    assert props["phase_clustering"] == pytest.approx(1.0)
    assert props["steps_per_period"] == pytest.approx(1.0)
    assert props["feet_stepping"] == 1.0


def test_random_steps_are_irregular_and_spread_over_the_period():
    rng = np.random.default_rng(0)
    events = rng.uniform(size=(4000, 6)) < 0.02
    props = teaching.event_properties(events, 23.0)
    assert props["step_cv"] > 0.5
    assert props["phase_clustering"] < 0.1
    assert props["feet_stepping"] == 6.0
    nothing = teaching.event_properties(np.zeros((100, 4), dtype=bool), 20.0)
    assert np.isnan(nothing["step_cv"]) and nothing["feet_stepping"] == 0.0


def _pairs(n: int = 8) -> pd.DataFrame:
    """Teacher i's learners sync closer to it the larger i is; teacher 0 drags."""
    ids = [f"quad_{i:02d}" for i in range(n)]
    rows = []
    for i, t in enumerate(ids):
        for j, learner in enumerate(ids):
            if i == j:
                continue
            rows.append(
                {
                    "teacher": t,
                    "learner": learner,
                    "mean_input": 0.2 if i == 0 else 1.0 + i,
                    "d_sync_free": 0.5,
                    "d_sync_target": 1.0 - 0.1 * i,
                    "d_learn_free": 0.5,
                    "d_learn_target": 0.45 if (i + j) % 2 else 0.55,
                    "learn_stability": 0.5 + 0.01 * i,
                    "mean_feedback": 1.0,
                    "free_period": 0.3 + 0.01 * j,
                    "free_stability": 0.8,
                    "free_height": 1.0,
                }
            )
    return pd.DataFrame(rows)


def test_teacher_outcomes_read_kept_pairs_only():
    out = teaching.teacher_outcomes(_pairs())
    assert "quad_00" not in out.index  # a dragger teaches no one
    assert out.loc["quad_07", "learners"] == 6  # kept learners only
    assert out.loc["quad_07", "d_sync_target"] == pytest.approx(0.3)
    assert out.loc["quad_06", "sync_success"] == pytest.approx(1.0)  # 0.5 > 0.4
    assert out.loc["quad_01", "sync_success"] == pytest.approx(0.0)  # 0.5 < 0.9


def test_correlations_and_their_intervals_over_teachers():
    pairs = _pairs()
    props = teaching.pair_properties(pairs)
    table = teaching.property_table(
        teaching.teacher_outcomes(pairs), props, teaching.PAIR_PROPERTIES, draws=400
    )
    c = table["mean_input"]["d_sync_target"]
    assert c["rho"] == pytest.approx(-1.0) and c["n"] == 7
    assert c["high"] == pytest.approx(-1.0)  # every resample is as monotone
    assert table["free_stability"]["sync_success"]["rho"] is None  # constant property
    few = teaching.correlation(pd.Series([1.0, 2.0, 3.0]), pd.Series([1.0, 2.0, 3.0]))
    assert few["rho"] is None and few["n"] == 3
    missing = teaching.property_table(
        teaching.teacher_outcomes(pairs), props, teaching.EVENT_PROPERTIES, draws=10
    )
    assert missing["step_cv"]["sync_success"] == {"rho": None, "low": None, "high": None, "n": 0}
