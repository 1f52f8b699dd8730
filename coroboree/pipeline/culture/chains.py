"""Transmission chains as jobs (``coro chain``): link k is a learning of link k−1's learned
gait, and one ``chain`` job gathers a chain's links into per-link measures.

A ``chain`` job's inputs are the origin's record-free job (or a sound job) and the link pair
jobs; link k's key depends on link k−1's, so a killed chain resumes at its first missing link.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

import pyarrow as pa

from coroboree.config import ExperimentConfig
from coroboree.method import culture, metrics
from coroboree.method.social import ProtocolParams, teacher_input
from coroboree.method.statistics import analysis
from coroboree.pipeline.culture.learning import (
    filter_decay,
    free_signal,
    learning_spec,
    pair_success,
)
from coroboree.pipeline.jobs import Job, Progress, RunReport, run_jobs
from coroboree.pipeline.social.freerun import FreeRuns, load_free
from coroboree.pipeline.social.pairs import compute_pair
from coroboree.pipeline.social.teachers import (
    FREE,
    LEARNED,
    SOUND,
    Teacher,
    has_learned_gait,
    load_teacher,
    teacher_record,
)
from coroboree.store import schemas
from coroboree.store.store import JobSpec, Store, job_spec

# --- the chain job ------------------------------------------------------------------------------


def chain_spec(
    plan: culture.ChainPlan,
    origin_key: str,
    link_keys: list[str],
    settings: dict[str, Any],
    origin_source: str = FREE,
) -> JobSpec:
    """The chain job of one chain: its plan, its origin (a free run, or with ``origin_source =
    "sound"`` a sound job) and its links so far."""
    inputs = {"origin": origin_key, **{f"link{k + 1:02d}": key for k, key in enumerate(link_keys)}}
    params = {**asdict(plan), **settings}
    if origin_source != FREE:
        params["origin_source"] = origin_source
    return job_spec(schemas.CHAIN, params, inputs)


@dataclass(frozen=True)
class _Origin:
    """What every link of a chain is measured against: the original rhythm z_T,0, its period
    in frames (t0) and in s, and the d-window of the config."""

    teacher: Teacher
    t0: int
    period_s: float
    window: metrics.DWindow


def _origin(spec: JobSpec, store: Store) -> _Origin:
    source = spec.params.get("origin_source", FREE)
    as_teacher = {"protocol": spec.params["protocol"]}  # a sound's period uses its convention
    if source != FREE:
        as_teacher["teacher_source"] = source
    origin_rec = teacher_record(store, as_teacher, spec.inputs["origin"])
    protocol = ProtocolParams(**spec.params["protocol"])
    window = metrics.D_WINDOWS[spec.params["d_window"]]
    origin = load_teacher(store, as_teacher, spec.inputs["origin"])
    t0 = max(1, origin.period(protocol.period))
    if source == FREE:
        origin_period = load_free(store, origin_rec).summary["period_s"]
    else:  # a sound: its period as `coro listen` measures it
        origin_period = store.read_table(origin_rec, "summary").to_pylist()[0]["period_s"]
    return _Origin(origin, t0, origin_period, window)


def _link_row(spec: JobSpec, store: Store, k: int, key: str, o: _Origin) -> dict[str, Any]:
    """The measures of link ``k`` (pair job ``key``) of the chain ``spec``."""
    rec = store.record(schemas.PAIR.name, key)
    if rec is None:
        raise RuntimeError(f"link {k} ({key[:12]}) is not done")
    row = store.read_table(rec, "pair").to_pylist()[0]
    learner_rec = store.record(schemas.RECORD_FREE.name, rec.ingredients["inputs"]["learner"])
    if learner_rec is None:
        raise RuntimeError(f"the free run of link {k}'s learner is not in the store")
    x_f, free_summary = free_signal(store, learner_rec)
    z0 = teacher_input(o.teacher.z_raw, filter_decay(learner_rec))  # as this learner hears it
    d_origin = None
    if has_learned_gait(rec):
        x_l = store.read_table(rec, "learned_signal")["x_learned"].to_numpy()
        d_origin = metrics.d_metric(x_l, z0, o.t0, o.window)
    return {
        "chain": spec.params["index"],
        "link": k,
        "origin": spec.params["teacher"],
        "teacher": row["teacher"],
        "learner": row["learner"],
        "learner_morphology": row["learner_morphology"],
        "pair_key": rec.key,
        "status": "learned" if has_learned_gait(rec) else "broken",
        "success": pair_success(row),
        "sync_success": analysis.row_success(row, "sync") is True,
        "mean_feedback": row["mean_feedback"],
        "d_origin": d_origin,
        "d_free_origin": metrics.d_metric(x_f, z0, o.t0, o.window),
        "d_teacher": row["d_learn_target"],
        "d_free": row["d_learn_free"],
        "learn_period_s": row["learn_period"],
        "learn_stability": row["learn_stability"],
        "origin_period_s": o.period_s,
        "learner_free_period_s": free_summary["period_s"],
    }


def compute_chain(spec: JobSpec, store: Store) -> dict[str, pa.Table]:
    """Per link: success, distances to the original rhythm, to its teacher and to its own free
    gait, the null (its free gait against the original), periods."""
    origin = _origin(spec, store)
    names = sorted(k for k in spec.inputs if k.startswith("link"))
    rows = [
        _link_row(spec, store, k, spec.inputs[name], origin)
        for k, name in enumerate(names, start=1)
    ]
    return {"links": schemas.table_from_rows(rows, schemas.CHAIN_LINKS)}


def chain_settings(cfg: ExperimentConfig) -> dict[str, Any]:
    """What a chain job's measures depend on besides its plan and its inputs."""
    from coroboree.pipeline import plan as planning

    return {
        "length": cfg.chain.length,
        "protocol": planning.protocol_for(cfg, cfg.chain.gamma).key_params(),
        "d_window": cfg.protocol.d_window,
    }


# --- running the chains -------------------------------------------------------------------------


@dataclass(frozen=True)
class ChainRun:
    """What ``coro chain`` did: per chain its job key (None if a link failed), links run,
    links found done, failures."""

    chains: tuple[culture.ChainPlan, ...]
    keys: tuple[str | None, ...]
    reports: tuple[RunReport, ...]
    broken: int


@dataclass
class _Links:
    """The chains' progress while their links run: each chain's current teacher (source, key,
    id), its link keys so far, the chains still growing and those stopped by a failure."""

    teacher: dict[int, tuple[str, str, str]]
    keys: dict[int, list[str]]
    alive: set[int]
    failed: set[int]


def _link_jobs(
    cfg: ExperimentConfig, plans: list[culture.ChainPlan], k: int, links: _Links, free: FreeRuns
) -> list[tuple[int, Job]]:
    """The pair jobs of link ``k`` (from 0) of every chain still growing, by chain index."""
    from coroboree.pipeline import plan as planning
    from coroboree.pipeline.sound.jobs import sound_stage_seed

    protocol = planning.protocol_for(cfg, cfg.chain.gamma)
    robots = {r.robot_id: r for r in free.robots}
    jobs = []
    for p in plans:
        if p.index not in links.alive:
            continue
        source, tkey, tid = links.teacher[p.index]
        learner = p.learners[k]
        lkey = free.keys[learner]
        if source == SOUND:
            seed = sound_stage_seed(cfg.protocol.stage_seeds, tkey, lkey)
        else:
            seed = planning.stage_seed(cfg, robots[tid], robots[learner], (tkey, lkey))
        spec = learning_spec(
            tid, source, tkey, learner, lkey, protocol, cfg.protocol.d_window, seed
        )
        jobs.append((p.index, Job(spec, compute_pair, f"chain {p.index} link {k + 1}")))
    return jobs


def _follow(store: Store, jobs: list[tuple[int, Job]], links: _Links) -> None:
    """After a batch of links: each chain's next teacher, or where it stops."""
    for index, job in jobs:
        rec = store.record(job.spec.kind, job.spec.key)
        if rec is None:  # the pair failed: the chain stops here, without a chain job
            links.alive.discard(index)
            links.failed.add(index)
            continue
        links.keys[index].append(rec.key)
        if has_learned_gait(rec):
            links.teacher[index] = (LEARNED, rec.key, job.spec.params["learner_id"])
        else:  # the feedback stage did not run: the chain is broken at this link
            links.alive.discard(index)


def run_chains(
    cfg: ExperimentConfig,
    store: Store,
    plans: list[culture.ChainPlan],
    free: FreeRuns,
    teachers: FreeRuns,
    retry_failed: bool,
    progress: Progress,
    sound_key: str | None = None,
) -> ChainRun:
    """Run the chains link by link: link k of every chain still unbroken in one batch on the
    workers, then each chain's chain job. ``sound_key``: the chains start from that sound job
    (their plans' teacher is its name) instead of a robot's free run."""
    cc = cfg.chain
    origin_source = FREE if sound_key is None else SOUND

    def origin_key(p: culture.ChainPlan) -> str:
        return teachers.keys[p.teacher] if sound_key is None else sound_key

    links = _Links(
        {p.index: (origin_source, origin_key(p), p.teacher) for p in plans},
        {p.index: [] for p in plans},
        {p.index for p in plans},
        set(),
    )
    reports = []
    for k in range(cc.length):
        jobs = _link_jobs(cfg, plans, k, links, free)
        if not jobs:
            break
        rep = run_jobs(
            store,
            [j for _, j in jobs],
            cfg.runner,
            f"chain links {k + 1}/{cc.length}",
            retry_failed=retry_failed,
            progress=progress,
        )
        reports.append(rep)
        _follow(store, jobs, links)
    settings = chain_settings(cfg)
    chain_jobs = [
        Job(
            chain_spec(p, origin_key(p), links.keys[p.index], settings, origin_source),
            compute_chain,
            f"chain {p.index}",
            {"config": cfg.name},
        )
        for p in plans
        if p.index not in links.failed
    ]
    reports.append(run_jobs(store, chain_jobs, cfg.runner, "chains", progress=progress))
    by_index = {int(j.spec.params["index"]): j for j in chain_jobs}
    keys = [
        job.spec.key
        if (job := by_index.get(p.index)) and store.status(job.spec) == "done"
        else None
        for p in plans
    ]
    broken = sum(len(links.keys[p.index]) < cc.length for p in plans if p.index not in links.failed)
    return ChainRun(tuple(plans), tuple(keys), tuple(reports), broken)


__all__ = ["ChainRun", "chain_settings", "chain_spec", "compute_chain", "run_chains"]
