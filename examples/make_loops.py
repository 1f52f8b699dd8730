"""Write the two example loops (``loop-120bpm.wav``, ``loop-100bpm.wav``) beside this script.

Each is two bars of 4/4 made with NumPy (``coroboree.method.sound.click_track``): a 1 kHz click on
every beat and a low 150 Hz hit on each bar's first beat, 22,050 Hz mono 16-bit, so the loop
repeats seamlessly (two bars last 4.0 s at 120 bpm, 4.8 s at 100 bpm). Teach the study's
robots with them:

    python examples/make_loops.py
    coro pairs configs/study.toml --teachers-wav examples --gamma 10
"""

from __future__ import annotations

from pathlib import Path

from coroboree.method import sound as audio

RATE = 22050
LOOPS = {"loop-120bpm.wav": 120.0, "loop-100bpm.wav": 100.0}
BARS, BEATS_PER_BAR = 2, 4
HERE = Path(__file__).resolve().parent


def loop(bpm: float, sr: int = RATE):
    """Two bars at ``bpm``: clicks on every beat, a low hit on every downbeat (mono, peak 0.9)."""
    seconds = BARS * BEATS_PER_BAR * 60.0 / bpm
    beats, _ = audio.click_track(bpm, seconds, sr, pitch_hz=1000.0)
    downbeats, _ = audio.click_track(bpm / BEATS_PER_BAR, seconds, sr, pitch_hz=150.0)
    return audio.normalise(beats + downbeats)


def main(folder: Path = HERE) -> list[Path]:
    """Write both loops into ``folder``; their paths."""
    written = []
    for name, bpm in LOOPS.items():
        path = folder / name
        audio.write_wav(path, loop(bpm), RATE)
        written.append(path)
    return written


if __name__ == "__main__":
    for path in main():
        print(path)
