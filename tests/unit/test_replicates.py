"""Replicates of a sweep (``[protocol] replicates``): their stage seeds and keys, the seed
spread and the interval for robots and seeds, the test–retest table, and how the report and
the verdict read them."""

from __future__ import annotations

import dataclasses
import math
import tomllib
from collections import defaultdict
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from coroboree.config import ExperimentConfig, ProtocolConfig
from coroboree.config.loading import config_from_dict
from coroboree.errors import CoroError
from coroboree.method.statistics.replicates import (
    Spread,
    agreement_with,
    combined_interval,
    replicate_summary,
    retest_correlations,
    seed_spread,
)
from coroboree.pipeline import plan
from coroboree.report.sweeps.replicates import replicates_section, summaries
from coroboree.report.sweeps.verdict import replicated, verdict_rows
from coroboree.robot.robot import Robot
from coroboree.store.record import JobRecord
from coroboree.store.sweep import Sweep, replicate_sets


def _robot(robot_id: str, origin: str = "legacy") -> Robot:
    return Robot(robot_id, robot_id.split("_")[0], (), None, origin)


def load_config_text(text: str) -> ExperimentConfig:
    return config_from_dict(tomllib.loads(text))


def _cfg(stage_seeds: str = "pair", replicates: int = 1) -> ExperimentConfig:
    protocol = ProtocolConfig(stage_seeds=stage_seeds, replicates=replicates)
    return dataclasses.replace(ExperimentConfig(), protocol=protocol)


def test_replicate_k_offsets_the_authors_stage_seeds():
    t, learner = _robot("quad_03"), _robot("hex_02")
    keys = ("a" * 64, "b" * 64)
    authors = 333 + 36 * 3 + 2 * (18 + 2)
    assert plan.stage_seed(_cfg(), t, learner, keys) == authors
    assert plan.stage_seed(_cfg(), t, learner, keys, 2) == authors + 2 * plan.REPLICATE_SEED_OFFSET


def test_replicates_of_other_robots_and_of_learner_seeds_derive_their_own():
    keys = ("a" * 64, "b" * 64)
    ours = _robot("quad_x", origin="evolved"), _robot("hex_y", origin="evolved")
    seeds = {plan.stage_seed(_cfg(), *ours, keys, k) for k in range(4)}
    assert len(seeds) == 4  # one per replicate
    learner = _cfg("learner")
    assert plan.stage_seed(learner, *ours, keys) is None  # replicate 0: the learner's own seed
    assert plan.stage_seed(learner, *ours, keys, 1) not in (
        None,
        plan.stage_seed(learner, *ours, keys, 2),
    )


def test_replicate_0_keeps_the_key_of_an_unreplicated_sweep():
    from coroboree.method.social import ProtocolParams
    from coroboree.pipeline.social.pairs import pair_spec

    pairs = [
        plan.PairJobSpec(
            pair_spec("t", "k1", "l", "k2", ProtocolParams(), "paper", stage_seed=5), "t->l"
        )
    ]
    cfg = _cfg()
    one = plan.sweep_for(cfg, 10.0, pairs)
    assert plan.sweep_for(cfg, 10.0, pairs, 0).key == one.key
    other = plan.sweep_for(cfg, 10.0, pairs, 1)
    assert other.key != one.key and other.params["replicate"] == 1 and "replicate" not in one.params
    assert plan.sweep_label(cfg, 10.0, "paper", 2) == "Γ=10 r2"
    assert plan.sweep_label(cfg, 10.0, "paper") == "Γ=10"


@pytest.mark.parametrize("bad", ["0", "2.5", "true", "21"])
def test_replicates_must_be_a_small_whole_number(bad):
    with pytest.raises(CoroError, match="protocol.replicates"):
        load_config_text(f'name = "x"\n[protocol]\nreplicates = {bad}\n')


def test_replicates_read_from_the_config():
    cfg = load_config_text('name = "x"\n[protocol]\nreplicates = 3\n')
    assert list(plan.replicates(cfg)) == [0, 1, 2]
    assert list(plan.replicates(load_config_text('name = "x"\n'))) == [0]


def test_seed_spread_and_the_interval_for_both_sources():
    s = seed_spread([0.70, 0.72, None, 0.74])
    assert s.n == 3 and s.mean == pytest.approx(0.72) and s.sd == pytest.approx(0.02)
    mean, low, high = combined_interval(0.70, 0.60, 0.75, s)
    seed = 1.959963984540054 * 0.02 / math.sqrt(3)
    assert mean == pytest.approx(0.72)
    assert low == pytest.approx(0.72 - math.hypot(0.10, seed))
    assert high == pytest.approx(0.72 + math.hypot(0.05, seed))
    one = seed_spread([0.7])
    assert math.isnan(one.sd)
    assert combined_interval(0.7, 0.6, 0.8, one) == pytest.approx((0.7, 0.6, 0.8))
    assert seed_spread([None]).n == 0


def _table(rng: np.random.Generator, base: np.ndarray, noise: float) -> pd.DataFrame:
    ids = [f"quad_{i:02d}" for i in range(6)]
    rows = []
    n = 0
    for t in ids:
        for learner in ids:
            if t == learner:
                continue
            rows.append(
                {
                    "teacher": t,
                    "learner": learner,
                    "mean_input": 1.0,
                    "sync_stability": base[n] + noise * rng.normal(),
                    "learn_stability": base[n] + noise * rng.normal(),
                    "d_learn_free": base[n] + noise * rng.normal(),
                    "d_sync_target": base[n],
                    "d_learn_target": base[n],
                }
            )
            n += 1
    return pd.DataFrame(rows)


def test_test_retest_is_one_for_identical_replicates_and_falls_with_noise():
    rng = np.random.default_rng(0)
    base = rng.uniform(size=30)
    same = retest_correlations([_table(rng, base, 0.0), _table(rng, base, 0.0)])
    assert all(r["pair"]["rho"] == pytest.approx(1.0) for r in same)
    noisy = retest_correlations(
        [_table(rng, base, 0.0), _table(rng, base, 0.3), _table(rng, base, 0.3)]
    )
    by = {r["measure"]: r for r in noisy}
    assert by["sync_stability"]["pair"]["rho"] < 0.95
    assert by["sync_stability"]["pair"]["couples"] == 3 and by["sync_stability"]["pair"]["n"] == 30
    assert by["d_sync_target"]["pair"]["rho"] == pytest.approx(1.0)  # not changed by the noise
    assert by["sync_stability"]["teacher"]["n"] == 6
    unrelated = agreement_with([_table(rng, base, 0.0)], _table(rng, rng.uniform(size=30), 0.0))
    assert abs(unrelated[0]["pair"]["rho"]) < 0.6


def _sweep(
    key: str, replicate: int, pairs: pd.DataFrame, estimate: float, gamma: float = 10.0
) -> Sweep:
    params = {"gamma": gamma, "protocol": {"n_frames": 4000}}
    if replicate:
        params["replicate"] = replicate
    ingredients = {"kind": "pair-sweep", "params": params}
    rec = JobRecord("pair-sweep", key, Path("/nowhere"), ingredients, {"info": {"config": "c"}})
    stat = {"estimate": estimate, "low": estimate - 0.1, "high": estimate + 0.1, "reason": ""}
    mixed = defaultdict(lambda: None, reason="not fitted here")
    inference = {
        "bootstrap": {"statistics": {"median_stability_learned": stat}},
        "mixed_model": mixed,
    }
    return Sweep(rec, pairs, gamma, {}, robots="six robots", inference=inference)


def test_replicate_sets_summaries_and_the_verdict_read_over_replicates():
    rng = np.random.default_rng(1)
    base = rng.uniform(size=30)
    group = [_sweep(f"{k}" * 64, k, _table(rng, base, 0.1), 0.70 + 0.02 * k) for k in range(3)]
    alone = _sweep("f" * 64, 0, _table(rng, base, 0.1), 0.5, gamma=5.0)
    other_free = _table(rng, base, 0.1).assign(mean_input=2.0)  # other free runs: no replicate
    other = _sweep("e" * 64, 1, other_free, 0.6)
    sets = replicate_sets([group[2], alone, group[0], other, group[1]])
    assert [[s.replicate for s in g] for g in sets] == [[0, 1, 2]]
    found = summaries([*group, alone])
    assert list(found) == [group[0].rec.key]
    row = found[group[0].rec.key]["statistics"]["median_stability_learned"]
    assert row["values"] == pytest.approx([0.70, 0.72, 0.74]) and row["mean"] == pytest.approx(0.72)
    assert row["combined_low"] < 0.72 - 0.1 and row["combined_high"] > 0.72 + 0.1
    o = replicated(
        {"estimate": 0.70, "low": 0.6, "high": 0.8},
        found[group[0].rec.key],
        "median_stability_learned",
    )
    assert o["estimate"] == pytest.approx(0.72) and o["replicates"] == 3
    rows = verdict_rows(None, [group[0].inference], [found[group[0].rec.key]])
    learned = next(r for r in rows if r["key"] == "median_stability_learned")
    assert learned["ours"][0]["estimate"] == pytest.approx(0.72)
    html = replicates_section([*group, alone], found)
    assert "3 replicates" in html and "test–retest" in html and "0.720" in html
    assert replicates_section([alone], {}) == ""


def test_a_summary_is_json_ready():
    import json

    rng = np.random.default_rng(2)
    base = rng.uniform(size=30)
    out = replicate_summary([None, None], [_table(rng, base, 0.1), _table(rng, base, 0.1)])
    json.dumps(out, allow_nan=False)
    assert out["statistics"]["median_stability_learned"]["n"] == 0
    assert isinstance(Spread(1, 2, 3, 4, 5), Spread)
