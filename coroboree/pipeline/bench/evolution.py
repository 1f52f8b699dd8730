"""The evolution's throughput (coro bench evolve, coro bench generation): locomotion
evaluations timed on one worker and on the config's workers, whole NSGA-III generations, and
the wall hours of whole evolutions projected from them."""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from coroboree.errors import CoroError
from coroboree.robot.bodies.base import BodyParams
from coroboree.robot.morphology import MORPHOLOGY_NAMES

if TYPE_CHECKING:
    from coroboree.config import (
        EvolutionConfig,
        ExperimentConfig,
        FilterEvolutionConfig,
        RunnerConfig,
    )

SELECTED_PER_RUN = 4  # Eq. 5 selects 3 or 4 controllers per run: the projection takes 4


def evolution_frames(
    evo: EvolutionConfig, filt: FilterEvolutionConfig, morphologies: int = 2
) -> dict[str, int]:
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

    def to_dict(self) -> dict[str, Any]:
        """One body's row of ``coro bench evolve --json`` (rates per second of wall time)."""
        return {
            "morphology": self.morphology,
            "individuals": self.individuals,
            "frames_per_individual": self.frames_per_individual,
            "individuals_per_s_one_worker": self.rate_one,
            "individuals_per_s_all_workers": self.rate_all,
            "workers": self.workers,
            "parallel_efficiency": self.efficiency,
            "frames_per_s_one_worker": self.frames_per_s_one,
            "scored_worst": self.failed,
            "physics": self.physics,
        }


def bench_evolve(
    morphology: str,
    evo: EvolutionConfig,
    individuals: int,
    runner: RunnerConfig,
    seed: int = 11,
    body: BodyParams | None = None,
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

    def to_dict(self) -> dict[str, Any]:
        """``coro bench generation --json``'s entry: every field, then frames/s."""
        return {**vars(self), "frames_per_s": self.frames_per_s}


def bench_generations(
    morphology: str,
    evo: EvolutionConfig,
    runner: RunnerConfig,
    generations: int,
    body: BodyParams,
    seed: int = 11,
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


# --- the commands ---------------------------------------------------------------------------------


@dataclass(frozen=True)
class EvolveBenchResult:
    """``coro bench evolve``: per morphology the measured rates, and projected wall hours of
    whole evolutions (locomotion, re-evaluation, filters) by config name and worker count."""

    benches: tuple[EvolveBench, ...]
    frames: dict[str, dict[str, int]]
    hours: dict[str, dict[int, float]]
    candidate_hours: dict[str, dict[int, float]] | None = None

    def to_dict(self) -> dict[str, Any]:
        """``coro bench evolve --json``: the bodies' rows, the frames and the hours (worker
        counts as keys), and the candidate bodies' hours when there are any."""
        data: dict[str, Any] = {
            "bodies": [b.to_dict() for b in self.benches],
            "frames": self.frames,
            "hours": self.hours,
        }
        if self.candidate_hours:
            data["candidate_hours"] = self.candidate_hours
        return data


def bench_evolution(
    cfg: ExperimentConfig,
    individuals: int,
    workers: tuple[int, ...] = (2, 16, 64),
    physics: dict[str, dict[str, Any]] | None = None,
) -> EvolveBenchResult:
    """Locomotion evaluations/s of both bodies at ``cfg``'s settings (one worker, then the
    config's workers), and the projected hours of ``cfg``'s and the paper's whole evolution on
    ``workers`` workers (at the local parallel efficiency of each body); with ``physics``
    overrides the same on the candidate bodies (each genotype on both in turn)."""
    from coroboree.pipeline.bench.frames import candidate_config

    cand = candidate_config(cfg, physics)
    timed = [
        bench_evolve(
            m,
            cfg.evolution,
            individuals,
            cfg.runner,
            body=cfg.body(m),
            candidate=cand and cand.body(m),
        )
        for m in MORPHOLOGY_NAMES
    ]
    benches = tuple(b for pair in timed for b in pair)
    frames, hours = projection(_with_paper(cfg), benches, workers)
    return EvolveBenchResult(benches, frames, hours["reference"], hours["candidate"] or None)


def _with_paper(cfg: ExperimentConfig) -> dict[str, ExperimentConfig]:
    """``cfg`` by its name, then the built-in paper config (when installed and not ``cfg``)."""
    from coroboree.config import load_config

    configs = {cfg.name: cfg}
    try:
        paper = load_config("paper")
        configs.setdefault(paper.name, paper)
    except CoroError:
        pass
    return configs


def projection(
    configs: dict[str, ExperimentConfig],
    benches: tuple[EvolveBench, ...],
    workers: tuple[int, ...],
) -> tuple[dict[str, dict[str, int]], dict[str, dict[str, dict[int, float]]]]:
    """Per config its whole evolution's frames (both morphologies, per part) and, per side
    ("reference", "candidate") with benches, its projected wall hours per worker count."""
    frames: dict[str, dict[str, int]] = {}
    hours: dict[str, dict[str, dict[int, float]]] = {"reference": {}, "candidate": {}}
    for name, c in configs.items():
        per = evolution_frames(c.evolution, c.filter_evolution, morphologies=1)
        frames[name] = {k: 2 * v for k, v in per.items()}
        for side in hours:
            side_benches = [b for b in benches if b.physics == side]
            if side_benches:
                hours[side][name] = {
                    n: sum(
                        projected_hours(per, b.frames_per_s_one, n, b.efficiency)
                        for b in side_benches
                    )
                    for n in workers
                }
    return frames, hours


def generations_bench(cfg: ExperimentConfig, generations: int = 2) -> list[GenerationBench]:
    """``coro bench generation``: ``generations`` whole NSGA-III generations per morphology at
    ``cfg``'s scale (population, evaluations, stage length) on its workers, timed."""
    if generations < 1:
        raise CoroError(f"--generations must be at least 1, got {generations}")
    return [
        bench_generations(m, cfg.evolution, cfg.runner, generations, cfg.body(m))
        for m in MORPHOLOGY_NAMES
    ]
