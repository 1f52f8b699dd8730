"""Sound in and out: a WAV's onsets as a teacher signal, click tracks, step events as sound.

Listening (``coro listen``): librosa's spectral-flux onset detector finds the
onsets of a WAV (mixed to mono); each onset becomes one impulse of
``impulse`` (default 50, the z_raw rule: one onset counts as one foot's step
event) on the controller's 15 ms frames (frame = round(t / 15 ms)). The
impulse train is fitted to a stage's length: a shorter sound is looped (its
onset times repeated every file duration, then quantised, so a loop does not
drift), a longer one is cut. Its period and stability come from
:func:`metrics.periodicity`, the estimator of gaits, applied to the impulse
train low-passed with a 50 ms time constant (see :func:`sound_periodicity`).

Sonifying (``coro sonify``): every step event becomes a short decaying sine
burst, one pitch per foot; the teacher on the left channel, the learner on the
right. Functions here are pure NumPy except :func:`detect_onsets` (librosa) and
the WAV reading and writing (soundfile).
"""

from __future__ import annotations

import io
import os
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from coroboree.errors import CoroError
from coroboree.method import metrics
from coroboree.robot.control.params import FRAME_SECONDS

IMPULSE = 50.0  # z_raw per onset, as per step event of a robot
SMOOTHING = 0.3  # per frame: the low-pass of the period estimate (time constant 50 ms)
OUT_RATE = 44100  # Hz, sonified WAVs
FOOT_PITCHES_HZ = (440.0, 660.0, 990.0, 1485.0, 2227.5, 3341.25)  # a fifth apart, per foot
HIT_SECONDS = 0.05  # length of one percussive hit
HIT_DECAY_SECONDS = 0.004  # its exponential decay (−87 dB at its end: no click when it stops)
PAD_SECONDS = 0.05  # silence put before a sound so that an onset at 0 s is found


@dataclass(frozen=True)
class OnsetSettings:
    """How onsets are found (librosa ``onset_strength`` and ``onset_detect``).

    sr: analysis sample rate (Hz; the sound is resampled); hop_length, n_fft:
    samples (64 and 256 at 22,050 Hz: 2.9 ms steps of an 11.6 ms window, so
    that hits one 15 ms frame apart stay two onsets); n_mels: mel bands;
    delta: peak-picking threshold over the local mean (librosa's default);
    wait_s: the shortest gap between two onsets (s), also the peak-picking
    pre-max window; avg_s: the local-mean window before and after (s).
    """

    sr: int = 22050
    hop_length: int = 64
    n_fft: int = 256
    n_mels: int = 40
    delta: float = 0.07
    wait_s: float = 0.01
    avg_s: float = 0.1

    def params(self) -> dict[str, Any]:
        return asdict(self)


@dataclass(frozen=True)
class Sound:
    """A decoded sound: mono samples (the channels' mean), sample rate (Hz), channels."""

    samples: np.ndarray
    sr: int
    channels: int

    @property
    def duration_s(self) -> float:
        return len(self.samples) / self.sr


def decode_wav(data: bytes, name: str) -> Sound:
    """Decode a sound file's bytes (WAV, or anything libsndfile reads); CoroError when it cannot."""
    import soundfile as sf

    try:
        samples, sr = sf.read(io.BytesIO(data), dtype="float64", always_2d=True)
    except Exception as exc:  # soundfile raises LibsndfileError, RuntimeError, TypeError
        why = str(exc).rpartition(": ")[2].rstrip(".") or type(exc).__name__
        raise CoroError(f"cannot read {name} as a sound file ({why})") from None
    if samples.shape[0] == 0:
        raise CoroError(f"{name} holds no samples")
    if not np.isfinite(samples).all():
        raise CoroError(f"{name} holds non-finite samples")
    return Sound(samples.mean(axis=1), int(sr), int(samples.shape[1]))


def read_wav(path: Path) -> tuple[bytes, Sound]:
    """The bytes of a sound file and the sound they hold; CoroError when missing or unreadable."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except IsADirectoryError:
        raise CoroError(f"{path} is a folder, not a sound file") from None
    except OSError as exc:
        raise CoroError(f"cannot read {path}: {exc.strerror or exc}") from None
    return data, decode_wav(data, str(path))


def detect_onsets(sound: Sound, settings: OnsetSettings) -> tuple[np.ndarray, np.ndarray]:
    """Onset times (s, from the start of the file, ascending) and their onset strengths."""
    import warnings

    import librosa

    y = sound.samples
    if sound.sr != settings.sr:
        y = librosa.resample(y, orig_sr=sound.sr, target_sr=settings.sr)
    pad = int(round(PAD_SECONDS * settings.sr))
    y = np.concatenate([np.zeros(pad), y])
    per_second = settings.sr / settings.hop_length
    with warnings.catch_warnings():  # empty mel filters at low sample rates: harmless here
        warnings.simplefilter("ignore", UserWarning)
        env = librosa.onset.onset_strength(
            y=y,
            sr=settings.sr,
            hop_length=settings.hop_length,
            n_fft=settings.n_fft,
            n_mels=settings.n_mels,
        )
    wait = max(1, int(round(settings.wait_s * per_second)))
    avg = max(1, int(round(settings.avg_s * per_second)))
    frames = librosa.onset.onset_detect(
        onset_envelope=env,
        sr=settings.sr,
        hop_length=settings.hop_length,
        pre_max=wait,
        post_max=1,
        pre_avg=avg,
        post_avg=avg + 1,
        delta=settings.delta,
        wait=wait,
    )
    times = frames * settings.hop_length / settings.sr - pad / settings.sr
    keep = (times >= -0.5 * FRAME_SECONDS) & (times < sound.duration_s)
    return np.clip(times[keep], 0.0, None), env[frames[keep]].astype(np.float64)


def length_rule(duration_s: float, n_frames: int) -> str:
    """How a sound of ``duration_s`` is fitted to ``n_frames``: loop (shorter by more than half a
    frame), cut (longer by more than half a frame) or exact."""
    stage = n_frames * FRAME_SECONDS
    if duration_s < stage - 0.5 * FRAME_SECONDS:
        return "loop"
    if duration_s > stage + 0.5 * FRAME_SECONDS:
        return "cut"
    return "exact"


def onset_counts(times: np.ndarray, duration_s: float, n_frames: int) -> np.ndarray:
    """Onsets per 15 ms frame over ``n_frames`` (int array): the onset times repeated every
    ``duration_s`` (a loop) as far as needed, rounded to frames, those past the end cut."""
    times = np.asarray(times, dtype=np.float64)
    if duration_s <= 0:
        raise ValueError(f"a sound must last longer than 0 s, got {duration_s}")
    repeats = int(np.ceil(n_frames * FRAME_SECONDS / duration_s)) + 1
    if length_rule(duration_s, n_frames) != "loop":
        repeats = 1
    every = (times[None, :] + duration_s * np.arange(repeats)[:, None]).ravel()
    frames = np.rint(every / FRAME_SECONDS).astype(np.int64)
    frames = frames[(frames >= 0) & (frames < n_frames)]
    return np.bincount(frames, minlength=n_frames).astype(np.int64)


def sound_periodicity(z_raw: np.ndarray, convention: str = "ours") -> metrics.Periodicity:
    """Period and stability of an impulse train, by the gaits' estimator (``metrics.periodicity``,
    the analysed part as for gaits) on the train low-passed with f = 0.3 per frame (50 ms).

    The low-pass plays the part of a gait's smooth motor signals: raw impulses a frame off
    (jitter, rounding to frames) do not correlate at all. The period of a sound is the
    estimator's ``fundamental`` (the shortest lag of a peak at least 80 % of the highest):
    on frame-quantised beats of a non-integer period the highest peak sits on a multiple of
    the beat where the rounding realigns (120 bpm: 33.3 frames, highest peak at 100).
    """
    z = np.asarray(z_raw, dtype=np.float64)
    smooth = metrics.lowpass(z, SMOOTHING)
    return metrics.periodicity(
        smooth[None, :], start=metrics.analysis_start(len(z)), convention=convention
    )


def sound_period(z_raw: np.ndarray, convention: str = "ours") -> int:
    """The period of an impulse train in frames (``sound_periodicity``'s fundamental; 0: none)."""
    return sound_periodicity(z_raw, convention).fundamental


# --- making sounds ------------------------------------------------------------------------


def hit(pitch_hz: float, sr: int = OUT_RATE) -> np.ndarray:
    """One percussive hit: a sine burst of ``pitch_hz`` with an abrupt attack and a 4 ms decay."""
    k = np.arange(int(round(HIT_SECONDS * sr)))
    return np.sin(2 * np.pi * pitch_hz * k / sr) * np.exp(-k / (HIT_DECAY_SECONDS * sr))


def render_hits(times_s: np.ndarray, pitch_hz: float, n_samples: int, sr: int) -> np.ndarray:
    """A mono track of ``n_samples`` with one hit at each time (s)."""
    out = np.zeros(n_samples)
    h = hit(pitch_hz, sr)
    for t in np.asarray(times_s, dtype=np.float64):
        i = int(round(t * sr))
        if 0 <= i < n_samples:
            m = min(len(h), n_samples - i)
            out[i : i + m] += h[:m]
    return out


def click_track(
    bpm: float,
    seconds: float,
    sr: int = OUT_RATE,
    drop: float = 0.0,
    jitter_s: float = 0.0,
    seed: int = 0,
    pitch_hz: float = 1000.0,
) -> tuple[np.ndarray, np.ndarray]:
    """A click track: mono samples (peak 0.9) and its click times (s).

    One click per beat from 0 s; each beat dropped with probability ``drop`` and moved by
    Gaussian jitter of ``jitter_s`` (s), drawn from ``seed``.
    """
    rng = np.random.default_rng(seed)
    beats = np.arange(0.0, seconds - 1e-9, 60.0 / bpm)
    times = beats + rng.normal(0.0, jitter_s, len(beats)) if jitter_s > 0 else beats
    kept = rng.random(len(beats)) >= drop
    times = np.clip(times[kept], 0.0, seconds)
    y = render_hits(times, pitch_hz, int(round(seconds * sr)), sr)
    return normalise(y), times


def event_times(events: np.ndarray) -> list[np.ndarray]:
    """Per foot (column of (N, m) events), the times (s) of its step events: frame × 15 ms."""
    ev = np.asarray(events, dtype=bool)
    return [np.flatnonzero(ev[:, j]) * FRAME_SECONDS for j in range(ev.shape[1])]


def sonify_events(events: np.ndarray, sr: int = OUT_RATE) -> np.ndarray:
    """A mono track of step events (N frames × m feet): a hit of foot j's pitch at each event,
    the track as long as the frames plus one hit."""
    ev = np.asarray(events, dtype=bool)
    if ev.shape[1] > len(FOOT_PITCHES_HZ):
        raise ValueError(f"at most {len(FOOT_PITCHES_HZ)} feet can be given pitches")
    n = int(round((ev.shape[0] * FRAME_SECONDS + HIT_SECONDS) * sr))
    out = np.zeros(n)
    for j, times in enumerate(event_times(ev)):
        out += render_hits(times, FOOT_PITCHES_HZ[j], n, sr)
    return out


def normalise(y: np.ndarray, peak: float = 0.9) -> np.ndarray:
    """Scale to a peak of ``peak`` (silence stays silence)."""
    top = float(np.max(np.abs(y))) if y.size else 0.0
    return y if top == 0.0 else y * (peak / top)


def stereo(left: np.ndarray, right: np.ndarray, peak: float = 0.9) -> np.ndarray:
    """(n, 2) samples of two mono tracks (the shorter padded with silence), one common scale."""
    n = max(len(left), len(right))
    out = np.zeros((n, 2))
    out[: len(left), 0] = left
    out[: len(right), 1] = right
    return normalise(out, peak)


def write_wav(path: Path, samples: np.ndarray, sr: int = OUT_RATE) -> None:
    """Write 16-bit PCM (mono (n,) or (n, channels)) atomically: a temp file, then a rename."""
    import soundfile as sf

    path = Path(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        sf.write(
            str(tmp), np.asarray(samples, dtype=np.float64), sr, subtype="PCM_16", format="WAV"
        )
        os.replace(tmp, path)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise CoroError(f"cannot write {path}: {exc.strerror or exc}") from None
