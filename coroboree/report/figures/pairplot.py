"""One pair's figure: autocorrelations (paper Fig. 6A), feedback against input, weights, threshold."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from coroboree.method import metrics
from coroboree.report.style import COLORS, figure, save
from coroboree.robot.control.params import FRAME_SECONDS


def autocorr_curves(traces: dict[str, Any], max_lag: int) -> dict[str, np.ndarray]:
    """Normalised autocorrelations over the analysed window of each signal present."""
    out = {}
    names = [
        ("z_teacher", "z_T (teacher)"),
        ("x_free", "x_F (free)"),
        ("x_sync", "x_S (sync)"),
        ("x_learned", "x_L (learned)"),
        ("z_learned", "z_L (feedback)"),
    ]
    for key, label in names:
        v = traces.get(key)
        if v is None:
            continue
        v = np.asarray(v, dtype=float)
        start = metrics.analysis_start(len(v))
        out[label] = metrics.norm_autocorr(v[start:], max_lag)
    return out


def plot_autocorrs(ax, curves: dict[str, np.ndarray]) -> None:
    colors = [
        COLORS["teacher"],
        COLORS["free"],
        COLORS["sync"],
        COLORS["learned"],
        COLORS["feedback"],
    ]
    for i, (label, ac) in enumerate(curves.items()):
        lags = np.arange(len(ac)) * FRAME_SECONDS
        color = colors[i % len(colors)]
        ax.plot(lags, ac + i, color=color, lw=1.2, label=label)
        ax.axhline(i, color="0.85", lw=0.6, zorder=0)
        # each curve named at its own baseline, right of the curves (a legend would cover them)
        ax.text(
            1.01, i, label, color=color, fontsize=7, va="center", transform=ax.get_yaxis_transform()
        )
    ax.set_xlabel("lag (s)")
    ax.set_ylabel("autocorrelation (offset by 1 each)")


#: The longest period (s) the autocorrelation panel takes for a gait's.
MAX_GAIT_PERIOD = 2.0


def plot_pair(row: dict[str, Any], traces: dict[str, Any], path: Path) -> None:
    """Write the pair's four-panel figure to ``path`` (PNG)."""
    # three gait periods of lag; a "period" beyond a gait's (no rhythm found) is not one
    periods = [
        p for p in (row.get("free_period"), row.get("sync_period")) if p and p <= MAX_GAIT_PERIOD
    ]
    max_lag = int(round(3 * max([*periods, 0.2]) / FRAME_SECONDS))
    fig, axes = figure(2, 2, figsize=(11, 7.5))
    plot_autocorrs(axes[0, 0], autocorr_curves(traces, max_lag))
    axes[0, 0].set_title("autocorrelations (cf. paper Fig. 6A)")
    ax = axes[0, 1]
    z_t = np.asarray(traces["z_teacher"])
    n = len(z_t)
    first = max(0, n - int(round(5.0 / FRAME_SECONDS)))
    t = np.arange(first, n) * FRAME_SECONDS
    ax.plot(t, z_t[first:], color=COLORS["teacher"], lw=1.0, label="z_T (teacher input)")
    if traces.get("z_learned") is not None:
        ax.plot(
            t,
            np.asarray(traces["z_learned"])[first:],
            color=COLORS["feedback"],
            lw=1.0,
            label="z_L (learned feedback)",
        )
    ax.set_xlabel("time in stage (s)")
    ax.set_ylabel("filter input")
    ax.set_title("feedback against the teacher's input (last 5 s)")
    low, high = ax.get_ylim()
    ax.set_ylim(low, high + 0.3 * (high - low))  # headroom: the legend above the curves
    ax.legend(loc="upper right", ncol=2)
    ax = axes[1, 0]
    w = traces.get("weights")
    if w is not None:
        w = np.asarray(w, dtype=float)
        tt = np.arange(len(w)) * FRAME_SECONDS
        for i in range(w.shape[1]):
            ax.plot(tt, w[:, i], lw=1.0, label=f"foot {i}")
        low, high = ax.get_ylim()
        ax.set_ylim(low - 0.35 * (high - low), high)  # room below the curves for the legend
        ax.legend(loc="lower right", ncol=3)
    else:
        ax.text(
            0.5,
            0.5,
            "no delays found: feedback not learned",
            ha="center",
            va="center",
            transform=ax.transAxes,
        )
    ax.set_xlabel("time in weight-learning stage (s)")
    ax.set_ylabel("weight w_i")
    ax.set_title("feedback weights (Eq. 10)")
    ax = axes[1, 1]
    b = traces.get("threshold")
    if b is not None:
        b = np.asarray(b, dtype=float)
        ax.plot(np.arange(len(b)) * FRAME_SECONDS, b, color=COLORS["feedback"], lw=1.2)
    else:
        ax.text(
            0.5, 0.5, "no self-synchronised stage", ha="center", va="center", transform=ax.transAxes
        )
    ax.set_xlabel("time in self-sync stage (s)")
    ax.set_ylabel("LIF threshold b")
    ax.set_title("homeostatic threshold (Eq. 11)")
    fig.suptitle(
        f"{row['teacher']} → {row['learner']}   Γ = {row['gamma']:g} s⁻¹   "
        f"d(x_S,x_F) = {_f(row.get('d_sync_free'))}, d(x_S,z_T) = {_f(row.get('d_sync_target'))}, "
        f"d(x_L,x_F) = {_f(row.get('d_learn_free'))}, d(x_L,z_T) = {_f(row.get('d_learn_target'))}"
    )
    save(fig, path)


def _f(v: float | None) -> str:
    return "–" if v is None else f"{v:.3f}"
