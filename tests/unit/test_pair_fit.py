"""The pair fit's pieces (issue 21's second stage): the split, the loss, the config, the space."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from coroboree.config import ExperimentConfig, PairFitConfig, load_config
from coroboree.errors import ConfigError, CoroError
from coroboree.method.pair_fit import MISSING, TOLERANCES, pair_fit_loss, wrong_side
from coroboree.pipeline.calibration.pair_fit import Space, fit_space
from coroboree.study.pair_split import learner_split

REPO = Path(__file__).resolve().parents[2]


def test_the_split_is_by_the_learners_index():
    assert [learner_split(r) for r in ("quad_00", "quad_01", "hex_02", "hex_17")] == [
        "train",
        "test",
        "train",
        "test",
    ]
    with pytest.raises(ValueError, match="not one of the study's robots"):
        learner_split("evolved_3a")


STUDY = {
    "sync_success": 0.465,
    "learn_success_ran": 0.237,
    "median_stability_sync": 0.664,
    "median_stability_learned": 0.760,
    "paired_learned_minus_sync": -0.060,
}


def test_each_goal_edge_costs_one():
    weights = dict.fromkeys(TOLERANCES, 1.0)
    loss, terms = pair_fit_loss(STUDY, STUDY, 0, weights)
    assert loss == 0.0 and set(terms) == {*TOLERANCES, "dragger_set"}
    edge = {k: v + TOLERANCES[k] for k, v in STUDY.items()}
    loss, terms = pair_fit_loss(edge, STUDY, 0, weights)
    assert all(terms[k] == pytest.approx(1.0) for k in TOLERANCES)
    assert loss == pytest.approx(len(TOLERANCES))
    twice = {**STUDY, "sync_success": STUDY["sync_success"] - 2 * 0.03}
    assert pair_fit_loss(twice, STUDY, 0, weights)[1]["sync_success"] == pytest.approx(4.0)


def test_a_missing_measure_and_the_robot_set_are_penalised():
    weights = {**dict.fromkeys(TOLERANCES, 1.0), "dragger_set": 4.0}
    ours = {**STUDY, "paired_learned_minus_sync": None}
    loss, terms = pair_fit_loss(ours, STUDY, 2, weights)
    assert terms["paired_learned_minus_sync"] == MISSING and terms["dragger_set"] == 8.0
    assert loss == pytest.approx(MISSING + 8.0)
    study = {"quad_17", "hex_04"}
    assert wrong_side({"quad_17", "hex_15"}, study, {"quad_17", "hex_04", "hex_15"}) == 2
    assert wrong_side(study, study, {"quad_17", "hex_04"}) == 0
    assert wrong_side({"hex_15"}, study, {"quad_00"}) == 0  # only the fit's robots count


def test_the_shipped_pair_fit_config_reads_its_start_bodies():
    cfg = load_config(
        REPO / "configs" / "experimental" / "study-7ms-pairs.toml", bodies_optional=True
    )
    start = load_config(REPO / "configs" / "experimental" / "study-7ms.toml")
    assert cfg.pair_fit.start_bodies == start.bodies and start.bodies
    assert Path(cfg.pair_fit.start) == REPO / "configs" / "bodies" / "calibrated-7ms.toml"
    space = fit_space(cfg)
    assert {(m, n) for m, n, _, _ in space.dims} == {
        ("quad", "sensor.debounce"),
        ("quad", "sensor.impact_force"),
        ("hex", "sensor.debounce"),
        ("hex", "sensor.impact_force"),
        ("hex", "sensor.clearance"),
    }


def test_a_point_sets_only_the_fitted_parameters():
    start = {
        "quad": {"kp": 10.0, "sensor": {"debounce": 4, "impact_force": 16.0}},
        "hex": {"kp": 11.0},
    }
    space = Space(
        (
            ("quad", "sensor.impact_force", 12.0, 40.0),
            ("quad", "sensor.debounce", 2.0, 5.0),
            ("hex", "sensor.clearance", 0.004, 0.014),
        )
    )
    x = space.start(start)
    assert x[0] == pytest.approx((16.0 - 12.0) / 28.0) and x[1] == pytest.approx(2 / 3)
    bodies = space.bodies(start, np.array([1.0, 0.0, 0.5]))
    assert bodies["quad"] == {"kp": 10.0, "sensor": {"debounce": 2, "impact_force": 40.0}}
    assert bodies["hex"]["kp"] == 11.0
    assert bodies["hex"]["sensor"]["clearance"] == pytest.approx(0.009)
    assert start["quad"]["sensor"]["impact_force"] == 16.0  # the start is not changed
    # out of the cube: clipped to the range
    assert space.bodies(start, np.array([1.5, -1.0, 0.0]))["quad"]["sensor"]["impact_force"] == 40.0


@pytest.mark.parametrize(
    ("section", "match"),
    [
        ({"quad": {"sensor.debounce": [3, 3]}}, "low < high"),
        ({"hex": {"wingspan": [1.0, 2.0]}}, "wingspan"),
        ({"weights": {"beauty": 1.0}}, "unknown term"),
        ({"population": 1}, "at least 2"),
        ({"sigma": 0.0}, r"\(0, 1\]"),
    ],
)
def test_bad_pair_fit_settings_are_named(section, match):
    with pytest.raises(ConfigError, match=match):
        PairFitConfig(**section).validate("pair_fit")


def test_no_parameter_to_fit_is_an_error():
    with pytest.raises(CoroError, match="no parameter to fit"):
        fit_space(ExperimentConfig())


def test_the_fit_never_writes_over_its_start(tmp_path):
    from coroboree import api
    from coroboree.store.store import Store

    start = tmp_path / "first.toml"
    start.write_text("[bodies.quad]\nkp = 9.0\n")
    cfg_path = tmp_path / "fit.toml"
    cfg_path.write_text(
        'bodies_from = "first.toml"\n[pair_fit]\nstart = "first.toml"\n'
        '[pair_fit.quad]\n"sensor.debounce" = [2, 5]\n'
    )
    cfg = load_config(cfg_path, bodies_optional=True)
    assert cfg.pair_fit.start_bodies == {"quad": {"kp": 9.0}}
    with pytest.raises(CoroError, match="is pair_fit.start"):
        api.run_pair_fit(cfg, Store(tmp_path / "store"), cfg_path)
    assert start.read_text() == "[bodies.quad]\nkp = 9.0\n"
