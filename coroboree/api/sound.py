"""Sound as a teacher and steps as sound (coro listen, coro learn --teacher-wav, coro sonify)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from coroboree.api.pairs import FreeRunsResult, LearnResult, _report_dict, learn_result
from coroboree.config import ExperimentConfig
from coroboree.pipeline.jobs import SILENT, Progress, RunReport
from coroboree.pipeline.sound import run as sound_run
from coroboree.robot.robot import Robot
from coroboree.store.store import Store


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
    return learn_result(sound_run.learn_from_sound(cfg, store, wav, learner, gamma, impulse))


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
    every WAV in ``folder``, one pair job each, then one sound sweep per Γ and learned-stage
    variant. Every file is read and listened to before anything is stored."""
    run = sound_run.run_sound_pairs(cfg, store, folder, gammas, source, resume, impulse, progress)
    sweeps = tuple(
        SoundSweepResult(
            s.gamma,
            s.report,
            None if s.record is None else s.record.key,
            None if s.record is None else sound_run.outcomes(store, s.record),
            s.learned_stage,
        )
        for s in run.sweeps
    )
    free = FreeRunsResult.of(run.free.free, run.free.free_report)
    return SoundPairsResult(run.heard, free, run.learners, sweeps)


SONIFY_STAGES = sound_run.SONIFY_STAGES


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


def sonify(
    cfg: ExperimentConfig, store: Store, ref: str, out: Path, stage: str = "free"
) -> SonifyResult:
    """``coro sonify``: step events as a stereo 44.1 kHz WAV, one pitch per foot. A robot id: its
    free run (the config's record-free job, run unless done) on both channels; a pair key:
    the teacher's signal as heard on the left, the learner's stage ``stage`` on the right (the
    pair is rerun: same key, same run)."""
    made, seconds = sound_run.sonify(cfg, store, ref, out, stage)
    return SonifyResult(Path(out), stage, seconds, made.left, made.right, *made.counts)
