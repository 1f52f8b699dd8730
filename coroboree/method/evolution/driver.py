"""``EvolutionRun``: NSGA-III driven generation by generation, checkpointed and resumable.

The checkpoint after every generation pickles the whole pymoo algorithm
(population, reference-point normalisation, the NumPy generator) with the
problem left out (it holds the runner), so that a resumed run ends with
exactly the population of an uninterrupted one. It is written and read by
``checkpoint``, which loads nothing but what such a pickle holds. The algorithm's own
generator is ``numpy.random.default_rng(derive_seed(seed, "nsga3"))``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from pymoo.core.algorithm import Algorithm
from pymoo.core.problem import Problem
from pymoo.core.termination import Termination

from coroboree.method.evolution import checkpoint
from coroboree.method.evolution.problems import BatchProblem
from coroboree.seeds import derive_seed

CHECKPOINT_FORMAT = "coroboree-evolution/1"

OnGeneration = Callable[[int, bytes, np.ndarray, np.ndarray], None]
OnProgress = Callable[[int, int, tuple[float, ...]], None]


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


def read_checkpoint(data: bytes | Path) -> Checkpoint:
    """The population and logbook stored in a checkpoint, its bytes or its file (no problem
    needed); CheckpointError for one that is refused (see ``checkpoint``)."""
    state = _load_state(data, None)
    return Checkpoint(
        state["generation"],
        state["evaluations"],
        state["X"],
        state["objectives"],
        tuple(state["logbook"]),
    )


def _load_state(data: bytes | Path, problem: Problem | None) -> dict[str, Any]:
    """The state dict of a checkpoint (bytes, or a file named in errors), loaded safely."""
    source = data if isinstance(data, Path) else None
    raw = checkpoint.read(data) if isinstance(data, Path) else data
    state = checkpoint.loads(raw, problem, source)
    found = state.get("format") if isinstance(state, dict) else type(state).__name__
    if found != CHECKPOINT_FORMAT:
        raise checkpoint.bad_checkpoint(
            source, f"is not an evolution checkpoint of format {CHECKPOINT_FORMAT} ({found!r})"
        )
    return state


def _stats(objectives: np.ndarray) -> dict[str, list[float]]:
    return {
        "min": [float(v) for v in objectives.min(axis=0)],
        "median": [float(v) for v in np.median(objectives, axis=0)],
        "max": [float(v) for v in objectives.max(axis=0)],
    }


class EvolutionRun:
    """A pymoo algorithm (NSGA-III; CMA-ES for the calibration) driven generation by
    generation with ask / evaluate / tell.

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
        data: bytes | Path,
        problem: BatchProblem,
        *,
        on_generation: OnGeneration | None = None,
        on_progress: OnProgress | None = None,
    ) -> EvolutionRun:
        """Continue a run from a checkpoint (its bytes or its file) with a fresh problem (and
        its runner). CheckpointError, naming the file, for one that is empty, truncated, not
        an evolution checkpoint, or names anything a checkpoint does not hold; nothing of it
        is run then and the file is left as it is."""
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
        """The current population: X (n, n_var) — int genes for an integer problem —,
        objectives (n, n_obj) maximised."""
        pop = self.algorithm.pop
        X = np.asarray(pop.get("X"), dtype=np.float64)
        if self.problem.vtype is int:
            X = np.rint(X).astype(np.int64)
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
        return checkpoint.dumps(state, self.problem)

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
