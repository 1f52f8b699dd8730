"""``--backend ray`` on a local Ray instance (ray.init() on this machine, loopback only): a
sweep's pair tables are byte-identical to loky's. Skipped without ray (``pip install -e
'.[ray]'``); about a minute on 2 cores."""

from __future__ import annotations

import pytest

from tests.conftest import coro, done_tables, short_sweep_config

pytestmark = pytest.mark.slow
pytest.importorskip("ray")

ROBOTS = "quad_00,quad_01,quad_02,hex_00,hex_01,hex_02"


def test_a_sweep_on_ray_equals_loky(legacy_dir, tmp_path):
    config = short_sweep_config(tmp_path / "ray.toml", legacy_dir, "ray-check")
    args = ["pairs", str(config), "--robots", ROBOTS]
    r = coro(*args, "--store", str(tmp_path / "loky"))
    assert r.returncode == 0, r.stderr[-2000:]
    r = coro(*args, "--store", str(tmp_path / "ray"), "--backend", "ray")
    assert r.returncode == 0, r.stderr[-2000:]
    expected = done_tables(tmp_path / "loky", "pair")
    assert len(expected) == 30 and done_tables(tmp_path / "ray", "pair") == expected
