"""The sweep report's figures (paper Figs. 2–6), each drawn from one pair table.

Every function takes a pair table (``schemas.PAIRS`` columns, as a DataFrame;
absent columns read as missing), writes one PNG and returns nothing. When the
table holds nothing to draw it raises :class:`Skipped` with the reason, which
the report prints in the figure's place. Panels without data show a note.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from matplotlib.colors import ListedColormap, LogNorm, Normalize
from matplotlib.patches import Patch
from matplotlib.ticker import LogLocator, MaxNLocator
from mpl_toolkits.axes_grid1 import make_axes_locatable

from coroboree.method import analysis
from coroboree.report.pairplot import autocorr_curves, plot_autocorrs
from coroboree.report.style import (
    COLORS,
    D_RANGE,
    DIAGONAL_COLOR,
    MISSING_COLOR,
    MORPH_COLORS,
    MORPH_ORDER,
    STAGE_LABELS,
    colormap,
    figure,
    note,
    panel_label,
    save,
)
from coroboree.robot.control.params import FRAME_SECONDS

PERIOD_RATIO_RANGE = (1 / 8, 16.0)  # Fig. 4A's x range; ratios beyond go to the end bins
SCATTER_FLOOR = 1e-4  # Fig. 5: d values below this (zero included) are drawn at it


class Skipped(Exception):
    """A figure that cannot be drawn from the data; the message says why."""


def column(pairs: pd.DataFrame, name: str) -> pd.Series:
    """Column ``name`` as floats; all-NaN when the table lacks it."""
    if name not in pairs.columns:
        return pd.Series(np.nan, index=pairs.index, dtype=float)
    return pd.to_numeric(pairs[name], errors="coerce").astype(float)


def _finite(values: Any) -> np.ndarray:
    v = np.asarray(values, dtype=float)
    return v[np.isfinite(v)]


# --- Fig. 2: teacher × learner matrices -------------------------------------------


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
    others = sorted({morph.get(r, "?") for r in robots} - set(MORPH_ORDER))
    order: list[str] = []
    for m in (*MORPH_ORDER, *others):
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


# --- Fig. 4: periods and stability -------------------------------------------------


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
        "free": _finite(column(pairs, "free_stability")),
        "sync": _finite(column(pairs, "sync_stability")),
        "learned": _finite(column(pairs, "learn_stability")[fed]),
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


# --- Fig. 5: cultural transmission ---------------------------------------------------


def _pct(k: int, n: int) -> str:
    return f"{100 * k / n:.1f} %" if n else "–"


def plot_transmission(pairs: pd.DataFrame, path: Path) -> None:
    """Fig. 5A/B: d(x, z_T) against d(x, x_F) for sync and learned, coloured by stability."""
    panels = [
        ("A", "sync", "x_S", "sync_stability", "synchronised"),
        ("B", "learn", "x_L", "learn_stability", "learned"),
    ]
    xs, ys = [], []
    for _, stage, _, _, _ in panels:
        xs.append(column(pairs, f"d_{stage}_free").to_numpy())
        ys.append(column(pairs, f"d_{stage}_target").to_numpy())
    finite = _finite(np.concatenate([*xs, *ys]))
    if not len(finite):
        raise Skipped("no d(x, x_F) and d(x, z_T) values")
    lo = max(SCATTER_FLOOR, finite.min()) / 1.6  # zeros and tiny values sit at the floor
    hi = max(finite.max(), 10 * lo) * 1.6
    fig, axes = figure(1, 2, figsize=(11.5, 5.2))
    norm = Normalize(0.0, 1.0)
    sc = None
    for ax, x, y, (letter, stage, sym, stab, name) in zip(axes, xs, ys, panels, strict=True):
        c = column(pairs, stab).to_numpy()
        mask = np.isfinite(x) & np.isfinite(y)
        if not mask.any():
            note(
                ax,
                f"no {name} values"
                + (" (the feedback stage never ran)" if stage == "learn" else ""),
            )
            panel_label(ax, letter)
            continue
        xm = np.maximum(x[mask], SCATTER_FLOOR)
        ym = np.maximum(y[mask], SCATTER_FLOOR)
        cm = c[mask]
        sc = ax.scatter(
            xm,
            ym,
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
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlim(lo, hi)
        ax.set_ylim(lo, hi)
        ax.set_aspect("equal")
        ax.xaxis.set_major_locator(LogLocator(base=10, numticks=12))
        ax.yaxis.set_major_locator(LogLocator(base=10, numticks=12))
        ax.set_xlabel(f"$d({sym}, x_F)$: distance from the learner's own free gait")
        ax.set_ylabel(f"$d({sym}, z_T)$: distance from the teacher's input")
        title = f"{name}: {mask.sum()} pairs"
        if x_floor or y_floor:
            title += (
                f"\n({x_floor + y_floor} value(s) below {SCATTER_FLOOR:g} drawn on the grey edge)"
            )
        ax.set_title(title)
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
        panel_label(ax, letter)
    if sc is None:
        import matplotlib.pyplot as plt

        plt.close(fig)
        raise Skipped("no pair has both distances")
    cax = make_axes_locatable(axes[1]).append_axes("right", size="4%", pad=0.15)
    fig.colorbar(sc, cax=cax, label="stability of the stage (autocorrelation peak, 0–1)")
    save(fig, path)


# --- Fig. 3 and Fig. 6A: one traced pair ----------------------------------------------


def _smooth(values: np.ndarray, seconds: float = 1.0) -> np.ndarray:
    width = max(1, int(round(seconds / FRAME_SECONDS)))
    return pd.Series(values).rolling(width, min_periods=1, center=True).mean().to_numpy()


def _present(traces: Mapping[str, Any], name: str) -> np.ndarray | None:
    v = traces.get(name)
    if v is None:
        return None
    v = np.asarray(v, dtype=float)
    return v if np.isfinite(v).any() else None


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
    ax = axes[0]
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
    if ft is not None and fs is not None and np.isfinite(ft) and np.isfinite(fs):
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
    if rt is not None and rs is not None and np.isfinite(rt) and np.isfinite(rs):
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
    for ax, name, label, letter in (
        (axes[1], "speed", "speed (m/s)", "B"),
        (axes[2], "turning", "turning rate (rad/s)", "C"),
    ):
        free = _present(traces, f"{name}_free")
        learned = _present(traces, f"{name}_learned")
        if free is None:
            note(ax, f"no {name} trace")
            continue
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
        ax.set_title(f"{name}, {row['teacher']} → {learner} (1 s moving mean)")
        lo, hi = ax.get_ylim()
        ax.set_ylim(lo, hi + 0.3 * (hi - lo))  # room for the legend above the curves
        ax.legend(loc="upper right", ncol=2)
        panel_label(ax, letter)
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


# --- Fig. 6B: the Γ sweep --------------------------------------------------------------


def plot_gamma(series: Mapping[str, Sequence[tuple[float, Mapping[str, Any]]]], path: Path) -> None:
    """Fig. 6B: learned success rates and median learned stability against Γ.

    ``series`` maps a label (one kind of sweep) to (Γ, sweep_statistics) pairs;
    labels with fewer than two Γ are left out.
    """
    usable = {
        k: sorted(v, key=lambda gs: gs[0]) for k, v in series.items() if len({g for g, _ in v}) >= 2
    }
    if not usable:
        raise Skipped("no kind of sweep has been run for more than one Γ")
    fig, axes = figure(1, 2, figsize=(11, 4.2))
    styles = ["-", "--", ":", "-."]
    for i, (label, points) in enumerate(usable.items()):
        g = [p[0] for p in points]

        def y(key: str, points=points) -> list[float]:
            return [np.nan if s.get(key) is None else float(s[key]) for _, s in points]

        ls = styles[i % len(styles)]
        axes[0].plot(
            g,
            100 * np.array(y("learn_success")),
            ls=ls,
            marker="o",
            color=COLORS["learned"],
            label=f"{label}: of all pairs",
        )
        axes[0].plot(
            g,
            100 * np.array(y("learn_success_ran")),
            ls=ls,
            marker="s",
            color=COLORS["feedback"],
            label=f"{label}: of pairs whose feedback ran",
        )
        axes[1].plot(
            g,
            y("median_stability_learned"),
            ls=ls,
            marker="o",
            color=COLORS["learned"],
            label=label,
        )
    axes[0].set_ylabel("learned success rate (%)")
    axes[0].set_title("success of feedback learning")
    axes[0].set_ylim(bottom=0)
    axes[1].set_ylabel("median stability, learned (0–1)")
    axes[1].set_title("median autocorrelation peak, learned gaits")
    for ax, letter in zip(axes, "AB", strict=True):
        ax.set_xlabel("LIF decay rate Γ (1/s)")
        ax.legend(loc="best")
        panel_label(ax, letter)
    save(fig, path)
