"""Tables of sounds as teachers (``coro listen``, ``coro pairs --teachers-wav``); times in s,
rates in Hz."""

from __future__ import annotations

import pyarrow as pa

# A sound file's onsets as a teacher signal (coroboree.method.sound): the file's sha256, its onsets,
# the impulse train fitted to a stage (looped or cut), its period and stability (s).
SOUND_SUMMARY = pa.schema(
    [
        pa.field("sha256", pa.string(), nullable=False),  # of the file's bytes
        pa.field("sample_rate", pa.int64(), nullable=False),  # Hz
        pa.field("channels", pa.int64(), nullable=False),
        pa.field("duration_s", pa.float64(), nullable=False),
        pa.field("n_onsets", pa.int64(), nullable=False),  # onsets found in the file
        pa.field("n_frames", pa.int64(), nullable=False),  # the stage the signal is fitted to
        pa.field("length_rule", pa.string(), nullable=False),  # "loop" | "cut" | "exact"
        pa.field("impulses", pa.int64(), nullable=False),  # onsets in the fitted signal
        pa.field("impulse", pa.float64(), nullable=False),  # z_raw per onset
        pa.field("mean_input", pa.float64(), nullable=False),  # mean z_raw (≈ mean z_T, any γ)
        pa.field("period_s", pa.float64(), nullable=False),  # audio.sound_period; 0: none
        pa.field("peak_period_s", pa.float64(), nullable=False),  # the highest peak's lag
        pa.field("stability", pa.float64(), nullable=False),  # the highest peak's height
    ]
)
SOUND_ONSETS = pa.schema(
    [
        pa.field("time_s", pa.float64(), nullable=False),  # from the start of the file
        pa.field("strength", pa.float64(), nullable=False),  # librosa's onset strength
    ]
)
SOUND_SIGNAL = pa.schema(
    [
        pa.field("frame", pa.int32(), nullable=False),
        pa.field("z_raw", pa.float64(), nullable=False),  # impulse × onsets in the frame
        pa.field("onsets", pa.int32(), nullable=False),
    ]
)
# The sound teachers of a sound sweep: the teacher id its pair rows use, its sound job.
SOUND_TEACHERS = pa.schema(
    [
        pa.field("teacher", pa.string(), nullable=False),
        pa.field("sound_key", pa.string(), nullable=False),
        *SOUND_SUMMARY,
    ]
)
