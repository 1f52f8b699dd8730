"""Sound as a teacher and steps as sound (coro listen, coro learn --teacher-wav, coro sonify)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from coroboree.api.pairs import (
    FreeRunsResult,
    LearnResult,
    _report_dict,
    check_gammas,
    learn_here,
    record_free,
)
from coroboree.config import ExperimentConfig
from coroboree.errors import CoroError
from coroboree.pipeline import plan, robotsets
from coroboree.pipeline.jobs import SILENT, Job, Progress, RunReport, run_jobs
from coroboree.pipeline.social.freerun import compute_free
from coroboree.robot.robot import Robot
from coroboree.store import schemas
from coroboree.store.store import JobRecord, Store


def listen_settings(cfg: ExperimentConfig | None, impulse: float | None = None) -> Any:
    """How sound files become teacher signals under ``cfg`` (its stage length; without a config
    the protocol's default 60 s), with ``impulse`` z_raw per onset (default 50)."""
    from coroboree.method import sound as audio
    from coroboree.pipeline.sound.jobs import ListenSettings

    n_frames = cfg.protocol.n_frames if cfg is not None else ListenSettings().n_frames
    return ListenSettings(impulse=audio.IMPULSE if impulse is None else impulse, n_frames=n_frames)


def listen(
    cfg: ExperimentConfig | None, store: Store, path: Path, impulse: float | None = None
) -> Any:
    """``coro listen``: a sound file's onsets as a teacher signal (``pipeline.sound.Heard``);
    its sound job is stored. A file that cannot be read or holds no onset stores nothing."""
    from coroboree.pipeline.sound.jobs import listen_file, store_heard

    heard = listen_file(Path(path), listen_settings(cfg, impulse))
    store_heard(store, heard)
    return heard


def _robot(cfg: ExperimentConfig, store: Store, ref: str) -> Robot:
    """A robot by id or genotype file (the study's robots imported when needed)."""
    return robotsets.robot_or_import(cfg, store, ref)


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
    from coroboree.pipeline.sound.jobs import listen_file, sound_pair_spec, store_heard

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
    return learn_here(store, spec, f"{heard.teacher_id}->{robot.robot_id}")


@dataclass(frozen=True)
class SoundSweepResult:
    """One Γ of ``coro pairs --teachers-wav``: the pair jobs' report, the sound-sweep key
    (None while a pair is missing) and per sound its outcomes (``pipeline.sound.sound_outcomes``;
    None without a sweep)."""

    gamma: float
    report: RunReport
    sweep_key: str | None
    outcomes: pd.DataFrame | None = None
    learned_stage: str = "paper"

    def to_dict(self) -> dict[str, Any]:
        return {
            "gamma": self.gamma,
            "learned_stage": self.learned_stage,
            "sweep_key": self.sweep_key,
            "report": _report_dict(self.report),
        }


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

    def to_dict(self) -> dict[str, Any]:
        return {
            "ok": self.ok,
            "sounds": [h.teacher_id for h in self.sounds],
            "learners": [r.robot_id for r in self.learners],
            "free": self.free.to_dict(),
            "sweeps": [s.to_dict() for s in self.sweeps],
        }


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
    from coroboree.pipeline.sound import jobs as sound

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
    info = {"config": cfg.name, "robots": source or cfg.robots.source}
    out = []
    for gamma in gammas:
        for variant in cfg.protocol.learned_stages:
            run = sound.run_sound_sweep(
                cfg, store, heard, learners, free.free.keys, gamma, info, resume, progress, variant
            )
            if run.record is None:
                out.append(SoundSweepResult(gamma, run.report, None, None, variant))
                continue
            outcomes = sound.sound_outcomes(*sound.load_sound_sweep(store, run.record))
            out.append(SoundSweepResult(gamma, run.report, run.record.key, outcomes, variant))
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

    def to_dict(self) -> dict[str, Any]:
        return {**self.__dict__, "path": str(self.path)}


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
) -> SonifyResult:
    """``coro sonify``: step events as a stereo 44.1 kHz WAV, one pitch per foot. A robot id: its
    free run (the config's record-free job, run unless done) on both channels; a pair key:
    the teacher's signal as heard on the left, the learner's stage ``stage`` on the right (the
    pair is rerun: same key, same run)."""
    from coroboree.method import sound as audio
    from coroboree.pipeline.social.freerun import load_free
    from coroboree.pipeline.social.pairs import heard_events, recorded_spec, simulate_pair
    from coroboree.pipeline.social.teachers import load_teacher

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
