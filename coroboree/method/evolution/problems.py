"""The pymoo problems of evolution: genotype batches become tasks for an injected runner.

An evaluation is a plain, picklable, module-level function of one frozen task
dataclass (``locomotion.evaluate_locomotion``, ``entrainment.evaluate_entrainment``).
A problem turns a batch of genotypes into tasks and hands them to an injected
*runner* ``runner(fn, tasks) -> [fn(task) for task in tasks]`` (in order; the
parallel one is ``pipeline.jobs.ordered_runner``).

Seeds: every evaluation seed is ``derive_seed(base_seed, tag, generation,
individual, repeat)``, so a genotype's fitness depends only on the job's base
seed and its place in the run — never on time, process or chunking.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any, TypeVar

import numpy as np
from pymoo.core.problem import Problem

from coroboree.method.entrainment import EntrainmentTask, evaluate_entrainment
from coroboree.method.evolution.locomotion import (
    EVOLUTION_RAMP_FRAMES,
    STAGE_FRAMES,
    STAGE_SECONDS,
    WORST_LOCOMOTION,
    LocomotionTask,
    evaluate_locomotion,
)
from coroboree.method.evolution.settings import EvolutionConfig, FilterEvolutionConfig
from coroboree.robot.bodies.base import BodyParams
from coroboree.robot.control.params import seconds_to_frames
from coroboree.robot.morphology import get_morphology
from coroboree.seeds import derive_seed

GENE_LOW = 1  # genes are initialised and mutated within 1..10 (METHOD §1)
GENE_HIGH = 10

T = TypeVar("T")
R = TypeVar("R")
Runner = Callable[[Callable[[T], R], Sequence[T]], list[R]]


def sequential_runner(fn: Callable[[T], R], tasks: Sequence[T]) -> list[R]:
    """Run ``fn(task)`` for each task in this process, in order."""
    return [fn(task) for task in tasks]


# --------------------------------------------------------------------------- problems


def genes_of(row: np.ndarray) -> tuple[int, ...]:
    """A population row as a tuple of Python ints (the genotype)."""
    return tuple(int(round(float(g))) for g in row)


class BatchProblem(Problem):
    """A pymoo Problem on integer genes 1..10 (or on ``bounds`` with ``vtype=float``) whose
    rows go to an injected runner as tasks.

    Subclasses give ``task_fn`` (a module-level function of one task returning
    the objectives to maximise) and ``tasks(X, generation)``. ``_evaluate``
    accepts the keywords ``generation`` (int, for the seeds) and
    ``on_chunk(n_done, objectives_so_far)``; with ``chunk_size`` the batch
    goes to the runner in chunks so that progress can be reported within a
    generation (results do not depend on it). The runner is not pickled.
    """

    task_fn: Callable[[Any], np.ndarray]

    def __init__(
        self,
        n_var: int,
        n_obj: int,
        *,
        base_seed: int,
        runner: Runner | None = None,
        chunk_size: int | None = None,
        bounds: tuple[float, float] = (GENE_LOW, GENE_HIGH),
        vtype: type = int,
    ) -> None:
        super().__init__(
            n_var=n_var,
            n_obj=n_obj,
            xl=bounds[0],
            xu=bounds[1],
            vtype=vtype,
            requires_kwargs=True,
        )
        if chunk_size is not None and chunk_size < 1:
            raise ValueError(f"chunk_size must be at least 1, got {chunk_size}")
        self.base_seed = int(base_seed)
        self.runner: Runner = runner if runner is not None else sequential_runner
        self.chunk_size = chunk_size

    def tasks(self, X: np.ndarray, generation: int) -> list[Any]:
        raise NotImplementedError

    def objectives_batch(
        self,
        X: np.ndarray,
        generation: int,
        on_chunk: Callable[[int, np.ndarray], None] | None = None,
    ) -> np.ndarray:
        """Objectives to maximise, (len(X), n_obj), evaluated through the runner."""
        tasks = self.tasks(np.asarray(X), generation)
        size = self.chunk_size or max(1, len(tasks))
        results: list[np.ndarray] = []
        for start in range(0, len(tasks), size):
            chunk = self.runner(type(self).task_fn, tasks[start : start + size])
            results.extend(np.asarray(r, dtype=np.float64) for r in chunk)
            if on_chunk is not None:
                on_chunk(len(results), np.array(results))
        return np.array(results, dtype=np.float64).reshape(len(tasks), self.n_obj)

    def _evaluate(
        self,
        x: np.ndarray,
        out: dict[str, Any],
        *args: Any,
        generation: int = 0,
        on_chunk: Callable[[int, np.ndarray], None] | None = None,
        **kwargs: Any,
    ) -> None:
        out["F"] = -self.objectives_batch(x, generation, on_chunk)

    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        state["runner"] = None
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        if self.runner is None:
            self.runner = sequential_runner


class LocomotionProblem(BatchProblem):
    """Locomotion (METHOD §4): CPG+body genes → F1–F4, median over ``evaluations`` seeds.

    Individual i of generation g is evaluated with seeds
    ``derive_seed(base_seed, "locomotion", g, i, k)``, k = 0 … evaluations−1.
    """

    task_fn = staticmethod(evaluate_locomotion)

    def __init__(
        self,
        morphology: str,
        *,
        base_seed: int,
        evaluations: int = 3,
        stage_frames: int = STAGE_FRAMES,
        ramp_frames: int = EVOLUTION_RAMP_FRAMES,
        body: BodyParams | None = None,
        lateral: str = "paper",
        runner: Runner | None = None,
        chunk_size: int | None = None,
    ) -> None:
        layout = get_morphology(morphology)
        super().__init__(
            layout.genotype_length, 4, base_seed=base_seed, runner=runner, chunk_size=chunk_size
        )
        if evaluations < 1:
            raise ValueError(f"evaluations must be at least 1, got {evaluations}")
        self.morphology = morphology
        self.evaluations = evaluations
        self.stage_frames = stage_frames
        self.ramp_frames = ramp_frames
        self.body = body
        self.lateral = lateral

    def seeds(self, generation: int | str, index: int, n: int | None = None) -> tuple[int, ...]:
        n = self.evaluations if n is None else n
        return tuple(
            derive_seed(self.base_seed, "locomotion", generation, index, k) for k in range(n)
        )

    def task(self, genes: tuple[int, ...], seeds: tuple[int, ...]) -> LocomotionTask:
        return LocomotionTask(
            self.morphology,
            genes,
            seeds,
            self.stage_frames,
            self.ramp_frames,
            self.body,
            self.lateral,
        )

    def tasks(self, X: np.ndarray, generation: int) -> list[LocomotionTask]:
        return [self.task(genes_of(x), self.seeds(generation, i)) for i, x in enumerate(X)]


class EntrainmentProblem(BatchProblem):
    """Filter evolution (METHOD §5): filter genes → one entrainment score per stimulus ratio.

    The robot (``cpg_body``) is fixed; ``free_period`` is its free gait period
    in frames. Individual i of generation g uses episode seeds
    ``derive_seed(base_seed, "entrainment", g, i, k)`` for ratio k, the
    stimulus-jitter generator ``derive_seed(base_seed, "jitter", g, i)`` and
    the silent-run seed ``derive_seed(base_seed, "silent", g, i)``. Jitter
    (``jitter`` × the stimulus period, s.d.) applies from generation
    ``jitter_from`` on (generation 0 is the initial population).
    """

    task_fn = staticmethod(evaluate_entrainment)

    def __init__(
        self,
        morphology: str,
        cpg_body: Sequence[int],
        free_period: float,
        *,
        base_seed: int,
        ratios: Sequence[float] = (0.618, 1.0, 1.618),
        n_frames: int = 2000,
        jitter: float = 0.02,
        jitter_from: int = 50,
        drive: float = 0.5,
        direction: float | None = None,
        ramp_frames: int = EVOLUTION_RAMP_FRAMES,
        body: BodyParams | None = None,
        runner: Runner | None = None,
        chunk_size: int | None = None,
    ) -> None:
        from coroboree.robot.genome import check_genes

        layout = get_morphology(morphology)
        super().__init__(
            layout.filter_genes,
            len(ratios),
            base_seed=base_seed,
            runner=runner,
            chunk_size=chunk_size,
        )
        if free_period <= 0:
            raise ValueError(f"the robot's free period must be positive, got {free_period}")
        self.morphology = morphology
        self.cpg_body = check_genes(cpg_body, layout.genotype_length, f"{morphology} CPG+body")
        self.free_period = float(free_period)
        self.ratios = tuple(float(r) for r in ratios)
        self.n_frames = int(n_frames)
        self.jitter = float(jitter)
        self.jitter_from = int(jitter_from)
        self.drive = float(drive)
        self.direction = direction
        self.ramp_frames = ramp_frames
        self.body = body

    def jitter_at(self, generation: int) -> float:
        return self.jitter if generation >= self.jitter_from else 0.0

    def tasks(self, X: np.ndarray, generation: int) -> list[EntrainmentTask]:
        b = self.base_seed
        return [
            EntrainmentTask(
                morphology=self.morphology,
                cpg_body=self.cpg_body,
                filter_genes=genes_of(x),
                free_period=self.free_period,
                ratios=self.ratios,
                n_frames=self.n_frames,
                seeds=tuple(
                    derive_seed(b, "entrainment", generation, i, k) for k in range(len(self.ratios))
                ),
                jitter_seed=derive_seed(b, "jitter", generation, i),
                silent_seed=derive_seed(b, "silent", generation, i),
                jitter=self.jitter_at(generation),
                drive=self.drive,
                direction=self.direction,
                ramp_frames=self.ramp_frames,
                body=self.body,
            )
            for i, x in enumerate(X)
        ]


def locomotion_problem(
    morphology: str,
    cfg: EvolutionConfig,
    base_seed: int,
    *,
    body: BodyParams | None = None,
    runner: Runner | None = None,
    chunk_size: int | None = None,
) -> LocomotionProblem:
    """The locomotion problem at the scale of ``cfg`` (stage length, evaluations, ramp, lateral rule)."""
    return LocomotionProblem(
        morphology,
        base_seed=base_seed,
        evaluations=cfg.evaluations,
        stage_frames=seconds_to_frames(cfg.stage_seconds),
        ramp_frames=cfg.ramp_frames,
        body=body,
        lateral=cfg.lateral,
        runner=runner,
        chunk_size=chunk_size,
    )


def entrainment_problem(
    morphology: str,
    cpg_body: Sequence[int],
    free_period: float,
    cfg: FilterEvolutionConfig,
    base_seed: int,
    *,
    drive: float = 0.5,
    direction: float | None = None,
    body: BodyParams | None = None,
    runner: Runner | None = None,
    chunk_size: int | None = None,
) -> EntrainmentProblem:
    """The filter-entrainment problem at the scale of ``cfg`` (ratios, seconds, jitter)."""
    return EntrainmentProblem(
        morphology,
        cpg_body,
        free_period,
        base_seed=base_seed,
        ratios=cfg.ratios,
        n_frames=seconds_to_frames(cfg.seconds),
        jitter=cfg.jitter,
        jitter_from=cfg.jitter_from,
        drive=drive,
        direction=direction,
        body=body,
        runner=runner,
        chunk_size=chunk_size,
    )


def reevaluate_locomotion(
    problem: LocomotionProblem, X: np.ndarray, evaluations: int = 15
) -> np.ndarray:
    """Final re-evaluation (METHOD §4): F1–F4 (maximised), median over ``evaluations`` seeds, (n, 4).

    Individual i gets seeds ``derive_seed(base_seed, "locomotion", "final", i, k)``.
    """
    tasks = [
        problem.task(genes_of(x), problem.seeds("final", i, evaluations))
        for i, x in enumerate(np.asarray(X))
    ]
    out = problem.runner(evaluate_locomotion, tasks)
    return np.array(out, dtype=np.float64).reshape(len(tasks), 4)


__all__ = [
    "EVOLUTION_RAMP_FRAMES",
    "GENE_HIGH",
    "GENE_LOW",
    "STAGE_FRAMES",
    "STAGE_SECONDS",
    "WORST_LOCOMOTION",
    "BatchProblem",
    "EntrainmentProblem",
    "LocomotionProblem",
    "LocomotionTask",
    "Runner",
    "entrainment_problem",
    "evaluate_locomotion",
    "genes_of",
    "locomotion_problem",
    "reevaluate_locomotion",
    "sequential_runner",
]
