"""A model of the paper's scale on W workers from measured task times and overheads.

Two schedules of the same tasks. Stage by stage (``stage_seconds``: ``coro`` before its
engine): NSGA-III runs one after another (each evolution and filter-evolution job in the
``coro`` process, its evaluations the parallel part), a generation waiting for its slowest
evaluation — its wall time the makespan of its population's evaluations handed in order to
the first free worker, each lengthened by the backend's per-task overhead, and never less
than the scheduler's serial cost of its tasks — and a sweep one makespan of all its pair
jobs. The engine's (``chains_seconds``): every run is a chain of generations, all chains side
by side on one pool, a generation's evaluations released when the one before it ends, so a
slow evaluation holds up only its own run. Pair jobs bear the per-task overhead and the
store's cost of a job; where several go in one task (Dask's batches of cheap jobs,
``dask_settings.dask_batch``) each bears its share of the per-task costs. Task times are
drawn from measured samples (seeded), so the makespan sees their spread. Where workers share
fewer cores than there are workers (16 processes on this 2-core machine), all the CPU work —
the tasks', the store's and the machinery's own — over the cores bounds a batch too.

All times are seconds.
"""

from __future__ import annotations

import heapq
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Overheads:
    """One backend's measured costs, in seconds per task: ``per_task_s`` a worker waits per
    task beyond its compute (dispatch and result; worker-seconds), ``cpu_per_task_s`` the CPU
    the machinery itself spends per task (scheduler, client, worker), ``store_s`` the CPU of a
    store-writing job's status check, atomic write and done-record, ``serial_s`` the
    scheduler's time per task that no number of workers shortens, ``background_cores`` the
    cores that the scheduler and idle workers keep busy whatever the tasks (heartbeats,
    monitors) — it matters only where workers share cores."""

    per_task_s: float
    cpu_per_task_s: float = 0.0
    store_s: float = 0.0
    serial_s: float = 0.0
    background_cores: float = 0.0


def makespan(durations: Sequence[float], workers: int) -> float:
    """Wall seconds of ``durations`` handed in order to whichever of ``workers`` is free first."""
    if workers < 1:
        raise ValueError(f"workers must be at least 1, got {workers}")
    if len(durations) <= workers:
        return float(max(durations, default=0.0))
    free = [0.0] * workers
    for d in durations:
        heapq.heappush(free, heapq.heappop(free) + float(d))
    return max(free)


def batch_seconds(
    durations: Sequence[float],
    workers: int,
    costs: Overheads,
    jobs: bool = False,
    cores: int | None = None,
    per_task: int = 1,
) -> float:
    """One barrier-bounded batch (a generation, or a whole sweep) of tasks: the longest of
    the makespan of the lengthened tasks, the scheduler's serial time, and — when the
    ``workers`` share ``cores`` CPUs (None: each has its own) — all the CPU work over the
    cores that the machinery's background leaves. ``jobs``: the tasks are store-writing jobs;
    ``per_task``: durations (jobs) per task, which share its per-task costs."""
    store = costs.store_s if jobs else 0.0
    k = max(1, per_task)
    latency = makespan([d + costs.per_task_s / k + store for d in durations], workers)
    serial = len(durations) * costs.serial_s / k
    if cores is None:
        return max(latency, serial)
    free = max(0.1, cores - costs.background_cores)
    cpu = (float(sum(durations)) + len(durations) * (costs.cpu_per_task_s / k + store)) / free
    return max(latency, serial, cpu)


@dataclass(frozen=True)
class Stage:
    """A part of the study: ``batches`` batches one after the other, each of ``tasks`` tasks
    whose times are drawn from ``sample``; ``jobs``: store-writing jobs (pairs), not evaluations;
    ``per_task``: jobs per task (1 but for Dask's batches of cheap jobs)."""

    name: str
    batches: int
    tasks: int
    sample: tuple[float, ...]
    jobs: bool = False
    per_task: int = 1


def stage_seconds(
    stage: Stage,
    workers: int,
    costs: Overheads,
    cores: int | None = None,
    draws: int = 20,
    seed: int = 0,
) -> float:
    """Wall seconds of ``stage`` on ``workers``: the mean of ``draws`` simulated batches
    (task times resampled from the stage's sample) times its number of batches."""
    rng = np.random.default_rng(seed)
    sample = np.asarray(stage.sample, dtype=np.float64)
    per_batch = [
        batch_seconds(
            rng.choice(sample, stage.tasks), workers, costs, stage.jobs, cores, stage.per_task
        )
        for _ in range(draws)
    ]
    return float(np.mean(per_batch)) * stage.batches


def efficiency(stage: Stage, workers: int, costs: Overheads) -> float:
    """Useful worker-seconds over the workers' wall-seconds: mean task time × tasks ×
    batches / (workers × wall)."""
    useful = float(np.mean(stage.sample)) * stage.tasks * stage.batches
    return useful / (workers * stage_seconds(stage, workers, costs))


# --- the engine: runs side by side on one pool -------------------------------------------------


@dataclass(frozen=True)
class Chain:
    """One job of the engine as the model sees it: ``batches`` batches one after the other
    (a run's generations), each of ``tasks`` tasks drawn from ``sample``; when it ends its
    ``then`` chains start (a run's filter evolutions after its selection)."""

    name: str
    batches: int
    tasks: int
    sample: tuple[float, ...]
    then: tuple[Chain, ...] = ()


def chains_seconds(
    chains: Sequence[Chain], workers: int, costs: Overheads, seed: int = 0
) -> tuple[float, float]:
    """Wall seconds and the workers' busy share when ``chains`` run side by side on one pool
    (``pipeline.engine``): every chain releases its next batch when its last one ends, all
    batches' tasks wait in one first-in-first-out queue for the first free worker, each task
    lengthened by ``costs.per_task_s`` and started no sooner than ``costs.serial_s`` after the
    one before (the scheduler). An event simulation; task times drawn from each chain's sample
    (seeded)."""
    if workers < 1:
        raise ValueError(f"workers must be at least 1, got {workers}")
    from collections import deque

    rng = np.random.default_rng(seed)
    queue: deque[tuple[int, float]] = deque()
    left: dict[int, int] = {}  # chain index → tasks of its batch not yet done
    batches: dict[int, int] = {}  # chain index → batches still to release
    known: list[Chain] = []

    def release(chain_id: int, at: float) -> None:
        chain = known[chain_id]
        if batches[chain_id] == 0:
            for child in chain.then:
                add(child, at)
            return
        batches[chain_id] -= 1
        draws = rng.choice(np.asarray(chain.sample), chain.tasks)
        left[chain_id] = chain.tasks
        queue.extend((chain_id, float(d) + costs.per_task_s) for d in draws)

    def add(chain: Chain, at: float) -> None:
        known.append(chain)
        batches[len(known) - 1] = chain.batches
        release(len(known) - 1, at)

    for chain in chains:
        add(chain, 0.0)
    running: list[tuple[float, int, int]] = []
    now = scheduler = busy = 0.0
    free, order = workers, 0
    while queue or running:
        while free and queue:
            chain_id, d = queue.popleft()
            start = max(now, scheduler + costs.serial_s)
            scheduler = start
            heapq.heappush(running, (start + d, order, chain_id))
            busy += d
            order += 1
            free -= 1
        now, _, chain_id = heapq.heappop(running)
        free += 1
        left[chain_id] -= 1
        if left[chain_id] == 0:
            release(chain_id, now)
    return now, busy / (workers * now) if now else 0.0
