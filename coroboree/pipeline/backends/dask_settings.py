"""The Dask settings of the clusters ``coro`` starts itself (a LocalCluster, Slurm worker jobs).

Each Dask process wakes up on timers that only feed diagnostics: the event loop's tick
monitor (every 20 ms by default, to warn of a blocked loop), the system monitor (every 0.5
s: CPU, memory and network for the dashboard) and the memory monitor (every 0.1 s). With 16
idle workers on 2 cores these timers alone kept 0.47 cores busy (``docs/benchmarks.md``), CPU
that the jobs then lack; at the intervals below they keep about 0.055. The statistical
profiler (a thread sampling each worker's stack every 10 ms) is off. None of these change what
a job computes, and a scheduler the user started (``runner.scheduler``) keeps its own settings.

A LocalCluster's workers are forked from one forkserver that has imported what a job needs
(``WORKER_PRELOAD``), instead of each starting a new interpreter and importing it again: 16
workers starting on 2 cores spent most of their first half-minute importing the same modules.
"""

from __future__ import annotations

import multiprocessing

QUIET_DASK: dict[str, object] = {
    "distributed.worker.profile.enabled": False,
    "distributed.admin.tick.interval": "1s",
    "distributed.admin.system-monitor.interval": "10s",
    "distributed.worker.memory.monitor-interval": "1s",
}


def env_name(key: str) -> str:
    """The environment variable that sets Dask config ``key`` in a new process
    (``distributed.admin.tick.interval`` → ``DASK_DISTRIBUTED__ADMIN__TICK__INTERVAL``)."""
    return "DASK_" + "__".join(part.upper().replace("-", "_") for part in key.split("."))


def quiet_env() -> dict[str, str]:
    """``QUIET_DASK`` as environment variables, for worker processes started elsewhere."""
    return {env_name(k): str(v) for k, v in QUIET_DASK.items()}


#: What the forkserver of a LocalCluster's workers imports once: Dask's worker and every job
#: family that runs on workers (their imports: MuJoCo, numba, SciPy, pyarrow).
WORKER_PRELOAD = (
    "distributed",
    "coroboree.pipeline.social.pairs",
    "coroboree.pipeline.social.freerun",
    "coroboree.pipeline.evolution.jobs",
    "coroboree.pipeline.calibration.jobs",
    "coroboree.pipeline.culture.jobs",
    "coroboree.pipeline.sound.jobs",
)


def forked_workers() -> dict[str, object]:
    """The Dask settings under which a LocalCluster forks its workers from a forkserver that
    has imported ``WORKER_PRELOAD``; none where the platform has no forkserver."""
    if "forkserver" not in multiprocessing.get_all_start_methods():
        return {}
    ctx = multiprocessing.get_context("forkserver")
    import dask
    from distributed.utils import get_mp_context

    with dask.config.set({"distributed.worker.multiprocessing-method": "forkserver"}):
        get_mp_context()  # Dask sets its own preload on first use; this list replaces it
    ctx.set_forkserver_preload(list(WORKER_PRELOAD))
    return {"distributed.worker.multiprocessing-method": "forkserver"}
