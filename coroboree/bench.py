"""Benchmarks measured within one process: ratios against a baseline in the same run."""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from coroboree.robots import Robot, assemble
from coroboree.sim.compiled import replay_physics
from coroboree.sim.episode import run_episode
from coroboree.store import JobSpec, Store


def best_of(fn: Callable[[], object], repeats: int) -> float:
    """The shortest wall time of ``repeats`` calls, s."""
    best = float("inf")
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return best


@dataclass(frozen=True)
class BodyBench:
    """Frames per second (one process, one core) of one body."""

    robot_id: str
    morphology: str
    frames: int
    physics_fps: float
    closed_loop_fps: float
    python_loop_fps: float

    @property
    def ratio(self) -> float:
        """Closed loop / physics alone (1.0: the controller costs nothing)."""
        return self.closed_loop_fps / self.physics_fps


def interleaved(fns: dict[str, Callable[[], object]], repeats: int) -> dict[str, float]:
    """Best CPU time of each function (this process), timed in turn ``repeats`` times so
    that drifts in machine speed hit all of them alike, s."""
    best = dict.fromkeys(fns, float("inf"))
    for _ in range(repeats):
        for name, fn in fns.items():
            t = time.process_time()
            fn()
            best[name] = min(best[name], time.process_time() - t)
    return best


def bench_body(robot: Robot, body_params: Any, frames: int = 4000, repeats: int = 9) -> BodyBench:
    """(a) physics replaying recorded targets, (b) the compiled closed loop, (c) the Python loop."""
    ctl, body = assemble(robot, body_params)
    run_episode(ctl, body, 50, seed=1)  # compile and warm up
    traj = run_episode(ctl, body, frames, seed=1)
    actions = traj.actions.copy()
    replay_physics(body, actions[:50])
    t = interleaved(
        {
            "physics": lambda: replay_physics(body, actions),
            "closed": lambda: run_episode(ctl, body, frames, seed=1),
        },
        repeats,
    )
    python = best_of(lambda: run_episode(ctl, body, frames, seed=1, engine="python"), 1)
    return BodyBench(
        robot.robot_id,
        robot.morphology,
        frames,
        frames / t["physics"],
        frames / t["closed"],
        frames / python,
    )


def demo_robot(morphology: str, seed: int = 7) -> Robot:
    """A seeded random robot, for benchmarks when the store has no robots."""
    from coroboree.morphology import get_morphology

    layout = get_morphology(morphology)
    rng = np.random.default_rng(seed)
    return Robot(
        f"random_{morphology}",
        morphology,
        tuple(int(g) for g in rng.integers(1, 11, layout.genotype_length)),
        tuple(int(g) for g in rng.integers(1, 11, layout.filter_genes)),
        "random",
    )


@dataclass(frozen=True)
class PairsBench:
    """Pairs run in one process and the projection to a sweep."""

    pairs: int
    frames: int
    seconds: float
    sweep_pairs: int
    workers: int

    @property
    def frames_per_second(self) -> float:
        return self.frames / self.seconds

    @property
    def projected_sweep_seconds(self) -> float:
        """Wall time of ``sweep_pairs`` pairs on ``workers`` cores at this rate."""
        return self.sweep_pairs * (self.seconds / self.pairs) / self.workers


def bench_pairs(store: Store, specs: list[JobSpec], n_frames: int, workers: int) -> PairsBench:
    """Time the pair jobs ``specs`` (three simulated stages each) in this process.

    Their free runs must be done; the first pair is run once more beforehand
    to compile and build models.
    """
    from coroboree.pipeline.pairs import simulate_pair

    simulate_pair(specs[0], store)  # warm up: compile, build models
    t = time.perf_counter()
    for spec in specs:
        simulate_pair(spec, store)
    wall = time.perf_counter() - t
    return PairsBench(len(specs), len(specs) * 3 * n_frames, wall, 930, workers)


# --- evolution throughput (coro bench evolve) ----------------------------------------------------

SELECTED_PER_RUN = 4  # Eq. 5 selects 3 or 4 controllers per run: the projection takes 4


def evolution_frames(evo: Any, filt: Any, morphologies: int = 2) -> dict[str, int]:
    """Episode frames of a config's whole evolution, per part (all morphologies together).

    locomotion: runs × population × generations individuals × evaluations × 3 stages;
    reevaluate: each run's final population × final_evaluations × 3 stages; filters: per run
    ``SELECTED_PER_RUN`` robots × population × generations × (one episode per ratio + the
    silent one). Frames are 15 ms.
    """
    from coroboree.control.params import seconds_to_frames

    stage = seconds_to_frames(evo.stage_seconds)
    runs = evo.runs * morphologies
    return {
        "locomotion": runs * evo.population * evo.generations * evo.evaluations * 3 * stage,
        "reevaluate": runs * evo.population * evo.final_evaluations * 3 * stage,
        "filters": runs
        * SELECTED_PER_RUN
        * filt.population
        * filt.generations
        * (len(filt.ratios) + 1)
        * seconds_to_frames(filt.seconds),
    }


@dataclass(frozen=True)
class EvolveBench:
    """Locomotion evaluations of one morphology at a config's settings: individuals per second
    on one worker (this process) and on all workers, and episode frames per second."""

    morphology: str
    individuals: int
    frames_per_individual: int
    one_worker_s: float
    all_workers_s: float
    workers: int
    failed: int  # individuals scored worst (an unstable episode): cheaper than the others

    @property
    def rate_one(self) -> float:
        return self.individuals / self.one_worker_s

    @property
    def rate_all(self) -> float:
        return self.individuals / self.all_workers_s

    @property
    def efficiency(self) -> float:
        """Parallel efficiency of the local workers: rate_all / (workers × rate_one)."""
        return self.rate_all / (self.workers * self.rate_one)

    @property
    def frames_per_s_one(self) -> float:
        return self.rate_one * self.frames_per_individual


def bench_evolve(
    morphology: str, evo: Any, individuals: int, runner: Any, seed: int = 11
) -> EvolveBench:
    """Time ``individuals`` random genotypes' locomotion evaluations (the config's evaluations and
    stage length), first in this process, then mapped over the config's workers."""
    from coroboree.control.params import seconds_to_frames
    from coroboree.evolution.problems import LocomotionTask, evaluate_locomotion
    from coroboree.morphology import get_morphology
    from coroboree.pipeline.jobs import ordered_runner

    layout = get_morphology(morphology)
    rng = np.random.default_rng(seed)
    stage = seconds_to_frames(evo.stage_seconds)
    tasks = [
        LocomotionTask(
            morphology,
            tuple(int(g) for g in rng.integers(1, 11, layout.genotype_length)),
            tuple(int(s) for s in rng.integers(0, 2**31 - 1, evo.evaluations)),
            stage,
            evo.ramp_frames,
            None,
            evo.lateral,
        )
        for _ in range(individuals)
    ]
    evaluate_locomotion(tasks[0])  # compile and build the model once here
    t = time.perf_counter()
    scores = [evaluate_locomotion(task) for task in tasks]
    one = time.perf_counter() - t
    with ordered_runner(runner) as run:
        run(evaluate_locomotion, tasks[: max(1, runner.workers)])  # start and warm the workers
        t = time.perf_counter()
        run(evaluate_locomotion, tasks)
        every = time.perf_counter() - t
    failed = sum(bool(np.all(s <= -1e5)) for s in scores)
    return EvolveBench(
        morphology,
        individuals,
        evo.evaluations * 3 * stage,
        one,
        every,
        max(1, runner.workers),
        failed,
    )


def projected_hours(frames: dict[str, int], frames_per_s: float, workers: int, eff: float) -> float:
    """Wall hours of ``frames`` episode frames at ``frames_per_s`` per worker on ``workers``
    workers with parallel efficiency ``eff``."""
    return sum(frames.values()) / (frames_per_s * workers * eff) / 3600.0
