"""What an evolution or calibration checkpoint may name: the allowlist ``checkpoint`` loads by.

Exactly the module-level names that real checkpoints of this code's NSGA-III (locomotion and
filter evolution) and CMA-ES (calibration) runs reference, found with ``checkpoint.scan``;
``tests/unit/test_checkpoint_safety.py`` makes fresh checkpoints of each kind and fails, naming
them, on any name missing here or listed here and unused.
"""

from __future__ import annotations

from typing import NamedTuple


class Global(NamedTuple):
    """A module-level name as a pickle names it."""

    module: str
    name: str

    def __str__(self) -> str:
        return f"{self.module}.{self.name}"


#: Classes of the objects a checkpoint holds: created without calling them (NEWOBJ), their
#: state then set attribute by attribute (BUILD).
CLASSES: frozenset[Global] = frozenset(
    Global(m, n)
    for m, names in {
        "coroboree.method.evolution.operators": ["UniformIntegerMutation"],
        "pymoo.algorithms.moo.nsga3": [
            "HyperplaneNormalization",
            "NSGA3",
            "ReferenceDirectionSurvival",
        ],
        "pymoo.algorithms.soo.nonconvex.cmaes": ["SimpleCMAES"],
        "pymoo.core.callback": ["Callback"],
        "pymoo.core.duplicate": ["DefaultDuplicateElimination", "NoDuplicateElimination"],
        "pymoo.core.evaluator": ["Evaluator"],
        "pymoo.core.individual": ["Individual"],
        "pymoo.core.initialization": ["Initialization"],
        "pymoo.core.mating": ["Mating"],
        "pymoo.core.repair": ["NoRepair"],
        "pymoo.core.variable": ["Real"],
        "pymoo.operators.crossover.pntx": ["TwoPointCrossover"],
        "pymoo.operators.repair.rounding": ["RoundingRepair"],
        "pymoo.operators.sampling.rnd": ["IntegerRandomSampling"],
        "pymoo.operators.selection.tournament": ["TournamentSelection"],
        "pymoo.termination.max_gen": ["MaximumGenerationTermination"],
        "pymoo.util.display.column": ["Column"],
        "pymoo.util.display.display": ["Display"],
        "pymoo.util.display.multi": ["MultiObjectiveOutput", "NumberOfNondominatedSolutions"],
        "pymoo.util.display.output": ["NumberOfEvaluations", "NumberOfGenerations"],
        "pymoo.util.display.single": [
            "AverageConstraintViolation",
            "MinimumConstraintViolation",
            "SingleObjectiveOutput",
        ],
        "pymoo.util.normalization": ["ZeroToOneNormalization"],
        "cma.boundary_handler": ["BoundTransform"],
        "cma.evolution_strategy": [
            "CMAEvolutionStrategy",
            "_CMASolutionDict_functional",
            "_CMAStopDict",
            "_StopTolXStagnation",
        ],
        "cma.logger": ["CMADataLogger"],
        "cma.optimization_tools": ["BestSolution"],
        "cma.options_parameters": ["CMAOptions", "CMAParameters"],
        "cma.recombination_weights": ["RecombinationWeights"],
        "cma.sampler": ["GaussFullSampler"],
        "cma.sigma_adaptation": ["CMAAdaptSigmaCSA"],
        "cma.transformations": [
            "BoxConstraintsLinQuadTransformation",
            "DiagonalDecoding",
            "GenoPheno",
            "RoundIntegerVariables",
        ],
        "cma.utilities.utils": [
            "BlancClass",
            "DictFromTagsInString",
            "ElapsedWCTime",
            "MoreToWrite",
            "SolutionDict",
        ],
    }.items()
    for n in names
)

#: The only things a checkpoint calls (REDUCE): NumPy's rebuilders of arrays, scalars, dtypes
#: and random generators, ``range`` (cma keeps one when it selects a single parent) and
#: ``getattr`` for the one bound method cma keeps (guarded).
CALLABLES: frozenset[Global] = frozenset(
    {
        Global("builtins", "getattr"),
        Global("builtins", "range"),
        Global("numpy", "dtype"),
        Global("numpy._core.multiarray", "_reconstruct"),
        Global("numpy._core.multiarray", "scalar"),
        Global("numpy._core.numeric", "_frombuffer"),
        Global("numpy.random._pickle", "__bit_generator_ctor"),
        Global("numpy.random._pickle", "__generator_ctor"),
        Global("numpy.random._pickle", "__randomstate_ctor"),
        Global("numpy.random.bit_generator", "__pyx_unpickle_SeedSequence"),
    }
)

#: Globals a checkpoint holds as values (attributes, arguments of the callables above).
VALUES: frozenset[Global] = frozenset(
    {
        Global("cma.evolution_strategy", "_cc_from_c1"),
        Global("cma.evolution_strategy", "_pass"),
        Global("cma.options_parameters", "is_feasible"),
        Global("numpy", "ndarray"),
        Global("numpy", "sum"),
        Global("numpy.linalg", "eigh"),
        Global("numpy.random._mt19937", "MT19937"),
        Global("numpy.random._pcg64", "PCG64"),
        Global("numpy.random.bit_generator", "SeedSequence"),
        Global("pymoo.core.duplicate", "default_attr"),
        Global("pymoo.core.population", "Population"),
    }
)

ALLOWED: frozenset[Global] = CLASSES | CALLABLES | VALUES

#: Module-level functions that a decorator without functools.wraps replaced by a closure
#: (pymoo's ``default_random_state``): plain pickle cannot name them, so the pickler writes a
#: persistent id ``("global", module, name)``.
PERSISTENT: frozenset[Global] = frozenset(
    {Global("pymoo.algorithms.moo.nsga3", "comp_by_cv_then_random")}
)
