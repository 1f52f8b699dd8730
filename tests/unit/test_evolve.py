"""Evolution core: operators, seeds, the ask/tell driver, checkpoint and resume (no physics)."""

from __future__ import annotations

import pickle
from dataclasses import dataclass

import numpy as np
import pytest

from coroboree.config import EvolutionConfig, FilterEvolutionConfig, RunnerConfig
from coroboree.method.evolution.driver import EvolutionRun, read_checkpoint
from coroboree.method.evolution.operators import (
    UniformIntegerMutation,
    filter_algorithm,
    generation_termination,
    locomotion_algorithm,
    make_nsga3,
    reference_directions,
)
from coroboree.method.evolution.problems import (
    GENE_HIGH,
    GENE_LOW,
    BatchProblem,
    EntrainmentProblem,
    LocomotionProblem,
    LocomotionTask,
    evaluate_locomotion,
    genes_of,
    sequential_runner,
)
from coroboree.pipeline.jobs import ordered_runner
from coroboree.seeds import derive_seed


@dataclass(frozen=True)
class ToyTask:
    genes: tuple[int, ...]
    seed: int


def toy_objectives(task: ToyTask) -> np.ndarray:
    """A cheap deterministic stand-in for physics: four conflicting objectives plus seeded noise."""
    g = np.asarray(task.genes, dtype=np.float64)
    noise = np.random.default_rng(task.seed).random(4) * 0.01
    return np.array([g[:4].sum(), -np.abs(g[4:8] - 5).sum(), (g % 3).sum(), -g.sum()]) + noise


class ToyProblem(BatchProblem):
    task_fn = staticmethod(toy_objectives)

    def __init__(self, base_seed: int, runner=None, chunk_size=None) -> None:
        super().__init__(12, 4, base_seed=base_seed, runner=runner, chunk_size=chunk_size)

    def tasks(self, X, generation):
        return [
            ToyTask(genes_of(x), derive_seed(self.base_seed, "toy", generation, i))
            for i, x in enumerate(X)
        ]


def make_run(seed: int, generations: int = 6, **kw) -> EvolutionRun:
    problem = ToyProblem(seed, chunk_size=kw.pop("chunk_size", None))
    algorithm = make_nsga3(4, 2, 12, crossover_prob=0.7, mutation_gene_prob=0.05)
    return EvolutionRun(problem, algorithm, generation_termination(generations), seed, **kw)


def test_derive_seed_is_deterministic_and_spread() -> None:
    assert derive_seed(1, 2, 3) == derive_seed(1, 2, 3)
    seeds = {derive_seed(1, "x", g, i) for g in range(10) for i in range(10)}
    assert len(seeds) == 100
    assert derive_seed(1, 0, 1) != derive_seed(2, 0, 1)
    assert all(0 <= s < 2**31 - 1 for s in seeds)


def test_reference_directions_and_population_check() -> None:
    assert len(reference_directions(4, 8)) == 165
    assert len(reference_directions(3, 12)) == 91
    with pytest.raises(ValueError, match="reference directions"):
        make_nsga3(4, 8, 160, 0.7, 0.05)
    loco = locomotion_algorithm(EvolutionConfig())
    assert loco.pop_size == 168 and loco.mating.crossover.prob.value == 0.7
    filt = filter_algorithm(FilterEvolutionConfig())
    assert filt.pop_size == 92 and len(filt.ref_dirs) == 91
    assert filt.mating.crossover.prob.value == 1.0


def test_uniform_integer_mutation_rate_and_range() -> None:
    problem = ToyProblem(1)
    mut = UniformIntegerMutation(prob_var=0.05)
    X = np.full((4000, 12), 5, dtype=np.int64)
    Xp = mut._do(problem, X, random_state=np.random.default_rng(0))
    assert Xp.dtype == X.dtype and np.all(X == 5)  # input untouched
    assert Xp.min() >= GENE_LOW and Xp.max() <= GENE_HIGH
    assert set(np.unique(Xp)) == set(range(1, 11))
    # a reset gene lands on its old value 1 time in 10: changed share ≈ 0.05 · 0.9
    changed = np.mean(Xp != 5)
    assert abs(changed - 0.045) < 0.004


def test_problems_have_the_right_shapes() -> None:
    assert LocomotionProblem("quad", base_seed=1).n_var == 32
    hex_p = LocomotionProblem("hex", base_seed=1)
    assert hex_p.n_var == 37 and hex_p.n_obj == 4
    assert list(hex_p.xl[:2]) == [1, 1] and list(hex_p.xu[:2]) == [10, 10]
    genes = [5] * 32
    ent = EntrainmentProblem("quad", genes, 40.0, base_seed=1)
    assert ent.n_var == 62 and ent.n_obj == 3
    assert EntrainmentProblem("hex", [5] * 37, 40.0, base_seed=1).n_var == 74
    assert ent.jitter_at(49) == 0.0 and ent.jitter_at(50) == 0.02


def test_locomotion_tasks_seeds_depend_on_generation_and_index() -> None:
    p = LocomotionProblem("quad", base_seed=7, evaluations=3)
    X = np.full((3, 32), 4)
    t0, t1 = p.tasks(X, 0), p.tasks(X, 1)
    assert t0 == p.tasks(X, 0)
    seeds0 = [t.seeds for t in t0]
    assert len({s for ss in seeds0 for s in ss}) == 9
    assert [t.seeds for t in t1] != seeds0
    assert LocomotionProblem("quad", base_seed=8).tasks(X, 0)[0].seeds != seeds0[0]


def test_runners_agree_and_keep_order() -> None:
    tasks = [ToyTask((i,) * 12, i) for i in range(5)]
    seq = sequential_runner(toy_objectives, tasks)
    with ordered_runner(RunnerConfig(backend="threading", workers=2)) as runner:
        thr = runner(toy_objectives, tasks)
    assert all(np.array_equal(a, b) for a, b in zip(seq, thr, strict=True))


def test_run_is_deterministic_and_seed_dependent() -> None:
    a = make_run(3).run()
    b = make_run(3).run()
    c = make_run(4).run()
    assert a.generations == 6 and a.X.shape == (12, 12) and a.objectives.shape == (12, 4)
    assert a.X.dtype == np.int64 and a.X.min() >= 1 and a.X.max() <= 10
    assert np.array_equal(a.X, b.X) and np.array_equal(a.objectives, b.objectives)
    assert not np.array_equal(a.X, c.X)
    # the objectives are the maximised ones, recomputable from the genes
    assert len(a.logbook) == 6 and a.logbook[-1]["generation"] == 6
    assert a.logbook[-1]["max"] == [float(v) for v in a.objectives.max(axis=0)]


def test_resume_from_checkpoint_gives_the_uninterrupted_result() -> None:
    full = make_run(11, generations=7).run()
    saved: dict[int, bytes] = {}
    seen: list[tuple[int, np.ndarray, np.ndarray]] = []

    def keep(gen: int, data: bytes, X: np.ndarray, F: np.ndarray) -> None:
        saved[gen] = data
        seen.append((gen, X, F))

    partial = make_run(11, generations=7, on_generation=keep)
    partial.run(max_generations=3)
    assert sorted(saved) == [1, 2, 3] and not partial.finished
    ck = read_checkpoint(saved[3])
    assert ck.generation == 3 and np.array_equal(ck.X, seen[-1][1])
    assert np.array_equal(ck.objectives, seen[-1][2]) and len(ck.logbook) == 3

    resumed = EvolutionRun.from_checkpoint(saved[3], ToyProblem(11))
    out = resumed.run()
    assert out.generations == 7 and out.evaluations == full.evaluations
    assert np.array_equal(out.X, full.X)
    assert np.array_equal(out.objectives, full.objectives)
    assert out.logbook == full.logbook

    # resuming from an earlier checkpoint, and from a checkpoint of a resumed run, agree too
    again = EvolutionRun.from_checkpoint(saved[1], ToyProblem(11))
    again.run(max_generations=2)
    twice = EvolutionRun.from_checkpoint(again.checkpoint(), ToyProblem(11)).run()
    assert np.array_equal(twice.X, full.X) and np.array_equal(twice.objectives, full.objectives)


def test_checkpoint_leaves_the_runner_out() -> None:
    run = make_run(5, generations=2)
    with ordered_runner(RunnerConfig(backend="threading", workers=2)) as runner:
        run.problem.runner = runner
        run.step()
        data = run.checkpoint()
    fresh = ToyProblem(5)
    resumed = EvolutionRun.from_checkpoint(data, fresh)
    assert resumed.algorithm.problem is fresh
    assert resumed.problem.runner is sequential_runner
    with pytest.raises(ValueError, match="checkpoint"):
        read_checkpoint(pickle.dumps({"format": "other"}))


def test_progress_reports_every_chunk() -> None:
    calls: list[tuple[int, int, tuple[float, ...]]] = []
    run = make_run(2, generations=3, chunk_size=5, on_progress=lambda *a: calls.append(a))
    res = run.run()
    done = [c[0] for c in calls]
    assert done == sorted(done) and done[-1] == res.evaluations
    assert all(c[1] == 36 for c in calls)
    assert len(calls) >= 9  # 3 generations × ⌈12/5⌉ chunks
    assert len(calls[-1][2]) == 4
    # chunking changes nothing in the result
    plain = make_run(2, generations=3).run()
    assert np.array_equal(plain.X, res.X)


def test_evaluate_locomotion_short_episode_is_deterministic() -> None:
    from tests.conftest import random_genotypes

    genes, _ = random_genotypes("quad", 3)
    genes = tuple(genes)
    a = evaluate_locomotion(LocomotionTask("quad", genes, (1, 2, 3), stage_frames=40))
    b = evaluate_locomotion(LocomotionTask("quad", genes, (1, 2, 3), stage_frames=40))
    assert a.shape == (4,) and np.all(np.isfinite(a)) and np.array_equal(a, b)
    singles = [
        evaluate_locomotion(LocomotionTask("quad", genes, (s,), stage_frames=40)) for s in (1, 2, 3)
    ]
    assert np.array_equal(a, np.median(np.array(singles), axis=0))


def test_unstable_simulation_gives_the_worst_fitness(monkeypatch: pytest.MonkeyPatch) -> None:
    from coroboree.method.evolution.problems import WORST_LOCOMOTION
    from coroboree.robot.sim import episode

    calls = []

    def unstable(*args, **kwargs):
        calls.append(kwargs["seed"])
        if len(calls) == 2:
            raise episode.SimulationError("test: unstable")
        return real(*args, **kwargs)

    real = episode.run_episode
    monkeypatch.setattr(episode, "run_episode", unstable)
    f = evaluate_locomotion(LocomotionTask("quad", (5,) * 32, (1, 2, 3), stage_frames=20))
    assert np.array_equal(f, np.full(4, WORST_LOCOMOTION)) and calls == [1, 2]
