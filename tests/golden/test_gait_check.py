"""``coro bench gaits`` end to end on the study's robots at a tiny scale: the reference against
itself is equivalent (the very same jobs), much weaker servos are not (exit 3), a bad
``--physics`` is one error line and touches no store."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from tests.conftest import coro, short_sweep_config

pytestmark = pytest.mark.golden


@pytest.fixture(scope="module")
def config(legacy_dir, tmp_path_factory) -> Path:
    return short_sweep_config(
        tmp_path_factory.mktemp("cfg") / "gaits.toml", legacy_dir, "gaits", 10.0
    )


def test_gait_check_of_the_reference_itself_and_of_weak_servos(config, tmp_path):
    store = str(tmp_path / "store")
    base = ["bench", "gaits", "--config", str(config), "--store", store]
    small = ["--replicates", "1", "--pair-robots", "2", "--json"]
    r = coro(*base, *small)
    assert r.returncode == 0, r.stderr[-2000:]
    same = json.loads(r.stdout)
    assert same["candidate"]["equivalent"] and same["robots"] == 36
    assert same["pairs_per_sweep"] == [12]
    assert all(m["median_change"] == 0 for m in same["candidate"]["measures"])
    assert {m["morphology"] for m in same["candidate"]["measures"]} == {"quad", "hex"}
    # the null (other seeds) is a real second sample: some measure moves
    assert any(m["median_change"] or m["spearman"] != 1 for m in same["null"]["measures"])

    r = coro(*base, *small, "--physics", "kp=3")
    assert r.returncode == 3, r.stderr[-2000:]
    weak = json.loads(r.stdout)
    assert not weak["candidate"]["equivalent"] and not weak["within_noise"]
    assert weak["physics"] == {"quad": {"kp": 3}, "hex": {"kp": 3}}
    assert any(not m["passed"] for m in weak["candidate"]["measures"])

    text = coro(*base, "--replicates", "1", "--pair-robots", "2", "--physics", "kp=3")
    assert text.returncode == 3 and text.stdout.strip().endswith("NOT equivalent")
    assert "null change" in text.stdout


def test_a_bad_physics_setting_is_one_line_and_no_store(config, tmp_path):
    store = tmp_path / "store"
    for bad, words in (
        ("quad.kpp=3", "--physics: bodies.quad.kpp: unknown key"),
        ("collision=legs", "collision: expected one of all, feet"),
        ("timestep", "--physics expects field=value"),
    ):
        r = coro("bench", "gaits", "--config", str(config), "--store", str(store), "--physics", bad)
        assert r.returncode == 1
        lines = r.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("coro: error:") and words in lines[0]
    r = coro("bench", "gaits", "--config", str(config), "--store", str(store), "--replicates", "0")
    assert r.returncode == 2 and "'--replicates': expected a whole number ≥ 1" in r.stderr
    assert not store.exists()
