"""The calibration's loss, its search space, CMA-ES resume, and the calibrated config it writes."""

from __future__ import annotations

import numpy as np
import pytest

from coroboree.errors import ConfigError
from coroboree.method.calibration import DEFAULT_WEIGHTS, RobotRun, evaluate, period_ok
from coroboree.pipeline.calibration.problem import decode, searched, start_point
from coroboree.pipeline.calibration.run import calibrated_toml
from coroboree.robot.bodies.registry import body_params, overrides_from
from coroboree.study.legacy import StudyFreeRuns

IDS = [f"hex_{i:02d}" for i in range(8)]


def study() -> StudyFreeRuns:
    mean_input = {r: float(v) for r, v in zip(IDS, [0.1, 2, 4, 6, 8, 10, 12, 14], strict=True)}
    return StudyFreeRuns(
        tuple(IDS),
        mean_input,
        {r: 0.3 for r in IDS},
        {r: float(i) for i, r in enumerate(IDS)},
        {},
        {},
    )


def run(rid: str, mean_input: float, period: int = 19, forward: float = 5.0) -> RobotRun:
    z = np.zeros(10)
    height = 1.0 + 0.01 * IDS.index(rid)
    return RobotRun(rid, mean_input, period, height, forward, abs(forward), False, 1.0, z, z)


def test_a_body_like_the_study_scores_near_zero_and_each_term_reacts():
    st = study()
    good = {r: run(r, st.mean_input[r]) for r in IDS}
    ev = evaluate(good, st, None)
    assert ev.loss < 1e-9 and ev.targets["input_spearman"] == pytest.approx(1.0)
    assert ev.targets["draggers_found"] == 1 and ev.targets["draggers_extra"] == 0
    # every robot twice as loud: the ranking still holds, the scale does not
    loud = evaluate({r: run(r, 2 * st.mean_input[r]) for r in IDS}, st, None)
    assert loud.terms["input_rank"] == pytest.approx(0) and loud.terms["input_scale"] > 0.5
    # reversed order, and the dragger stepping, and a robot that makes another drag
    rev = {r: run(r, 15 - st.mean_input[r]) for r in IDS}
    bad = evaluate(rev, st, None)
    assert bad.terms["input_rank"] > 1.5 and bad.terms["draggers"] > 0
    extra = dict(good, hex_03=run("hex_03", 0.2))
    assert evaluate(extra, st, None).targets["draggers_extra"] == 1
    # a robot that does not walk, or with the wrong period
    lame = dict(good, hex_04=run("hex_04", 6.0, forward=0.1), hex_05=run("hex_05", 8.0, period=31))
    ev = evaluate(lame, st, None)
    assert ev.targets["walking"] == 6 and ev.targets["periods_within"] == 6
    assert set(DEFAULT_WEIGHTS) == set(ev.terms)


def test_the_dragger_set_term_counts_robots_on_the_wrong_side_of_the_rule_only_when_asked():
    st = study()
    good = {r: run(r, st.mean_input[r]) for r in IDS}
    weights = {**DEFAULT_WEIGHTS, "dragger_set": 4.0}
    assert "dragger_set" not in evaluate(good, st, None).terms  # off by default: no new record
    assert evaluate(good, st, None, weights).terms["dragger_set"] == 0.0
    # the study's dragger walks (0.6 > 0.5) and a walker drags: two robots, 4 each
    wrong = dict(good, hex_00=run("hex_00", 0.6), hex_03=run("hex_03", 0.5))
    ev = evaluate(wrong, st, None, weights)
    assert ev.terms["dragger_set"] == 8.0
    assert ev.loss == pytest.approx(sum(ev.terms.values()))
    # just inside the rule on both sides costs nothing in this term
    edge = dict(good, hex_00=run("hex_00", 0.5), hex_03=run("hex_03", 0.51))
    assert evaluate(edge, st, None, weights).terms["dragger_set"] == 0.0


def test_periods_match_within_two_frames_or_at_twice_or_half():
    assert period_ok(20, 0.3) and period_ok(22, 0.3) and not period_ok(23, 0.3)
    assert period_ok(40, 0.3) and period_ok(10, 0.3) and not period_ok(0, 0.3)


def test_the_search_space_decodes_to_body_overrides():
    space = {
        "kp": (8.0, 12.0),
        "sensor.debounce": (2.0, 5.0),
        "sensor.impact_window": (2.0, 2.0),
        "solref.0": (0.01, 0.03),
    }
    assert list(searched(space)) == ["kp", "sensor.debounce", "solref.0"]
    o = decode("hex", space, np.array([0.5, 1.0, 0.0]))
    assert o == {
        "kp": 10.0,
        "sensor": {"debounce": 5, "impact_window": 2},
        "solref": [0.01, 1.0],
    }
    body = body_params("hex", o)
    assert body.sensor.debounce == 5 and body.solref == (0.01, 1.0)
    x0 = start_point("hex", space)  # kp 12 → 1.0, debounce 2 → 0.0, solref 0.02 → 0.5
    np.testing.assert_allclose(x0, [1.0, 0.0, 0.5])
    with pytest.raises(ConfigError, match="not a parameter"):
        overrides_from("hex", {"kpp": 1.0})
    with pytest.raises(ConfigError, match="numeric parameter of the step sensor"):
        overrides_from("hex", {"sensor.sampling": 1.0})


def test_a_field_left_out_of_job_keys_can_be_searched():
    # torque_limit 0 (no cap) is left out of job keys; the search still starts from it
    space = {"torque_limit": (0.0, 8.0), "kp": (8.0, 16.0)}
    np.testing.assert_allclose(start_point("hex", space), [0.0, 0.5])  # no cap, kp 12
    body = body_params("hex", decode("hex", space, np.array([0.25, 0.5])))
    assert body.torque_limit == 2.0 and body.kp == 12.0


def test_the_calibrated_config_reads_back_as_the_same_bodies(tmp_path):
    from coroboree.config import load_config

    overrides = {
        "quad": {
            "kp": 8.25,
            "solref": [0.017, 1.0],
            "sensor": {"debounce": 4, "impact_force": 25.5},
        },
        "hex": {"kp": 9.5, "sensor": {"clearance": 0.0075}},
    }
    (tmp_path / "calibrated.toml").write_text(calibrated_toml(overrides, ["made by a test"]))
    (tmp_path / "exp.toml").write_text('name = "x"\nbodies_from = "calibrated.toml"\n')
    cfg = load_config(tmp_path / "exp.toml")
    for morph in ("quad", "hex"):
        assert cfg.body(morph) == body_params(morph, overrides[morph])


def test_cmaes_resumes_from_a_checkpoint_bit_for_bit():
    from dataclasses import dataclass

    from pymoo.algorithms.soo.nonconvex.cmaes import SimpleCMAES

    from coroboree.method.evolution.driver import EvolutionRun
    from coroboree.method.evolution.operators import generation_termination
    from coroboree.method.evolution.problems import BatchProblem

    @dataclass(frozen=True)
    class Point:
        x: tuple[float, ...]

    class Bowl(BatchProblem):
        task_fn = staticmethod(lambda p: np.array([-sum((v - 0.3) ** 2 for v in p.x)]))

        def __init__(self):
            super().__init__(3, 1, base_seed=1, bounds=(0.0, 1.0), vtype=float)

        def tasks(self, X, generation):
            return [Point(tuple(float(v) for v in x)) for x in X]

    def make():
        alg = SimpleCMAES(sigma=0.3, opts={"popsize": 6, "verbose": -9}, x0=np.full(3, 0.5))
        return EvolutionRun(Bowl(), alg, generation_termination(8), 4)

    full = make().run()
    saved = {}
    part = make()
    part.on_generation = lambda g, data, X, F: saved.__setitem__(g, data)
    part.run(max_generations=3)
    resumed = EvolutionRun.from_checkpoint(saved[3], Bowl()).run()
    assert resumed.generations == full.generations == 8
    np.testing.assert_array_equal(resumed.X, full.X)
    np.testing.assert_array_equal(resumed.objectives, full.objectives)
    assert full.X.dtype == np.float64 and -full.objectives.max() < 0.05


def test_calibration_target(tmp_path):
    """``coro calibrate``'s --write default: the file bodies_from names, else calibrated.toml in
    the bodies/ folder beside the config (or beside its experimental/ folder) when there is one,
    else beside the config; an explicit --write wins."""
    import dataclasses
    from pathlib import Path

    from coroboree import api
    from coroboree.config import ExperimentConfig

    config = tmp_path / "sub" / "study.toml"
    cfg = dataclasses.replace(ExperimentConfig(), bodies_from="calibrated-fast.toml")
    assert api.calibration_target(cfg, config, None) == tmp_path / "sub" / "calibrated-fast.toml"
    for own in ("", "default"):
        cfg = dataclasses.replace(ExperimentConfig(), bodies_from=own)
        assert api.calibration_target(cfg, config, None) == tmp_path / "sub" / "calibrated.toml"
    assert api.calibration_target(cfg, config, Path("x.toml")) == Path("x.toml")
    (tmp_path / "sub" / "bodies").mkdir(parents=True)
    bodies = tmp_path / "sub" / "bodies" / "calibrated.toml"
    assert api.calibration_target(cfg, config, None) == bodies
    assert api.calibration_target(cfg, tmp_path / "sub" / "experimental" / "x.toml", None) == bodies
    assert api.calibration_target(cfg, tmp_path / "sub" / "other" / "x.toml", None) == (
        tmp_path / "sub" / "other" / "calibrated.toml"
    )
    cfg = dataclasses.replace(cfg, bodies_from="../bodies/calibrated-7ms.toml")
    target = api.calibration_target(cfg, tmp_path / "sub" / "experimental" / "x.toml", None)
    assert target == tmp_path / "sub" / "bodies" / "calibrated-7ms.toml"
