"""Robot societies as jobs (``coro society``): one ``society-round`` job per round.

Round 0's inputs are the members' record-free jobs; round r's the previous round's job and
this round's learnings (pair jobs that keep their learned gaits). A round's state is each
member's current gait; its summary the society's diversity (periods in s).
"""

from __future__ import annotations

from collections import Counter
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
import pyarrow as pa

from coroboree.config import ExperimentConfig
from coroboree.errors import CoroError
from coroboree.method import culture, metrics
from coroboree.method.social import ProtocolParams
from coroboree.pipeline.culture.learning import free_signal, learning_spec, pair_success
from coroboree.pipeline.jobs import Job, Progress, RunReport, run_jobs
from coroboree.pipeline.social.freerun import FreeRuns, load_free
from coroboree.pipeline.social.pairs import compute_pair
from coroboree.pipeline.social.sweeps import run_pairs_then_gather
from coroboree.pipeline.social.teachers import FREE, LEARNED, has_learned_gait
from coroboree.robot.control.params import FRAME_SECONDS
from coroboree.robot.robot import Robot
from coroboree.store import schemas
from coroboree.store.store import JobRecord, JobSpec, Store, job_spec

# --- the round job ------------------------------------------------------------------------------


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
    """A member's current gait as a signal: x_F of its free run, or x_L of its learning."""
    if gait.source == "own":
        rec = store.record(schemas.RECORD_FREE.name, gait.gait_key)
        if rec is None:
            raise RuntimeError(f"the free run {gait.gait_key[:12]} is not in the store")
        return free_signal(store, rec)[0]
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
    """The society's diversity after a round: period clusters, mean pairwise d, adoptions,
    successes and the most widespread lineage."""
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


def _first_round(spec: JobSpec, store: Store) -> dict[str, pa.Table]:
    """Round 0: every member with its own free gait."""
    members = list(spec.params["members"])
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
        "state": _state_table(0, state, list(spec.params["morphologies"]), None, None),
        "summary": _summary(store, 0, state, None, spec.params),
    }


def compute_round(spec: JobSpec, store: Store) -> dict[str, pa.Table]:
    """Round 0: every member with its own free gait. Round r: the previous state, every member's
    learning of this round (from the teacher the seeded rule picks), then the adoptions."""
    r = int(spec.params["round"])
    if r == 0:
        return _first_round(spec, store)
    members = list(spec.params["members"])
    morphologies = list(spec.params["morphologies"])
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


def society_settings(
    cfg: ExperimentConfig, members: list[str], morphologies: list[str]
) -> dict[str, Any]:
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
        "protocol": planning.protocol_for(cfg, sc.gamma).key_params(),
        "d_window": cfg.protocol.d_window,
    }


# --- running the rounds -------------------------------------------------------------------------


@dataclass(frozen=True)
class SocietyRun:
    """What ``coro society`` did: the round jobs' keys (round 0 first) and the pair reports."""

    members: tuple[str, ...]
    rounds: tuple[str, ...]
    reports: tuple[RunReport, ...]


def _learnings(
    cfg: ExperimentConfig,
    members: list[Robot],
    state: list[culture.Gait],
    teachers: list[int],
    learner_keys: list[str],
    protocol: ProtocolParams,
) -> list[JobSpec]:
    """Round r's pair jobs, each with its stage seed (from the teacher's current gait)."""
    from coroboree.pipeline import plan as planning

    seeds = [
        planning.stage_seed(cfg, members[t], members[i], (state[t].gait_key, learner_keys[i]))
        for i, t in enumerate(teachers)
    ]
    return round_learnings(state, teachers, learner_keys, protocol, cfg.protocol.d_window, seeds)


def run_society(
    cfg: ExperimentConfig,
    store: Store,
    members: list[Robot],
    free: FreeRuns,
    retry_failed: bool,
    progress: Progress,
) -> SocietyRun:
    """Round 0 from the members' free runs, then round after round: every member's learning
    of the round in one batch on the workers, then the round job."""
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
        specs = _learnings(cfg, members, state, teachers, learner_keys, protocol)
        jobs = [
            Job(s, compute_pair, f"round {r}: {ids[teachers[i]]}->{ids[i]}")
            for i, s in enumerate(specs)
        ]
        inputs = {"previous": keys[-1], **{f"pair{i:03d}": s.key for i, s in enumerate(specs)}}
        spec = round_spec(r, settings, inputs)
        gathering = Job(spec, compute_round, f"round {r}", {"config": cfg.name})
        run = run_pairs_then_gather(
            store,
            cfg.runner,
            jobs,
            lambda job=gathering: job,
            f"round {r}/{sc.rounds}",
            "round",
            retry_failed,
            progress,
        )
        reports.append(run.report)
        if not run.report.ok:
            label, key, err = (run.report.failed + run.report.skipped_failed)[0]
            raise CoroError(f"round {r}: the learning {label} ({key[:12]}) failed: {err}")
        keys.append(spec.key)
    if store.record(schemas.SOCIETY_ROUND.name, keys[-1]) is None:
        raise CoroError(f"the last society round failed: {store.failure_message(spec)}")
    return SocietyRun(tuple(ids), tuple(keys), tuple(reports))


__all__ = [
    "SocietyRun",
    "compute_round",
    "read_state",
    "round_learnings",
    "round_spec",
    "society_settings",
    "run_society",
]
