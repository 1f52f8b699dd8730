"""The gait-equivalence check as jobs (coro bench gaits): replicate free runs and pair sweeps
of the reference bodies, of the candidate bodies (``--physics``) and of a second set of
reference replicates (the null), compared by :mod:`coroboree.method.equivalence`.

Every run is a stored job (record-free with a replicate number, pair, pair-sweep), so an
interrupted check resumes where it stopped.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from coroboree.config import ExperimentConfig
from coroboree.errors import CoroError
from coroboree.method import equivalence
from coroboree.method.statistics import analysis
from coroboree.pipeline import plan
from coroboree.pipeline.bench.frames import with_physics
from coroboree.pipeline.jobs import SILENT, Job, Progress, run_jobs
from coroboree.pipeline.social.freerun import FreeRuns, compute_free, free_runs
from coroboree.pipeline.social.sweeps import run_gathering
from coroboree.robot.morphology import MORPHOLOGY_NAMES
from coroboree.robot.robot import Robot
from coroboree.store import schemas
from coroboree.store.store import Store
from coroboree.study.paper import PAPER_GAMMA


@dataclass(frozen=True)
class GaitCheckResult:
    """``coro bench gaits``: the check of the candidate and the null (two independent sets of
    reference replicates), and what they compared."""

    check: equivalence.Equivalence
    null: equivalence.Equivalence
    physics: dict[str, dict[str, Any]]
    pair_robots: tuple[str, ...]
    gamma: float
    reference: equivalence.Runs

    @property
    def within_noise(self) -> bool:
        """The verdict: the candidate keeps the gaits (``coro bench gaits`` exits 3 if not)."""
        return self.check.within_noise(self.null)

    def to_dict(self) -> dict[str, Any]:
        """``coro bench gaits --json``: the settings, what was compared, the verdict, then the
        candidate's check and the null's (non-finite numbers as null)."""
        return {
            "physics": self.physics,
            "replicates": self.check.replicates,
            "robots": len(self.check.robots),
            "pair_robots": list(self.pair_robots),
            "gamma": self.gamma,
            "pairs_per_sweep": [s["n_pairs"] for s in self.reference.sweeps],
            "within_noise": self.check.within_noise(self.null),
            "candidate": self.check.to_dict(),
            "null": self.null.to_dict(),
        }


def falls(store: Store, free: FreeRuns) -> list[str]:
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


def replicate_runs(
    cfg: ExperimentConfig,
    store: Store,
    robots: list[Robot],
    replicates: range,
    pair_ids: list[str],
    gamma: float,
    label: str,
    progress: Progress,
) -> equivalence.Runs:
    """Free runs of ``robots`` and a pair sweep of ``pair_ids`` on each replicate's free runs."""
    from coroboree.pipeline.social.pairs import compute_pair, compute_sweep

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
        planned.append(
            plan.pair_specs(cfg, fr, gamma, thinning=plan.teacher_thinning(cfg, store, fr))
        )
    jobs = [Job(p.spec, compute_pair, p.label) for ps in planned for p in ps]
    run_jobs(
        store, jobs, cfg.runner, f"pairs Γ={gamma:g}, {label}", retry_failed=True, progress=progress
    )
    sweeps = []
    for ps in planned:
        spec = plan.sweep_for(cfg, gamma, ps)
        rec = run_gathering(
            store, cfg.runner, Job(spec, compute_sweep, f"sweep Γ={gamma:g}"), "sweep"
        )
        if rec is None:
            raise CoroError(f"a pair sweep of the {label} did not complete (see 'coro status')")
        sweeps.append(analysis.sweep_statistics(store.read_table(rec, "pairs").to_pandas()))
    return equivalence.Runs(
        tuple(f.summaries for f in frees),
        tuple(tuple(falls(store, f)) for f in frees),
        tuple(sweeps),
    )


def candidate_bodies(
    cfg: ExperimentConfig, physics: dict[str, dict[str, Any]], replicates: int
) -> ExperimentConfig:
    """The config the check's candidate side runs (``cfg`` with the ``physics`` overrides),
    after the checks of the request: at least one replicate, one set of bodies."""
    if replicates < 1:
        raise CoroError(f"--replicates must be at least 1, got {replicates}")
    if plan.split_bodies(cfg):
        raise CoroError(
            "the gait check compares one set of bodies: this config puts teachers on other bodies"
        )
    return with_physics(cfg, physics)


def gait_check(
    cfg: ExperimentConfig,
    store: Store,
    physics: dict[str, dict[str, Any]],
    study: FreeRuns,
    gamma: float = PAPER_GAMMA,
    replicates: int = 3,
    per_morphology: int = 5,
    progress: Progress = SILENT,
) -> GaitCheckResult:
    """Is ``cfg``'s bodies with the ``physics`` overrides gait-equivalent to ``cfg``'s bodies?

    ``study``: the record-free runs of the study's 36 robots on ``cfg``'s bodies (which of them
    step). Both sides run ``replicates`` free runs of the 36 and, on each, a pair sweep at
    ``gamma`` of the first ``per_morphology`` robots of each morphology that step on the
    reference bodies (90 pairs with 5); a third set of reference replicates gives the null."""
    candidate = candidate_bodies(cfg, physics, replicates)
    robots = list(study.robots)
    chosen: list[str] = []
    for m in MORPHOLOGY_NAMES:
        chosen += [r.robot_id for r in study.stepping if r.morphology == m][:per_morphology]
    reps = range(replicates)
    ref = replicate_runs(cfg, store, robots, reps, chosen, gamma, "reference", progress)
    new = replicate_runs(candidate, store, robots, reps, chosen, gamma, "candidate", progress)
    null_reps = range(replicates, 2 * replicates)
    null = replicate_runs(cfg, store, robots, null_reps, chosen, gamma, "null", progress)
    morph = {r.robot_id: r.morphology for r in robots}
    return GaitCheckResult(
        equivalence.compare(morph, ref, new),
        equivalence.compare(morph, ref, null),
        physics,
        tuple(chosen),
        gamma,
        ref,
    )
