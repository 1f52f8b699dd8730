"""Where a pair's teacher signal comes from: a robot's free run, a learned gait, or a sound.

A pair job's ``teacher`` input names a job; its ``teacher_source`` parameter
says which kind (absent: ``"free"``, a record-free job, so the keys of
ordinary pairs are what they always were):

- ``"free"`` — a robot's free run (``record-free``): the study's protocol;
- ``"learned"`` — a pair job run with ``keep_learned``: the learner's step
  events in its self-synchronised stage (its ``learned_signal`` table), so a
  learned gait can teach the next learner (transmission chains);
- ``"sound"`` — a ``sound`` job (``coro listen``): a sound file's onsets,
  one impulse each, fitted to the stage (``coroboree.method.sound``); no body, so
  its period (``audio.sound_period``) is given in frames;

Every source gives the same :class:`Teacher`: z_raw (50 per step event), the
events per channel, and the motor signals when a body made them (for the
teacher period, estimated as for gaits); a source without a body gives its
period in frames instead.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import pyarrow as pa

from coroboree.method import metrics
from coroboree.robot.sim.episode import Trajectory
from coroboree.store import schemas
from coroboree.store.store import JobRecord, Store

FREE, LEARNED, SOUND = "free", "learned", "sound"
SOURCE_KINDS = {
    FREE: schemas.RECORD_FREE.name,
    LEARNED: schemas.PAIR.name,
    SOUND: schemas.SOUND.name,
}


@dataclass(frozen=True)
class Teacher:
    """A teacher signal as a pair job hears it.

    events: (N, channels) bool; motor: (N, limbs) complex or None; period_frames:
    the period when there is no motor signal to estimate it from.
    """

    label: str
    morphology: str
    z_raw: np.ndarray
    events: np.ndarray
    motor: np.ndarray | None = None
    period_frames: int | None = None

    @property
    def n_frames(self) -> int:
        return len(self.z_raw)

    def period(self, convention: str) -> int:
        """The teacher's period in frames: from its motor signals as for gaits, else as given."""
        if self.motor is not None:
            n = self.n_frames
            return metrics.periodicity(
                self.motor.T, start=metrics.analysis_start(n), convention=convention
            ).period
        if self.period_frames is None:
            raise ValueError(f"the teacher signal {self.label} has no period")
        return int(self.period_frames)


def teacher_source(params: dict[str, Any]) -> str:
    """The source of a pair job's teacher (``"free"`` when its parameters do not say)."""
    return str(params.get("teacher_source", FREE))


def teacher_record(store: Store, params: dict[str, Any], key: str) -> JobRecord:
    """The done job a pair's teacher signal comes from."""
    source = teacher_source(params)
    if source not in SOURCE_KINDS:
        raise ValueError(f"unknown teacher source {source!r}")
    rec = store.record(SOURCE_KINDS[source], key)
    if rec is None:
        raise RuntimeError(f"the pair's teacher ({source}, job {key[:12]}) is not in the store")
    return rec


def has_learned_gait(rec: JobRecord) -> bool:
    """Whether a pair job kept a learned gait (run with keep_learned, its feedback stage ran)."""
    return "learned_signal" in rec.done["tables"]


def load_teacher(store: Store, params: dict[str, Any], key: str) -> Teacher:
    """The teacher signal of a pair job with parameters ``params`` and teacher input ``key``."""
    from coroboree.pipeline.social.freerun import load_free

    rec = teacher_record(store, params, key)
    source = teacher_source(params)
    if source == FREE:
        free = load_free(store, rec)
        return Teacher(
            str(rec.params["robot_id"]),
            str(rec.params["robot"]["morphology"]),
            free.z_raw,
            free.events,
            free.motor,
        )
    if source == SOUND:  # a sound file's onsets: one channel, no body
        from coroboree.method.sound import sound_period

        signal = store.read_table(rec, "signal")
        z_raw = signal["z_raw"].to_numpy()
        convention = str(params.get("protocol", {}).get("period", "ours"))
        return Teacher(
            str(params.get("teacher_id", key[:12])),
            SOUND,
            z_raw,
            (signal["onsets"].to_numpy() > 0)[:, None],
            None,
            sound_period(z_raw, convention),
        )
    # a learned gait: the learner of that pair job, in its self-synchronised stage
    if not has_learned_gait(rec):
        raise RuntimeError(
            f"the pair job {key[:12]} kept no learned gait (its feedback stage did not run, "
            "or it was not run with keep_learned)"
        )
    row = store.read_table(rec, "pair").to_pylist()[0]
    table = store.read_table(rec, "learned_signal")
    motor = np.array(table["motor_re"].to_pylist()) + 1j * np.array(table["motor_im"].to_pylist())
    return Teacher(
        f"{row['learner']} (learned from {row['teacher']})",
        str(row["learner_morphology"]),
        table["z_raw"].to_numpy(),
        np.array(table["events"].to_pylist(), dtype=bool),
        motor,
    )


def learned_signal_table(traj: Trajectory, x_learned: np.ndarray, impulse: float) -> pa.Table:
    """A learner's self-synchronised stage as a teacher signal (``schemas.LEARNED_SIGNAL``):
    ``impulse`` per step event, as a free run's z_raw."""
    return pa.Table.from_pydict(
        {
            "frame": np.arange(traj.n_frames, dtype=np.int32),
            "z_raw": traj.impulses(impulse),
            "events": traj.events.tolist(),
            "motor_re": traj.motor.real.tolist(),
            "motor_im": traj.motor.imag.tolist(),
            "x_learned": np.asarray(x_learned, dtype=np.float64),
        },
        schema=schemas.LEARNED_SIGNAL,
    )
