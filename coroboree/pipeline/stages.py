"""Every stage of a config: the graph ``coro run`` executes and ``coro status``, ``coro dag`` and
``coro gc CONFIG`` list — the pipeline's stages as far as the store lets them be known, with a
config's calibration branch (calibrate, pair-fit) that ``coro run`` does not run.

The job specs themselves come from :mod:`coroboree.pipeline.plan`; this module puts them in
stages, in order, and says of each stage what is not yet known and why.
"""

from __future__ import annotations

from dataclasses import dataclass

from coroboree.config import ExperimentConfig
from coroboree.errors import CoroError
from coroboree.pipeline.analysis import analysis_spec
from coroboree.pipeline.plan import (
    CALIBRATION,
    Stage,
    evolution_plan,
    evolved_robots,
    free_specs,
    pair_specs,
    replicates,
    split_bodies,
    sweep_for,
    sweep_label,
    sweep_robots,
    teacher_thinning,
)
from coroboree.pipeline.robotsets import robots_in_store
from coroboree.pipeline.social.freerun import FreeRuns, free_runs
from coroboree.pipeline.social.pairs import telling_trace_jobs
from coroboree.robot.robot import Robot
from coroboree.store import schemas
from coroboree.store.store import JobSpec, Store


def config_stages(cfg: ExperimentConfig, store: Store) -> list[Stage]:
    """:func:`stages` with the pair-fit stage after the calibration (when the config fits)."""
    from coroboree.pipeline.calibration import pair_fit

    out = stages(cfg, store)
    fit = pair_fit.fit_stage(cfg, store)
    if fit is None:
        return out
    after = next((i + 1 for i, s in enumerate(out) if s.name == "calibrate"), 0)
    return [*out[:after], fit, *out[after:]]


def calibration_stage(cfg: ExperimentConfig, store: Store) -> Stage | None:
    """The config's calibrate jobs (``coro calibrate``), when it has a calibration space."""
    from coroboree.pipeline.calibration import jobs as cal

    if not any(cfg.calibration.space(m) for m in cal.MORPHS):
        return None
    robots = list(store.iter_records(schemas.LEGACY_ROBOTS.name))
    study = list(store.iter_records(schemas.STUDY_FREE_RUNS.name))
    if not robots or not study:
        note = "known once 'coro calibrate' has read the study's free runs"
        return Stage("calibrate", (), note, CALIBRATION, ("import-legacy",))
    chain = cal.calibration_chain(cfg, store, robots[0].key, study[0].key)
    total = len(cfg.calibration.order) * cfg.calibration.rounds
    note = "" if len(chain) == total else f"{total - len(chain)} more known once these are done"
    return Stage("calibrate", tuple(chain), note, CALIBRATION, ("import-legacy",))


def import_stages(cfg: ExperimentConfig, store: Store) -> list[Stage]:
    """The import of the study's published data (its robots, for a config that learns among
    them; its sweeps, for the report's comparison) and the analysis of each imported sweep.
    Nothing for a config of evolved robots when the data is not there."""
    from coroboree.pipeline.legacy_import import import_specs
    from coroboree.study.data import missing_data_hint

    folder = cfg.robots.legacy_folder()
    if not folder.is_dir():
        if cfg.robots.source == "evolved":
            return []
        return [Stage("import-legacy", (), missing_data_hint(folder))]
    specs = import_specs(folder)
    out = [Stage("import-legacy", tuple(specs))]
    for spec in specs[1:]:
        rec = store.record(spec.kind, spec.key)
        at = f"study Γ={spec.params['gamma']:g}"
        known = () if rec is None else (analysis_spec(rec),)
        note = "" if known else "known once it is imported"
        out.append(Stage(f"analysis {at}", known, note, after=("import-legacy",)))
    return out


def config_robots(cfg: ExperimentConfig, store: Store) -> list[Robot] | None:
    """The robots the config's sweeps use (its ``ids`` of them, in that order, when it names
    some), or None while they are not in the store (the evolved set before its robots job is
    done, the study's before the import)."""
    if cfg.robots.source == "evolved":
        robots = evolved_robots(cfg, store)
    else:
        robots = robots_in_store(store, (schemas.LEGACY_ROBOTS.name,)) or None
        if robots is not None and cfg.robots.source == "study" and not cfg.robots.ids:
            from coroboree.pipeline.legacy_import import study_robot_ids

            kept = set(study_robot_ids(store) or ())
            robots = [r for r in robots if r.robot_id in kept] or None
    if robots is None or not cfg.robots.ids:
        return robots
    by_id = {r.robot_id: r for r in robots}
    unknown = [i for i in cfg.robots.ids if i not in by_id]
    if unknown:
        raise CoroError(
            f"robots.ids: {', '.join(unknown)} not among the {cfg.robots.source} robots "
            f"({', '.join(sorted(by_id)[:4])}, …)"
        )
    return [by_id[i] for i in cfg.robots.ids]


@dataclass(frozen=True)
class FreeRunPlan:
    """The free runs of a robot set: every record-free job (the learners', and the teachers'
    where they run on other bodies) and what the store holds of each side."""

    specs: tuple[JobSpec, ...]
    learners: FreeRuns
    teachers: FreeRuns

    @property
    def complete(self) -> bool:
        return self.learners.complete and self.teachers.complete

    @property
    def stepping(self) -> list[Robot]:
        return sweep_robots(self.teachers, self.learners)


def free_run_plan(cfg: ExperimentConfig, store: Store, robots: list[Robot]) -> FreeRunPlan:
    """The free runs of ``robots`` on the config's bodies (and the teachers' bodies)."""
    specs = free_specs(cfg, robots)
    teacher_specs = free_specs(cfg, robots, teachers=True) if split_bodies(cfg) else specs
    both = {s.key: s for s in (*specs.values(), *teacher_specs.values())}
    learners = free_runs(store, robots, specs)
    teachers = free_runs(store, robots, teacher_specs) if split_bodies(cfg) else learners
    return FreeRunPlan(tuple(both.values()), learners, teachers)


def evolution_stages(cfg: ExperimentConfig, store: Store) -> list[Stage]:
    """evolve → reevaluate → select → filter-evolve → robots, as far as known."""
    plan = evolution_plan(cfg, store)
    known = "" if plan.robots is not None else "known once every run is selected"
    robots = (plan.robots,) if plan.robots else ()
    return [
        Stage("evolve", plan.evolve),
        Stage("reevaluate", plan.reevaluate, after=("evolve",)),
        Stage("select", plan.select, after=("reevaluate",)),
        Stage("filter-evolve", plan.filters, known, after=("select",)),
        Stage("robots", robots, known, after=("select", "filter-evolve")),
    ]


def sweep_stages(
    cfg: ExperimentConfig,
    store: Store,
    free: FreeRunPlan,
    gamma: float,
    variant: str,
    replicate: int = 0,
) -> list[Stage]:
    """One Γ, learned-stage variant and replicate: its pairs, the sweep gathering them, the
    traces of its telling pairs and its analysis (the last two known once the sweep is done)."""
    thinning = teacher_thinning(cfg, store, free.teachers)
    pairs = pair_specs(cfg, free.teachers, gamma, free.learners, thinning, variant, replicate)
    at = sweep_label(cfg, gamma, variant, replicate)
    out = [Stage(f"pairs {at}", tuple(p.spec for p in pairs), after=("record-free",))]
    if not pairs:
        return out
    sweep = sweep_for(cfg, gamma, pairs, replicate)
    out.append(Stage(f"pair-sweep {at}", (sweep,), after=(f"pairs {at}",)))
    rec = store.record(sweep.kind, sweep.key)
    note = "" if rec is not None else "known once the sweep is done"
    traces = () if rec is None else tuple(j.spec for j in telling_trace_jobs(store, rec))
    out.append(Stage(f"pair-traces {at}", traces, note, after=(f"pairs {at}",)))
    analysis = () if rec is None else (analysis_spec(rec),)
    out.append(Stage(f"analysis {at}", analysis, note, after=(f"pair-sweep {at}",)))
    return out


def stages(cfg: ExperimentConfig, store: Store) -> list[Stage]:
    """Every stage of the config's pipeline with the jobs the store lets be known."""
    out: list[Stage] = []
    calibration = calibration_stage(cfg, store)
    if calibration is not None:
        out.append(calibration)
    out += import_stages(cfg, store)
    if cfg.robots.source == "evolved":
        out += evolution_stages(cfg, store)
    robots = config_robots(cfg, store)
    source = robots_stage(cfg)
    if robots is None:
        note = "known once the robots are"
        return [
            *out,
            Stage("record-free", (), note, after=source),
            Stage("pairs", (), note, after=("record-free",)),
            Stage("pair-sweep", (), note, after=("pairs",)),
        ]
    return out + social_stages(cfg, store, robots, source)


def robots_stage(cfg: ExperimentConfig) -> tuple[str, ...]:
    """The stage the config's robots come from: its evolution's robots job, or the import."""
    return ("robots",) if cfg.robots.source == "evolved" else ("import-legacy",)


def social_stages(
    cfg: ExperimentConfig, store: Store, robots: list[Robot], source: tuple[str, ...] = ()
) -> list[Stage]:
    """The free runs of ``robots`` (planned from the stages ``source``), then per Γ and
    learned-stage variant (and replicate) of the config its pairs, sweep, traces and analysis (``coro pairs``,
    and ``coro run`` once the robots are known)."""
    free = free_run_plan(cfg, store, robots)
    out = [Stage("record-free", free.specs, after=source)]
    if not free.complete:
        note = "known once every free run is done"
        return [*out, Stage("pairs", (), note, after=("record-free",))]
    for gamma in cfg.protocol.gammas:
        for variant in cfg.protocol.learned_stages:
            for k in replicates(cfg):
                out += sweep_stages(cfg, store, free, gamma, variant, k)
    return out
