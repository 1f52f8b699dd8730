"""Faults during `coro pairs`: kill -9, a corrupted job file, two processes on one store."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pyarrow.parquet as pq
import pytest

pytestmark = pytest.mark.golden

ROBOTS = "quad_01,quad_05,hex_03,hex_08"  # 12 pairs


@pytest.fixture(scope="module")
def config(legacy_dir, tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("cfg") / "faults.toml"
    path.write_text(
        f'name = "faults"\n[robots]\nsource = "legacy"\nlegacy_path = "{legacy_dir}"\n'
        "[protocol]\nseconds = 15.0\ngammas = [10.0]\n[runner]\nworkers = 2\n"
    )
    return path


def start(config: Path, store: Path, *extra: str) -> subprocess.Popen:
    return subprocess.Popen(
        [
            sys.executable,
            "-m",
            "coroboree.cli",
            "pairs",
            str(config),
            "--robots",
            ROBOTS,
            "--store",
            str(store),
            *extra,
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )


def finish(config: Path, store: Path, *extra: str) -> subprocess.CompletedProcess:
    p = start(config, store, *extra)
    out, err = p.communicate(timeout=600)
    return subprocess.CompletedProcess(p.args, p.returncode, out, err)


def sweep_rows(store: Path) -> list[tuple]:
    (path,) = list((store / "jobs" / "pair-sweep").rglob("pairs.parquet"))
    rows = pq.read_table(path).to_pylist()
    return sorted(tuple(sorted((k, str(v)) for k, v in r.items())) for r in rows)


def n_done(store: Path, kind: str) -> int:
    return (
        len(list((store / "jobs" / kind).glob("*/*/done.json")))
        if (store / "jobs" / kind).is_dir()
        else 0
    )


@pytest.fixture(scope="module")
def reference(config, tmp_path_factory) -> list[tuple]:
    store = tmp_path_factory.mktemp("reference")
    r = finish(config, store)
    assert r.returncode == 0, r.stderr
    rows = sweep_rows(store)
    assert len(rows) == 12
    return rows


def kill_when(p: subprocess.Popen, cond, timeout: float = 300) -> None:
    t0 = time.time()
    while not cond():
        if p.poll() is not None or time.time() - t0 > timeout:
            break
        time.sleep(0.02)
    os.killpg(p.pid, signal.SIGKILL)
    p.wait()


@pytest.mark.parametrize("when", ["during record-free", "after 1 pair", "after 7 pairs"])
def test_kill_9_then_resume_gives_the_uninterrupted_tables(config, reference, tmp_path, when):
    p = start(config, tmp_path)
    if when == "during record-free":
        kill_when(p, lambda: n_done(tmp_path, "record-free") >= 1)
    else:
        k = int(when.split()[1])
        kill_when(p, lambda: n_done(tmp_path, "pair") >= k)
    assert n_done(tmp_path, "pair-sweep") == 0
    r = finish(config, tmp_path, "--resume")
    assert r.returncode == 0, r.stderr
    assert sweep_rows(tmp_path) == reference
    assert n_done(tmp_path, "pair") == 12  # no pair lost or duplicated


def test_a_corrupted_job_file_is_reported_and_redone(config, reference, tmp_path):
    assert finish(config, tmp_path).returncode == 0
    victim = sorted((tmp_path / "jobs" / "pair").rglob("pair.parquet"))[3]
    victim.write_bytes(victim.read_bytes()[:100])  # half-written
    r = finish(config, tmp_path, "--resume")
    assert r.returncode == 0, r.stderr
    assert str(victim.parent) in r.stderr and "corrupt" in r.stderr
    assert "1 run" in r.stdout
    assert sweep_rows(tmp_path) == reference
    assert list((tmp_path / "quarantine").rglob("pair.parquet"))


def test_two_processes_on_one_store(config, reference, tmp_path):
    a, b = start(config, tmp_path, "--workers", "1"), start(config, tmp_path, "--workers", "1")
    outs = [p.communicate(timeout=600) for p in (a, b)]
    assert a.returncode == 0 and b.returncode == 0, outs
    assert sweep_rows(tmp_path) == reference
    assert n_done(tmp_path, "pair") == 12
    for f in (tmp_path / "jobs").rglob("*.parquet"):
        pq.read_table(f)  # every file readable
