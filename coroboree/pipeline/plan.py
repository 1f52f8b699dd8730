"""Which jobs a config implies: the specs of each stage (``coroboree.pipeline.stages`` puts
them in the graph that run, status and dag read) and the one pair spec ``coro pairs`` and
``coro learn`` share.

Later specs can only be made once their inputs are done (the robots selected by evolution,
the free runs that say which robots step), so each function plans as far as the store lets
it be known.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from coroboree.errors import CoroError
from coroboree.method.social import ProtocolParams
from coroboree.pipeline.evolution import jobs as evo
from coroboree.pipeline.social.freerun import FreeRuns, FreeRunSettings, free_spec
from coroboree.pipeline.social.pairs import pair_spec, sweep_spec
from coroboree.robot.morphology import MORPHOLOGY_NAMES
from coroboree.robot.robot import Robot, robot_from_genes
from coroboree.seeds import derive_seed
from coroboree.store.store import JobSpec, Store

if TYPE_CHECKING:
    from coroboree.config import ExperimentConfig


@dataclass(frozen=True)
class EvolutionPlan:
    """The evolution jobs of a config; later stages only where their inputs are done."""

    evolve: tuple[JobSpec, ...]
    reevaluate: tuple[JobSpec, ...]
    select: tuple[JobSpec, ...]
    filters: tuple[JobSpec, ...]
    robots: JobSpec | None
    excluded: tuple[str, ...]  # selected robots without a free gait (no filter evolved)


def evolution_plan(cfg: ExperimentConfig, store: Store) -> EvolutionPlan:
    """evolve → reevaluate → select for every morphology and run; filters once selected."""
    evolve = [
        evo.evolve_spec(cfg, m, r) for m in evo.MORPHS for r in range(1, cfg.evolution.runs + 1)
    ]
    reeval = [evo.reevaluate_spec(cfg, e) for e in evolve]
    select = [evo.select_spec(cfg, r) for r in reeval]
    filters, excluded, all_selected = [], [], True
    for s in select:
        rec = store.record(s.kind, s.key)
        if rec is None:
            all_selected = False
            continue
        for row in store.read_table(rec, "selected").to_pylist():
            if row["free_period_s"] > 0:
                filters.append(evo.filter_spec(cfg, s, row))
            else:
                excluded.append(row["robot_id"])
    robots = None
    if all_selected:
        robots = evo.robots_spec(
            [s.key for s in select], {f.params["robot_id"]: f.key for f in filters}
        )
    return EvolutionPlan(
        tuple(evolve), tuple(reeval), tuple(select), tuple(filters), robots, tuple(excluded)
    )


def evolved_robots(cfg: ExperimentConfig, store: Store) -> list[Robot] | None:
    """This config's evolved robot set, or None while its robots job is not done."""
    plan = evolution_plan(cfg, store)
    rec = store.record(plan.robots.kind, plan.robots.key) if plan.robots is not None else None
    if rec is None:
        return None
    rows = store.read_table(rec, "robots").to_pylist()
    return [
        robot_from_genes(r["robot_id"], r["morphology"], r["cpg_body"], r["filter"], "evolved")
        for r in rows
    ]


def free_settings(cfg: ExperimentConfig) -> FreeRunSettings:
    return FreeRunSettings(seconds=cfg.protocol.seconds, drive=cfg.protocol.drive)


def free_specs(
    cfg: ExperimentConfig, robots: list[Robot], teachers: bool = False, replicate: int = 0
) -> dict[str, JobSpec]:
    """The record-free job of every robot (by id), on the config's bodies (or, for
    ``teachers``, on the teachers' bodies: the same unless ``teacher_bodies_from`` is set);
    ``replicate`` > 0: the replicate runs with other seeds."""
    settings = free_settings(cfg)
    body = cfg.teacher_body if teachers else cfg.body
    return {r.robot_id: free_spec(r, settings, body(r.morphology), replicate) for r in robots}


def split_bodies(cfg: ExperimentConfig) -> bool:
    """Whether teachers and learners run on different bodies (an ablation)."""
    return bool(cfg.teacher_bodies_from)


def protocol_for(
    cfg: ExperimentConfig, gamma: float, learned_stage: str | None = None
) -> ProtocolParams:
    """The protocol constants of a config at one Γ, with one of its learned-stage variants
    (default: the first it lists)."""
    p = cfg.protocol
    try:
        return ProtocolParams(
            n_frames=p.n_frames,
            gamma=gamma,
            homeostasis=p.homeostasis,
            drive=p.drive,
            stage_seeds=p.stage_seeds,
            period=p.period,
            learned_stage=learned_stage or p.learned_stages[0],
        )
    except ValueError as exc:
        raise CoroError(str(exc)) from None


def study_index(robot: Robot) -> int | None:
    """A study robot's place in the study's list of 36 (quadrupeds 0–17, hexapods 18–35)."""
    if robot.origin != "legacy":
        return None
    morph, _, number = robot.robot_id.partition("_")
    if morph not in MORPHOLOGY_NAMES or not number.isdigit():
        return None
    return int(number) + (18 if morph == "hex" else 0)


#: Replicate k > 0 of a sweep of the study's robots adds k times this to the authors' stage seeds.
REPLICATE_SEED_OFFSET = 100_000


def stage_seed(
    cfg: ExperimentConfig,
    teacher: Robot,
    learner: Robot,
    keys: tuple[str, str],
    replicate: int = 0,
) -> int | None:
    """The seed of a pair's sync, weight-learning and self-sync stages (None: the learner's own).

    With ``stage_seeds = "pair"``: the authors' 333 + 36·teacher + 2·learner for two of the
    study's robots (their indices in its list); for other robots a seed derived from the
    two free-run keys. Replicate k > 0 (``[protocol] replicates``) has stage seeds of its own:
    the authors' plus k·:data:`REPLICATE_SEED_OFFSET`, else derived from k and the two keys
    (also under ``stage_seeds = "learner"``, whose replicate 0 restarts from the learner's seed).
    """
    ti, li = study_index(teacher), study_index(learner)
    if cfg.protocol.stage_seeds != "pair":
        return derive_seed(replicate, "stages", *keys) if replicate else None
    if ti is not None and li is not None:
        return 333 + 36 * ti + 2 * li + REPLICATE_SEED_OFFSET * replicate
    return derive_seed(replicate, "stages", *keys)


def replicates(cfg: ExperimentConfig) -> range:
    """The replicate indices of every sweep of a config (0 alone unless it asks for more)."""
    return range(cfg.protocol.replicates)


def teacher_thinning(
    cfg: ExperimentConfig, store: Store, teachers: FreeRuns
) -> dict[str, float] | None:
    """Per morphology the probability of keeping a teacher's step event (``teacher_signal =
    "thinned"``): the study's median mean input of that morphology's kept teachers over ours
    (capped at 1), or None for the signals as recorded."""
    if cfg.protocol.teacher_signal != "thinned":
        return None
    from coroboree.pipeline.legacy_import import study_robot_ids, study_teacher_inputs

    published, kept = study_teacher_inputs(store), study_robot_ids(store)
    if published is None or kept is None:
        raise CoroError(
            "thinned teacher signals are fitted to the study's mean inputs: "
            f"its published data is not in the store {store.root} (run 'coro import-legacy')"
        )
    out = {}
    for morph in sorted({r.morphology for r in teachers.stepping}):
        study = [published[r] for r in kept if r.startswith(morph + "_")]
        ours = [
            teachers.summaries[r.robot_id]["mean_input"]
            for r in teachers.stepping
            if r.morphology == morph
        ]
        out[morph] = float(min(1.0, np.median(study) / np.median(ours)))
    return out


@dataclass(frozen=True)
class PairJobSpec:
    """A planned pair job and its label (``teacher->learner``)."""

    spec: JobSpec
    label: str


def sweep_robots(teachers: FreeRuns, learners: FreeRuns) -> list[Robot]:
    """The robots of a sweep: those that step as teachers and whose free run as learners is done."""
    return [r for r in teachers.stepping if r.robot_id in learners.summaries]


def pair_job(
    cfg: ExperimentConfig,
    teacher: Robot,
    learner: Robot,
    keys: tuple[str, str],
    protocol: ProtocolParams,
    thinning: dict[str, float] | None = None,
    replicate: int = 0,
) -> PairJobSpec:
    """The pair job of one teacher and learner (``coro pairs`` and ``coro learn`` alike).

    keys: the teacher's and the learner's record-free keys; thinning: the probability
    per teacher morphology (``teacher_thinning``; None: the signal as recorded); replicate:
    the sweep's replicate (its stage seeds, :func:`stage_seed`).
    """
    signal = (
        {"rule": "as-recorded"}
        if thinning is None
        else {"rule": "thinned", "keep": thinning[teacher.morphology]}
    )
    spec = pair_spec(
        teacher.robot_id,
        keys[0],
        learner.robot_id,
        keys[1],
        protocol,
        cfg.protocol.d_window,
        stage_seed=stage_seed(cfg, teacher, learner, keys, replicate),
        teacher_signal=signal,
    )
    return PairJobSpec(spec, f"{teacher.robot_id}->{learner.robot_id}")


def pair_specs(
    cfg: ExperimentConfig,
    teachers: FreeRuns,
    gamma: float,
    learners: FreeRuns | None = None,
    thinning: dict[str, float] | None = None,
    learned_stage: str | None = None,
    replicate: int = 0,
) -> list[PairJobSpec]:
    """Every teacher × learner pair of the robots that step (teacher ≠ learner), in order.

    learners: the learners' free runs when they differ from the teachers'; thinning: the
    probability per teacher morphology (``teacher_thinning``); learned_stage: the
    variant of the self-sync stage (default: the config's first); replicate: the sweep's
    replicate (its pairs' stage seeds).
    """
    learners = learners or teachers
    protocol = protocol_for(cfg, gamma, learned_stage)
    robots = sweep_robots(teachers, learners)
    return [
        pair_job(
            cfg,
            t,
            learner,
            (teachers.keys[t.robot_id], learners.keys[learner.robot_id]),
            protocol,
            thinning,
            replicate,
        )
        for t in robots
        for learner in robots
        if t.robot_id != learner.robot_id
    ]


def sweep_for(
    cfg: ExperimentConfig, gamma: float, pairs: list[PairJobSpec], replicate: int = 0
) -> JobSpec:
    """The sweep job of one Γ's pair jobs (of replicate ``replicate``: its key names it when
    it is not 0, so replicate 0's key is the key of an unreplicated sweep)."""
    settings: dict[str, Any] = {
        "protocol": pairs[0].spec.params["protocol"],
        "d_window": cfg.protocol.d_window,
        "teacher_signal": cfg.protocol.teacher_signal,
    }
    if replicate:
        settings["replicate"] = replicate
    return sweep_spec(gamma, [p.spec.key for p in pairs], settings)


@dataclass(frozen=True)
class Stage:
    """One stage of a config's pipeline: the jobs known so far, and why more are not.

    branch: '' for a stage of the run; else the name of a branch that ``coro run`` does not
    need and runs not (``calibration``: the calibrate and pair-fit jobs, whose results the
    config reads from a shipped ``[bodies]`` file; their own commands run them).
    after: the stages whose results this stage's jobs are planned from or read, known before
    any job is (``coro dag`` draws these edges from the start)."""

    name: str
    specs: tuple[JobSpec, ...]
    note: str = ""
    branch: str = ""
    after: tuple[str, ...] = ()


#: The branch of the calibrate and pair-fit stages (``coro calibrate``, ``coro fit-pairs``).
CALIBRATION = "calibration"


def sweep_label(cfg: ExperimentConfig, gamma: float, learned_stage: str, replicate: int = 0) -> str:
    """'Γ=10', or 'Γ=10 floor' when the config compares learned-stage variants or runs one
    that is not the paper's; ' r1', ' r2', … for the replicates after the first."""
    at = (
        f"Γ={gamma:g}"
        if cfg.protocol.learned_stages == ("paper",)
        else f"Γ={gamma:g} {learned_stage}"
    )
    return f"{at} r{replicate}" if replicate else at
