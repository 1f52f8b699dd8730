"""Benchmarks measured within one process: ratios against a baseline in the same run."""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from functools import partial
from typing import Any

import numpy as np

from coroboree.robot.robot import Robot, assemble
from coroboree.robot.sim.compiled import replay_physics
from coroboree.robot.sim.episode import run_episode
from coroboree.store.store import JobSpec, Store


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
    """Frames per second (one process, one core) of one body; ``physics``: "reference" (the
    config's bodies) or "candidate" (with ``--physics`` overrides)."""

    robot_id: str
    morphology: str
    frames: int
    physics_fps: float
    closed_loop_fps: float
    python_loop_fps: float
    physics: str = "reference"
    steps_per_frame: int = 3
    profile: tuple[tuple[str, float], ...] = ()  # MuJoCo's timers: (stage, share of mj_step)

    @property
    def step_us(self) -> float:
        """Microseconds per physics step, from the timed physics replay."""
        return 1e6 / (self.physics_fps * self.steps_per_frame)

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


#: MuJoCo's timers read by ``mujoco_profile``: our name → mjtTimer member.
MUJOCO_TIMERS = {
    "position": "mjTIMER_POSITION",
    "collision": "mjTIMER_POS_COLLISION",
    "broad phase": "mjTIMER_COL_BROAD",
    "narrow phase": "mjTIMER_COL_NARROW",
    "velocity": "mjTIMER_VELOCITY",
    "actuation": "mjTIMER_ACTUATION",
    "constraint solver": "mjTIMER_CONSTRAINT",
    "advance": "mjTIMER_ADVANCE",
}


def mujoco_profile(ctl: Any, body: Any, frames: int) -> tuple[tuple[str, float], ...]:
    """One closed-loop episode with MuJoCo's timers from zero: the share of ``mj_step``'s time
    of each stage of ``MUJOCO_TIMERS`` (collision is part of position). The timers' own
    clock reads slow the steps they time, so their durations are shares, not speeds."""
    import mujoco

    run_episode(ctl, body, frames, seed=1)  # the episode resets the data, and the timers with it
    timers = body.data.timer
    step = timers[mujoco.mjtTimer.mjTIMER_STEP]
    if step.number == 0 or step.duration <= 0:
        return ()
    return tuple(
        (name, timers[getattr(mujoco.mjtTimer, member)].duration / step.duration)
        for name, member in MUJOCO_TIMERS.items()
    )


def bench_body(
    robot: Robot, body_params: Any, frames: int = 4000, repeats: int = 9, candidate: Any = None
) -> list[BodyBench]:
    """(a) physics replaying recorded targets, (b) the compiled closed loop, (c) the Python
    loop; with ``candidate`` body parameters the same on them too, (a) and (b) of both bodies
    timed in turn (one list: the reference's bench, then the candidate's)."""
    bodies = {"reference": body_params} | ({"candidate": candidate} if candidate else {})
    fns: dict[str, Callable[[], object]] = {}
    loops = {}
    profiles = {}
    steps = {}
    for name, params in bodies.items():
        ctl, body = assemble(robot, params)
        run_episode(ctl, body, 50, seed=1)  # compile and warm up
        actions = run_episode(ctl, body, frames, seed=1).actions.copy()
        replay_physics(body, actions[:50])
        fns[f"{name} physics"] = partial(replay_physics, body, actions)
        fns[f"{name} closed"] = partial(run_episode, ctl, body, frames, seed=1)
        loops[name] = partial(run_episode, ctl, body, frames, seed=1, engine="python")
        profiles[name] = mujoco_profile(ctl, body, frames)
        steps[name] = body.n_substeps
    t = interleaved(fns, repeats)
    return [
        BodyBench(
            robot.robot_id,
            robot.morphology,
            frames,
            frames / t[f"{name} physics"],
            frames / t[f"{name} closed"],
            frames / best_of(loops[name], 1),
            name,
            steps[name],
            profiles[name],
        )
        for name in bodies
    ]


def demo_robot(morphology: str, seed: int = 7) -> Robot:
    """A seeded random robot, for benchmarks when the store has no robots."""
    from coroboree.robot.morphology import get_morphology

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
    from coroboree.robot.control.params import seconds_to_frames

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
    physics: str = "reference"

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
    morphology: str,
    evo: Any,
    individuals: int,
    runner: Any,
    seed: int = 11,
    body: Any = None,
    candidate: Any = None,
) -> list[EvolveBench]:
    """Time ``individuals`` random genotypes' locomotion evaluations (the config's evaluations and
    stage length) on ``body``, first in this process, then mapped over the config's workers.
    With ``candidate`` body parameters the same genotypes on them too: in this process each
    genotype on both bodies in turn, then each body over the workers (reference first)."""
    from coroboree.method.evolution.problems import LocomotionTask, evaluate_locomotion
    from coroboree.pipeline.jobs import ordered_runner
    from coroboree.robot.control.params import seconds_to_frames
    from coroboree.robot.morphology import get_morphology

    layout = get_morphology(morphology)
    rng = np.random.default_rng(seed)
    stage = seconds_to_frames(evo.stage_seconds)
    genotypes = [
        (
            tuple(int(g) for g in rng.integers(1, 11, layout.genotype_length)),
            tuple(int(s) for s in rng.integers(0, 2**31 - 1, evo.evaluations)),
        )
        for _ in range(individuals)
    ]
    bodies = [body] + ([candidate] if candidate is not None else [])
    tasks = [
        [
            LocomotionTask(morphology, g, s, stage, evo.ramp_frames, b, evo.lateral)
            for g, s in genotypes
        ]
        for b in bodies
    ]
    for ts in tasks:
        evaluate_locomotion(ts[0])  # compile and build the model once here
    one = [0.0] * len(bodies)
    scores: list[list[np.ndarray]] = [[] for _ in bodies]
    for i in range(individuals):
        for k, ts in enumerate(tasks):
            t = time.perf_counter()
            scores[k].append(evaluate_locomotion(ts[i]))
            one[k] += time.perf_counter() - t
    every = []
    with ordered_runner(runner) as run:
        run(evaluate_locomotion, tasks[0][: max(1, runner.workers)])  # start and warm the workers
        for ts in tasks:
            t = time.perf_counter()
            run(evaluate_locomotion, ts)
            every.append(time.perf_counter() - t)
    return [
        EvolveBench(
            morphology,
            individuals,
            evo.evaluations * 3 * stage,
            one[k],
            every[k],
            max(1, runner.workers),
            sum(bool(np.all(s <= -1e5)) for s in scores[k]),
            "reference" if k == 0 else "candidate",
        )
        for k in range(len(bodies))
    ]


def projected_hours(frames: dict[str, int], frames_per_s: float, workers: int, eff: float) -> float:
    """Wall hours of ``frames`` episode frames at ``frames_per_s`` per worker on ``workers``
    workers with parallel efficiency ``eff``."""
    return sum(frames.values()) / (frames_per_s * workers * eff) / 3600.0


@dataclass(frozen=True)
class GenerationBench:
    """Wall seconds of whole NSGA-III generations of one morphology at a config's scale, run
    through the evolution's own code (problem, algorithm, runner), nothing stored."""

    morphology: str
    population: int
    frames_per_individual: int
    workers: int
    seconds: tuple[float, ...]  # per generation: the initial population first

    @property
    def frames_per_s(self) -> float:
        """Episode frames per second of wall time over the bred generations (all if only one)."""
        bred = self.seconds[1:] or self.seconds
        return self.population * self.frames_per_individual * len(bred) / sum(bred)


def bench_generations(
    morphology: str, evo: Any, runner: Any, generations: int, body: Any, seed: int = 11
) -> GenerationBench:
    """Run ``generations`` generations (the initial population counts as the first) of the
    locomotion evolution of ``evo`` on ``body`` over ``runner``'s workers, timing each."""
    from coroboree.method.evolution.driver import EvolutionRun
    from coroboree.method.evolution.operators import generation_termination, locomotion_algorithm
    from coroboree.method.evolution.problems import evaluate_locomotion, locomotion_problem
    from coroboree.pipeline.jobs import ordered_runner
    from coroboree.robot.control.params import seconds_to_frames

    stage = seconds_to_frames(evo.stage_seconds)
    times: list[float] = []
    with ordered_runner(runner) as run:
        problem = locomotion_problem(morphology, evo, seed, body=body, runner=run)
        warm = [
            problem.task((1,) * problem.n_var, problem.seeds("warm", k))
            for k in range(max(1, runner.workers))
        ]
        run(evaluate_locomotion, warm)  # start the workers and compile there
        gens = EvolutionRun(
            problem, locomotion_algorithm(evo), generation_termination(generations), seed
        )
        while not gens.finished:
            t = time.perf_counter()
            gens.step()
            times.append(time.perf_counter() - t)
    return GenerationBench(
        morphology,
        evo.population,
        evo.evaluations * 3 * stage,
        max(1, runner.workers),
        tuple(times),
    )
