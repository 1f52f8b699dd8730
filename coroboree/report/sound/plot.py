"""Figures of sounds: one sound file as heard (``coro listen --plot``) and a sound sweep's
outcomes (the report's "Learning from sound")."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from coroboree.method import metrics
from coroboree.method import sound as audio
from coroboree.report.style import COLORS, MORPH_COLORS, figure, note, panel_label, save
from coroboree.robot.control.params import FRAME_SECONDS


def plot_heard(heard: Any, path: Path, window_s: float = 8.0) -> None:
    """A sound file as a teacher signal: its waveform and onsets (first ``window_s``), the
    impulse train and its low-pass on the frames, and the autocorrelation that gives the period."""
    _, sound = audio.read_wav(heard.path)
    s = heard.summary
    fig, axes = figure(3, 1, figsize=(10, 8))
    ax = axes[0]
    shown = min(window_s, sound.duration_s)
    n = int(round(shown * sound.sr))
    ax.plot(np.arange(n) / sound.sr, sound.samples[:n], lw=0.5, color="0.4")
    for t in heard.onset_times[heard.onset_times < shown]:
        ax.axvline(t, color=COLORS["sync"], lw=0.8, alpha=0.8)
    ax.set_xlim(0, shown)
    ax.set_xlabel("time in the file (s)")
    ax.set_ylabel("sample (mono)")
    ax.set_title(f"{heard.path.name}: {s['n_onsets']} onsets (orange) in {s['duration_s']:.2f} s")
    panel_label(ax, "A")

    ax = axes[1]
    z = heard.z_raw
    frames = min(len(z), int(round(window_s / FRAME_SECONDS)))
    t = np.arange(frames) * FRAME_SECONDS
    ax.vlines(t[z[:frames] > 0], 0, z[:frames][z[:frames] > 0], color=COLORS["teacher"], lw=1.0)
    ax.plot(t, metrics.lowpass(z, audio.SMOOTHING)[:frames], color=COLORS["free"], lw=1.0)
    ax.set_xlabel("time in the stage (s)")
    ax.set_ylabel("z_raw")
    ax.set_title(
        f"teacher signal: {s['impulse']:g} per onset on 15 ms frames ({s['length_rule']} to "
        f"{s['n_frames']} frames); blue: low-passed (50 ms), for the period"
    )
    panel_label(ax, "B")

    ax = axes[2]
    smooth = metrics.lowpass(z, audio.SMOOTHING)
    start = metrics.analysis_start(len(z))
    max_lag = min(len(z) - start - 1, int(round(4 * max(s["period_s"], 0.5) / FRAME_SECONDS)))
    if max_lag < 2:
        note(ax, "too short for an autocorrelation")
    else:
        ac = metrics.norm_autocorr(smooth[start:], max_lag)
        ax.plot(np.arange(max_lag + 1) * FRAME_SECONDS, ac, color=COLORS["free"], lw=1.2)
        if s["period_s"] > 0:
            ax.axvline(s["period_s"], color=COLORS["sync"], ls="--", lw=1.0)
        ax.set_xlabel("lag (s)")
        ax.set_ylabel("autocorrelation")
        ax.set_title(
            f"period {s['period_s']:.3f} s (dashed; the shortest peak ≥ 80 % of the highest), "
            f"stability {s['stability']:.3f}"
        )
    panel_label(ax, "C")
    save(fig, path)


def plot_sound_outcomes(outcomes: pd.DataFrame, pairs: pd.DataFrame, path: Path) -> None:
    """A: per sound, how many learners ran the feedback stage, synchronised and learned;
    B: per learner, its sync-stage period over the sound's period (log₂), by morphology."""
    fig, axes = figure(1, 2, figsize=(11, 4.2))
    ax = axes[0]
    x = np.arange(len(outcomes))
    width = 0.26
    bars = (
        ("feedback_ran", "feedback ran", COLORS["feedback"]),
        ("sync_success", "synchronised", COLORS["sync"]),
        ("learn_success", "learned", COLORS["learned"]),
    )
    for i, (col, label, color) in enumerate(bars):
        ax.bar(x + (i - 1) * width, outcomes[col], width, label=label, color=color)
    for xi, n in zip(x, outcomes["learners"], strict=True):
        ax.hlines(n, xi - 1.5 * width, xi + 1.5 * width, color="0.3", lw=1.0)
    ax.set_xticks(x, outcomes["teacher"], rotation=20, ha="right")
    ax.set_ylabel("learners (line: all learners)")
    ax.set_ylim(0, 1.35 * max(1, int(outcomes["learners"].max() if len(outcomes) else 1)))
    ax.legend(loc="upper right", ncol=3)
    panel_label(ax, "A")

    ax = axes[1]
    rng = np.random.default_rng(0)
    shown = False
    logs: list[float] = []
    for i, r in enumerate(outcomes.itertuples()):
        df = pairs[pairs["teacher"] == r.teacher]
        if r.period_s <= 0 or df.empty:
            continue
        ratio = pd.to_numeric(df["sync_period"], errors="coerce") / r.period_s
        good = ratio > 0
        for morph, color in MORPH_COLORS.items():
            sel = good & (df["learner_morphology"] == morph)
            if sel.any():
                jitter = rng.uniform(-0.15, 0.15, int(sel.sum()))
                logs += np.log2(ratio[sel]).tolist()
                ax.scatter(
                    i + jitter,
                    np.log2(ratio[sel]),
                    s=14,
                    color=color,
                    label=morph if i == 0 else None,
                )
                shown = True
    if not shown:
        note(ax, "no sync-stage periods")
    else:
        for v in (-1, 0, 1):
            ax.axhline(v, color="0.6", ls=":", lw=0.8)
        ax.set_xticks(np.arange(len(outcomes)), outcomes["teacher"], rotation=20, ha="right")
        ticks = np.arange(min(-1, int(np.floor(min(logs)))), max(1, int(np.ceil(max(logs)))) + 1)
        ax.set_yticks(ticks, [f"{2.0**t:g}" if t >= 0 else f"1/{2**-t}" for t in ticks])
        ax.set_ylabel("learner's sync period / sound's period")
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0))
    panel_label(ax, "B")
    save(fig, path)
