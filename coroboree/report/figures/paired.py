"""The paired figure of the sweep report (issue 22): per pair with feedback, its sync stability
against its learned stability, coloured by morphology pair, the diagonal drawn.

Stabilities are the study's autocorrelation stability (0–1). The pairs are the paired sample
of ``method.decomposition`` (kept pairs with mean feedback > 0 and both stabilities), so the
share above the diagonal is the decomposition's share improving.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from coroboree.method.statistics.decomposition import (
    InferenceError,
    kept_sweep,
    numeric_column,
    sample_masks,
)
from coroboree.report.figures.matrix import morphologies
from coroboree.report.figures.table import Skipped
from coroboree.report.style import figure, save
from coroboree.study.paper import FOOT_DRAGGER_INPUT

#: Teacher → learner morphology pairs, in the legend's order, and their colours (quadruped
#: learners brown, hexapod learners blue; dark when the teacher has the same body).
MORPH_PAIRS = ("quad→quad", "quad→hex", "hex→quad", "hex→hex")
MORPH_PAIR_COLORS = {
    "quad→quad": "#8c2d04",
    "hex→quad": "#fd8d3c",
    "hex→hex": "#08519c",
    "quad→hex": "#6baed6",
}
OTHER_COLOR = "#777777"  # a pair whose morphologies are not known


def _morphology(robot: str, known: dict[str, str]) -> str:
    if robot in known:
        return known[robot]
    return robot.split("_")[0] if robot.startswith(("quad_", "hex_")) else "?"


def paired_points(pairs: pd.DataFrame) -> pd.DataFrame:
    """The paired pairs of a sweep: teacher, learner, ``morph_pair`` ("quad→hex", …), ``sync``
    and ``learned`` stability. Raises :class:`Skipped` when the table cannot be read as one
    sweep (the reason in words)."""
    try:
        kept = kept_sweep(pairs, FOOT_DRAGGER_INPUT)
    except InferenceError as exc:
        raise Skipped(str(exc)) from exc
    both = sample_masks(kept)["paired"]
    known = morphologies(pairs)
    sub = kept[both]
    teachers, learners = sub["teacher"].astype(str), sub["learner"].astype(str)
    return pd.DataFrame(
        {
            "teacher": teachers.to_numpy(),
            "learner": learners.to_numpy(),
            "morph_pair": [
                f"{_morphology(t, known)}→{_morphology(lr, known)}"
                for t, lr in zip(teachers, learners, strict=True)
            ],
            "sync": numeric_column(sub, "sync_stability").to_numpy(),
            "learned": numeric_column(sub, "learn_stability").to_numpy(),
        }
    )


def _pct(v: float) -> str:
    return f"{100 * v:.1f} %"


def draw_paired(
    ax,
    pairs: pd.DataFrame,
    interval: tuple[float | None, float | None] | None = None,
    legend_ax=None,
) -> pd.DataFrame:
    """The paired figure on ``ax``; returns :func:`paired_points`. ``interval``: the share
    improving's robot-level interval (fractions), printed beside the share in the title. The
    legend goes on ``legend_ax`` (an empty axes beside, hidden), else to the right of ``ax``.
    Raises :class:`Skipped` when no pair has both stabilities."""
    points = paired_points(pairs)
    if points.empty:
        raise Skipped("no pair with feedback (mean > 0) and both stabilities")
    above = points["learned"] > points["sync"]
    groups = [g for g in MORPH_PAIRS if (points["morph_pair"] == g).any()]
    groups += sorted(set(points["morph_pair"]) - set(MORPH_PAIRS))
    for group in groups:
        sel = points["morph_pair"] == group
        share = float(above[sel].mean())
        ax.scatter(
            points.loc[sel, "sync"],
            points.loc[sel, "learned"],
            s=11,
            alpha=0.65,
            linewidths=0,
            color=MORPH_PAIR_COLORS.get(group, OTHER_COLOR),
            label=f"{group.replace('→', ' → ')}: n = {int(sel.sum())}, {_pct(share)} above",
        )
    ax.plot([0, 1], [0, 1], color="0.25", lw=1.0, ls="--", zorder=0, label="learned = sync")
    med = (float(np.median(points["sync"])), float(np.median(points["learned"])))
    ax.scatter(
        [med[0]],
        [med[1]],
        marker="P",
        s=70,
        color="black",
        edgecolor="white",
        zorder=4,
        label=f"medians ({med[0]:.3f}, {med[1]:.3f})",
    )
    ax.set_xlim(-0.02, 1.02)
    ax.set_ylim(-0.02, 1.02)
    ax.set_aspect("equal")
    ax.set_xlabel("sync stability (autocorrelation peak, 0–1)")
    ax.set_ylabel("learned stability (autocorrelation peak, 0–1)")
    share = _pct(float(above.mean()))
    if interval and interval[0] is not None and interval[1] is not None:
        share += f" [{100 * interval[0]:.1f}, {100 * interval[1]:.1f}]"
    ax.set_title(
        f"the same pairs, with feedback (n = {len(points)})\n"
        f"{share} above the diagonal (learned > sync)",
        loc="left",
    )
    if legend_ax is None:
        ax.legend(
            loc="upper left", bbox_to_anchor=(1.03, 1.0), borderaxespad=0, title="teacher → learner"
        )
    else:
        legend_ax.axis("off")
        handles, labels = ax.get_legend_handles_labels()
        legend_ax.legend(
            handles, labels, loc="center left", borderaxespad=0, title="teacher → learner"
        )
    return points


def plot_paired(
    pairs: pd.DataFrame, path: Path, interval: tuple[float | None, float | None] | None = None
) -> None:
    """The paired figure as a PNG at ``path`` (see :func:`draw_paired`)."""
    fig, (ax, legend_ax) = figure(1, 2, figsize=(7.4, 4.3), gridspec_kw={"width_ratios": [1, 0.72]})
    try:
        draw_paired(ax, pairs, interval, legend_ax)
    except Skipped:
        import matplotlib.pyplot as plt

        plt.close(fig)
        raise
    save(fig, path)
