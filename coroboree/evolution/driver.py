"""Locomotion and filter evolution with NSGA-III (METHOD §4–5): problems, operators, driver.

The pieces are kept apart (DESIGN 6):

* evaluation functions — plain, picklable, module-level: ``evaluate_locomotion``
  here and ``entrainment.evaluate_entrainment``;
* pymoo ``Problem`` s that turn a batch of genotypes into evaluation tasks and
  hand them to an injected *runner* ``runner(fn, list_of_args) -> list`` (each
  element of ``list_of_args`` is a tuple of positional arguments of ``fn``);
* the algorithm (``make_nsga3`` and the two config factories) and the
  termination (``generation_termination``);
* ``EvolutionRun``, an ask/tell driver that checkpoints the whole run after
  every generation and resumes from any checkpoint bit for bit.

Sign convention: objectives here are the study's, to be *maximised*; pymoo
minimises, so the problems hand pymoo ``−objectives``. Everything this module
returns or reports (results, logbook, checkpoints, callbacks) uses the
maximised values.

Seeds: every evaluation seed is ``derive_seed(base_seed, tag, generation,
individual, repeat)`` (sha256 of the canonical JSON of those parts), so a
genotype's fitness depends only on the job's base seed and its place in the
run — never on time, process or chunking. The algorithm's own generator is
``numpy.random.default_rng(derive_seed(base_seed, "nsga3"))``.
"""

from __future__ import annotations

import hashlib
import importlib
import io
import json
import math
import pickle
import sys
import types
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from pymoo.algorithms.moo.nsga3 import NSGA3
from pymoo.core.algorithm import Algorithm
from pymoo.core.mutation import Mutation
from pymoo.core.problem import Problem
from pymoo.core.termination import Termination
from pymoo.operators.crossover.pntx import TwoPointCrossover
from pymoo.operators.repair.rounding import RoundingRepair
from pymoo.operators.sampling.rnd import IntegerRandomSampling
from pymoo.termination.max_gen import MaximumGenerationTermination
from pymoo.util.ref_dirs import get_reference_directions

from coroboree.config import EvolutionConfig, FilterEvolutionConfig
from coroboree.control.params import FRAME_SECONDS
from coroboree.entrainment import evaluate_entrainment
from coroboree.morphology import get_morphology

GENE_LOW = 1  # genes are initialised and mutated within 1..10 (METHOD §1)
GENE_HIGH = 10
WORST_LOCOMOTION = -1e6  # every objective of a genotype whose simulation failed
STAGE_SECONDS = 10.0  # one evolution stage (METHOD §0)
STAGE_FRAMES = int(round(STAGE_SECONDS / FRAME_SECONDS))  # 667 frames
EVOLUTION_RAMP_FRAMES = 20
SEED_MODULUS = 2**31 - 1  # seeds stay below 2³¹ − 1 (the controller also uses seed + 1)
CHECKPOINT_FORMAT = "coroboree-evolution/1"

Runner = Callable[[Callable[..., Any], Sequence[tuple[Any, ...]]], list[Any]]
OnGeneration = Callable[[int, bytes, np.ndarray, np.ndarray], None]
OnProgress = Callable[[int, int, tuple[float, ...]], None]


# --------------------------------------------------------------------------- seeds


def derive_seed(base_seed: int, *parts: int | str) -> int:
    """A seed in 0 … 2³¹−2 from ``base_seed`` and ``parts`` (sha256 of their canonical JSON)."""
    blob = json.dumps([int(base_seed), *parts], separators=(",", ":")).encode()
    return int.from_bytes(hashlib.sha256(blob).digest()[:8], "big") % SEED_MODULUS


# --------------------------------------------------------------------------- runners


def sequential_runner(fn: Callable[..., Any], args: Sequence[tuple[Any, ...]]) -> list[Any]:
    """Run ``fn(*a)`` for each ``a`` in this process, in order."""
    return [fn(*a) for a in args]


class JoblibRunner:
    """``runner(fn, args)`` on ``joblib.Parallel``; loky keeps its workers between calls.

    Results come back in the order of ``args``. n_jobs 1 or backend
    "sequential" runs in this process.
    """

    def __init__(self, n_jobs: int = 2, backend: str = "loky") -> None:
        if n_jobs < 1:
            raise ValueError(f"n_jobs must be at least 1, got {n_jobs}")
        self.n_jobs = n_jobs
        self.backend = backend
        self._parallel: Any = None

    def __call__(self, fn: Callable[..., Any], args: Sequence[tuple[Any, ...]]) -> list[Any]:
        if self.n_jobs == 1 or self.backend == "sequential":
            return sequential_runner(fn, args)
        import joblib

        if self._parallel is None:
            self._parallel = joblib.Parallel(n_jobs=self.n_jobs, backend=self.backend)
        return list(self._parallel(joblib.delayed(fn)(*a) for a in args))

    def __getstate__(self) -> dict[str, Any]:
        return {"n_jobs": self.n_jobs, "backend": self.backend, "_parallel": None}


def joblib_runner(n_jobs: int = 2, backend: str = "loky") -> Runner:
    """A runner on joblib with ``n_jobs`` workers of ``backend`` (loky: worker processes reused)."""
    return JoblibRunner(n_jobs, backend)


# --------------------------------------------------------------------------- locomotion


def evaluate_locomotion(
    morphology: str,
    cpg_body_genes: Sequence[int],
    seeds: Sequence[int],
    stage_frames: int = STAGE_FRAMES,
    ramp_frames: int = EVOLUTION_RAMP_FRAMES,
    bodies: Mapping[str, Mapping[str, Any]] | None = None,
    lateral: str = "paper",
) -> np.ndarray:
    """F1–F4 (maximised) of a CPG+body genotype: the per-objective median over ``seeds``.

    Each seed runs one episode of 3·stage_frames frames (15 ms each) on the
    morphology's MuJoCo body with the three-stage drive/direction schedule of
    ``objectives.evaluation_schedule``, no filter, and the joint ramp over
    ``ramp_frames``. bodies: the experiment's ``[bodies.*]`` overrides.

    A simulation that goes unstable (``SimulationError``) or any non-finite
    objective in *any* of the seeds gives every objective ``WORST_LOCOMOTION``
    (−1e6): physics failure is not noise to be averaged away by the median,
    and the generation goes on.
    """
    from coroboree.bodies.registry import make_body
    from coroboree.control.controller import Controller
    from coroboree.episode import SimulationError, run_episode
    from coroboree.genome import decode_controller
    from coroboree.objectives import evaluation_schedule, objectives

    if not seeds:
        raise ValueError("evaluate_locomotion needs at least one seed")
    worst = np.full(4, WORST_LOCOMOTION)
    spec = decode_controller(morphology, cpg_body_genes, None)
    body = make_body(morphology, (bodies or {}).get(morphology))
    ctl = Controller(spec)
    schedule = evaluation_schedule(morphology, stage_frames)
    values = []
    for seed in seeds:
        try:
            traj = run_episode(
                ctl,
                body,
                3 * stage_frames,
                seed=int(seed),
                drive=schedule.drive,
                direction=schedule.direction,
                ramp_frames=ramp_frames,
                label=f"{morphology} genotype",
            )
        except SimulationError:
            return worst
        f = objectives(traj, schedule.bounds, lateral)
        if not np.all(np.isfinite(f)):
            return worst
        values.append(f)
    return np.median(np.array(values), axis=0)


# --------------------------------------------------------------------------- problems


class BatchProblem(Problem):
    """A pymoo Problem on integer genes 1..10 whose rows go to an injected runner.

    Subclasses give ``task_fn`` (a module-level function returning the row's
    objectives to maximise) and ``tasks(X, generation)``. ``_evaluate``
    accepts the keywords ``generation`` (int, for the seeds) and
    ``on_chunk(n_done, objectives_so_far)``; with ``chunk_size`` the batch
    goes to the runner in chunks so that progress can be reported within a
    generation (results do not depend on it). The runner is not pickled.
    """

    task_fn: Callable[..., np.ndarray]

    def __init__(
        self,
        n_var: int,
        n_obj: int,
        *,
        base_seed: int,
        runner: Runner | None = None,
        chunk_size: int | None = None,
    ) -> None:
        super().__init__(
            n_var=n_var,
            n_obj=n_obj,
            xl=GENE_LOW,
            xu=GENE_HIGH,
            vtype=int,
            requires_kwargs=True,
        )
        if chunk_size is not None and chunk_size < 1:
            raise ValueError(f"chunk_size must be at least 1, got {chunk_size}")
        self.base_seed = int(base_seed)
        self.runner: Runner = runner if runner is not None else sequential_runner
        self.chunk_size = chunk_size

    def tasks(self, X: np.ndarray, generation: int) -> list[tuple[Any, ...]]:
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


def genes_of(row: np.ndarray) -> tuple[int, ...]:
    """A population row as a tuple of Python ints (the genotype)."""
    return tuple(int(round(float(g))) for g in row)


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
        bodies: Mapping[str, Mapping[str, Any]] | None = None,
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
        self.bodies = {k: dict(v) for k, v in (bodies or {}).items()}
        self.lateral = lateral

    def seeds(self, generation: int | str, index: int, n: int | None = None) -> list[int]:
        n = self.evaluations if n is None else n
        return [derive_seed(self.base_seed, "locomotion", generation, index, k) for k in range(n)]

    def tasks(self, X: np.ndarray, generation: int) -> list[tuple[Any, ...]]:
        return [
            (
                self.morphology,
                genes_of(x),
                self.seeds(generation, i),
                self.stage_frames,
                self.ramp_frames,
                self.bodies,
                self.lateral,
            )
            for i, x in enumerate(X)
        ]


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
        bodies: Mapping[str, Mapping[str, Any]] | None = None,
        runner: Runner | None = None,
        chunk_size: int | None = None,
    ) -> None:
        from coroboree.genome import check_genes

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
        self.bodies = {k: dict(v) for k, v in (bodies or {}).items()}

    task_fn = staticmethod(evaluate_entrainment)

    def jitter_at(self, generation: int) -> float:
        return self.jitter if generation >= self.jitter_from else 0.0

    def tasks(self, X: np.ndarray, generation: int) -> list[tuple[Any, ...]]:
        b = self.base_seed
        return [
            (
                self.morphology,
                self.cpg_body,
                genes_of(x),
                self.free_period,
                self.ratios,
                self.n_frames,
                [derive_seed(b, "entrainment", generation, i, k) for k in range(len(self.ratios))],
                derive_seed(b, "jitter", generation, i),
                derive_seed(b, "silent", generation, i),
                self.jitter_at(generation),
                self.drive,
                self.direction,
                self.ramp_frames,
                self.bodies,
            )
            for i, x in enumerate(X)
        ]


def locomotion_problem(
    morphology: str,
    cfg: EvolutionConfig,
    base_seed: int,
    *,
    bodies: Mapping[str, Mapping[str, Any]] | None = None,
    lateral: str = "paper",
    runner: Runner | None = None,
    chunk_size: int | None = None,
) -> LocomotionProblem:
    """The locomotion problem at the scale of ``cfg`` (stage length, evaluations, ramp)."""
    return LocomotionProblem(
        morphology,
        base_seed=base_seed,
        evaluations=cfg.evaluations,
        stage_frames=int(round(cfg.stage_seconds / FRAME_SECONDS)),
        ramp_frames=cfg.ramp_frames,
        bodies=bodies,
        lateral=lateral,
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
    bodies: Mapping[str, Mapping[str, Any]] | None = None,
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
        n_frames=int(round(cfg.seconds / FRAME_SECONDS)),
        jitter=cfg.jitter,
        jitter_from=cfg.jitter_from,
        drive=drive,
        direction=direction,
        bodies=bodies,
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
        (
            problem.morphology,
            genes_of(x),
            problem.seeds("final", i, evaluations),
            problem.stage_frames,
            problem.ramp_frames,
            problem.bodies,
            problem.lateral,
        )
        for i, x in enumerate(np.asarray(X))
    ]
    out = problem.runner(evaluate_locomotion, tasks)
    return np.array(out, dtype=np.float64).reshape(len(tasks), 4)


# --------------------------------------------------------------------------- operators


class UniformIntegerMutation(Mutation):
    """Uniform integer reset: each gene, with probability ``prob_var``, becomes a uniform draw from low…high.

    (DEAP's mutUniformInt, which the study used; the draw may return the old
    value.) ``prob`` is the probability that an offspring is mutated at all.
    """

    def __init__(
        self, prob: float = 1.0, prob_var: float = 0.05, low: int = GENE_LOW, high: int = GENE_HIGH
    ) -> None:
        super().__init__(prob=prob, prob_var=prob_var)
        self.low = int(low)
        self.high = int(high)

    def _do(
        self, problem: Problem, X: np.ndarray, *args: Any, random_state: Any = None, **kwargs: Any
    ) -> np.ndarray:
        p = float(self.get_prob_var(problem))
        Xp = np.array(X, copy=True)
        mask = random_state.random(Xp.shape) < p
        Xp[mask] = random_state.integers(self.low, self.high + 1, size=int(mask.sum()))
        return Xp


def reference_directions(n_obj: int, partitions: int) -> np.ndarray:
    """Das–Dennis reference directions: C(partitions + n_obj − 1, n_obj − 1) rows."""
    return get_reference_directions("das-dennis", n_obj, n_partitions=partitions)


def make_nsga3(
    n_obj: int,
    partitions: int,
    population: int,
    crossover_prob: float,
    mutation_gene_prob: float,
    mutation_prob: float = 1.0,
) -> NSGA3:
    """NSGA-III on integer genes 1..10: random integer sampling, two-point crossover
    (``crossover_prob`` per mating), uniform integer mutation (``mutation_prob`` per
    offspring, ``mutation_gene_prob`` per gene), rounding repair, duplicates eliminated.
    """
    ref_dirs = reference_directions(n_obj, partitions)
    if population < len(ref_dirs):
        raise ValueError(
            f"population {population} is smaller than the {len(ref_dirs)} reference directions"
        )
    return NSGA3(
        ref_dirs=ref_dirs,
        pop_size=population,
        sampling=IntegerRandomSampling(),
        crossover=TwoPointCrossover(prob=crossover_prob),
        mutation=UniformIntegerMutation(prob=mutation_prob, prob_var=mutation_gene_prob),
        repair=RoundingRepair(),
        eliminate_duplicates=True,
    )


def locomotion_algorithm(cfg: EvolutionConfig) -> NSGA3:
    """NSGA-III for locomotion: 4 objectives; mutation applied to every offspring
    (the study's MUTPB = 1.0; the config has no key for it)."""
    return make_nsga3(4, cfg.partitions, cfg.population, cfg.crossover_prob, cfg.mutation_gene_prob)


def filter_algorithm(cfg: FilterEvolutionConfig) -> NSGA3:
    """NSGA-III for filter entrainment: one objective per stimulus ratio."""
    return make_nsga3(
        len(cfg.ratios),
        cfg.partitions,
        cfg.population,
        cfg.crossover_prob,
        cfg.mutation_gene_prob,
        cfg.mutation_prob,
    )


def generation_termination(generations: int) -> Termination:
    """Stop after ``generations`` evaluated populations (the initial one counts as the first)."""
    if generations < 1:
        raise ValueError(f"generations must be at least 1, got {generations}")
    return MaximumGenerationTermination(generations)


# --------------------------------------------------------------------------- driver


@dataclass(frozen=True, eq=False)
class EvolutionResult:
    """The final population: X (n, n_var) int genes, objectives (n, n_obj) maximised;
    generations completed; individual evaluations done; the per-generation logbook."""

    X: np.ndarray
    objectives: np.ndarray
    generations: int
    evaluations: int
    logbook: tuple[dict[str, Any], ...]


@dataclass(frozen=True, eq=False)
class Checkpoint:
    """What a checkpoint holds, readable without the problem: generation, population, logbook."""

    generation: int
    evaluations: int
    X: np.ndarray
    objectives: np.ndarray
    logbook: tuple[dict[str, Any], ...]


def _decorated_global(obj: Any) -> tuple[str, str] | None:
    """(module, name) of a module-level function that a decorator without functools.wraps
    replaced by a closure (pymoo's ``default_random_state``): plain pickle cannot name it."""
    if not isinstance(obj, types.FunctionType) or "<locals>" not in obj.__qualname__:
        return None
    for cell in obj.__closure__ or ():
        inner = cell.cell_contents
        if isinstance(inner, types.FunctionType):
            module = sys.modules.get(inner.__module__)
            if module is not None and getattr(module, inner.__name__, None) is obj:
                return inner.__module__, inner.__name__
    return None


class _Pickler(pickle.Pickler):
    """Pickles an algorithm with its problem replaced by a placeholder (the problem holds
    the runner), and decorated module-level functions by name."""

    def __init__(self, file: io.BytesIO, problem: Problem) -> None:
        super().__init__(file, protocol=pickle.HIGHEST_PROTOCOL)
        self._problem = problem

    def persistent_id(self, obj: Any) -> Any:
        if obj is self._problem:
            return ("problem",)
        name = _decorated_global(obj)
        return None if name is None else ("global", *name)


class _Unpickler(pickle.Unpickler):
    def __init__(self, file: io.BytesIO, problem: Problem | None) -> None:
        super().__init__(file)
        self._problem = problem

    def persistent_load(self, pid: Any) -> Any:
        if pid == ("problem",):
            return self._problem
        if isinstance(pid, tuple) and len(pid) == 3 and pid[0] == "global":
            return getattr(importlib.import_module(pid[1]), pid[2])
        raise pickle.UnpicklingError(f"unknown persistent id {pid!r}")


def read_checkpoint(data: bytes) -> Checkpoint:
    """The population and logbook stored in a checkpoint (no problem needed)."""
    state = _load_state(data, None)
    return Checkpoint(
        state["generation"],
        state["evaluations"],
        state["X"],
        state["objectives"],
        tuple(state["logbook"]),
    )


def _load_state(data: bytes, problem: Problem | None) -> dict[str, Any]:
    state = _Unpickler(io.BytesIO(data), problem).load()
    if not isinstance(state, dict) or state.get("format") != CHECKPOINT_FORMAT:
        raise ValueError("not an evolution checkpoint of this version")
    return state


def _stats(objectives: np.ndarray) -> dict[str, list[float]]:
    return {
        "min": [float(v) for v in objectives.min(axis=0)],
        "median": [float(v) for v in np.median(objectives, axis=0)],
        "max": [float(v) for v in objectives.max(axis=0)],
    }


class EvolutionRun:
    """NSGA-III driven generation by generation with ask / evaluate / tell.

    After every generation ``on_generation(generation, checkpoint_bytes, X,
    objectives)`` gets the number of completed generations (1 after the
    initial population), a checkpoint and the surviving population (int
    genes, maximised objectives). The checkpoint pickles the whole pymoo
    algorithm — population, reference-point normalisation, the NumPy
    generator — with the problem left out, plus the logbook and counters;
    ``EvolutionRun.from_checkpoint(data, problem)`` continues from it and
    ends with exactly the population an uninterrupted run ends with.
    ``on_progress(evaluations_done, evaluations_total, best)`` reports after
    each runner chunk; best is the running per-objective maximum.
    """

    def __init__(
        self,
        problem: BatchProblem,
        algorithm: Algorithm,
        termination: Termination,
        seed: int,
        *,
        on_generation: OnGeneration | None = None,
        on_progress: OnProgress | None = None,
    ) -> None:
        self.problem = problem
        self.algorithm = algorithm
        self.on_generation = on_generation
        self.on_progress = on_progress
        self.generation = 0
        self.evaluations = 0
        self.logbook: list[dict[str, Any]] = []
        self.best: np.ndarray | None = None
        algorithm.setup(
            problem, termination=termination, seed=derive_seed(seed, "nsga3"), verbose=False
        )

    @classmethod
    def from_checkpoint(
        cls,
        data: bytes,
        problem: BatchProblem,
        *,
        on_generation: OnGeneration | None = None,
        on_progress: OnProgress | None = None,
    ) -> EvolutionRun:
        """Continue a run from a checkpoint with a fresh problem (and its runner)."""
        state = _load_state(data, problem)
        run = cls.__new__(cls)
        run.problem = problem
        run.algorithm = state["algorithm"]
        run.on_generation = on_generation
        run.on_progress = on_progress
        run.generation = state["generation"]
        run.evaluations = state["evaluations"]
        run.logbook = list(state["logbook"])
        run.best = state["best"]
        return run

    @property
    def generations_total(self) -> int | None:
        n = getattr(self.algorithm.termination, "n_max_gen", None)
        return int(n) if n is not None and math.isfinite(n) else None

    @property
    def finished(self) -> bool:
        return not self.algorithm.has_next()

    def population(self) -> tuple[np.ndarray, np.ndarray]:
        """The current population: X (n, n_var) int, objectives (n, n_obj) maximised."""
        pop = self.algorithm.pop
        X = np.rint(pop.get("X")).astype(np.int64)
        return X, -np.asarray(pop.get("F"), dtype=np.float64)

    def checkpoint(self) -> bytes:
        """The complete state after the last completed generation, as bytes."""
        X, F = self.population()
        state = {
            "format": CHECKPOINT_FORMAT,
            "generation": self.generation,
            "evaluations": self.evaluations,
            "logbook": list(self.logbook),
            "best": self.best,
            "X": X,
            "objectives": F,
            "algorithm": self.algorithm,
        }
        buf = io.BytesIO()
        _Pickler(buf, self.problem).dump(state)
        return buf.getvalue()

    def _total(self, batch: int) -> int:
        total = self.generations_total
        pop_size = int(getattr(self.algorithm, "pop_size", batch))
        if total is None:
            return self.evaluations + batch
        return max(self.evaluations + batch, total * pop_size)

    def step(self) -> None:
        """Evaluate one generation (the initial population first) and let the algorithm select."""
        if self.finished:
            raise RuntimeError("the run has already finished")
        pop = self.algorithm.ask()
        done_before = self.evaluations
        total = self._total(len(pop))

        def on_chunk(n_done: int, objectives: np.ndarray) -> None:
            best = objectives.max(axis=0)
            self.best = best if self.best is None else np.maximum(self.best, best)
            if self.on_progress is not None:
                self.on_progress(done_before + n_done, total, tuple(float(b) for b in self.best))

        self.algorithm.evaluator.eval(
            self.problem, pop, generation=self.generation, on_chunk=on_chunk
        )
        self.algorithm.tell(infills=pop)
        self.generation += 1
        self.evaluations += len(pop)
        X, F = self.population()
        self.logbook.append({"generation": self.generation, "evaluations": len(pop), **_stats(F)})
        if self.on_generation is not None:
            self.on_generation(self.generation, self.checkpoint(), X, F)

    def run(self, max_generations: int | None = None) -> EvolutionResult:
        """Step until the termination says stop (or ``max_generations`` more steps), then return the population."""
        steps = 0
        while not self.finished and (max_generations is None or steps < max_generations):
            self.step()
            steps += 1
        return self.result()

    def result(self) -> EvolutionResult:
        X, F = self.population()
        return EvolutionResult(X, F, self.generation, self.evaluations, tuple(self.logbook))
