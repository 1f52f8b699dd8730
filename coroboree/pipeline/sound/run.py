"""The sound family run: a learner hearing a sound file (``coro learn --teacher-wav``), every
learner against every sound (``coro pairs --teachers-wav``), and step events made sound
(``coro sonify``)."""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from coroboree.config import ExperimentConfig
from coroboree.errors import CoroError
from coroboree.method import sound as sound_science
from coroboree.pipeline import plan, robotsets
from coroboree.pipeline.jobs import SILENT, Job, Progress, RunReport, run_jobs
from coroboree.pipeline.social import run as social
from coroboree.pipeline.social.freerun import compute_free, load_free
from coroboree.pipeline.social.pairs import (
    PairRun,
    heard_events,
    recorded_spec,
    run_pair_here,
    simulate_pair,
)
from coroboree.pipeline.social.teachers import load_teacher
from coroboree.pipeline.sound import jobs as sound_jobs
from coroboree.robot.robot import Robot
from coroboree.store import schemas
from coroboree.store.store import JobRecord, Store


def listen_settings(
    cfg: ExperimentConfig | None, impulse: float | None = None
) -> sound_jobs.ListenSettings:
    """How sound files become teacher signals under ``cfg`` (its stage length; without a config
    the protocol's default 60 s), with ``impulse`` z_raw per onset (default 50)."""
    settings = sound_jobs.ListenSettings
    n_frames = cfg.protocol.n_frames if cfg is not None else settings().n_frames
    return settings(
        impulse=sound_science.IMPULSE if impulse is None else impulse, n_frames=n_frames
    )


def listen(
    cfg: ExperimentConfig | None, store: Store, path: Path, impulse: float | None = None
) -> sound_jobs.Heard:
    """A sound file's onsets as a teacher signal; its sound job is stored. A file that cannot
    be read or holds no onset stores nothing."""
    heard = sound_jobs.listen_file(Path(path), listen_settings(cfg, impulse))
    sound_jobs.store_heard(store, heard)
    return heard


def free_record(cfg: ExperimentConfig, store: Store, robot: Robot) -> JobRecord:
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
) -> PairRun:
    """One learner hearing a sound file, in this process; the sound, the pair and its trace
    are stored (the file is checked before anything is)."""
    social.check_gammas((gamma,))
    heard = sound_jobs.listen_file(Path(wav), listen_settings(cfg, impulse))
    robot = robotsets.robot_or_import(cfg, store, learner)
    if robot.spec().filter is None:
        raise CoroError(f"the learner {robot.robot_id} has no filter genotype")
    free = free_record(cfg, store, robot)
    sound_jobs.store_heard(store, heard)
    spec = sound_jobs.sound_pair_spec(
        heard.teacher_id,
        heard.spec.key,
        robot.robot_id,
        free.key,
        plan.protocol_for(cfg, gamma),
        cfg.protocol.d_window,
    )
    return run_pair_here(store, spec, f"{heard.teacher_id}->{robot.robot_id}")


@dataclass(frozen=True)
class SoundSweepRun:
    """One Γ and learned-stage variant: the pair jobs' report and the sound sweep's record
    (None while a pair is missing)."""

    gamma: float
    learned_stage: str
    report: RunReport
    record: JobRecord | None


@dataclass(frozen=True)
class SoundPairsRun:
    """The sounds heard, the learners' free runs, and per Γ and variant the sound sweep."""

    heard: tuple[sound_jobs.Heard, ...]
    free: social.SocialRun
    learners: tuple[Robot, ...]
    sweeps: tuple[SoundSweepRun, ...]


def run_sound_pairs(
    cfg: ExperimentConfig,
    store: Store,
    folder: Path,
    gammas: tuple[float, ...] | None = None,
    source: str | None = None,
    resume: bool = False,
    impulse: float | None = None,
    progress: Progress = SILENT,
) -> SoundPairsRun:
    """Every learner of the config's robot set (foot-draggers included: they only learn) against
    every WAV in ``folder``, one pair job each, then one sound sweep per Γ and learned-stage
    variant. Every file is read and listened to before anything is stored."""
    gammas = tuple(gammas or cfg.protocol.gammas)
    social.check_gammas(gammas)
    settings = listen_settings(cfg, impulse)
    heard = [sound_jobs.listen_file(p, settings) for p in sound_jobs.sound_files(Path(folder))]
    free = social.record_free(cfg, store, source, progress)
    learned = free.free.learners
    learners = [r for r in learned.robots if r.robot_id in learned.summaries]
    if not learners:
        raise CoroError("no learner's free run is done (see 'coro status')")
    for h in heard:
        sound_jobs.store_heard(store, h)
    info = {"config": cfg.name, "robots": source or cfg.robots.source}
    out = []
    for gamma in gammas:
        for variant in cfg.protocol.learned_stages:
            run = sound_jobs.run_sound_sweep(
                cfg, store, heard, learners, learned.keys, gamma, info, resume, progress, variant
            )
            out.append(SoundSweepRun(gamma, variant, run.report, run.record))
    return SoundPairsRun(tuple(heard), free, tuple(learners), tuple(out))


SONIFY_STAGES = ("free", "sync", "learned")


@dataclass(frozen=True)
class Sonified:
    """Step events as a stereo WAV: its samples, what is on each channel, how many events."""

    samples: np.ndarray
    left: str
    right: str
    counts: tuple[int, int]


def _pair_record(store: Store, ref: str) -> JobRecord | None:
    """The done pair job whose key starts with ``ref`` (at least 6 hex digits), else None."""
    if len(ref) < 6 or any(c not in "0123456789abcdef" for c in ref.lower()):
        return None
    keys = [e["key"] for e in store.explain(ref.lower()) if e.get("kind") == schemas.PAIR.name]
    recs = [r for r in (store.record(schemas.PAIR.name, k) for k in dict.fromkeys(keys)) if r]
    if len(recs) > 1:
        raise CoroError(f"{len(recs)} pair jobs have keys starting {ref!r}: give more of the key")
    return recs[0] if recs else None


def sonify(
    cfg: ExperimentConfig, store: Store, ref: str, out: Path, stage: str = "free"
) -> tuple[Sonified, float]:
    """Step events written as a stereo 44.1 kHz WAV at ``out``, one pitch per foot, and its
    seconds. A robot id: its free run (the config's record-free job, run unless done) on both
    channels; a pair key: the teacher's signal as heard on the left, the learner's stage
    ``stage`` on the right (the pair is rerun: same key, same run)."""
    if stage not in SONIFY_STAGES:
        raise CoroError(f"--stage must be one of {', '.join(SONIFY_STAGES)}, got {stage!r}")
    pair = _pair_record(store, ref)
    if pair is None and re.fullmatch(r"[0-9a-f]{6,64}", ref):
        raise CoroError(
            f"no pair job with a key starting {ref!r} in the store {store.root}, nor a robot "
            "of that id (a pair job's key: 'coro learn TEACHER LEARNER' prints it)"
        )
    made = _robot_sound(cfg, store, ref, stage) if pair is None else _pair_sound(store, pair, stage)
    sound_science.write_wav(Path(out), made.samples)
    return made, len(made.samples) / sound_science.OUT_RATE


def _robot_sound(cfg: ExperimentConfig, store: Store, ref: str, stage: str) -> Sonified:
    robot = robotsets.robot_or_import(cfg, store, ref)
    if stage != "free":
        raise CoroError(
            f"a robot alone has only its free run: use --stage free, or give a pair key "
            f"for the {stage} stage"
        )
    events = load_free(store, free_record(cfg, store, robot)).events
    track = sound_science.sonify_events(events)
    name = f"{robot.robot_id} (free run)"
    return Sonified(sound_science.stereo(track, track), name, name, (int(events.sum()),) * 2)


def _pair_sound(store: Store, pair: JobRecord, stage: str) -> Sonified:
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
    left, right = sound_science.sonify_events(t_events), sound_science.sonify_events(gait.events)
    counts = (int(t_events.sum()), int(gait.events.sum()))
    return Sonified(
        sound_science.stereo(left, right),
        f"{row['teacher']} (teacher)",
        f"{row['learner']} ({stage} stage)",
        counts,
    )


def outcomes(store: Store, rec: JobRecord) -> Any:
    """Per sound its outcomes in a done sound sweep (``jobs.sound_outcomes``)."""
    return sound_jobs.sound_outcomes(*sound_jobs.load_sound_sweep(store, rec))
