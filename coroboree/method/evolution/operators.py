"""The NSGA-III algorithm on integer genotypes (METHOD §4–5) and its termination.

Two-point crossover, uniform integer mutation on 1…10 (DEAP's mutUniformInt,
which the study used), rounding repair and duplicate elimination, with Das–
Dennis reference directions.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from pymoo.algorithms.moo.nsga3 import NSGA3
from pymoo.core.mutation import Mutation
from pymoo.core.problem import Problem
from pymoo.core.termination import Termination
from pymoo.operators.crossover.pntx import TwoPointCrossover
from pymoo.operators.repair.rounding import RoundingRepair
from pymoo.operators.sampling.rnd import IntegerRandomSampling
from pymoo.termination.max_gen import MaximumGenerationTermination
from pymoo.util.ref_dirs import get_reference_directions

from coroboree.method.evolution.problems import GENE_HIGH, GENE_LOW
from coroboree.method.evolution.settings import EvolutionConfig, FilterEvolutionConfig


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
