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
