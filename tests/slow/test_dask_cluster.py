"""A real Dask cluster on this machine: `dask scheduler` and two `dask worker` processes (the
CLI, loopback only, each in its own process group) run a 90-pair sweep with identical tables
to loky's, and a second sweep survives one worker killed with kill -9 in the middle.

About two minutes on 2 cores: ``.venv/bin/pytest -m slow tests/slow/test_dask_cluster.py``.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tests.conftest import (
    REPO,
    coro,
    done_tables,
    short_sweep_config,
    sweep_equals_loky,
    wait_for_done,
)

pytestmark = pytest.mark.slow
pytest.importorskip("distributed")

ROBOTS = "quad_00,quad_01,quad_02,quad_03,quad_04,hex_00,hex_01,hex_02,hex_03,hex_05"


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _dask() -> str:
    exe = shutil.which("dask", path=str(Path(sys.executable).parent))
    if exe is None:
        pytest.skip("the dask command is not installed beside this Python")
    return exe


def _start(args: list[str]) -> subprocess.Popen:
    return subprocess.Popen(
        args,
        cwd=REPO,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,  # its own process group: kill -9 takes its children too
    )


def _kill(proc: subprocess.Popen) -> None:
    with contextlib.suppress(ProcessLookupError):
        os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()


def _wait_for(address: str, n_workers: int, timeout: float = 60.0) -> None:
    from distributed import Client

    with Client(address, timeout="20s") as client:
        client.wait_for_workers(n_workers, timeout=timeout)


@pytest.fixture()
def cluster(tmp_path):
    dask = _dask()
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    procs = [
        _start([dask, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"])
    ]
    try:
        time.sleep(2)
        for i in range(2):
            procs.append(
                _start(
                    [
                        dask,
                        "worker",
                        address,
                        "--nthreads",
                        "1",
                        "--nworkers",
                        "1",
                        "--no-dashboard",
                        "--local-directory",
                        str(tmp_path / f"worker{i}"),
                    ]
                )
            )
        _wait_for(address, 2)
        yield address, procs
    finally:
        for p in reversed(procs):
            _kill(p)


def test_a_sweep_on_a_dask_cluster_equals_loky_and_survives_a_killed_worker(
    cluster, legacy_dir, tmp_path
):
    address, procs = cluster
    config = short_sweep_config(tmp_path / "dask.toml", legacy_dir, "dask-check")
    args = ["pairs", str(config), "--robots", ROBOTS]

    loky = tmp_path / "loky"
    r = coro(*args, "--store", str(loky))
    assert r.returncode == 0, r.stderr[-2000:]
    expected = done_tables(loky, "pair")
    assert len(expected) == 90

    on_dask = tmp_path / "dask"
    r = coro(*args, "--store", str(on_dask), "--scheduler", address)
    assert r.returncode == 0, r.stderr[-2000:]
    assert done_tables(on_dask, "pair") == expected

    killed = tmp_path / "killed"
    run = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "coroboree.cli",
            *args,
            "--store",
            str(killed),
            "--scheduler",
            address,
        ],
        cwd=REPO,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    wait_for_done(killed, "pair", 20, run)
    assert run.poll() is None, "the sweep ended before a worker could be killed"
    _kill(procs[1])  # one worker (and its nanny) gone, in the middle of the sweep
    out, err = run.communicate(timeout=600)
    assert run.returncode == 0, err[-2000:]
    tables = done_tables(killed, "pair")
    assert tables == expected  # nothing lost, nothing doubled, the same bytes
    assert "90 pairs" in out


def test_a_sweep_on_a_local_cluster_of_forked_workers_equals_loky(legacy_dir, tmp_path):
    """``--backend dask`` without a scheduler: a LocalCluster whose workers are forked from a
    preloaded forkserver and take the 90 pairs two to a task (``dask_batch``)."""
    assert sweep_equals_loky(legacy_dir, tmp_path, ROBOTS, "--backend", "dask") == 90
