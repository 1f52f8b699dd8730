"""The slurm backend: Dask workers in Slurm jobs through dask-jobqueue's ``SLURMCluster``.

The scheduler runs in the ``coro`` process (on the login or submit node); each Slurm job
runs ``cores`` single-threaded Dask workers that connect back to it, and joblib's Dask
backend hands them jobs exactly as for ``backend = "dask"``. The number of jobs is kept at
``ceil(workers / cores)`` (or adapts between ``minimum_jobs`` and ``maximum_jobs``), so a
job that Slurm pre-empts, cancels or ends at its walltime is a lost worker whose tasks Dask
reruns elsewhere, and a replacement job is submitted. Workers stop by themselves 60 s after
the scheduler is gone (dask-jobqueue's ``death_timeout``), so a killed ``coro`` leaves no
job behind for long.
"""

from __future__ import annotations

import math
import shlex
import shutil
import subprocess
import sys
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from coroboree.config import RunnerConfig, SlurmConfig
from coroboree.errors import CoroError
from coroboree.pipeline.backends.dask_settings import QUIET_DASK, quiet_env

#: Set in every worker job unless ``worker_env`` says otherwise: the parallelism is across
#: jobs, so BLAS stays on one thread per worker (as on loky workers); the Dask workers'
#: profiler and diagnostic timers are as on a LocalCluster (``dask_settings``).
WORKER_ENV = {
    "OMP_NUM_THREADS": "1",
    "OPENBLAS_NUM_THREADS": "1",
    "MKL_NUM_THREADS": "1",
    **quiet_env(),
}
JOB_NAME = "coro-worker"


def worker_jobs(slurm: SlurmConfig, workers: int) -> int:
    """Slurm jobs that hold ``workers`` worker processes at ``slurm.cores`` per job."""
    return max(1, math.ceil(workers / slurm.cores))


def job_bounds(slurm: SlurmConfig, workers: int) -> tuple[int, int]:
    """(minimum, maximum) number of Slurm jobs: fixed at :func:`worker_jobs` unless
    ``maximum_jobs`` asks for adaptive scaling."""
    if slurm.maximum_jobs:
        return slurm.minimum_jobs, slurm.maximum_jobs
    n = worker_jobs(slurm, workers)
    return n, n


def prologue(slurm: SlurmConfig) -> list[str]:
    """The job script's lines before the worker starts: the user's, then the environment."""
    env = {**WORKER_ENV, **slurm.worker_env}
    return [*slurm.prologue, *(f"export {k}={shlex.quote(v)}" for k, v in env.items())]


def cluster_options(slurm: SlurmConfig) -> dict[str, Any]:
    """Keyword arguments of ``SLURMCluster`` for ``slurm``; empty settings are left out, so
    dask-jobqueue's own configuration (or Slurm's default) applies to them."""
    options: dict[str, Any] = {
        "cores": slurm.cores,
        "processes": slurm.cores,  # one single-threaded worker per CPU
        "memory": slurm.memory,
        "walltime": slurm.walltime,
        "job_name": JOB_NAME,
        "job_extra_directives": list(slurm.job_extra_directives),
        "job_script_prologue": prologue(slurm),
        "python": slurm.python or sys.executable,
        "scheduler_options": {"dashboard_address": None},
    }
    for name in ("queue", "account", "interface", "log_directory", "local_directory"):
        if getattr(slurm, name):
            options[name] = getattr(slurm, name)
    if slurm.scheduler_host:
        options["scheduler_options"]["host"] = slurm.scheduler_host
    return options


def check_submission(job_script: str) -> None:
    """``sbatch --test-only`` on the worker job: a partition, account or limit that Slurm
    refuses is one clear error before anything runs (Slurm submits nothing)."""
    sbatch = shutil.which("sbatch")
    if sbatch is None:
        raise CoroError(
            "the slurm backend needs Slurm's sbatch on PATH (run coro on a node "
            "that can submit jobs)"
        )
    with tempfile.TemporaryDirectory() as tmp:
        script = Path(tmp) / "coro-worker.sh"
        script.write_text(job_script)
        r = subprocess.run([sbatch, "--test-only", str(script)], capture_output=True, text=True)
    if r.returncode != 0:
        lines = [line for line in (r.stderr or r.stdout).splitlines() if line.strip()]
        reason = lines[-1].strip() if lines else f"sbatch exited with {r.returncode}"
        raise CoroError(f"Slurm refuses the worker job: {reason}")


@contextmanager
def slurm_client(runner: RunnerConfig, workers: int) -> Iterator[Any]:
    """A Dask client whose workers are Slurm jobs, for the length of the ``with`` block."""
    try:
        import dask
        from dask.distributed import Client
        from dask_jobqueue import SLURMCluster
    except ImportError:
        raise CoroError(
            "the slurm backend needs dask-jobqueue (pip install 'coroboree[slurm]')"
        ) from None
    slurm = runner.slurm
    with dask.config.set(QUIET_DASK):  # the scheduler's timers, in this process
        cluster = SLURMCluster(**cluster_options(slurm))
    with cluster:
        check_submission(cluster.job_script())
        low, high = job_bounds(slurm, workers)
        cluster.adapt(minimum_jobs=low, maximum_jobs=high)
        with Client(cluster) as client:
            try:  # a task, not wait_for_workers: adaptive scaling from 0 jobs starts one for it
                client.submit(_probe, pure=False).result(timeout=slurm.start_timeout or None)
            except TimeoutError:
                raise CoroError(
                    f"no Slurm worker job started within {slurm.start_timeout:g} s "
                    "(see squeue); nothing ran"
                ) from None
            yield client


def _probe() -> bool:
    return True
