"""The Dask settings of the clusters ``coro`` starts itself (a LocalCluster, Slurm worker jobs).

Each Dask process wakes up on timers that only feed diagnostics: the event loop's tick
monitor (every 20 ms by default, to warn of a blocked loop), the system monitor (every 0.5
s: CPU, memory and network for the dashboard) and the memory monitor (every 0.1 s). With 16
idle workers on 2 cores these timers alone kept 0.47 cores busy (``docs/benchmarks.md``), CPU
that the jobs then lack; at the intervals below they keep 0.09. The statistical profiler (a
thread sampling each worker's stack every 10 ms) is off. None of these change what a job
computes, and a scheduler the user started (``runner.scheduler``) keeps its own settings.
"""

from __future__ import annotations

QUIET_DASK: dict[str, object] = {
    "distributed.worker.profile.enabled": False,
    "distributed.admin.tick.interval": "200ms",
    "distributed.admin.system-monitor.interval": "2s",
    "distributed.worker.memory.monitor-interval": "1s",
}


def env_name(key: str) -> str:
    """The environment variable that sets Dask config ``key`` in a new process
    (``distributed.admin.tick.interval`` → ``DASK_DISTRIBUTED__ADMIN__TICK__INTERVAL``)."""
    return "DASK_" + "__".join(part.upper().replace("-", "_") for part in key.split("."))


def quiet_env() -> dict[str, str]:
    """``QUIET_DASK`` as environment variables, for worker processes started elsewhere."""
    return {env_name(k): str(v) for k, v in QUIET_DASK.items()}
