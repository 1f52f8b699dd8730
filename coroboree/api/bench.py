"""The benchmarks and the gait-equivalence check (coro bench); they run in ``pipeline.bench``,
``pipeline.bench_evolution`` and ``pipeline.gaitcheck``. Every result has ``to_dict()``: its
``--json`` form (a list result: each entry's)."""

from __future__ import annotations

from typing import Any

from coroboree.api.pairs import record_free
from coroboree.config import ExperimentConfig
from coroboree.pipeline.bench import evolution as bench_evolution
from coroboree.pipeline.bench import frames as bench
from coroboree.pipeline.bench import gaitcheck
from coroboree.pipeline.bench.evolution import EvolveBenchResult, GenerationBench
from coroboree.pipeline.bench.frames import (
    BodyBench,
    PairsBench,
    candidate_config,
    parse_physics,
    with_physics,
)
from coroboree.pipeline.bench.gaitcheck import GaitCheckResult
from coroboree.pipeline.jobs import SILENT, Progress
from coroboree.store.store import Store
from coroboree.study.paper import PAPER_GAMMA

__all__ = [
    "BodyBench",
    "EvolveBenchResult",
    "GaitCheckResult",
    "GenerationBench",
    "PairsBench",
    "bench_bodies",
    "bench_evolve",
    "bench_generations",
    "bench_pairs",
    "candidate_config",
    "gait_check",
    "parse_physics",
    "with_physics",
]


def bench_bodies(
    cfg: ExperimentConfig,
    store: Store,
    robots: str,
    seconds: float,
    physics: dict[str, dict[str, Any]] | None = None,
) -> list[BodyBench]:
    """``coro bench bodies``: physics alone vs the closed loop, per robot (default quad_01,
    hex_03); with ``physics`` overrides also on the candidate bodies, timed in turn."""
    return bench.bench_bodies(cfg, store, robots, seconds, physics)


def bench_pairs(cfg: ExperimentConfig, store: Store, robots: str, n_pairs: int) -> PairsBench:
    """``coro bench pairs``: pair jobs timed on one core, projected to the 930-pair sweep."""
    free = record_free(bench.one_core(cfg), store, robots or bench.PAIR_ROBOTS)
    return bench.time_pairs(cfg, store, free.teachers, free.free, n_pairs)


def bench_evolve(
    cfg: ExperimentConfig,
    individuals: int,
    workers: tuple[int, ...] = (2, 16, 64),
    physics: dict[str, dict[str, Any]] | None = None,
) -> EvolveBenchResult:
    """``coro bench evolve``: locomotion evaluations/s of both bodies at ``cfg``'s settings and
    the projected hours of ``cfg``'s and the paper's whole evolution on ``workers`` workers;
    with ``physics`` overrides the same on the candidate bodies."""
    return bench_evolution.bench_evolution(cfg, individuals, workers, physics)


def gait_check(
    cfg: ExperimentConfig,
    store: Store,
    physics: dict[str, dict[str, Any]],
    gamma: float = PAPER_GAMMA,
    replicates: int = 3,
    per_morphology: int = 5,
    progress: Progress = SILENT,
) -> GaitCheckResult:
    """``coro bench gaits``: is ``cfg``'s bodies with the ``physics`` overrides gait-equivalent
    to ``cfg``'s bodies? (``pipeline.gaitcheck``; every run is a stored job, resumable.)"""
    gaitcheck.candidate_bodies(cfg, physics, replicates)  # refuse before anything runs
    study = record_free(cfg, store, "legacy", progress).free
    return gaitcheck.gait_check(
        cfg, store, physics, study, gamma, replicates, per_morphology, progress
    )


def bench_generations(cfg: ExperimentConfig, generations: int = 2) -> list[GenerationBench]:
    """``coro bench generation``: ``generations`` whole NSGA-III generations per morphology at
    ``cfg``'s scale (population, evaluations, stage length) on its workers, timed."""
    return bench_evolution.generations_bench(cfg, generations)
