"""``--backend ray``: on a local Ray instance started by ``ray.init()`` (loopback only) a
sweep's pair tables are byte-identical to loky's; on a Ray head started with ``ray start``
(its own process group) a sweep whose Ray worker is killed with kill -9 in the middle ends,
after ``--resume``, with the same tables: nothing lost, nothing doubled. Skipped without ray
(``pip install -e '.[ray]'``); about two minutes on 2 cores."""

from __future__ import annotations

import contextlib
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest

from tests.conftest import (
    REPO,
    coro,
    done_count,
    done_tables,
    short_sweep_config,
    sweep_equals_loky,
    wait_for_done,
)

pytestmark = pytest.mark.slow
pytest.importorskip("ray")

ROBOTS = "quad_00,quad_01,quad_02,hex_00,hex_01,hex_02"


def test_a_sweep_on_ray_equals_loky(legacy_dir, tmp_path):
    assert sweep_equals_loky(legacy_dir, tmp_path, ROBOTS, "--backend", "ray") == 30


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _ray_workers() -> list[int]:
    """Pids of Ray's worker processes (command lines starting ``ray::``), busy ones first."""
    out = subprocess.run(["ps", "-eo", "pid=,args="], capture_output=True, text=True).stdout
    rows = [line.split(None, 1) for line in out.splitlines() if len(line.split(None, 1)) == 2]
    workers = [
        (int(pid), args)
        for pid, args in rows
        if args.startswith("ray::") and not args.split()[0].endswith("Agent")  # not Ray's own
    ]
    return [pid for pid, args in sorted(workers, key=lambda w: "IDLE" in w[1])]


@pytest.fixture()
def ray_head():
    ray = shutil.which("ray", path=str(Path(sys.executable).parent))
    if ray is None:
        pytest.skip("the ray command is not installed beside this Python")
    port = _free_port()
    env = {**os.environ, "RAY_USAGE_STATS_ENABLED": "0"}
    temp = tempfile.mkdtemp(prefix="ray", dir="/tmp")  # short: Ray's socket paths have a limit
    head = subprocess.Popen(
        [
            ray,
            "start",
            "--head",
            "--block",
            "--node-ip-address",
            "127.0.0.1",
            "--port",
            str(port),
            "--num-cpus",
            "2",
            "--include-dashboard",
            "false",
            "--disable-usage-stats",
            "--temp-dir",
            temp,
        ],
        cwd=REPO,
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,  # its own process group: kill -9 takes its children too
    )
    try:
        deadline = time.time() + 90
        while time.time() < deadline:  # the head's GCS accepts connections once it is up
            with socket.socket() as s, contextlib.suppress(OSError):
                s.connect(("127.0.0.1", port))
                break
            time.sleep(0.5)
        time.sleep(3)
        yield f"127.0.0.1:{port}", env
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(head.pid, signal.SIGKILL)
        head.wait()
        shutil.rmtree(temp, ignore_errors=True)


def test_a_ray_sweep_with_a_killed_worker_resumes_to_the_same_tables(
    ray_head, legacy_dir, tmp_path
):
    address, env = ray_head
    config = short_sweep_config(tmp_path / "ray.toml", legacy_dir, "ray-kill")
    args = [sys.executable, "-m", "coroboree.cli", "pairs", str(config), "--robots", ROBOTS]
    r = coro("pairs", str(config), "--robots", ROBOTS, "--store", str(tmp_path / "loky"))
    assert r.returncode == 0, r.stderr[-2000:]
    expected = done_tables(tmp_path / "loky", "pair")
    assert len(expected) == 30

    store = tmp_path / "killed"
    env = {**env, "RAY_ADDRESS": address}
    run = subprocess.Popen(
        [*args, "--store", str(store), "--backend", "ray"],
        cwd=REPO,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        wait_for_done(store, "pair", 6, run, poll=0.1)
        assert run.poll() is None, "the sweep ended before a worker could be killed"
        victims = _ray_workers()
        assert victims, "no Ray worker process found"
        os.kill(victims[0], signal.SIGKILL)
    except BaseException:
        run.kill()
        raise
    _, err = run.communicate(timeout=600)  # the lost actor stops the run with one line:
    if run.returncode != 0:
        last = err.strip().splitlines()[-1]
        assert last.startswith("coro: error: pairs Γ=10: a ray worker was lost"), err[-2000:]
        assert last.endswith("run the command again with --resume")
    resumed = subprocess.run(  # --resume finishes what is missing
        [*args, "--store", str(store), "--backend", "ray", "--resume"],
        cwd=REPO,
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert resumed.returncode == 0, resumed.stderr[-2000:]
    assert done_tables(store, "pair") == expected  # nothing lost, nothing doubled, same bytes
    assert done_count(store, "pair") == 30
