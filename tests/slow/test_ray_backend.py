"""``--backend ray`` on a local Ray instance (ray.init() on this machine, loopback only): a
sweep's pair tables are byte-identical to loky's. Skipped without ray (``pip install -e
'.[ray]'``); about a minute on 2 cores."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.conftest import coro

pytestmark = pytest.mark.slow
pytest.importorskip("ray")

ROBOTS = "quad_00,quad_01,quad_02,hex_00,hex_01,hex_02"
CONFIG = """
name = "ray-check"
[robots]
source = "legacy"
legacy_path = "{legacy}"
[protocol]
seconds = 20.0
gammas = [10.0]
[runner]
backend = "loky"
workers = 2
"""


def _pair_tables(store: Path) -> dict[str, bytes]:
    return {
        done.parent.name: (done.parent / "pair.parquet").read_bytes()
        for done in (store / "jobs" / "pair").glob("*/*/done.json")
    }


def test_a_sweep_on_ray_equals_loky(legacy_dir, tmp_path):
    config = tmp_path / "ray.toml"
    config.write_text(CONFIG.format(legacy=legacy_dir))
    args = ["pairs", str(config), "--robots", ROBOTS]
    r = coro(*args, "--store", str(tmp_path / "loky"))
    assert r.returncode == 0, r.stderr[-2000:]
    r = coro(*args, "--store", str(tmp_path / "ray"), "--backend", "ray")
    assert r.returncode == 0, r.stderr[-2000:]
    expected = _pair_tables(tmp_path / "loky")
    assert len(expected) == 30 and _pair_tables(tmp_path / "ray") == expected
