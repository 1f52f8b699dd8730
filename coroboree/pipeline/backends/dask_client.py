"""Running on Dask (a LocalCluster, a scheduler the user started, Slurm worker jobs): the
client, the calls in flight, and how many jobs go in one task.

:func:`coroboree.pipeline.jobs.run_jobs` and ``ordered_runner`` use these for the ``dask``
and ``slurm`` backends; the settings of the clusters ``coro`` starts itself are in
:mod:`coroboree.pipeline.backends.dask_settings`.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

from coroboree.config import RunnerConfig
from coroboree.errors import CoroError

#: Backends whose workers are Dask workers.
DASK_BACKENDS = ("dask", "slurm")


class DaskMap:
    """``par(delayed_calls)`` on a Dask client, results as they finish, with at most
    ``window`` calls in flight (more are submitted as results come back).

    Not joblib's Dask backend: it scatters each argument over 1 kB (a job) to a worker before
    the call, a round trip more per job, and keeps only twice the workers it saw at the start
    in flight, so workers that join later (Slurm jobs) wait. Not everything at once either:
    10,000 futures submitted together starved the scheduler on 2 cores until the client lost
    its connection (measured)."""

    def __init__(self, client: Any, window: int) -> None:
        self.client = client
        self.window = max(1, window)

    def __call__(self, calls: Any) -> Iterator[Any]:
        from distributed import as_completed

        pending = iter(calls)

        def submit(n: int) -> list[Any]:
            return [
                self.client.submit(fn, *args, pure=False, **kw)
                for fn, args, kw in itertools.islice(pending, n)
            ]

        running = as_completed(submit(self.window))
        for future in running:
            for more in submit(1):
                running.add(more)
            yield future.result()


def dask_window(runner: RunnerConfig, workers: int) -> int:
    """Calls in flight on Dask: four per worker the run may have, and at least 16."""
    return max(16, 4 * dask_workers(runner, workers))


def dask_workers(runner: RunnerConfig, workers: int) -> int:
    """The workers a Dask run may have: ``workers``, or Slurm's adaptive maximum if more."""
    if runner.backend == "slurm" and runner.slurm.maximum_jobs:
        return max(workers, runner.slurm.maximum_jobs * runner.slurm.cores)
    return workers


@contextmanager
def dask_client(runner: RunnerConfig, workers: int) -> Iterator[Any]:
    if runner.backend == "slurm":
        from coroboree.pipeline.backends.slurm import slurm_client

        with slurm_client(runner, workers) as client:
            yield client
        return
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError:
        raise CoroError(
            "the dask backend needs dask[distributed] (pip install 'dask[distributed]')"
        ) from None
    if runner.scheduler:
        try:
            client = Client(runner.scheduler, timeout="3s")
        except (OSError, TimeoutError) as exc:
            raise CoroError(
                f"cannot reach the Dask scheduler at {runner.scheduler} ({type(exc).__name__})"
            ) from None
        with client:
            yield client
        return
    import dask

    from coroboree.pipeline.backends.dask_settings import QUIET_DASK, forked_workers
    from coroboree.pipeline.backends.numerics import single_threaded_numerics

    # the forkserver starts with the first worker: one BLAS thread, as for loky's workers
    with single_threaded_numerics(), dask.config.set({**QUIET_DASK, **forked_workers()}):
        cluster = LocalCluster(
            n_workers=workers,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address=None,
        )
    with cluster, Client(cluster) as client:
        yield client


def dask_batch(n_jobs: int, runner: RunnerConfig) -> int:
    """Jobs per Dask task: up to ``DASK_BATCH``, keeping at least 16 tasks per worker the run
    may have, so that the last tasks leave no worker idle for long. A task costs 3.5–4 ms of
    CPU beyond its work (the client's, the scheduler's and the worker's, with 16 workers on 2
    cores: ``scripts/bench_scale.py dispatch``); a batch pays it once for its jobs."""
    return max(1, min(DASK_BATCH, n_jobs // (16 * dask_workers(runner, runner.workers))))


DASK_BATCH = 8  # at most this many jobs per Dask task
