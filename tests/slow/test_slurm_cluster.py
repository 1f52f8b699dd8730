"""A real Slurm on this machine: munged, slurmctld and slurmd on 127.0.0.1, each its own
process with its configuration in a temporary folder (``scripts/slurm_node.py``), stopped by
pid at the end. Through Slurm worker jobs (``backend = "slurm"``): a 90-pair sweep whose
tables are byte-identical to loky's; a second sweep during which one worker job is
``scancel``led, ending with the same tables (nothing lost, nothing doubled); a short
evolution identical to loky's.

Needs root and the packages of ``scripts/install_slurm.sh`` (skipped with that reason
otherwise); about four minutes on 2 cores::

    bash scripts/install_slurm.sh
    .venv/bin/pytest -m slow tests/slow/test_slurm_cluster.py
"""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys
from pathlib import Path

import pyarrow.parquet as pq
import pytest

from tests.conftest import REPO, coro, done_tables, wait_for_done

pytestmark = pytest.mark.slow
pytest.importorskip("dask_jobqueue")

ROBOTS = "quad_00,quad_01,quad_02,quad_03,quad_04,hex_00,hex_01,hex_02,hex_03,hex_05"
SLURM = """[runner.slurm]
queue = "debug"
memory = "1GB"
walltime = "00:30:00"
scheduler_host = "127.0.0.1"
log_directory = "{logs}"
start_timeout = 120.0
"""


def _slurm_node_module():
    spec = importlib.util.spec_from_file_location("slurm_node", REPO / "scripts/slurm_node.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules["slurm_node"] = module  # its dataclasses look themselves up here
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def slurm(tmp_path_factory):
    """A running single-node Slurm; SLURM_CONF set for this process and its children."""
    node_module = _slurm_node_module()
    folder = tmp_path_factory.mktemp("slurm")
    try:
        node = node_module.start(folder, cpus=4)
    except node_module.SlurmUnavailable as exc:
        pytest.skip(f"no local Slurm: {exc} (bash scripts/install_slurm.sh, as root)")
    old = os.environ.get("SLURM_CONF")
    os.environ["SLURM_CONF"] = str(node.conf)
    try:
        yield node
    finally:
        if old is None:
            os.environ.pop("SLURM_CONF", None)
        else:
            os.environ["SLURM_CONF"] = old
        node_module.stop(node.folder)


def _config(path: Path, legacy: Path, name: str, backend: str) -> Path:
    text = (
        f'name = "{name}"\n[robots]\nsource = "legacy"\nlegacy_path = "{legacy}"\n'
        "[protocol]\nseconds = 20.0\ngammas = [10.0]\n"
        f'[runner]\nbackend = "{backend}"\nworkers = 2\n'
    )
    path.write_text(text + SLURM.format(logs=path.parent / "slurm-logs"))
    return path


def _worker_jobs() -> list[str]:
    out = subprocess.run(
        ["squeue", "-h", "-n", "coro-worker", "-t", "RUNNING", "-o", "%i"],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    return out.split()


def test_a_sweep_through_slurm_equals_loky_and_survives_a_cancelled_job(
    slurm, legacy_dir, tmp_path
):
    loky = _config(tmp_path / "loky.toml", legacy_dir, "slurm-check", "loky")
    on_slurm = _config(tmp_path / "slurm.toml", legacy_dir, "slurm-check", "slurm")
    r = coro("pairs", str(loky), "--robots", ROBOTS, "--store", str(tmp_path / "loky"))
    assert r.returncode == 0, r.stderr[-2000:]
    expected = done_tables(tmp_path / "loky", "pair")
    assert len(expected) == 90

    r = coro("pairs", str(on_slurm), "--robots", ROBOTS, "--store", str(tmp_path / "slurm"))
    assert r.returncode == 0, r.stderr[-2000:]
    assert done_tables(tmp_path / "slurm", "pair") == expected
    assert list((tmp_path / "slurm-logs").glob("coro-worker-*.out")), "no Slurm job ran"

    store = tmp_path / "cancelled"
    run = subprocess.Popen(
        [sys.executable, "-m", "coroboree.cli", "pairs", str(on_slurm), "--robots", ROBOTS]
        + ["--store", str(store)],
        cwd=REPO,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    wait_for_done(store, "pair", 20, run)
    assert run.poll() is None, "the sweep ended before a worker job could be cancelled"
    jobs = _worker_jobs()
    assert len(jobs) == 2, jobs
    subprocess.run(["scancel", jobs[0]], check=True)  # one worker job gone mid-sweep
    out, err = run.communicate(timeout=900)
    assert run.returncode == 0, err[-2000:]
    assert done_tables(store, "pair") == expected  # nothing lost, nothing doubled
    assert "90 pairs" in out


TINY = """name = "tiny-slurm"
seed = 5
[evolution]
runs = 1
population = 6
generations = 3
partitions = 1
evaluations = 1
final_evaluations = 2
stage_seconds = 1.0
[runner]
backend = "{backend}"
workers = 2
"""


def _evolve_tables(store: Path) -> dict[str, list]:
    return {
        f"{p.parent.name}/{p.stem}": pq.read_table(p).to_pylist()
        for p in sorted((store / "jobs" / "evolve").rglob("*.parquet"))
    }


def test_an_evolution_through_slurm_equals_loky(slurm, tmp_path):
    tables = {}
    for backend in ("loky", "slurm"):
        config = tmp_path / f"{backend}.toml"
        text = TINY.format(backend=backend) + SLURM.format(logs=tmp_path / "slurm-logs")
        config.write_text(text)
        r = coro("evolve", str(config), "--store", str(tmp_path / backend), timeout=900)
        assert r.returncode == 0, r.stderr[-2000:]
        tables[backend] = _evolve_tables(tmp_path / backend)
    assert list((tmp_path / "slurm-logs").glob("coro-worker-*.out")), "no Slurm job ran"
    assert len(tables["loky"]) == 6  # two morphologies x (population, logbook, final)
    assert tables["slurm"] == tables["loky"]
