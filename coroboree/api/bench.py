"""The benchmarks and the gait-equivalence check (coro bench)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np

from coroboree.api.pairs import record_free
from coroboree.config import ExperimentConfig, RunnerConfig
from coroboree.errors import CoroError
from coroboree.method import analysis
from coroboree.pipeline import plan
from coroboree.pipeline.freerun import FreeRuns, compute_free, free_runs
from coroboree.pipeline.jobs import SILENT, Job, Progress, run_jobs
from coroboree.robot.robot import Robot
from coroboree.store import schemas
from coroboree.store.store import Store


def bench_bodies(
    cfg: ExperimentConfig,
    store: Store,
    robots: str,
    seconds: float,
    physics: dict[str, dict[str, Any]] | None = None,
) -> list[Any]:
    """``coro bench bodies``: physics alone vs the closed loop, per robot (default quad_01,
    hex_03); with ``physics`` overrides also on the candidate bodies, timed in turn."""
    from coroboree.pipeline import bench
    from coroboree.robot.control.params import seconds_to_frames
    from coroboree.robot.robot import find_robot, robots_in_store

    if robots:
        chosen = [find_robot(store, r.strip()) for r in robots.split(",")]
    else:
        have = {r.robot_id: r for r in robots_in_store(store)}
        chosen = [
            have.get("quad_01") or bench.demo_robot("quad"),
            have.get("hex_03") or bench.demo_robot("hex"),
        ]
    frames = seconds_to_frames(seconds)
    cand = candidate_config(cfg, physics)
    return [
        b
        for r in chosen
        for b in bench.bench_body(
            r, cfg.body(r.morphology), frames, candidate=cand and cand.body(r.morphology)
        )
    ]


def bench_pairs(cfg: ExperimentConfig, store: Store, robots: str, n_pairs: int) -> Any:
    """``coro bench pairs``: pair jobs timed on one core, projected to the 930-pair sweep."""
    from coroboree.pipeline import bench

    seq = dataclasses.replace(cfg, runner=RunnerConfig(backend="sequential", workers=1))
    free = record_free(seq, store, robots or "quad_01,quad_05,hex_03,hex_08")
    planned = plan.pair_specs(seq, free.teachers, cfg.protocol.gammas[0], free.free)[:n_pairs]
    if not planned:
        raise CoroError("no pairs to time")
    return bench.bench_pairs(
        store, [p.spec for p in planned], cfg.protocol.n_frames, cfg.runner.workers
    )


@dataclass(frozen=True)
class EvolveBenchResult:
    """``coro bench evolve``: per morphology the measured rates, and projected wall hours of
    whole evolutions (locomotion, re-evaluation, filters) by config name and worker count."""

    benches: tuple[Any, ...]
    frames: dict[str, dict[str, int]]
    hours: dict[str, dict[int, float]]
    candidate_hours: dict[str, dict[int, float]] | None = None


def bench_evolve(
    cfg: ExperimentConfig,
    individuals: int,
    workers: tuple[int, ...] = (2, 16, 64),
    physics: dict[str, dict[str, Any]] | None = None,
) -> EvolveBenchResult:
    """Locomotion evaluations/s of both bodies at ``cfg``'s settings (one worker, then the
    config's workers), and the projected hours of ``cfg``'s and the paper's whole evolution on
    ``workers`` workers (at the local parallel efficiency of each body); with ``physics``
    overrides the same on the candidate bodies (each genotype on both in turn)."""
    from coroboree.config import load_config
    from coroboree.pipeline import bench

    cand = candidate_config(cfg, physics)
    timed = [
        bench.bench_evolve(
            m,
            cfg.evolution,
            individuals,
            cfg.runner,
            body=cfg.body(m),
            candidate=cand and cand.body(m),
        )
        for m in ("quad", "hex")
    ]
    benches = tuple(b for pair in timed for b in pair)
    configs = {cfg.name: cfg}
    try:
        paper = load_config("paper")
        configs.setdefault(paper.name, paper)
    except CoroError:
        pass
    frames: dict[str, dict[str, int]] = {}
    hours: dict[str, dict[str, dict[int, float]]] = {"reference": {}, "candidate": {}}
    for name, c in configs.items():
        per = bench.evolution_frames(c.evolution, c.filter_evolution, morphologies=1)
        frames[name] = {k: 2 * v for k, v in per.items()}
        for side in hours:
            side_benches = [b for b in benches if b.physics == side]
            if side_benches:
                hours[side][name] = {
                    n: sum(
                        bench.projected_hours(per, b.frames_per_s_one, n, b.efficiency)
                        for b in side_benches
                    )
                    for n in workers
                }
    return EvolveBenchResult(benches, frames, hours["reference"], hours["candidate"] or None)


def parse_physics(items: list[str]) -> dict[str, dict[str, Any]]:
    """``--physics`` items ``[quad.|hex.]field=value`` → body overrides per morphology (an item
    without a morphology applies to both); values are JSON numbers or bare strings."""
    import json

    out: dict[str, dict[str, Any]] = {"quad": {}, "hex": {}}
    for item in items:
        name, sep, text = item.partition("=")
        if not sep or not name.strip() or not text.strip():
            raise CoroError(f"--physics expects field=value, got {item!r}")
        morph, _, field = name.strip().rpartition(".")
        if morph and morph not in out:
            raise CoroError(
                f"--physics {item!r}: unknown morphology {morph!r}; expected quad or hex"
            )
        try:
            value = json.loads(text)
        except json.JSONDecodeError:
            value = text.strip()
        for m in (morph,) if morph else tuple(out):
            out[m][field] = value
    return out


def with_physics(cfg: ExperimentConfig, physics: dict[str, dict[str, Any]]) -> ExperimentConfig:
    """``cfg`` with the body overrides ``physics`` on top of its own (learners' and teachers'),
    checked as a config's ``[bodies]`` would be."""
    from coroboree.errors import ConfigError

    def merged(bodies: dict[str, dict[str, Any]]) -> dict[str, dict[str, Any]]:
        return {m: {**bodies.get(m, {}), **physics.get(m, {})} for m in ("quad", "hex")}

    out = dataclasses.replace(cfg, bodies=merged(cfg.bodies))
    if cfg.teacher_bodies_from:
        out = dataclasses.replace(out, teacher_bodies=merged(cfg.teacher_bodies))
    try:
        out.validate()
    except ConfigError as exc:
        raise CoroError(f"--physics: {exc}") from None
    return out


def candidate_config(
    cfg: ExperimentConfig, physics: dict[str, dict[str, Any]] | None
) -> ExperimentConfig | None:
    """:func:`with_physics` of ``cfg``, or None when ``physics`` sets nothing."""
    return with_physics(cfg, physics) if physics and any(physics.values()) else None


def _falls(store: Store, free: FreeRuns) -> list[str]:
    """Robots whose stored free run sank below the fall height (a share of standing height)."""
    from coroboree.robot.bodies.mujoco_body import FALL_HEIGHT_FRACTION

    out = []
    for r in free.robots:
        rec = store.record(schemas.RECORD_FREE.name, free.keys[r.robot_id])
        if rec is None:
            continue
        height = store.read_table(rec, "trace")["height"].to_numpy()  # the one column needed
        if float(np.min(height)) < FALL_HEIGHT_FRACTION:
            out.append(r.robot_id)
    return out


@dataclass(frozen=True)
class GaitCheckResult:
    """``coro bench gaits``: the check of the candidate and the null (two independent sets of
    reference replicates), and what they compared."""

    check: Any  # equivalence.Equivalence
    null: Any  # equivalence.Equivalence
    physics: dict[str, dict[str, Any]]
    pair_robots: tuple[str, ...]
    gamma: float
    reference: Any  # equivalence.Runs


def _replicate_runs(
    cfg: ExperimentConfig,
    store: Store,
    robots: list[Robot],
    replicates: range,
    pair_ids: list[str],
    gamma: float,
    label: str,
    progress: Progress,
) -> Any:
    """Free runs of ``robots`` and a pair sweep of ``pair_ids`` on each replicate's free runs."""
    from coroboree.method import equivalence
    from coroboree.pipeline.pairs import compute_pair, compute_sweep

    specs = [plan.free_specs(cfg, robots, replicate=k) for k in replicates]
    jobs = [
        Job(s[r.robot_id], compute_free, f"{r.robot_id} #{k}")
        for k, s in zip(replicates, specs, strict=True)
        for r in robots
    ]
    run_jobs(store, jobs, cfg.runner, f"free runs, {label}", retry_failed=True, progress=progress)
    frees = [free_runs(store, robots, s) for s in specs]
    chosen = [r for r in robots if r.robot_id in pair_ids]
    planned = []
    for s in specs:
        fr = free_runs(store, chosen, s)
        planned.append(plan.pair_specs(cfg, fr, gamma, keep=plan.teacher_keep(cfg, store, fr)))
    jobs = [Job(p.spec, compute_pair, p.label) for ps in planned for p in ps]
    run_jobs(
        store, jobs, cfg.runner, f"pairs Γ={gamma:g}, {label}", retry_failed=True, progress=progress
    )
    sweeps = []
    for ps in planned:
        spec = plan.sweep_for(cfg, gamma, ps)
        run_jobs(store, [Job(spec, compute_sweep, f"sweep Γ={gamma:g}")], cfg.runner, "sweep")
        rec = store.record(spec.kind, spec.key)
        if rec is None:
            raise CoroError(f"a pair sweep of the {label} did not complete (see 'coro status')")
        sweeps.append(analysis.sweep_statistics(store.read_table(rec, "pairs").to_pandas()))
    return equivalence.Runs(
        tuple(f.summaries for f in frees),
        tuple(tuple(_falls(store, f)) for f in frees),
        tuple(sweeps),
    )


def gait_check(
    cfg: ExperimentConfig,
    store: Store,
    physics: dict[str, dict[str, Any]],
    gamma: float = 10.0,
    replicates: int = 3,
    per_morphology: int = 5,
    progress: Progress = SILENT,
) -> GaitCheckResult:
    """Is ``cfg``'s bodies with the ``physics`` overrides gait-equivalent to ``cfg``'s bodies?

    Both sides run ``replicates`` free runs of the study's 36 robots and, on each, a pair
    sweep at ``gamma`` of the first ``per_morphology`` robots of each morphology that step on
    the reference bodies (90 pairs with 5); a third set of reference replicates gives the
    null. Compared by :mod:`coroboree.method.equivalence`; every run is a stored job (resumable)."""
    from coroboree.method import equivalence

    if replicates < 1:
        raise CoroError(f"--replicates must be at least 1, got {replicates}")
    if plan.split_bodies(cfg):
        raise CoroError(
            "the gait check compares one set of bodies: this config puts teachers on other bodies"
        )
    candidate = with_physics(cfg, physics)
    first = record_free(cfg, store, "legacy", progress).free
    robots = list(first.robots)
    chosen: list[str] = []
    for m in ("quad", "hex"):
        chosen += [r.robot_id for r in first.kept if r.morphology == m][:per_morphology]
    reps = range(replicates)
    ref = _replicate_runs(cfg, store, robots, reps, chosen, gamma, "reference", progress)
    new = _replicate_runs(candidate, store, robots, reps, chosen, gamma, "candidate", progress)
    null_reps = range(replicates, 2 * replicates)
    null = _replicate_runs(cfg, store, robots, null_reps, chosen, gamma, "null", progress)
    morph = {r.robot_id: r.morphology for r in robots}
    return GaitCheckResult(
        equivalence.compare(morph, ref, new),
        equivalence.compare(morph, ref, null),
        physics,
        tuple(chosen),
        gamma,
        ref,
    )


def bench_generations(cfg: ExperimentConfig, generations: int = 2) -> list[Any]:
    """``coro bench generation``: ``generations`` whole NSGA-III generations per morphology at
    ``cfg``'s scale (population, evaluations, stage length) on its workers, timed."""
    from coroboree.pipeline import bench

    if generations < 1:
        raise CoroError(f"--generations must be at least 1, got {generations}")
    return [
        bench.bench_generations(m, cfg.evolution, cfg.runner, generations, cfg.body(m))
        for m in ("quad", "hex")
    ]
