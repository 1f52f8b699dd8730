"""The gait-equivalence rules: per-morphology measures, falls, failures, pair counts, noise."""

from __future__ import annotations

import math

import numpy as np
import pytest

from coroboree import api
from coroboree.config import ExperimentConfig
from coroboree.errors import CoroError
from coroboree.method import equivalence
from coroboree.method.equivalence import Runs, compare

ROBOTS = {f"quad_{i:02d}": "quad" for i in range(8)} | {f"hex_{i:02d}": "hex" for i in range(8)}


def _summaries(scale: dict[str, float] | None = None, order: list[str] | None = None):
    """Free-run rows with distinct per-robot values; ``scale`` multiplies measures,
    ``order`` reassigns the values to robots (a permutation breaks the ranking)."""
    ids = list(ROBOTS)
    order = order or ids
    out = {}
    for rank, rid in enumerate(order):
        x = 1.0 + rank
        row = {
            "mean_input": 2.0 * x,
            "period_s": 0.3 + 0.01 * x,
            "stability": 0.9 + 0.005 * x,
            "forward_m": 3.0 * x,
            "steps_per_foot": [100 + x, 102 + x],
        }
        for k, f in (scale or {}).items():
            row[k] = [v * f for v in row[k]] if isinstance(row[k], list) else row[k] * f
        out[ids[rank] if order is ids else rid] = row
    return out


def _runs(summaries, falls=(), counts=(40, 20)):
    sweep = {"sync_success_count": counts[0], "learn_success_count": counts[1]}
    return Runs((summaries,), (tuple(falls),), (sweep,))


def test_identical_runs_are_equivalent():
    ref = _runs(_summaries())
    check = compare(ROBOTS, ref, ref)
    assert check.passed
    assert len(check.measures) == 2 * len(equivalence.FREE_MEASURES)
    assert all(m.spearman == pytest.approx(1.0) and m.median_change == 0 for m in check.measures)


def test_a_shifted_median_fails_and_a_small_one_passes():
    ref = _runs(_summaries())
    assert compare(ROBOTS, ref, _runs(_summaries({"forward_m": 1.04}))).passed
    check = compare(ROBOTS, ref, _runs(_summaries({"forward_m": 1.10})))
    failed = [(m.name, m.morphology) for m in check.measures if not m.passed]
    assert failed == [("forward_m", "quad"), ("forward_m", "hex")]
    assert not check.passed


def test_a_broken_ranking_fails_spearman():
    ids = list(ROBOTS)
    swapped = ids[::-1]  # reverses the ranking within each morphology
    check = compare(ROBOTS, _runs(_summaries()), _runs(_summaries(order=swapped)))
    assert not check.passed
    assert all(m.spearman < 0 for m in check.measures if m.name == "mean_input")


def test_new_falls_and_failures_fail():
    ref = _summaries()
    assert not compare(ROBOTS, _runs(ref), _runs(ref, falls=["hex_02"])).passed
    assert compare(ROBOTS, _runs(ref, falls=["hex_02"]), _runs(ref, falls=["hex_02"])).passed
    missing = {k: v for k, v in ref.items() if k != "quad_03"}  # its job failed
    check = compare(ROBOTS, _runs(ref), _runs(missing))
    assert check.new_failures == ("quad_03",) and not check.passed


def test_pair_counts_within_three():
    ref = _runs(_summaries(), counts=(40, 20))
    assert compare(ROBOTS, ref, _runs(_summaries(), counts=(43, 17))).passed
    assert not compare(ROBOTS, ref, _runs(_summaries(), counts=(44, 20))).passed


def test_within_noise_only_where_the_null_fails_too():
    ref = _runs(_summaries())
    cand = compare(ROBOTS, ref, _runs(_summaries({"forward_m": 1.10})))
    quiet_null = compare(ROBOTS, ref, ref)
    noisy_null = compare(ROBOTS, ref, _runs(_summaries({"forward_m": 1.20})))
    assert not cand.within_noise(quiet_null)
    assert cand.within_noise(noisy_null)
    worse = compare(ROBOTS, ref, _runs(_summaries({"forward_m": 1.30})))
    assert not worse.within_noise(noisy_null)


def test_robot_means_average_replicates_and_skip_missing():
    a, b = _summaries(), _summaries({"mean_input": 2.0})
    del b["quad_00"]
    runs = Runs((a, b), ((), ()), ({}, {}))
    assert runs.robot_mean("quad_00", "mean_input") == a["quad_00"]["mean_input"]
    assert runs.robot_mean("quad_01", "mean_input") == pytest.approx(
        1.5 * a["quad_01"]["mean_input"]
    )
    assert math.isnan(Runs((), (), ()).robot_mean("quad_00", "stability"))
    assert np.isfinite(equivalence.measure(a["hex_01"], "steps_per_foot"))


def test_physics_options_are_parsed_and_checked():
    assert api.parse_physics(["timestep=0.0075", "hex.collision=feet"]) == {
        "quad": {"timestep": 0.0075},
        "hex": {"timestep": 0.0075, "collision": "feet"},
    }
    for bad in ("timestep", "=1", "dog.kp=3"):
        with pytest.raises(CoroError):
            api.parse_physics([bad])
    cfg = ExperimentConfig()
    fast = api.with_physics(cfg, api.parse_physics(["timestep=0.0075"]))
    assert fast.body("quad").timestep == 0.0075 and cfg.body("quad").timestep == 0.005
    with pytest.raises(CoroError, match="--physics: bodies.quad.kpp: unknown key"):
        api.with_physics(cfg, api.parse_physics(["quad.kpp=3"]))
    with pytest.raises(CoroError, match="collision"):
        api.with_physics(cfg, api.parse_physics(["collision=legs"]))


def test_replicate_free_runs_have_their_own_keys_and_seeds():
    from coroboree.pipeline.bench.frames import demo_robot
    from coroboree.pipeline.social.freerun import FreeRunSettings, free_spec
    from coroboree.robot.bodies.registry import body_params

    robot, body, settings = demo_robot("quad"), body_params("quad"), FreeRunSettings()
    plain = free_spec(robot, settings, body)
    assert free_spec(robot, settings, body, replicate=0) == plain  # replicate 0: the free run
    assert "replicate" not in plain.params
    other = free_spec(robot, settings, body, replicate=1)
    assert other.key != plain.key and other.seed("cpg") != plain.seed("cpg")
