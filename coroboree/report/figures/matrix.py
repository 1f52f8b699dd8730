"""Fig. 2 of the sweep report: d(x_S, x_F) and d(x_L, x_F) as teacher × learner matrices,
robots grouped by morphology (d is Eq. 12's distance, dimensionless)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.colors import ListedColormap, LogNorm
from matplotlib.patches import Patch
from mpl_toolkits.axes_grid1 import make_axes_locatable

from coroboree.report.figures.table import Skipped, column
from coroboree.report.style import (
    D_RANGE,
    DIAGONAL_COLOR,
    MISSING_COLOR,
    MORPH_COLORS,
    colormap,
    figure,
    panel_label,
    save,
)
from coroboree.robot.morphology import MORPHOLOGY_NAMES


def morphologies(pairs: pd.DataFrame) -> dict[str, str]:
    """Each robot's morphology, from the teacher and learner columns."""
    out: dict[str, str] = {}
    for who in ("teacher", "learner"):
        col = f"{who}_morphology"
        if who in pairs.columns and col in pairs.columns:
            for robot, morph in zip(pairs[who], pairs[col], strict=True):
                out.setdefault(str(robot), str(morph))
    return out


def robot_order(pairs: pd.DataFrame, grouped: bool = True) -> list[str]:
    """The robots of a table, in table order, or grouped as the paper's Fig. 2.

    Grouped: quadrupeds, then hexapods (then any other morphology), each group
    ordered by the robot's mean d(x_S, x_F) as a learner (the mean over its
    teachers; robots without a value last, then by id).
    """
    robots = [str(r) for r in pd.unique(pd.concat([pairs["teacher"], pairs["learner"]]))]
    if not grouped:
        return robots
    morph = morphologies(pairs)
    mean_sync = column(pairs, "d_sync_free").groupby(pairs["learner"].astype(str)).mean()
    others = sorted({morph.get(r, "?") for r in robots} - set(MORPHOLOGY_NAMES))
    order: list[str] = []
    for m in (*MORPHOLOGY_NAMES, *others):
        group = [r for r in robots if morph.get(r, "?") == m]
        score = {r: mean_sync.get(r, np.nan) for r in group}
        order += sorted(group, key=lambda r: (not np.isfinite(score[r]), score[r], r))
    return order


def pair_matrix(pairs: pd.DataFrame, name: str, order: Sequence[str]) -> np.ndarray:
    """The teacher × learner matrix of column ``name``: rows teachers, columns learners.

    NaN where the table has no finite value, and on the diagonal.
    """
    index = {r: i for i, r in enumerate(order)}
    matrix = np.full((len(order), len(order)), np.nan)
    values = column(pairs, name).to_numpy()
    for t, learner, v in zip(pairs["teacher"], pairs["learner"], values, strict=True):
        i, j = index.get(str(t)), index.get(str(learner))
        if i is None or j is None or i == j or not np.isfinite(v) or np.isfinite(matrix[i, j]):
            continue
        matrix[i, j] = v
    return matrix


def _blocks(order: Sequence[str], morph: Mapping[str, str]) -> list[tuple[str, int, int]]:
    """Runs of one morphology in ``order``: (morphology, first index, end index)."""
    blocks: list[tuple[str, int, int]] = []
    for i, r in enumerate(order):
        m = morph.get(r, "?")
        if blocks and blocks[-1][0] == m:
            blocks[-1] = (m, blocks[-1][1], i + 1)
        else:
            blocks.append((m, i, i + 1))
    return blocks


def _draw_matrix(
    ax, matrix: np.ndarray, order: Sequence[str], morph: Mapping[str, str], grouped: bool
):
    n = len(order)
    shown = np.where(np.isfinite(matrix), np.clip(matrix, *D_RANGE), np.nan)
    im = ax.imshow(
        shown, cmap=colormap(), norm=LogNorm(*D_RANGE), interpolation="nearest", aspect="equal"
    )
    diagonal = np.full((n, n), np.nan)
    np.fill_diagonal(diagonal, 1.0)
    ax.imshow(diagonal, cmap=ListedColormap([DIAGONAL_COLOR]), interpolation="nearest")
    size = 8 if n <= 36 else 6 if n <= 60 else 4
    ax.set_xticks(range(n), order, rotation=90, fontsize=size)
    ax.set_yticks(range(n), order, fontsize=size)
    for labels in (ax.get_xticklabels(), ax.get_yticklabels()):
        for label in labels:
            label.set_color(MORPH_COLORS.get(morph.get(label.get_text(), ""), "black"))
    ax.tick_params(length=0)
    for spine in ax.spines.values():
        spine.set_visible(True)
    if grouped:
        for m, start, end in _blocks(order, morph):
            if start > 0:
                ax.axhline(start - 0.5, color="black", lw=1.4)
                ax.axvline(start - 0.5, color="black", lw=1.4)
            ax.text(
                (start + end - 1) / 2,
                1.01,
                m,
                transform=ax.get_xaxis_transform(),
                ha="center",
                va="bottom",
                fontsize=9,
                fontweight="bold",
                color=MORPH_COLORS.get(m, "black"),
            )
    ax.set_xlabel("learner")
    ax.set_ylabel("teacher (its free steps are the input $z_T$)")
    return im


def plot_matrices(pairs: pd.DataFrame, path: Path, grouped: bool = True) -> None:
    """Fig. 2A/B: d(x_S, x_F) and d(x_L, x_F) per teacher (row) and learner (column)."""
    order = robot_order(pairs, grouped) if len(pairs) else []
    if len(order) < 2:
        raise Skipped("fewer than two robots in the table")
    morph = morphologies(pairs)
    n = len(order)
    side = max(3.2, 0.17 * n + 1.2)
    fig, axes = figure(1, 2, figsize=(2 * side + 1.6, side + 1.6))
    panels = [
        ("A", "d_sync_free", "synchronised vs free: $d(x_S, x_F)$"),
        ("B", "d_learn_free", "learned vs free: $d(x_L, x_F)$"),
    ]
    im = None
    for ax, (letter, name, title) in zip(axes, panels, strict=True):
        matrix = pair_matrix(pairs, name, order)
        im = _draw_matrix(ax, matrix, order, morph, grouped)
        if not np.isfinite(matrix).any():
            ax.text(
                0.5,
                0.5,
                "no values" + ("\n(the feedback stage\nnever ran)" if letter == "B" else ""),
                transform=ax.transAxes,
                ha="center",
                va="center",
                fontsize=9,
                bbox={"facecolor": "white", "edgecolor": "0.5"},
            )
        ax.set_title(title, pad=18)
        panel_label(ax, letter)
    spare = make_axes_locatable(axes[0]).append_axes("right", size="4%", pad=0.15)
    spare.set_visible(False)  # keeps A and B the same size
    cax = make_axes_locatable(axes[1]).append_axes("right", size="4%", pad=0.15)
    fig.colorbar(im, cax=cax, extend="both", label="$d$ (Eq. 12, dimensionless; log scale)")
    axes[0].legend(
        handles=[
            Patch(facecolor=MISSING_COLOR, edgecolor="0.5", label="no value (B: feedback not run)"),
            Patch(facecolor=DIAGONAL_COLOR, edgecolor="0.5", label="diagonal: not tested"),
        ],
        loc="upper left",
        bbox_to_anchor=(0.0, -0.16 if n > 12 else -0.25),
        ncol=2,
        fontsize=8,
    )
    save(fig, path)
