"""chain and society-round jobs: transmission chains and robot societies as content-addressed jobs.

Every learning is an ordinary pair job run with ``keep_learned`` (its learned
gait stored as table ``learned_signal``), whose teacher input is either a
record-free job (a free gait) or the pair job of the previous learning
(``teacher_source = "learned"``). So link k's key depends on link k−1's key,
and a killed chain resumes at its first missing link.

A ``chain`` job gathers one chain's links (inputs: the origin's record-free
job and the link pair jobs) into the per-link measures; a ``society-round`` job
is the society's state after round r (inputs: the previous round's job and this
round's pair jobs; round 0: the members' record-free jobs).
"""

from __future__ import annotations

from collections import Counter
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
import pyarrow as pa

from coroboree.errors import CoroError
from coroboree.method import analysis, culture, metrics
from coroboree.method.social import ProtocolParams, teacher_input
from coroboree.pipeline.freerun import FreeRuns, job_robot, load_free
from coroboree.pipeline.jobs import Job, Progress, RunReport, run_jobs
from coroboree.pipeline.pairs import compute_pair, pair_spec
from coroboree.pipeline.teachers import (
    FREE,
    LEARNED,
    SOUND,
    has_learned_gait,
    load_teacher,
    teacher_record,
)
from coroboree.robot.control.params import FRAME_SECONDS
from coroboree.robot.robot import Robot
from coroboree.store import schemas
from coroboree.store.store import JobRecord, JobSpec, Store, job_spec

# --- what every learning of a chain or society is -----------------------------------------------


def learning_spec(
    teacher_id: str,
    teacher_source: str,
    teacher_key: str,
    learner_id: str,
    learner_key: str,
    protocol: ProtocolParams,
    d_window: str,
    stage_seed: int | None,
) -> JobSpec:
    """The pair job of one learning: its learned gait is kept, so it can teach in turn."""
    label = teacher_id if teacher_source == FREE else f"{teacher_id} (learned)"
    return pair_spec(
        label,
        teacher_key,
        learner_id,
        learner_key,
        protocol,
        d_window,
        stage_seed=stage_seed,
        teacher_source=teacher_source,
        keep_learned=True,
    )


def pair_success(row: dict[str, Any]) -> bool:
    """The study's success of the learned stage, d(x_L, x_F) > d(x_L, z_T) (False without one)."""
    return analysis.row_success(row, "learn") is True


def _decay(rec: JobRecord) -> float:
    """The filter decay γ of a record-free job's robot."""
    spec = job_robot(rec.params).spec()
    return spec.filter.decay if spec.filter is not None else 0.0


def _free_signal(store: Store, rec: JobRecord) -> tuple[np.ndarray, dict[str, Any]]:
    """x_F of a record-free job: its step train low-passed with its robot's filter decay."""
    free = load_free(store, rec)
    return metrics.lowpass(free.z_raw, metrics.frame_decay(_decay(rec))), free.summary


# --- chains -----------------------------------------------------------------------------------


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


def compute_chain(spec: JobSpec, store: Store) -> dict[str, pa.Table]:
    """Per link: success, distances to the original rhythm, to its teacher and to its own free
    gait, the null (its free gait against the original), periods."""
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
    rows = []
    names = sorted(k for k in spec.inputs if k.startswith("link"))
    for k, name in enumerate(names, start=1):
        rec = store.record(schemas.PAIR.name, spec.inputs[name])
        if rec is None:
            raise RuntimeError(f"link {k} ({spec.inputs[name][:12]}) is not done")
        row = store.read_table(rec, "pair").to_pylist()[0]
        learner_rec = store.record(schemas.RECORD_FREE.name, rec.ingredients["inputs"]["learner"])
        if learner_rec is None:
            raise RuntimeError(f"the free run of link {k}'s learner is not in the store")
        x_f, free_summary = _free_signal(store, learner_rec)
        z0 = teacher_input(origin.z_raw, _decay(learner_rec))  # as this learner would hear it
        d_origin = None
        if has_learned_gait(rec):
            x_l = store.read_table(rec, "learned_signal")["x_learned"].to_numpy()
            d_origin = metrics.d_metric(x_l, z0, t0, window)
        rows.append(
            {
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
                "d_free_origin": metrics.d_metric(x_f, z0, t0, window),
                "d_teacher": row["d_learn_target"],
                "d_free": row["d_learn_free"],
                "learn_period_s": row["learn_period"],
                "learn_stability": row["learn_stability"],
                "origin_period_s": origin_period,
                "learner_free_period_s": free_summary["period_s"],
            }
        )
    return {"links": schemas.table_from_rows(rows, schemas.CHAIN_LINKS)}


# --- societies --------------------------------------------------------------------------------


def round_spec(round_index: int, settings: dict[str, Any], inputs: dict[str, str]) -> JobSpec:
    """The society-round job of round ``round_index`` (0: the members' free runs)."""
    return job_spec(schemas.SOCIETY_ROUND, {"round": round_index, **settings}, inputs)


def read_state(store: Store, rec: JobRecord) -> list[culture.Gait]:
    """A society-round job's state as gaits, in member order."""
    fields = culture.Gait.__dataclass_fields__
    return [
        culture.Gait(**{k: v for k, v in row.items() if k in fields})
        for row in store.read_table(rec, "state").to_pylist()
    ]


def _state_table(
    round_index: int,
    state: list[culture.Gait],
    morphologies: list[str],
    teachers: list[str] | None = None,
    outcomes: list[culture.Outcome] | None = None,
) -> pa.Table:
    """The state rows of a round; ``teachers`` (ids) and ``outcomes``: what each member did
    this round (None in round 0)."""
    rows = []
    for i, g in enumerate(state):
        row = {**asdict(g), "round": round_index, "morphology": morphologies[i]}
        if teachers is not None and outcomes is not None:
            row.update(
                learned_from=teachers[i], pair_key=outcomes[i].pair_key, success=outcomes[i].success
            )
        rows.append(row)
    return schemas.table_from_rows(rows, schemas.SOCIETY_STATE)


def _gait_signal(store: Store, gait: culture.Gait) -> np.ndarray:
    if gait.source == "own":
        rec = store.record(schemas.RECORD_FREE.name, gait.gait_key)
        if rec is None:
            raise RuntimeError(f"the free run {gait.gait_key[:12]} is not in the store")
        return _free_signal(store, rec)[0]
    rec = store.record(schemas.PAIR.name, gait.gait_key)
    if rec is None or not has_learned_gait(rec):
        raise RuntimeError(f"the learned gait {gait.gait_key[:12]} is not in the store")
    return store.read_table(rec, "learned_signal")["x_learned"].to_numpy()


def _summary(
    store: Store,
    round_index: int,
    state: list[culture.Gait],
    outcomes: list[culture.Outcome] | None,
    settings: dict[str, Any],
) -> pa.Table:
    window = metrics.D_WINDOWS[settings["d_window"]]
    signals = [_gait_signal(store, g) for g in state]
    periods = [
        int(round(g.period_s / FRAME_SECONDS)) if np.isfinite(g.period_s) else 1 for g in state
    ]
    origins = Counter(g.origin for g in state)
    top, size = sorted(origins.items(), key=lambda kv: (-kv[1], kv[0]))[0]
    row = {
        "round": round_index,
        "robots": len(state),
        "period_clusters": culture.period_clusters(
            [g.period_s for g in state], settings["period_tolerance"]
        ),
        "mean_pairwise_d": culture.mean_pairwise_d(signals, periods, window),
        "adopted": sum(g.source == "learned" for g in state),
        "successes": sum(o.success for o in outcomes) if outcomes else 0,
        "largest_origin": top,
        "largest_size": size,
    }
    return schemas.table_from_rows([row], schemas.SOCIETY_SUMMARY)


def compute_round(spec: JobSpec, store: Store) -> dict[str, pa.Table]:
    """Round 0: every member with its own free gait. Round r: the previous state, every member's
    learning of this round (from the teacher the seeded rule picks), then the adoptions."""
    r = int(spec.params["round"])
    members = list(spec.params["members"])
    morphologies = list(spec.params["morphologies"])
    if r == 0:
        state = []
        for i, robot in enumerate(members):
            key = spec.inputs[f"robot{i:03d}"]
            rec = store.record(schemas.RECORD_FREE.name, key)
            if rec is None:
                raise RuntimeError(f"the free run of {robot} is not in the store")
            s = load_free(store, rec).summary
            state.append(
                culture.Gait(robot, "own", key, "", robot, 0, 0, s["period_s"], s["stability"])
            )
        return {
            "state": _state_table(0, state, morphologies, None, None),
            "summary": _summary(store, 0, state, None, spec.params),
        }
    prev = store.record(schemas.SOCIETY_ROUND.name, spec.inputs["previous"])
    if prev is None:
        raise RuntimeError("the previous round is not in the store")
    before = read_state(store, prev)
    graph = culture.neighbours(
        len(members), spec.params["topology"], spec.params["degree"], spec.params["seed"]
    )
    teachers = culture.choose_teachers(graph, spec.params["seed"], r)
    outcomes = []
    for i in range(len(members)):
        rec = store.record(schemas.PAIR.name, spec.inputs[f"pair{i:03d}"])
        if rec is None:
            raise RuntimeError(f"the learning of {members[i]} in round {r} is not done")
        row = store.read_table(rec, "pair").to_pylist()[0]
        ok = has_learned_gait(rec) and pair_success(row)
        outcomes.append(culture.Outcome(rec.key, ok, row["learn_period"], row["learn_stability"]))
    after = culture.next_state(before, teachers, outcomes, r)
    return {
        "state": _state_table(r, after, morphologies, [members[t] for t in teachers], outcomes),
        "summary": _summary(store, r, after, outcomes, spec.params),
    }


def round_learnings(
    state: list[culture.Gait],
    teachers: list[int],
    learner_keys: list[str],
    protocol: ProtocolParams,
    d_window: str,
    stage_seeds: list[int | None],
) -> list[JobSpec]:
    """The pair jobs of one round: member i learns member ``teachers[i]``'s current gait."""
    out = []
    for i, t in enumerate(teachers):
        g = state[t]
        source = FREE if g.source == "own" else LEARNED
        out.append(
            learning_spec(
                g.robot,
                source,
                g.gait_key,
                state[i].robot,
                learner_keys[i],
                protocol,
                d_window,
                stage_seeds[i],
            )
        )
    return out


# --- running them -------------------------------------------------------------------------------


@dataclass(frozen=True)
class ChainRun:
    """What ``coro chain`` did: per chain its job key (None if a link failed), links run,
    links found done, failures."""

    chains: tuple[culture.ChainPlan, ...]
    keys: tuple[str | None, ...]
    reports: tuple[RunReport, ...]
    broken: int


def run_chains(
    cfg: Any,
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
    from coroboree.pipeline import plan as planning
    from coroboree.pipeline.sound import sound_stage_seed

    cc = cfg.chain
    protocol = planning.protocol_for(cfg, cc.gamma)
    robots = {r.robot_id: r for r in free.robots}
    origin_source = FREE if sound_key is None else SOUND

    def origin_key(p: culture.ChainPlan) -> str:
        return teachers.keys[p.teacher] if sound_key is None else sound_key

    prev: dict[int, tuple[str, str, str]] = {
        p.index: (origin_source, origin_key(p), p.teacher) for p in plans
    }
    links: dict[int, list[str]] = {p.index: [] for p in plans}
    alive = {p.index for p in plans}
    failed: set[int] = set()
    reports = []
    for k in range(cc.length):
        jobs = []
        for p in plans:
            if p.index not in alive:
                continue
            source, tkey, tid = prev[p.index]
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
        for index, job in jobs:
            rec = store.record(job.spec.kind, job.spec.key)
            if rec is None:  # the pair failed: the chain stops here, without a chain job
                alive.discard(index)
                failed.add(index)
                continue
            links[index].append(rec.key)
            if has_learned_gait(rec):
                prev[index] = (LEARNED, rec.key, job.spec.params["learner_id"])
            else:  # the feedback stage did not run: the chain is broken at this link
                alive.discard(index)
    settings = chain_settings(cfg)
    chain_jobs = [
        Job(
            chain_spec(p, origin_key(p), links[p.index], settings, origin_source),
            compute_chain,
            f"chain {p.index}",
            {"config": cfg.name},
        )
        for p in plans
        if p.index not in failed
    ]
    reports.append(run_jobs(store, chain_jobs, cfg.runner, "chains", progress=progress))
    keys = []
    jobs_by_index = {int(j.spec.params["index"]): j for j in chain_jobs}
    for p in plans:
        job = jobs_by_index.get(p.index)
        keys.append(job.spec.key if job and store.status(job.spec) == "done" else None)
    broken = sum(len(links[p.index]) < cc.length for p in plans if p.index not in failed)
    return ChainRun(tuple(plans), tuple(keys), tuple(reports), broken)


def chain_settings(cfg: Any) -> dict[str, Any]:
    """What a chain job's measures depend on besides its plan and its inputs."""
    from coroboree.pipeline import plan as planning

    return {
        "length": cfg.chain.length,
        "protocol": asdict(planning.protocol_for(cfg, cfg.chain.gamma)),
        "d_window": cfg.protocol.d_window,
    }


@dataclass(frozen=True)
class SocietyRun:
    """What ``coro society`` did: the round jobs' keys (round 0 first) and the pair reports."""

    members: tuple[str, ...]
    rounds: tuple[str, ...]
    reports: tuple[RunReport, ...]


def society_settings(cfg: Any, members: list[str], morphologies: list[str]) -> dict[str, Any]:
    """The parameters every round job of a society shares."""
    from coroboree.pipeline import plan as planning

    sc = cfg.society
    return {
        "members": members,
        "morphologies": morphologies,
        "topology": sc.topology,
        "degree": sc.degree,
        "seed": sc.seed,
        "period_tolerance": sc.period_tolerance,
        "protocol": asdict(planning.protocol_for(cfg, sc.gamma)),
        "d_window": cfg.protocol.d_window,
    }


def run_society(
    cfg: Any,
    store: Store,
    members: list[Robot],
    free: FreeRuns,
    retry_failed: bool,
    progress: Progress,
) -> SocietyRun:
    """Round 0 from the members' free runs, then round after round: every member's learning
    of the round in one batch on the workers, then the round job."""
    from coroboree.pipeline import plan as planning

    sc = cfg.society
    ids = [r.robot_id for r in members]
    settings = society_settings(cfg, ids, [r.morphology for r in members])
    protocol = ProtocolParams(**settings["protocol"])
    learner_keys = [free.keys[i] for i in ids]
    graph = culture.neighbours(len(ids), sc.topology, sc.degree, sc.seed)
    spec = round_spec(0, settings, {f"robot{i:03d}": k for i, k in enumerate(learner_keys)})
    reports = [run_jobs(store, [Job(spec, compute_round, "round 0")], cfg.runner, "round 0")]
    keys = [spec.key]
    for r in range(1, sc.rounds + 1):
        rec = store.record(schemas.SOCIETY_ROUND.name, keys[-1])
        if rec is None:
            raise CoroError(
                f"society round {r - 1} failed: {store.failure_message(spec) or 'not stored'}"
            )
        state = read_state(store, rec)
        teachers = culture.choose_teachers(graph, sc.seed, r)
        seeds = [
            planning.stage_seed(cfg, members[t], members[i], (state[t].gait_key, learner_keys[i]))
            for i, t in enumerate(teachers)
        ]
        specs = round_learnings(
            state, teachers, learner_keys, protocol, cfg.protocol.d_window, seeds
        )
        jobs = [
            Job(s, compute_pair, f"round {r}: {ids[teachers[i]]}->{ids[i]}")
            for i, s in enumerate(specs)
        ]
        rep = run_jobs(store, jobs, cfg.runner, f"round {r}/{sc.rounds}", retry_failed, progress)
        reports.append(rep)
        if rep.failed or rep.skipped_failed:
            label, key, err = (rep.failed + rep.skipped_failed)[0]
            raise CoroError(f"round {r}: the learning {label} ({key[:12]}) failed: {err}")
        inputs = {"previous": keys[-1], **{f"pair{i:03d}": s.key for i, s in enumerate(specs)}}
        spec = round_spec(r, settings, inputs)
        run_jobs(
            store,
            [Job(spec, compute_round, f"round {r}", {"config": cfg.name})],
            cfg.runner,
            "round",
        )
        keys.append(spec.key)
    if store.record(schemas.SOCIETY_ROUND.name, keys[-1]) is None:
        raise CoroError(f"the last society round failed: {store.failure_message(spec)}")
    return SocietyRun(tuple(ids), tuple(keys), tuple(reports))
