"""The sweep report's figures of one traced pair: Fig. 3 (the learner's speed in m/s and
turning rate in rad/s, free against learned) and Fig. 6A (the pair's autocorrelations)."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from matplotlib.ticker import MaxNLocator

from coroboree.report.figures.pairplot import autocorr_curves, plot_autocorrs
from coroboree.report.figures.table import Skipped, column
from coroboree.report.style import COLORS, figure, note, panel_label, save
from coroboree.robot.control.params import FRAME_SECONDS


def _smooth(values: np.ndarray, seconds: float = 1.0) -> np.ndarray:
    """A centred moving mean over ``seconds`` (s) of frames."""
    width = max(1, int(round(seconds / FRAME_SECONDS)))
    return pd.Series(values).rolling(width, min_periods=1, center=True).mean().to_numpy()


def _present(traces: Mapping[str, Any], name: str) -> np.ndarray | None:
    """Trace ``name`` as floats, or None when absent or without a finite value."""
    v = traces.get(name)
    if v is None:
        return None
    v = np.asarray(v, dtype=float)
    return v if np.isfinite(v).any() else None


def _both_finite(a: Any, b: Any) -> bool:
    return a is not None and b is not None and np.isfinite(a) and np.isfinite(b)


def _movement_panel(ax, pairs: pd.DataFrame, row: Mapping[str, Any], learner: str) -> None:
    """Fig. 3A: mean speed against mean turning rate, free and learned with every teacher."""
    mine = pairs[pairs["learner"].astype(str) == learner]
    lt, ls = column(mine, "learn_turning").to_numpy(), column(mine, "learn_speed").to_numpy()
    ok = np.isfinite(lt) & np.isfinite(ls)
    if ok.any():
        ax.scatter(
            lt[ok],
            ls[ok],
            marker="^",
            s=22,
            color=COLORS["learned"],
            alpha=0.45,
            linewidths=0,
            label=f"learned, each teacher (n = {ok.sum()})",
        )
    ft, fs = row.get("free_turning"), row.get("free_speed")
    if _both_finite(ft, fs):
        ax.scatter(
            [ft],
            [fs],
            marker="o",
            s=70,
            color=COLORS["free"],
            edgecolor="black",
            label="free (drive 0.5)",
            zorder=3,
        )
    rt, rs = row.get("learn_turning"), row.get("learn_speed")
    if _both_finite(rt, rs):
        ax.scatter(
            [rt],
            [rs],
            marker="^",
            s=110,
            color=COLORS["learned"],
            edgecolor="black",
            label=f"learned from {row['teacher']}",
            zorder=4,
        )
    ax.set_xlabel("mean turning rate (rad/s)")
    ax.set_ylabel("mean speed (m/s)")
    ax.xaxis.set_major_locator(MaxNLocator(4))
    ax.set_title(f"{learner}: free vs learned (drive 0.5)")
    ax.margins(x=0.15, y=0.45)
    ax.legend(loc="upper center", ncol=1, fontsize=8)
    panel_label(ax, "A")


def _time_panel(ax, traces: Mapping[str, Any], title: str, quantity: tuple[str, str, str]) -> None:
    """Fig. 3B or C: one quantity over time (1 s moving mean), free and learned stage.

    ``quantity``: (trace name stem, axis label, panel letter); ``title`` ends the panel's title.
    """
    name, label, letter = quantity
    free = _present(traces, f"{name}_free")
    learned = _present(traces, f"{name}_learned")
    if free is None:
        note(ax, f"no {name} trace")
        return
    t = np.arange(len(free)) * FRAME_SECONDS
    ax.plot(t, _smooth(free), color=COLORS["free"], lw=1.3, label="free")
    if learned is not None:
        ax.plot(
            np.arange(len(learned)) * FRAME_SECONDS,
            _smooth(learned),
            color=COLORS["learned"],
            lw=1.3,
            label="learned (feedback on)",
        )
    else:
        ax.text(
            0.5,
            0.95,
            "feedback not learned: no learned stage",
            transform=ax.transAxes,
            ha="center",
            va="top",
            fontsize=8,
        )
    ax.set_xlabel("time in stage (s)")
    ax.set_ylabel(label)
    ax.set_title(f"{name}, {title} (1 s moving mean)")
    lo, hi = ax.get_ylim()
    ax.set_ylim(lo, hi + 0.3 * (hi - lo))  # room for the legend above the curves
    ax.legend(loc="upper right", ncol=2)
    panel_label(ax, letter)


def plot_switching(
    pairs: pd.DataFrame, row: Mapping[str, Any], traces: Mapping[str, Any], path: Path
) -> None:
    """Fig. 3 as far as the store allows: the learner's speed and turning, free against learned.

    A: mean speed against mean turning rate, free and learned with every
    teacher of the sweep (the traced pair marked). B, C: the traced pair's
    speed and turning rate over time in the free and the learned stage.
    """
    if _present(traces, "speed_free") is None:
        raise Skipped("the trace has no speed")
    learner = str(row["learner"])
    fig, axes = figure(1, 3, figsize=(14, 4.4), gridspec_kw={"width_ratios": [1, 1.3, 1.3]})
    _movement_panel(axes[0], pairs, row, learner)
    pair = f"{row['teacher']} → {learner}"
    _time_panel(axes[1], traces, pair, ("speed", "speed (m/s)", "B"))
    _time_panel(axes[2], traces, pair, ("turning", "turning rate (rad/s)", "C"))
    save(fig, path)


def plot_autocorr_example(row: Mapping[str, Any], traces: Mapping[str, Any], path: Path) -> None:
    """Fig. 6A: the pair's autocorrelations of z_T, x_F, x_S, x_L and z_L, offset by 1 each."""
    if _present(traces, "z_teacher") is None:
        raise Skipped("the trace has no teacher input")
    periods = [row.get(k) for k in ("free_period", "sync_period", "learn_period")]
    longest = max([p for p in periods if p is not None and np.isfinite(p) and p < 5.0] + [0.3])
    max_lag = int(round(3 * longest / FRAME_SECONDS))
    present = {k: v for k, v in traces.items() if _present(traces, k) is not None}
    curves = autocorr_curves(present, max_lag)
    fig, ax = figure(1, 1, figsize=(8.5, 5.2))
    plot_autocorrs(ax, curves)
    handles, labels = ax.get_legend_handles_labels()
    ax.legend(handles[::-1], labels[::-1], loc="upper left", bbox_to_anchor=(1.01, 1.0))

    def f(name: str) -> str:
        v = row.get(name)
        return "–" if v is None or not np.isfinite(v) else f"{v:.3f}"

    ax.text(
        1.03,
        0.45,
        f"$d(x_S, x_F)$ = {f('d_sync_free')}\n$d(x_L, x_F)$ = {f('d_learn_free')}\n"
        f"$d(x_S, z_T)$ = {f('d_sync_target')}\n$d(x_L, z_T)$ = {f('d_learn_target')}",
        transform=ax.transAxes,
        va="top",
        fontsize=9,
    )
    ax.set_title(f"{row['teacher']} → {row['learner']}: autocorrelations, last 40 s of each stage")
    save(fig, path)
