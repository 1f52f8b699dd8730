"""Evolution as jobs: kill -9 and --resume end with the uninterrupted population; the chain to robots."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pyarrow.parquet as pq
import pytest

TINY = """name = "tiny"
seed = 5
[evolution]
runs = 1
population = 6
generations = {generations}
partitions = 1
evaluations = 1
final_evaluations = 2
stage_seconds = 1.0
[filter_evolution]
population = 4
generations = 2
partitions = 1
seconds = 3.0
jitter_from = 1
[protocol]
seconds = 10.0
[runner]
workers = 2
"""


def coro(*args: str, **kw) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "coroboree.cli", *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
        **kw,
    )


def done(p: subprocess.Popen) -> subprocess.CompletedProcess:
    out, err = p.communicate(timeout=600)
    return subprocess.CompletedProcess(p.args, p.returncode, out, err)


@pytest.fixture(scope="module")
def config(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("cfg") / "tiny.toml"
    path.write_text(TINY.format(generations=10))
    return path


def tables(store: Path, kind: str = "evolve") -> dict[str, list]:
    out = {}
    for path in sorted((store / "jobs" / kind).rglob("*.parquet")):
        out[f"{path.parent.name[:8]}/{path.stem}"] = pq.read_table(path).to_pylist()
    return out


@pytest.fixture(scope="module")
def reference(config, tmp_path_factory) -> dict[str, list]:
    store = tmp_path_factory.mktemp("ref")
    r = done(coro("evolve", str(config), "--store", str(store)))
    assert r.returncode == 0, r.stderr
    t = tables(store)
    assert len(t) == 6  # two runs x (population, logbook, final)
    return t


@pytest.mark.parametrize("after", [2, 6])
def test_kill_9_then_resume_gives_the_uninterrupted_population(config, reference, tmp_path, after):
    p = coro("evolve", str(config), "--store", str(tmp_path))
    ck = tmp_path / "checkpoints" / "evolve"
    t0 = time.time()
    while time.time() - t0 < 120 and p.poll() is None:
        if any(ck.rglob(f"gen_{after:05d}.parquet")):
            break
        time.sleep(0.01)
    os.killpg(p.pid, signal.SIGKILL)
    p.wait()
    assert any(ck.rglob("state.pkl")), "the run should have left a checkpoint"
    r = done(coro("evolve", str(config), "--store", str(tmp_path), "--resume"))
    assert r.returncode == 0, r.stderr
    assert tables(tmp_path) == reference
    assert not any(ck.rglob("*.pkl"))  # checkpoints go once the job is done


def test_the_chain_to_the_robot_set(config, tmp_path):
    r = done(coro("select", str(config), "--store", str(tmp_path)))
    assert r.returncode == 1 and "run 'coro evolve' first" in r.stderr
    assert done(coro("evolve", str(config), "--store", str(tmp_path))).returncode == 0
    r = done(coro("filter-evolve", str(config), "--store", str(tmp_path)))
    assert r.returncode == 1 and "run 'coro select' first" in r.stderr
    r = done(coro("select", str(config), "--store", str(tmp_path)))
    assert r.returncode == 0, r.stderr
    lines = [ln for ln in r.stdout.splitlines() if ln.startswith(("quad_r1", "hex_r1"))]
    assert 4 <= len(lines) <= 8  # 2-4 per run after Eq. 5 collapses duplicates
    r = done(coro("filter-evolve", str(config), "--store", str(tmp_path)))
    assert r.returncode == 0, r.stderr
    (robots,) = list((tmp_path / "jobs" / "robots").rglob("robots.parquet"))
    rows = pq.read_table(robots).to_pylist()
    with_gait = [ln for ln in lines if "no gait" not in ln]
    assert len(rows) == len(with_gait)
    for row in rows:
        assert (
            row["origin"] == "evolved" and len(row["filter"]) in (62, 74) and row["base_period"] > 0
        )
    again = done(coro("evolve", str(config), "--store", str(tmp_path)))
    assert "2 already done, 0 run" in again.stdout


def test_bad_config_fails_before_any_simulation(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(TINY.format(generations=0))
    r = done(coro("evolve", str(bad), "--store", str(tmp_path / "s")))
    assert r.returncode == 1 and "evolution.generations: must be at least 1" in r.stderr
    assert not (tmp_path / "s").exists()
