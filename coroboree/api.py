"""What the CLI calls: typed functions of a config and a store; they return results, never print.

Progress (bars, stage lines) goes to the :class:`~coroboree.pipeline.jobs.Progress`
the caller hands in. Which jobs a config implies comes from
``pipeline.plan``; how each is computed from its job family's module.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from coroboree.config import ExperimentConfig, RunnerConfig
from coroboree.errors import CoroError
from coroboree.method import analysis
from coroboree.pipeline import plan
from coroboree.pipeline.freerun import FreeRuns, compute_free, free_runs
from coroboree.pipeline.jobs import SILENT, Job, Progress, RunReport, run_jobs
from coroboree.pipeline.legacy_import import ImportResult
from coroboree.robot.robot import Robot
from coroboree.store import schemas
from coroboree.store.gc import GcPlan, apply_gc, plan_gc
from coroboree.store.store import JobRecord, Store


def import_legacy(path: Path, store: Store) -> ImportResult:
    """Import the study's published robots and pair sweeps; does no work when already done."""
    from coroboree.pipeline.legacy_import import import_legacy as run_import

    return run_import(Path(path), store)


# --- analysis ---------------------------------------------------------------------------


def pair_sweeps(store: Store) -> list[tuple[JobRecord, pd.DataFrame]]:
    """Every pair sweep table in the store (the study's and ours), with its job record."""
    out = []
    for kind in schemas.SWEEP_KINDS:
        for rec in store.iter_records(kind.name):
            out.append((rec, store.read_table(rec, "pairs").to_pandas()))
    return out


@dataclass(frozen=True)
class SweepStats:
    """The statistics of one sweep, the job they came from, the config that made it (ours)
    and which robots it used (in words; ``study_robots``: over the study's own)."""

    kind: str
    key: str
    stats: dict[str, Any]
    config: str = ""
    robots: str = ""
    study_robots: bool = False


def analyze(store: Store, progress: Progress = SILENT) -> list[SweepStats]:
    """METHOD §7's statistics for every pair sweep in the store, ordered by kind, config and Γ.

    Read from each sweep's analysis job; a sweep without one gets it (run once, stored).
    """
    from coroboree.pipeline import analysis as analysis_jobs
    from coroboree.report.replication import over_study_robots, robot_set_label

    sweeps = pair_sweeps(store)
    if not sweeps:
        raise CoroError(
            f"no pair sweeps in the store {store.root} (run 'coro import-legacy' or 'coro pairs')"
        )
    analysis_jobs.run_analyses(store, [rec for rec, _ in sweeps], progress)
    legacy = [df for rec, df in sweeps if rec.kind == schemas.LEGACY_PAIRS.name]
    study_ids = analysis.kept_robots(legacy[0]) if legacy else None
    results = []
    for rec, df in sweeps:
        stats = analysis_jobs.statistics(store, rec)
        if stats is None:
            why = analysis_jobs.failure(store, rec) or "its analysis job is not readable"
            raise CoroError(f"the analysis of {rec.kind} {rec.key[:12]} failed: {why}")
        is_legacy = rec.kind == schemas.LEGACY_PAIRS.name
        results.append(
            SweepStats(
                rec.kind,
                rec.key,
                stats,
                str(rec.done.get("info", {}).get("config", "")),
                robot_set_label(df, study_ids),
                is_legacy or over_study_robots(df, study_ids),
            )
        )
    return sorted(results, key=lambda r: (r.kind, r.config, r.stats["gamma"], r.key))


# --- robots, free runs and pairs ------------------------------------------------------------


def robot_set(cfg: ExperimentConfig, store: Store, source: str | None = None) -> list[Robot]:
    """The robots a config's sweep uses: 'legacy' (the study's 36), 'study' (its 31: the 36
    less its own foot-draggers, by its published mean inputs), 'evolved', or robot ids a,b,c."""
    from coroboree.pipeline.legacy_import import study_robot_ids
    from coroboree.robot.robot import find_robot, robots_in_store

    legacy_kind = (schemas.LEGACY_ROBOTS.name,)
    source = source or cfg.robots.source
    if source in ("legacy", "study"):
        robots = robots_in_store(store, legacy_kind)
        if not robots:
            import_legacy(Path(cfg.robots.legacy_path), store)
            robots = robots_in_store(store, legacy_kind)
        if source == "study":
            kept = set(study_robot_ids(store) or ())
            if not kept:
                raise CoroError(
                    f"the study's published pair table is not in the store {store.root} "
                    "(run 'coro import-legacy')"
                )
            robots = [r for r in robots if r.robot_id in kept]
        return robots
    if source == "evolved":
        robots = robots_in_store(store, (schemas.EVOLVED_ROBOTS.name,))
        if not robots:
            raise CoroError(
                f"no evolved robots in the store {store.root} (run 'coro evolve', 'coro select' and 'coro filter-evolve')"
            )
        return robots
    ids = [s.strip() for s in source.split(",") if s.strip()]
    if len(ids) < 2:
        raise CoroError(
            f"--robots needs 'legacy', 'study', 'evolved' or at least two robot ids, got {source!r}"
        )
    if len(set(ids)) != len(ids):
        raise CoroError(f"--robots lists a robot twice: {source!r}")
    legacy = Path(cfg.robots.legacy_path)
    if not robots_in_store(store, legacy_kind) and legacy.is_dir():
        import_legacy(legacy, store)  # the study's robots are a pure import: make them available
    return [find_robot(store, i) for i in ids]


@dataclass(frozen=True)
class FreeRunsResult:
    """The free runs of a robot set and what running them did. ``teachers`` and ``free``
    (the learners') are one set unless the config puts teachers on other bodies."""

    free: FreeRuns
    report: RunReport
    teachers: FreeRuns

    @property
    def kept(self) -> list[Robot]:
        return plan.kept_pair_robots(self.teachers, self.free)


def record_free(
    cfg: ExperimentConfig, store: Store, source: str | None = None, progress: Progress = SILENT
) -> FreeRunsResult:
    """Run (or find) every robot's free run (on the teachers' bodies too, when they differ);
    draggers are flagged."""
    robots = robot_set(cfg, store, source)
    specs = plan.free_specs(cfg, robots)
    teacher_specs = plan.free_specs(cfg, robots, teachers=True) if plan.split_bodies(cfg) else {}
    jobs = [Job(specs[r.robot_id], compute_free, r.robot_id) for r in robots]
    jobs += [
        Job(teacher_specs[r.robot_id], compute_free, f"{r.robot_id} (teacher)")
        for r in robots
        if teacher_specs
    ]
    report = run_jobs(store, jobs, cfg.runner, "record-free", retry_failed=True, progress=progress)
    learners = free_runs(store, robots, specs)
    teachers = free_runs(store, robots, teacher_specs) if teacher_specs else learners
    return FreeRunsResult(learners, report, teachers)


@dataclass(frozen=True)
class SweepResult:
    """One Γ of ``coro pairs``: the pair jobs' report, the sweep key (None if incomplete) and
    the report of the telling pairs' trace jobs (None without a sweep)."""

    gamma: float
    report: RunReport
    sweep_key: str | None
    traces: RunReport | None = None


@dataclass(frozen=True)
class PairsResult:
    """What ``coro pairs`` did: the free runs, then per Γ the pairs and the sweep."""

    free: FreeRunsResult
    sweeps: tuple[SweepResult, ...]

    @property
    def ok(self) -> bool:
        return self.free.report.ok and all(s.report.ok for s in self.sweeps)


def check_gammas(gammas: tuple[float, ...]) -> None:
    for g in gammas:
        if not (g > 0 and math.isfinite(g)):
            raise CoroError(f"Γ must be a positive finite number, got {g}")


def run_pairs(
    cfg: ExperimentConfig,
    store: Store,
    gammas: tuple[float, ...] | None = None,
    source: str | None = None,
    resume: bool = False,
    progress: Progress = SILENT,
) -> PairsResult:
    """The all-pairs sweep for each Γ; skips done pairs, retries failed ones only with ``resume``."""
    from coroboree.pipeline.pairs import compute_pair, compute_sweep, telling_trace_jobs

    gammas = tuple(gammas or cfg.protocol.gammas)
    check_gammas(gammas)
    free = record_free(cfg, store, source, progress)
    if len(free.kept) < 2:
        raise CoroError(
            f"fewer than two robots step (mean input > 0.5): {len(free.kept)} of {len(free.free.robots)}"
        )
    keep = plan.teacher_keep(cfg, store, free.teachers)
    out = []
    for gamma in gammas:
        planned = plan.pair_specs(cfg, free.teachers, gamma, free.free, keep)
        jobs = [Job(p.spec, compute_pair, p.label) for p in planned]
        desc = f"pairs Γ={gamma:g}"
        rep = run_jobs(store, jobs, cfg.runner, desc, retry_failed=resume, progress=progress)
        sweep_key = None
        traces = None
        if rep.ok:
            spec = plan.sweep_for(cfg, gamma, planned)
            info = {"config": cfg.name, "robots": source or cfg.robots.source}
            job = Job(spec, compute_sweep, f"sweep Γ={gamma:g}", info)
            run_jobs(store, [job], cfg.runner, "sweep")
            sweep_rec = store.record(spec.kind, spec.key)
            if sweep_rec is not None:
                sweep_key = spec.key
                jobs = telling_trace_jobs(store, sweep_rec)
                traces = run_jobs(store, jobs, cfg.runner, f"traces Γ={gamma:g}", progress=progress)
        out.append(SweepResult(gamma, rep, sweep_key, traces))
    return PairsResult(free, tuple(out))


@dataclass(frozen=True)
class LearnResult:
    row: dict[str, Any]
    traces: dict[str, Any]
    pair_key: str


def learn_pair(
    cfg: ExperimentConfig, store: Store, teacher: str, learner: str, gamma: float
) -> LearnResult:
    """One pair in this process; its row and traces are stored (pair and pair-trace jobs)."""
    from coroboree.pipeline.pairs import pair_spec

    check_gammas((gamma,))
    if teacher == learner:
        raise CoroError(f"the teacher and the learner are the same robot ({teacher})")
    res = record_free(cfg, store, f"{teacher},{learner}")
    if not res.report.ok:
        label, _, err = (res.report.failed + res.report.skipped_failed)[0]
        raise CoroError(f"the free run of {label} failed: {err}")
    t_robot, l_robot = res.free.robots
    if t_robot.robot_id not in res.teachers.summaries or l_robot.robot_id not in res.free.summaries:
        raise CoroError("the free runs of the pair are not in the store")
    keys = (res.teachers.keys[t_robot.robot_id], res.free.keys[l_robot.robot_id])
    keep = plan.teacher_keep(cfg, store, res.teachers)
    t_id, l_id = t_robot.robot_id, l_robot.robot_id
    spec = pair_spec(
        t_id,
        keys[0],
        l_id,
        keys[1],
        plan.protocol_for(cfg, gamma),
        cfg.protocol.d_window,
        stage_seed=plan.stage_seed(cfg, t_robot, l_robot, keys),
        teacher_signal=None
        if keep is None
        else {"rule": "thinned", "keep": keep[t_robot.morphology]},
    )
    return _learn_here(store, spec, f"{t_id}->{l_id}")


def _learn_here(store: Store, spec: Any, label: str) -> LearnResult:
    """Run one pair job in this process; store its row and its trace unless they are done."""
    from coroboree.pipeline.pairs import pair_trace_table, simulate_pair, trace_spec

    row, traces = simulate_pair(spec, store)
    if store.status(spec) != "done":
        store.write_job(
            spec, {"pair": schemas.table_from_rows([row], schemas.PAIRS)}, info={"label": label}
        )
    tspec = trace_spec(spec.key)
    if store.status(tspec) != "done":
        store.write_job(tspec, {"trace": pair_trace_table(traces)})
    return LearnResult(row, traces, spec.key)


# --- culture: transmission chains and societies ----------------------------------------------


def _configured(cfg: ExperimentConfig, section: str, **overrides: Any) -> ExperimentConfig:
    """``cfg`` with the given (non-None) overrides of its ``[chain]`` or ``[society]`` section."""
    from coroboree.errors import ConfigError

    given = {k: v for k, v in overrides.items() if v is not None}
    part = dataclasses.replace(getattr(cfg, section), **given)
    try:
        part.validate(section)
    except ConfigError as exc:
        raise CoroError(str(exc)) from None
    return dataclasses.replace(cfg, **{section: part})


def run_chains(
    cfg: ExperimentConfig,
    store: Store,
    chains: int | None = None,
    length: int | None = None,
    seed_teacher: str | None = None,
    resume: bool = False,
    progress: Progress = SILENT,
    source: str | None = None,
    seed_wav: Path | None = None,
) -> Any:
    """``coro chain``: the config's transmission chains (``[chain]``, overridden by the
    arguments), over the robots of its robot set that step; with ``seed_wav`` every chain
    starts from that sound (``coro listen``'s teacher signal) instead of a robot."""
    from coroboree.method import culture
    from coroboree.pipeline import culture as culture_jobs

    cfg = _configured(cfg, "chain", chains=chains, length=length, seed_teacher=seed_teacher)
    cc = cfg.chain
    free = record_free(cfg, store, source, progress)
    kept = free.kept
    teachers = [r.robot_id for r in kept]
    learners = [r.robot_id for r in kept if not cc.morphology or r.morphology == cc.morphology]
    sound_key = None
    if seed_wav is not None:
        from coroboree.pipeline.sound import listen_file, store_heard

        if cc.seed_teacher:
            raise CoroError("give either a seed teacher or a seed sound, not both")
        heard = listen_file(Path(seed_wav), listen_settings(cfg))
        sound_key = store_heard(store, heard).key
        teachers = [heard.teacher_id]
        cc = dataclasses.replace(cc, seed_teacher=heard.teacher_id)
        cfg = dataclasses.replace(cfg, chain=cc)
    elif cc.seed_teacher and cc.seed_teacher not in teachers:
        raise CoroError(
            f"the seed teacher {cc.seed_teacher!r} is not one of the robots that step: "
            + ", ".join(teachers)
        )
    try:
        plans = [
            culture.draw_chain(i, cc.seed, teachers, learners, cc.length, cc.seed_teacher)
            for i in range(cc.chains)
        ]
    except ValueError as exc:
        raise CoroError(str(exc)) from None
    return culture_jobs.run_chains(
        cfg, store, plans, free.free, free.teachers, resume, progress, sound_key
    )


def run_society(
    cfg: ExperimentConfig,
    store: Store,
    size: int | None = None,
    rounds: int | None = None,
    topology: str | None = None,
    resume: bool = False,
    progress: Progress = SILENT,
    source: str | None = None,
) -> Any:
    """``coro society``: the config's robot society (``[society]``, overridden by the
    arguments): the first ``size`` robots of its robot set that step (0: all)."""
    from coroboree.pipeline import culture as culture_jobs

    cfg = _configured(cfg, "society", size=size, rounds=rounds, topology=topology)
    free = record_free(cfg, store, source, progress)
    kept = free.kept
    n = cfg.society.size or len(kept)
    if n > len(kept):
        raise CoroError(f"a society of {n} robots needs {n} that step; {len(kept)} do")
    if n < 2:
        raise CoroError("a society needs at least two robots that step")
    return culture_jobs.run_society(cfg, store, kept[:n], free.free, resume, progress)


# --- sound: learning from sound files, step events as sound ----------------------------------


def listen_settings(cfg: ExperimentConfig | None, impulse: float | None = None) -> Any:
    """How sound files become teacher signals under ``cfg`` (its stage length; without a config
    the protocol's default 60 s), with ``impulse`` z_raw per onset (default 50)."""
    from coroboree.method import audio
    from coroboree.pipeline.sound import ListenSettings

    n_frames = cfg.protocol.n_frames if cfg is not None else ListenSettings().n_frames
    return ListenSettings(impulse=audio.IMPULSE if impulse is None else impulse, n_frames=n_frames)


def listen(
    cfg: ExperimentConfig | None, store: Store, path: Path, impulse: float | None = None
) -> Any:
    """``coro listen``: a sound file's onsets as a teacher signal (``pipeline.sound.Heard``);
    its sound job is stored. A file that cannot be read or holds no onset stores nothing."""
    from coroboree.pipeline.sound import listen_file, store_heard

    heard = listen_file(Path(path), listen_settings(cfg, impulse))
    store_heard(store, heard)
    return heard


def _robot(cfg: ExperimentConfig, store: Store, ref: str) -> Robot:
    """A robot by id or genotype file; an id of the study's (quad_00 … hex_17) not in the store
    imports the study's robots first, when the config's study data folder exists (as
    ``robot_set`` does)."""
    import re

    from coroboree.robot.robot import find_robot, robots_in_store

    try:
        return find_robot(store, ref)
    except CoroError:
        legacy = Path(cfg.robots.legacy_path)
        study_id = re.fullmatch(r"(quad|hex)_\d\d", ref) is not None
        if not study_id or robots_in_store(store, (schemas.LEGACY_ROBOTS.name,)):
            raise
        if not legacy.is_dir():
            raise
    import_legacy(legacy, store)
    return find_robot(store, ref)


def _free_record(cfg: ExperimentConfig, store: Store, robot: Robot) -> JobRecord:
    """The robot's record-free job on the config's (learners') body, run unless done."""
    spec = plan.free_specs(cfg, [robot])[robot.robot_id]
    rep = run_jobs(store, [Job(spec, compute_free, robot.robot_id)], cfg.runner, "record-free")
    rec = store.record(spec.kind, spec.key)
    if rec is None:
        err = (rep.failed + rep.skipped_failed)[0][2] if not rep.ok else "not in the store"
        raise CoroError(f"the free run of {robot.robot_id} failed: {err}")
    return rec


def learn_from_sound(
    cfg: ExperimentConfig,
    store: Store,
    wav: Path,
    learner: str,
    gamma: float,
    impulse: float | None = None,
) -> LearnResult:
    """``coro learn --teacher-wav``: one learner hearing a sound file, in this process; the
    sound, the pair and its trace are stored (the file is checked before anything is)."""
    from coroboree.pipeline.sound import listen_file, sound_pair_spec, store_heard

    check_gammas((gamma,))
    heard = listen_file(Path(wav), listen_settings(cfg, impulse))
    robot = _robot(cfg, store, learner)
    if robot.spec().filter is None:
        raise CoroError(f"the learner {robot.robot_id} has no filter genotype")
    free = _free_record(cfg, store, robot)
    store_heard(store, heard)
    spec = sound_pair_spec(
        heard.teacher_id,
        heard.spec.key,
        robot.robot_id,
        free.key,
        plan.protocol_for(cfg, gamma),
        cfg.protocol.d_window,
    )
    return _learn_here(store, spec, f"{heard.teacher_id}->{robot.robot_id}")


@dataclass(frozen=True)
class SoundSweepResult:
    """One Γ of ``coro pairs --teachers-wav``: the pair jobs' report and the sound-sweep key
    (None while a pair is missing)."""

    gamma: float
    report: RunReport
    sweep_key: str | None


@dataclass(frozen=True)
class SoundPairsResult:
    """What ``coro pairs --teachers-wav`` did: the sounds, the learners' free runs, per Γ the
    pairs and the sound sweep."""

    sounds: tuple[Any, ...]
    free: FreeRunsResult
    learners: tuple[Robot, ...]
    sweeps: tuple[SoundSweepResult, ...]

    @property
    def ok(self) -> bool:
        return self.free.report.ok and all(s.report.ok for s in self.sweeps)


def run_sound_pairs(
    cfg: ExperimentConfig,
    store: Store,
    folder: Path,
    gammas: tuple[float, ...] | None = None,
    source: str | None = None,
    resume: bool = False,
    impulse: float | None = None,
    progress: Progress = SILENT,
) -> SoundPairsResult:
    """Every learner of the config's robot set (foot-draggers included: they only learn) against
    every WAV in ``folder``, one pair job each, then one sound sweep per Γ. Every file is read
    and listened to before anything is stored."""
    from coroboree.pipeline import sound
    from coroboree.pipeline.pairs import compute_pair

    gammas = tuple(gammas or cfg.protocol.gammas)
    check_gammas(gammas)
    settings = listen_settings(cfg, impulse)
    heard = [sound.listen_file(p, settings) for p in sound.sound_files(Path(folder))]
    free = record_free(cfg, store, source, progress)
    learners = [r for r in free.free.robots if r.robot_id in free.free.summaries]
    if not learners:
        raise CoroError("no learner's free run is done (see 'coro status')")
    for h in heard:
        sound.store_heard(store, h)
    sounds = {h.teacher_id: h.spec.key for h in heard}
    out = []
    for gamma in gammas:
        protocol = plan.protocol_for(cfg, gamma)
        jobs = [
            Job(
                sound.sound_pair_spec(
                    h.teacher_id,
                    h.spec.key,
                    r.robot_id,
                    free.free.keys[r.robot_id],
                    protocol,
                    cfg.protocol.d_window,
                ),
                compute_pair,
                f"{h.teacher_id}->{r.robot_id}",
            )
            for h in heard
            for r in learners
        ]
        desc = f"sound pairs Γ={gamma:g}"
        rep = run_jobs(store, jobs, cfg.runner, desc, retry_failed=resume, progress=progress)
        sweep_key = None
        if rep.ok:
            common = {
                "protocol": jobs[0].spec.params["protocol"],
                "d_window": cfg.protocol.d_window,
            }
            spec = sound.sound_sweep_spec(gamma, [j.spec.key for j in jobs], sounds, common)
            info = {"config": cfg.name, "robots": source or cfg.robots.source}
            job = Job(spec, sound.compute_sound_sweep, f"sound sweep Γ={gamma:g}", info)
            run_jobs(store, [job], cfg.runner, "sound sweep")
            if store.record(spec.kind, spec.key) is not None:
                sweep_key = spec.key
        out.append(SoundSweepResult(gamma, rep, sweep_key))
    return SoundPairsResult(tuple(heard), free, tuple(learners), tuple(out))


SONIFY_STAGES = ("free", "sync", "learned")


@dataclass(frozen=True)
class SonifyResult:
    """A WAV written by ``coro sonify``: what is on each channel, and how many step events."""

    path: Path
    stage: str
    seconds: float
    left: str
    right: str
    left_events: int
    right_events: int


def _pair_record(store: Store, ref: str) -> JobRecord | None:
    """The done pair job whose key starts with ``ref`` (at least 6 hex digits), else None."""
    if len(ref) < 6 or any(c not in "0123456789abcdef" for c in ref.lower()):
        return None
    found = [p for p in store.find_key(ref.lower()) if p.parent.parent.name == schemas.PAIR.name]
    recs = [r for r in (store.record(schemas.PAIR.name, p.name) for p in found) if r is not None]
    if len(recs) > 1:
        raise CoroError(f"{len(recs)} pair jobs have keys starting {ref!r}: give more of the key")
    return recs[0] if recs else None


def sonify(
    cfg: ExperimentConfig, store: Store, ref: str, out: Path, stage: str = "free"
) -> SonifyResult:
    """``coro sonify``: step events as a stereo 44.1 kHz WAV, one pitch per foot. A robot id: its
    free run (the config's record-free job, run unless done) on both channels; a pair key:
    the teacher's signal as heard on the left, the learner's stage ``stage`` on the right (the
    pair is rerun: same key, same run)."""
    from coroboree.method import audio
    from coroboree.pipeline.freerun import load_free
    from coroboree.pipeline.pairs import heard_events, recorded_spec, simulate_pair
    from coroboree.pipeline.teachers import load_teacher

    if stage not in SONIFY_STAGES:
        raise CoroError(f"--stage must be one of {', '.join(SONIFY_STAGES)}, got {stage!r}")
    pair = _pair_record(store, ref)
    if pair is None:
        robot = _robot(cfg, store, ref)
        if stage != "free":
            raise CoroError(
                f"a robot alone has only its free run: use --stage free, or give a pair key "
                f"for the {stage} stage"
            )
        events = load_free(store, _free_record(cfg, store, robot)).events
        track = audio.sonify_events(events)
        left = right = f"{robot.robot_id} (free run)"
        samples, counts = audio.stereo(track, track), (int(events.sum()),) * 2
    else:
        spec = recorded_spec(pair)
        row, traces = simulate_pair(spec, store)
        gait = traces.get(f"{stage}_gait")
        if gait is None:
            raise CoroError(
                f"the pair {pair.key[:12]} has no learned stage: no delays were found, so its "
                "feedback stage did not run"
            )
        teacher = load_teacher(store, spec.params, spec.inputs["teacher"])
        t_events = heard_events(teacher, spec.inputs["teacher"], spec.params["teacher_signal"])
        samples = audio.stereo(audio.sonify_events(t_events), audio.sonify_events(gait.events))
        left, right = f"{row['teacher']} (teacher)", f"{row['learner']} ({stage} stage)"
        counts = (int(t_events.sum()), int(gait.events.sum()))
    audio.write_wav(Path(out), samples)
    seconds = len(samples) / audio.OUT_RATE
    return SonifyResult(Path(out), stage, seconds, left, right, *counts)


# --- evolution ----------------------------------------------------------------------------


def _must_succeed(report: RunReport) -> RunReport:
    for _label, key, err in report.failed:
        raise CoroError(f"{report.desc} job {key[:12]} failed: {err}")
    return report


def run_evolve(
    cfg: ExperimentConfig, store: Store, resume: bool = False, progress: Progress = SILENT
) -> list[RunReport]:
    """Every evolve job of the config, then the final re-evaluation of each."""
    from coroboree.pipeline import evolution as evo
    from coroboree.pipeline.jobs import ordered_runner

    p = plan.evolution_plan(cfg, store)
    with ordered_runner(cfg.runner) as runner:
        evolve = partial(evo.compute_evolve, runner=runner, resume=resume, progress=progress)
        jobs = [
            Job(s, evolve, f"evolve {s.params['morphology']} run {s.params['run']}")
            for s in p.evolve
        ]
        first = _must_succeed(run_jobs(store, jobs, cfg.runner, "evolve", here=True))
        reeval = partial(evo.compute_reevaluate, runner=runner)
        jobs = [Job(s, reeval, "reevaluate") for s in p.reevaluate]
        second = _must_succeed(run_jobs(store, jobs, cfg.runner, "reevaluate", here=True))
    return [first, second]


def run_select(cfg: ExperimentConfig, store: Store) -> tuple[RunReport, list[dict[str, Any]]]:
    """Eq. 5 on every re-evaluated run; returns the selected robots."""
    from coroboree.pipeline import evolution as evo
    from coroboree.pipeline.jobs import ordered_runner

    p = plan.evolution_plan(cfg, store)
    missing = [s for s in p.reevaluate if store.status(s) != "done"]
    if missing:
        raise CoroError(
            f"{len(missing)} of {len(p.reevaluate)} evolution runs are not done: run 'coro evolve' first"
        )
    with ordered_runner(cfg.runner) as runner:
        select = partial(evo.compute_select, runner=runner)
        jobs = [Job(s, select, "select") for s in p.select]
        report = _must_succeed(run_jobs(store, jobs, cfg.runner, "select", here=True))
    rows = []
    for s in p.select:
        rows += store.read_table(store.record(s.kind, s.key), "selected").to_pylist()
    return report, rows


def run_filter_evolve(
    cfg: ExperimentConfig, store: Store, resume: bool = False, progress: Progress = SILENT
) -> tuple[RunReport, plan.EvolutionPlan]:
    """Filter evolution for every selected robot with a gait, then the evolved robot set."""
    from coroboree.pipeline import evolution as evo
    from coroboree.pipeline.jobs import ordered_runner

    p = plan.evolution_plan(cfg, store)
    if p.robots is None:
        raise CoroError("not every evolution run has its selection: run 'coro select' first")
    with ordered_runner(cfg.runner) as runner:
        filt = partial(evo.compute_filter, runner=runner, resume=resume, progress=progress)
        jobs = [Job(s, filt, f"filter {s.params['robot_id']}") for s in p.filters]
        report = _must_succeed(run_jobs(store, jobs, cfg.runner, "filter-evolve", here=True))
    robots = [Job(p.robots, evo.compute_robots, "robots")]
    _must_succeed(run_jobs(store, robots, cfg.runner, "robots", here=True))
    return report, p


def evolved_robots(cfg: ExperimentConfig, store: Store) -> list[Robot]:
    """This config's evolved robot set (the robots job of its plan)."""
    robots = plan.evolved_robots(cfg, store)
    if robots is None:
        raise CoroError(
            f"this config's evolved robots are not in the store {store.root} "
            "(run 'coro evolve', 'coro select' and 'coro filter-evolve', or 'coro run')"
        )
    return robots


def init_configs(folder: Path, force: bool = False) -> list[Path]:
    """Copy the built-in configs into ``folder``; refuses to overwrite a file unless ``force``."""
    from coroboree.config import packaged_configs

    sources = packaged_configs()
    if not sources:
        raise CoroError("no built-in configs are installed with this package")
    folder = Path(folder)
    targets = {folder / path.name: path for path in sources.values()}
    clash = sorted(str(t) for t in targets if t.exists())
    if clash and not force:
        raise CoroError(f"{clash[0]} exists (use --force to overwrite); nothing written")
    folder.mkdir(parents=True, exist_ok=True)
    for target, source in sorted(targets.items()):
        target.write_bytes(source.read_bytes())
    return sorted(targets)


# --- status, the whole pipeline --------------------------------------------------------------


def pipeline_status(
    cfg: ExperimentConfig, store: Store, verify: bool = False
) -> list[dict[str, Any]]:
    """Per stage of the config's pipeline: jobs done, missing, failed, corrupt (as far as known).

    verify: re-hash every table instead of trusting the store's state record.
    """
    rows = []
    for stage in plan.stages(cfg, store):
        states = [store.status(s, verify) for s in stage.specs]
        rows.append(
            {
                "stage": stage.name,
                "jobs": len(stage.specs),
                **{
                    state: states.count(state) for state in ("done", "missing", "failed", "corrupt")
                },
                "note": stage.note,
            }
        )
    return rows


def pipeline_dag(cfg: ExperimentConfig, store: Store) -> list[dict[str, Any]]:
    """The config's stages as a graph: per stage its jobs, their kinds, and how many input
    edges come from each earlier stage (as far as the plan is known)."""
    stages = plan.stages(cfg, store)
    where = {spec.key: st.name for st in stages for spec in st.specs}
    rows = []
    for st in stages:
        inputs: dict[str, int] = {}
        for spec in st.specs:
            for key in spec.inputs.values():
                name = where.get(key, "outside this config")
                inputs[name] = inputs.get(name, 0) + 1
        rows.append(
            {
                "stage": st.name,
                "jobs": len(st.specs),
                "kinds": sorted({s.kind for s in st.specs}),
                "inputs": inputs,
                "done": sum(store.status(s) == "done" for s in st.specs),
                "note": st.note,
            }
        )
    return rows


def collect_garbage(
    store: Store, cfgs: list[ExperimentConfig], include_quarantine: bool, delete: bool
) -> tuple[GcPlan, int | None]:
    """``coro gc``: what the store no longer needs (see ``housekeeping``), keeping whatever the
    configs' jobs own; freed only with ``delete``. Returns the plan and the bytes freed."""
    if not store.root.is_dir():
        raise CoroError(f"the store {store.root} does not exist")
    keep = frozenset(s.key for cfg in cfgs for st in plan.stages(cfg, store) for s in st.specs)
    found = plan_gc(store, include_quarantine, keep)
    return found, apply_gc(found) if delete else None


def explain(store: Store, key: str) -> list[dict[str, Any]]:
    """Everything the store knows about jobs whose key starts with ``key``."""
    if len(key) < 4:
        raise CoroError("give at least 4 characters of the key")
    out = store.explain(key)
    if not out:
        raise CoroError(f"no job with a key starting {key!r} in the store {store.root}")
    return out


@dataclass(frozen=True)
class RunResult:
    stages: tuple[str, ...]
    pairs: PairsResult
    report: Path
    stats: list[SweepStats]


def run_pipeline(
    cfg: ExperimentConfig,
    store: Store,
    resume: bool = False,
    report_dir: Path | None = None,
    progress: Progress = SILENT,
) -> RunResult:
    """evolve → select → filter-evolve → record-free → pairs → analyze → report, skipping done jobs."""
    from coroboree.report.build import build_report

    lines = []

    def say(line: str) -> None:
        lines.append(line)
        progress.note(line)

    legacy = Path(cfg.robots.legacy_path)
    if legacy.is_dir():  # the study's published sweeps, for the report's comparison
        imp = import_legacy(legacy, store)
        say(f"import-legacy: {len(imp.written)} written, {len(imp.skipped)} already done")
    if cfg.robots.source == "evolved":
        for r in run_evolve(cfg, store, resume, progress):
            say(f"{r.desc}: {r.ran} run, {r.already_done} already done")
        res, _ = run_select(cfg, store)
        say(f"select: {res.ran} run, {res.already_done} already done")
        res, p = run_filter_evolve(cfg, store, resume, progress)
        say(
            f"filter-evolve: {res.ran} run, {res.already_done} already done; {len(p.filters)} robots"
        )
    pairs = run_pairs(cfg, store, resume=resume, progress=progress)
    for s in pairs.sweeps:
        rep = s.report
        say(
            f"pairs Γ={s.gamma:g}: {rep.ran} run, {rep.already_done} already done, {len(rep.failed)} failed"
        )
        if s.traces is not None:
            say(
                f"traces Γ={s.gamma:g}: {s.traces.total} telling pairs, {s.traces.ran} run, "
                f"{s.traces.already_done} already done, {len(s.traces.failed)} failed"
            )
    stats = analyze(store, progress)
    path = build_report(store, report_dir or Path("report") / cfg.name)
    return RunResult(tuple(lines), pairs, path, stats)


# --- one robot: sim and bench ------------------------------------------------------------------


@dataclass(frozen=True)
class SimResult:
    robot: Robot
    trajectory: Any
    summary: Any
    body: Any


def simulate(
    cfg: ExperimentConfig,
    store: Store,
    robot_ref: str,
    seconds: float,
    drive: float,
    direction: float | None,
    seed: int,
) -> SimResult:
    """Run one robot freely (no filter input) for ``seconds`` on the config's body."""
    from coroboree.method.gaits import summarise
    from coroboree.robot.control.params import seconds_to_frames
    from coroboree.robot.robot import assemble, find_robot
    from coroboree.robot.sim.episode import run_episode

    if seconds <= 0:
        raise CoroError(f"the duration must be positive, got {seconds} s")
    n = seconds_to_frames(seconds)
    if n < 2:
        raise CoroError(f"{seconds} s is shorter than two 15 ms frames")
    robot = find_robot(store, robot_ref)
    body_params = cfg.body(robot.morphology)
    ctl, body = assemble(robot, body_params)
    traj = run_episode(
        ctl,
        body,
        n,
        seed=seed,
        drive=drive,
        direction=direction,
        label=robot.robot_id,
        stage="free run",
    )
    spec = robot.spec()
    decay = spec.filter.decay if spec.filter is not None else 0.0
    return SimResult(robot, traj, summarise(robot, traj, decay), body_params)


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


# --- calibration ----------------------------------------------------------------------------


@dataclass(frozen=True)
class CalibrationResult:
    """The calibrate jobs run (in order), the best row of each, and the config written."""

    reports: tuple[RunReport, ...]
    best: tuple[tuple[str, dict[str, Any]], ...]  # (job key, best row)
    overrides: dict[str, dict[str, Any]]
    written: Path | None


def run_calibrate(
    cfg: ExperimentConfig,
    store: Store,
    morphology: str | None = None,
    resume: bool = False,
    write: Path | None = None,
    progress: Progress = SILENT,
) -> CalibrationResult:
    """Fit the bodies and step sensors to the study's free runs (``pipeline.calibration``),
    then write the calibrated bodies as a config fragment to ``write`` (when given)."""
    from coroboree.pipeline import calibration as cal
    from coroboree.pipeline.jobs import ordered_runner

    if morphology is not None and morphology not in cal.MORPHS:
        raise CoroError(f"--morphology must be quad or hex, got {morphology!r}")
    from coroboree.pipeline.legacy_import import import_robots

    legacy = Path(cfg.robots.legacy_path)
    robots_key = import_robots(legacy, store)  # genotypes only: no pair table is read
    study = cal.import_study_free_runs(legacy, store)
    reports = []
    with ordered_runner(cfg.runner) as runner:
        compute = partial(cal.compute_calibrate, runner=runner, resume=resume, progress=progress)
        while True:
            chain = cal.calibration_chain(cfg, store, robots_key, study.key, morphology)
            todo = [s for s in chain if store.status(s) != "done"]
            if not todo:
                break
            spec = todo[0]
            label = f"calibrate {spec.params['morphology']} round {spec.params['round']}"
            rep = run_jobs(store, [Job(spec, compute, label)], cfg.runner, label, here=True)
            reports.append(_must_succeed(rep))
    best = tuple((s.key, cal.best_of(store, s)) for s in chain)
    overrides = cal.calibrated_overrides(store, chain)
    written = None
    if write is not None:
        header = [
            f"Calibrated bodies and step sensors: written by 'coro calibrate' from {cfg.name}.",
            "Fitted to the study's free-run data only (mean inputs, free periods and heights,",
            "d(x_F, z_T)); its learning outcomes were not read. Jobs (coro why KEY):",
            *(
                f"  {s.params['morphology']} round {s.params['round']}: calibrate {s.key}"
                for s in chain
            ),
        ]
        write = Path(write)
        tmp = write.with_name(f".{write.name}.tmp")
        tmp.write_text(cal.calibrated_toml(overrides, header))
        tmp.replace(write)
        written = write
    return CalibrationResult(tuple(reports), best, overrides, written)


def check_calibration(
    cfg: ExperimentConfig, store: Store, progress: Progress = SILENT
) -> dict[str, Any]:
    """The calibration targets on the config's bodies, measured on the record-free runs of the
    study's 36 robots (the project's own seeds, one run each), per morphology."""
    from coroboree.method import calibration as cal
    from coroboree.pipeline import calibration as pcal
    from coroboree.pipeline.freerun import load_free

    legacy = Path(cfg.robots.legacy_path)
    study_spec = pcal.import_study_free_runs(legacy, store)
    study = pcal.load_study_targets(store, study_spec.key)
    res = record_free(cfg, store, "legacy", progress)
    decays = {r.robot_id: r.spec().filter.decay for r in res.free.robots}
    learner_decays = tuple(decays[r] for r in study.robot_ids)
    runs = {}
    for r in res.free.robots:
        rec = store.record(schemas.RECORD_FREE.name, res.free.keys[r.robot_id])
        if rec is None:
            raise CoroError(f"the free run of {r.robot_id} failed: see 'coro status'")
        f = load_free(store, rec)
        s = f.summary
        runs[r.robot_id] = cal.robot_run(
            r.robot_id,
            f.z_raw,
            f.motor,
            f.height,
            s["forward_m"],
            float(np.hypot(f.x[-1] - f.x[0], f.y[-1] - f.y[0])),
            decays[r.robot_id],
            learner_decays,
            f.events,
        )
    out = {}
    for morph in pcal.MORPHS:
        own = {k: v for k, v in runs.items() if k.startswith(morph + "_")}
        periods = {k: max(1, v.period) for k, v in own.items()}
        shape = cal.d_free_target(own, runs, decays, periods)
        ev = cal.evaluate(own, study, shape)
        ev.targets["periods_within_all"] = sum(
            cal.period_ok(own[k].period, study.free_period_s[k]) for k in own
        )
        out[morph] = ev
    return out
