"""Fig. 4 of the sweep report: output-to-input period ratios (A) and gait stability (B) per
stage (periods in s, stability the autocorrelation peak height, 0–1)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from coroboree.report.figures.table import Skipped, column, finite
from coroboree.report.style import COLORS, STAGE_LABELS, figure, note, panel_label, save

PERIOD_RATIO_RANGE = (1 / 8, 16.0)  # Fig. 4A's x range; ratios beyond go to the end bins


def teacher_free_periods(pairs: pd.DataFrame) -> pd.Series:
    """Each robot's own free period (s): its ``free_period`` as a learner (the median over its rows)."""
    return column(pairs, "free_period").groupby(pairs["learner"].astype(str)).median()


def period_ratios(pairs: pd.DataFrame) -> dict[str, np.ndarray]:
    """Output-to-input period ratios per stage: the learner's period in that stage over
    the teacher's free period (the teacher's ``free_period`` in the rows where it learns)."""
    teacher_period = pairs["teacher"].astype(str).map(teacher_free_periods(pairs)).astype(float)
    out = {}
    for stage, name in (
        ("free", "free_period"),
        ("sync", "sync_period"),
        ("learned", "learn_period"),
    ):
        ratio = (column(pairs, name) / teacher_period).to_numpy()
        out[stage] = ratio[np.isfinite(ratio) & (ratio > 0)]
    return out


def _ratio_ticks(ax) -> None:
    ticks = [1 / 8, 1 / 4, 1 / 3, 1 / 2, 1, 2, 3, 4, 8, 16]
    names = ["1/8", "1/4", "1/3", "1/2", "1", "2", "3", "4", "8", "16"]
    ax.set_xscale("log", base=2)
    ax.set_xticks(ticks, names)
    ax.minorticks_off()
    for t in (1 / 3, 1 / 2, 1, 2, 3):
        ax.axvline(t, color="0.6", lw=0.8, ls=":", zorder=0)


def plot_period_ratios(pairs: pd.DataFrame, ax) -> bool:
    """Fig. 4A on ``ax``: histograms of the period ratio per stage. False when empty."""
    ratios = period_ratios(pairs)
    if not any(len(v) for v in ratios.values()):
        note(
            ax,
            "no periods: the ratio needs the learner's stage period and the teacher's free period",
        )
        return False
    lo, hi = PERIOD_RATIO_RANGE
    step = 1 / 6  # six bins per octave, centred on the powers of two (ratio 1 sits mid-bin)
    edges = 2.0 ** np.arange(np.log2(lo) - step / 2, np.log2(hi) + step / 2 + 1e-9, step)
    beyond = 0
    for stage, values in ratios.items():
        if not len(values):
            continue
        beyond += int(((values < lo) | (values > hi)).sum())
        clipped = np.clip(values, edges[0] * 1.0001, edges[-1] * 0.9999)
        weights = np.full(len(clipped), 100.0 / len(clipped))
        ax.hist(
            clipped,
            bins=edges,
            weights=weights,
            histtype="step",
            lw=1.8,
            color=COLORS[stage],
            label=f"{STAGE_LABELS[stage]} (n = {len(values)})",
        )
    _ratio_ticks(ax)
    ax.set_xlim(lo, hi)
    ax.set_xlabel("learner's period in the stage / teacher's free period")
    ax.set_ylabel("share of the stage's pairs per bin (%)")
    ax.set_title("output-to-input period ratio")
    ax.legend(loc="upper right")
    if beyond:
        ax.text(
            0.01,
            0.98,
            f"{beyond} ratio(s) outside 1/8…16 drawn in the end bins",
            transform=ax.transAxes,
            va="top",
            fontsize=7,
            color="0.35",
        )
    return True


def stability_groups(pairs: pd.DataFrame) -> dict[str, np.ndarray]:
    """Stabilities per stage; learned only for pairs whose mean feedback is > 0."""
    fed = column(pairs, "mean_feedback") > 0
    return {
        "free": finite(column(pairs, "free_stability")),
        "sync": finite(column(pairs, "sync_stability")),
        "learned": finite(column(pairs, "learn_stability")[fed]),
    }


def plot_stability(pairs: pd.DataFrame, ax, p_value: float | None = None) -> bool:
    """Fig. 4B on ``ax``: violins of the stability per stage. False when empty."""
    groups = stability_groups(pairs)
    if not any(len(v) for v in groups.values()):
        note(ax, "no stability values")
        return False
    labels = {
        "free": "free",
        "sync": "synchronised",
        "learned": "learned\n(mean feedback > 0)",
    }
    for pos, (stage, values) in enumerate(groups.items()):
        color = COLORS[stage]
        if len(values) >= 2 and np.ptp(values) > 0:
            parts = ax.violinplot(values, positions=[pos], widths=0.8, showextrema=False)
            for body in parts["bodies"]:
                body.set_facecolor(color)
                body.set_edgecolor(color)
                body.set_alpha(0.45)
        if len(values):
            q1, med, q3 = np.percentile(values, [25, 50, 75])
            ax.vlines(pos, q1, q3, color="0.2", lw=3)
            ax.scatter([pos], [med], color="white", edgecolor="0.2", s=28, zorder=3)
            ax.text(pos + 0.08, med, f"{med:.2f}", va="center", fontsize=8)
        else:
            ax.text(pos, 0.5, "none", ha="center", va="center", fontsize=8, color="0.4")
    ax.set_xticks(range(len(groups)), [f"{labels[s]}\nn = {len(v)}" for s, v in groups.items()])
    ax.set_xlim(-0.6, len(groups) - 0.4)
    ax.set_ylim(-0.02, 1.05)
    ax.set_ylabel("stability: autocorrelation peak height (0–1)")
    title = "gait stability (median, quartiles)"
    if p_value is not None:
        title += f"\nsync vs learned: Mann–Whitney p = {p_value:.2g}"
    ax.set_title(title)
    return True


def plot_periods_and_stability(
    pairs: pd.DataFrame, path: Path, p_value: float | None = None
) -> None:
    """Fig. 4A/B in one figure."""
    fig, axes = figure(1, 2, figsize=(11, 4.3), gridspec_kw={"width_ratios": [1.5, 1]})
    drawn = plot_period_ratios(pairs, axes[0])
    drawn = plot_stability(pairs, axes[1], p_value) or drawn
    if not drawn:
        import matplotlib.pyplot as plt

        plt.close(fig)
        raise Skipped("no periods and no stabilities in the table")
    panel_label(axes[0], "A")
    panel_label(axes[1], "B")
    save(fig, path)
