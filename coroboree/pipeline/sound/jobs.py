"""sound jobs (a sound file as a teacher signal) and sound-sweep jobs (learners of sounds).

A ``sound`` job is keyed by the sha256 of the file's bytes and the settings
(onset detection, impulse per onset, the stage length it is fitted to), not
by its name or path: the same bytes under another name are the same job. Its
tables: ``summary`` (one row), ``onsets`` (the file's onset times) and
``signal`` (the impulse train on the 15 ms frames, looped or cut to the stage,
``coroboree.method.sound``). A pair job with ``teacher_source = "sound"`` has a sound
job as its teacher input (``pipeline.teachers``).

Sound teachers do not enter the robot sweeps (``pair-sweep``), whose analysis
keeps only robots that teach; a ``sound-sweep`` job (one per Γ) gathers the
rows of every learner × sound pair instead, and the sounds it used.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import pandas as pd
import pyarrow as pa

from coroboree.errors import CoroError
from coroboree.method import sound as audio
from coroboree.method.social import ProtocolParams
from coroboree.method.statistics import analysis
from coroboree.pipeline.jobs import SILENT, Job, Progress
from coroboree.pipeline.social.pairs import compute_pair, pair_spec
from coroboree.pipeline.social.teachers import SOUND
from coroboree.robot.control.params import FRAME_SECONDS
from coroboree.seeds import derive_seed
from coroboree.store import schemas
from coroboree.store.store import JobRecord, JobSpec, Store, StoreError, job_spec

if TYPE_CHECKING:
    from coroboree.config import ExperimentConfig
    from coroboree.pipeline.social.sweeps import SweepRun
    from coroboree.robot.robot import Robot

LENGTH_RULE = "loop when shorter, cut when longer"  # audio.onset_counts
SOUND_SUFFIXES = (".wav",)


@dataclass(frozen=True)
class ListenSettings:
    """How a sound becomes a teacher signal: onset detection, z_raw per onset, stage length."""

    onsets: audio.OnsetSettings = field(default_factory=audio.OnsetSettings)
    impulse: float = audio.IMPULSE
    n_frames: int = 4000

    def __post_init__(self) -> None:
        if not (self.impulse > 0 and np.isfinite(self.impulse)):
            raise CoroError(f"the impulse per onset must be positive, got {self.impulse}")
        if self.n_frames < 2:
            raise CoroError(f"a stage of {self.n_frames} frames is too short")


def sound_spec(sha256: str, settings: ListenSettings) -> JobSpec:
    """The sound job of a file with this sha256 under ``settings``."""
    params = {
        "sha256": sha256,
        "onsets": settings.onsets.params(),
        "impulse": float(settings.impulse),
        "n_frames": int(settings.n_frames),
        "length_rule": LENGTH_RULE,
    }
    return job_spec(schemas.SOUND, params)


@dataclass(frozen=True)
class Heard:
    """A sound file listened to (nothing stored yet): its teacher id (the file's stem), its job
    and the job's tables."""

    path: Path
    teacher_id: str
    spec: JobSpec
    tables: dict[str, pa.Table]

    @property
    def summary(self) -> dict[str, Any]:
        return self.tables["summary"].to_pylist()[0]

    @property
    def z_raw(self) -> np.ndarray:
        return self.tables["signal"]["z_raw"].to_numpy()

    @property
    def onset_times(self) -> np.ndarray:
        return self.tables["onsets"]["time_s"].to_numpy()


def sound_tables(sound: audio.Sound, sha256: str, settings: ListenSettings) -> dict[str, pa.Table]:
    """The tables of a sound job: the onsets of ``sound``, its signal on the stage, its summary."""
    times, strengths = audio.detect_onsets(sound, settings.onsets)
    counts = audio.onset_counts(times, sound.duration_s, settings.n_frames)
    z_raw = settings.impulse * counts.astype(np.float64)
    per = audio.sound_periodicity(z_raw)
    summary = {
        "sha256": sha256,
        "sample_rate": sound.sr,
        "channels": sound.channels,
        "duration_s": sound.duration_s,
        "n_onsets": len(times),
        "n_frames": settings.n_frames,
        "length_rule": audio.length_rule(sound.duration_s, settings.n_frames),
        "impulses": int(counts.sum()),
        "impulse": float(settings.impulse),
        "mean_input": float(np.mean(z_raw)),
        "period_s": per.fundamental * FRAME_SECONDS,
        "peak_period_s": per.period * FRAME_SECONDS,
        "stability": per.stability,
    }
    return {
        "summary": schemas.table_from_rows([summary], schemas.SOUND_SUMMARY),
        "onsets": pa.Table.from_pydict(
            {"time_s": times, "strength": strengths}, schema=schemas.SOUND_ONSETS
        ),
        "signal": pa.Table.from_pydict(
            {
                "frame": np.arange(settings.n_frames, dtype=np.int32),
                "z_raw": z_raw,
                "onsets": counts.astype(np.int32),
            },
            schema=schemas.SOUND_SIGNAL,
        ),
    }


def listen_file(path: Path, settings: ListenSettings) -> Heard:
    """Read, hash and listen to one sound file; CoroError when it cannot be read or holds no
    onset. Stores nothing."""
    data, sound = audio.read_wav(path)
    sha = hashlib.sha256(data).hexdigest()
    tables = sound_tables(sound, sha, settings)
    if tables["onsets"].num_rows == 0:
        raise CoroError(f"no onsets found in {path} (silent, or no percussive attacks)")
    return Heard(Path(path), Path(path).stem, sound_spec(sha, settings), tables)


def store_heard(store: Store, heard: Heard) -> JobRecord:
    """Write the sound job of ``heard`` unless it is done; its record."""
    if store.status(heard.spec) == "done":
        return store.record(heard.spec.kind, heard.spec.key)
    return store.write_job(heard.spec, heard.tables, info={"label": heard.path.name})


def sound_files(folder: Path) -> list[Path]:
    """The WAV files directly in ``folder``, by name; CoroError for a missing or empty folder or
    two files of one name (their stem is their teacher id)."""
    folder = Path(folder)
    if not folder.is_dir():
        raise CoroError(f"{folder} is not a folder")
    files = sorted(
        p for p in folder.iterdir() if p.is_file() and p.suffix.lower() in SOUND_SUFFIXES
    )
    if not files:
        raise CoroError(f"no .wav files in {folder}")
    stems = [p.stem for p in files]
    twice = sorted({s for s in stems if stems.count(s) > 1})
    if twice:
        raise CoroError(f"two sound files are named {twice[0]} in {folder}")
    return files


def sound_stage_seed(stage_seeds: str, sound_key: str, learner_key: str) -> int | None:
    """The seed of the stages after the free one (``plan.stage_seed`` for a teacher that is no
    robot of the study's list): None with ``stage_seeds = "learner"``, else derived from the
    two keys."""
    if stage_seeds != "pair":
        return None
    return derive_seed(0, "stages", sound_key, learner_key)


def sound_pair_spec(
    teacher_id: str,
    sound_key: str,
    learner_id: str,
    learner_key: str,
    protocol: ProtocolParams,
    d_window: str,
) -> JobSpec:
    """The pair job of a learner hearing a sound (its signal as recorded: thinning is a rule
    for robot teachers)."""
    return pair_spec(
        teacher_id,
        sound_key,
        learner_id,
        learner_key,
        protocol,
        d_window,
        stage_seed=sound_stage_seed(protocol.stage_seeds, sound_key, learner_key),
        teacher_source=SOUND,
    )


def sound_sweep_spec(
    gamma: float, pair_keys: list[str], sounds: dict[str, str], settings: dict[str, Any]
) -> JobSpec:
    """The sound-sweep job of one Γ: its pair jobs and its sounds (teacher id → sound job)."""
    inputs = {f"pair{i:05d}": k for i, k in enumerate(pair_keys)}
    inputs.update({f"sound:{name}": key for name, key in sorted(sounds.items())})
    return job_spec(schemas.SOUND_SWEEP, {"gamma": gamma, **settings}, inputs)


def compute_sound_sweep(spec: JobSpec, store: Store) -> dict[str, pa.Table]:
    """Gather the pair rows of a sound sweep and the summaries of its sounds."""
    pairs, sounds = [], []
    for name in sorted(spec.inputs):
        key = spec.inputs[name]
        if name.startswith("pair"):
            rec = store.record(schemas.PAIR.name, key)
            if rec is None:
                raise RuntimeError(f"pair job {key[:12]} is not done")
            pairs.append(store.read_table(rec, "pair"))
        else:
            rec = store.record(schemas.SOUND.name, key)
            if rec is None:
                raise RuntimeError(f"sound job {key[:12]} is not done")
            row = store.read_table(rec, "summary").to_pylist()[0]
            sounds.append({"teacher": name.partition(":")[2], "sound_key": key, **row})
    return {
        "pairs": pa.concat_tables(pairs) if pairs else schemas.PAIRS.empty_table(),
        "sounds": schemas.table_from_rows(sounds, schemas.SOUND_TEACHERS),
    }


OUTCOME_COLUMNS = (
    "teacher",
    "period_s",
    "mean_input",
    "learners",
    "feedback_ran",
    "sync_success",
    "learn_success",
    "median_sync_ratio",
    "median_sync_stability",
    "median_learn_stability",
)


def sound_outcomes(pairs: pd.DataFrame, sounds: pd.DataFrame) -> pd.DataFrame:
    """Per sound of a sound sweep: its period (s) and mean input, how many learners heard it,
    how many ran the feedback stage, synchronised (d(x_S, x_F) > d(x_S, z_T)) and learned
    (d(x_L, x_F) > d(x_L, z_T)); the median of the learners' sync period over the sound's, and
    the median sync and learned stabilities (learned: pairs with mean feedback > 0)."""
    rows = []
    for s in sounds.itertuples():
        df = pairs[pairs["teacher"] == s.teacher]
        learned = df[df["status"] == "learned"]
        fed = learned[pd.to_numeric(learned["mean_feedback"], errors="coerce") > 0]
        ratio = df["sync_period"] / s.period_s if s.period_s > 0 else pd.Series(dtype=float)
        rows.append(
            {
                "teacher": s.teacher,
                "period_s": s.period_s,
                "mean_input": s.mean_input,
                "learners": len(df),
                "feedback_ran": len(learned),
                "sync_success": analysis.success(df, "sync")[0],
                "learn_success": analysis.success(learned, "learn")[0],
                "median_sync_ratio": float(ratio.median()) if len(ratio) else float("nan"),
                "median_sync_stability": float(df["sync_stability"].median()),
                "median_learn_stability": float(fed["learn_stability"].median()),
            }
        )
    return pd.DataFrame(rows, columns=list(OUTCOME_COLUMNS))


def load_sound_sweep(store: Store, rec: JobRecord) -> tuple[pd.DataFrame, pd.DataFrame]:
    """A sound sweep's pair rows and sounds, as DataFrames."""
    return (
        store.read_table(rec, "pairs").to_pandas(),
        store.read_table(rec, "sounds").to_pandas(),
    )


@dataclass(frozen=True)
class StoredSoundSweep:
    """One sound sweep of the store: its record, pair rows, sounds and per-sound outcomes."""

    rec: JobRecord
    pairs: pd.DataFrame
    sounds: pd.DataFrame
    outcomes: pd.DataFrame

    @property
    def config(self) -> str:
        return str(self.rec.done.get("info", {}).get("config", ""))

    @property
    def robots(self) -> str:
        return str(self.rec.done.get("info", {}).get("robots", ""))


def stored_sound_sweeps(store: Store) -> tuple[list[StoredSoundSweep], list[str]]:
    """Every readable sound sweep of the store by config, Γ and key; notes on unreadable ones."""
    recs = sorted(
        store.iter_records(schemas.SOUND_SWEEP.name),
        key=lambda r: (str(r.done.get("info", {}).get("config", "")), r.params["gamma"], r.key),
    )
    out, notes = [], []
    for rec in recs:
        try:
            pairs, sounds = load_sound_sweep(store, rec)
        except StoreError as exc:
            notes.append(f"sound-sweep {rec.key[:12]} left out: {exc}")
            continue
        out.append(StoredSoundSweep(rec, pairs, sounds, sound_outcomes(pairs, sounds)))
    return out, notes


def run_sound_sweep(
    cfg: ExperimentConfig,
    store: Store,
    heard: list[Heard],
    learners: list[Robot],
    free_keys: dict[str, str],
    gamma: float,
    info: dict[str, Any],
    resume: bool = False,
    progress: Progress = SILENT,
    learned_stage: str | None = None,
) -> SweepRun:
    """One Γ and learned-stage variant (default: the config's first) of ``coro pairs
    --teachers-wav``: every learner against every sound (learners' record-free keys in
    ``free_keys``), then the sound sweep gathering them."""
    from coroboree.pipeline import plan
    from coroboree.pipeline.social.sweeps import run_pairs_then_gather

    protocol = plan.protocol_for(cfg, gamma, learned_stage)
    d_window = cfg.protocol.d_window
    jobs = [
        Job(
            sound_pair_spec(
                h.teacher_id, h.spec.key, r.robot_id, free_keys[r.robot_id], protocol, d_window
            ),
            compute_pair,
            f"{h.teacher_id}->{r.robot_id}",
        )
        for h in heard
        for r in learners
    ]
    sounds = {h.teacher_id: h.spec.key for h in heard}

    def sweep() -> Job:
        common = {"protocol": jobs[0].spec.params["protocol"], "d_window": d_window}
        spec = sound_sweep_spec(gamma, [j.spec.key for j in jobs], sounds, common)
        return Job(spec, compute_sound_sweep, f"sound sweep Γ={gamma:g}", info)

    desc = f"sound pairs {plan.sweep_label(cfg, gamma, protocol.learned_stage)}"
    return run_pairs_then_gather(
        store, cfg.runner, jobs, sweep, desc, "sound sweep", resume, progress
    )
