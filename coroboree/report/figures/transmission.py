"""Fig. 5 of the sweep report, cultural transmission: per pair, the distance from the teacher's
input d(x, z_T) against the distance from the learner's own free gait d(x, x_F), for the
synchronised (A) and learned (B) stages, coloured by the stage's stability (0–1)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.colors import Normalize
from matplotlib.ticker import LogLocator
from mpl_toolkits.axes_grid1 import make_axes_locatable

from coroboree.method.statistics import analysis
from coroboree.report.figures.table import Skipped, column, finite
from coroboree.report.style import colormap, figure, note, panel_label, save

SCATTER_FLOOR = 1e-4  # Fig. 5: d values below this (zero included) are drawn at it

# (panel letter, stage, symbol of the stage's output, stability column, stage name)
_PANELS = (
    ("A", "sync", "x_S", "sync_stability", "synchronised"),
    ("B", "learn", "x_L", "learn_stability", "learned"),
)


def _pct(k: int, n: int) -> str:
    return f"{100 * k / n:.1f} %" if n else "–"


def _axis_range(xs: list[np.ndarray], ys: list[np.ndarray]) -> tuple[float, float]:
    """Both panels' common log range; zeros and tiny values sit at the floor."""
    values = finite(np.concatenate([*xs, *ys]))
    if not len(values):
        raise Skipped("no d(x, x_F) and d(x, z_T) values")
    lo = max(SCATTER_FLOOR, values.min()) / 1.6
    hi = max(values.max(), 10 * lo) * 1.6
    return lo, hi


def _log_square(ax, lo: float, hi: float, sym: str) -> None:
    """Log axes over [lo, hi] on both sides, equal aspect, labelled for stage output ``sym``."""
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlim(lo, hi)
    ax.set_ylim(lo, hi)
    ax.set_aspect("equal")
    ax.xaxis.set_major_locator(LogLocator(base=10, numticks=12))
    ax.yaxis.set_major_locator(LogLocator(base=10, numticks=12))
    ax.set_xlabel(f"$d({sym}, x_F)$: distance from the learner's own free gait")
    ax.set_ylabel(f"$d({sym}, z_T)$: distance from the teacher's input")


def _success_box(ax, pairs: pd.DataFrame, stage: str) -> None:
    """The stage's success share at the lower right, the meaning of the upper left beside it."""
    k, n, ran = analysis.success(pairs, stage)
    text = f"success (below the diagonal):\n{_pct(k, n)} of all {n} pairs ({k})"
    if stage == "learn":
        text += f"\n{_pct(k, ran)} of the {ran} whose feedback ran"
    ax.text(
        0.97,
        0.03,
        text,
        transform=ax.transAxes,
        ha="right",
        va="bottom",
        fontsize=8,
        bbox={"facecolor": "white", "edgecolor": "0.6", "alpha": 0.9},
    )
    ax.text(
        0.03,
        0.97,
        "closer to own\nfree gait",
        transform=ax.transAxes,
        va="top",
        fontsize=7,
        color="0.4",
    )


def _draw_panel(
    ax,
    pairs: pd.DataFrame,
    x: np.ndarray,
    y: np.ndarray,
    panel: tuple[str, str, str, str, str],
    span: tuple[float, float],
    norm: Normalize,
):
    """One stage's scatter on ``ax``; returns the scatter, or None (a note) when empty."""
    letter, stage, sym, stab, name = panel
    lo, hi = span
    c = column(pairs, stab).to_numpy()
    mask = np.isfinite(x) & np.isfinite(y)
    if not mask.any():
        note(
            ax,
            f"no {name} values" + (" (the feedback stage never ran)" if stage == "learn" else ""),
        )
        panel_label(ax, letter)
        return None
    cm = c[mask]
    sc = ax.scatter(
        np.maximum(x[mask], SCATTER_FLOOR),
        np.maximum(y[mask], SCATTER_FLOOR),
        c=np.where(np.isfinite(cm), cm, np.nan),
        cmap=colormap(),
        norm=norm,
        s=12,
        linewidths=0,
        alpha=0.85,
        plotnonfinite=True,
    )
    ax.plot([lo, hi], [lo, hi], color="0.3", lw=1, ls="--", zorder=0)
    x_floor = int((x[mask] < SCATTER_FLOOR).sum())
    y_floor = int((y[mask] < SCATTER_FLOOR).sum())
    if x_floor:
        ax.axvspan(lo, SCATTER_FLOOR * 1.3, color="0.92", zorder=-1, lw=0)
    if y_floor:
        ax.axhspan(lo, SCATTER_FLOOR * 1.3, color="0.92", zorder=-1, lw=0)
    _log_square(ax, lo, hi, sym)
    title = f"{name}: {mask.sum()} pairs"
    if x_floor or y_floor:
        title += f"\n({x_floor + y_floor} value(s) below {SCATTER_FLOOR:g} drawn on the grey edge)"
    ax.set_title(title)
    _success_box(ax, pairs, stage)
    panel_label(ax, letter)
    return sc


def plot_transmission(pairs: pd.DataFrame, path: Path) -> None:
    """Fig. 5A/B: d(x, z_T) against d(x, x_F) for sync and learned, coloured by stability."""
    xs = [column(pairs, f"d_{stage}_free").to_numpy() for _, stage, *_ in _PANELS]
    ys = [column(pairs, f"d_{stage}_target").to_numpy() for _, stage, *_ in _PANELS]
    span = _axis_range(xs, ys)
    fig, axes = figure(1, 2, figsize=(11.5, 5.2))
    norm = Normalize(0.0, 1.0)
    sc = None
    for ax, x, y, panel in zip(axes, xs, ys, _PANELS, strict=True):
        drawn = _draw_panel(ax, pairs, x, y, panel, span, norm)
        sc = drawn if drawn is not None else sc
    if sc is None:
        import matplotlib.pyplot as plt

        plt.close(fig)
        raise Skipped("no pair has both distances")
    cax = make_axes_locatable(axes[1]).append_axes("right", size="4%", pad=0.15)
    fig.colorbar(sc, cax=cax, label="stability of the stage (autocorrelation peak, 0–1)")
    save(fig, path)
