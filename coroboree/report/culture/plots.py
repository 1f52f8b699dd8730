"""The culture section's figures: a chain set's three panels and a society's three panels
(d on a log scale, periods as log2 ratios, shares in %)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from coroboree.report.culture.chains import ChainSet, per_generation, period_ratio
from coroboree.report.culture.society import Society
from coroboree.report.style import COLORS, MORPH_COLORS, figure, note, panel_label, save

# --- chains -----------------------------------------------------------------------------------


def _band(ax: Any, x: np.ndarray, groups: list[np.ndarray], color: str, label: str, ls="-"):
    """Medians of ``groups`` over ``x`` as a line, their quartiles as a band."""
    med = [np.median(g) if len(g) else np.nan for g in groups]
    lo = [np.quantile(g, 0.25) if len(g) else np.nan for g in groups]
    hi = [np.quantile(g, 0.75) if len(g) else np.nan for g in groups]
    ax.plot(x, med, ls=ls, marker="o", color=color, label=label)
    ax.fill_between(x, lo, hi, color=color, alpha=0.18, lw=0)


def _fidelity_panel(ax: Any, cs: ChainSet, ks: np.ndarray) -> None:
    """A: d to the original rhythm over generations, against the null and the own teacher."""
    links = cs.links
    ran = links[links["status"] == "learned"]
    _band(
        ax,
        ks,
        [ran.loc[ran["link"] == k, "d_origin"].dropna().to_numpy() for k in ks],
        COLORS["learned"],
        "learned gait x_L,k vs the original z_T,0",
    )
    _band(
        ax,
        ks,
        [links.loc[links["link"] == k, "d_free_origin"].to_numpy() for k in ks],
        COLORS["free"],
        "null: the learner's free gait x_F,k vs z_T,0",
        ls="--",
    )
    _band(
        ax,
        ks,
        [ran.loc[ran["link"] == k, "d_teacher"].dropna().to_numpy() for k in ks],
        COLORS["teacher"],
        "x_L,k vs its own teacher z_T,k",
        ls=":",
    )
    ax.set_yscale("log")
    ax.set_xlabel("generation (link k)")
    ax.set_ylabel("d (median, band: quartiles)")
    ax.set_title("fidelity to the original rhythm")
    ax.legend(fontsize=7, loc="best")
    panel_label(ax, "A")


def _period_panel(ax: Any, cs: ChainSet, ks: np.ndarray) -> None:
    """B: the learned period over the original's, against the learners' own (log2)."""
    links = cs.links
    ran = links[links["status"] == "learned"]
    learned = period_ratio(ran["learn_period_s"], ran["origin_period_s"])
    own = period_ratio(links["learner_free_period_s"], links["origin_period_s"])
    _band(
        ax,
        ks,
        [np.log2(learned[ran["link"] == k].dropna().to_numpy()) for k in ks],
        COLORS["learned"],
        "learned period / original period",
    )
    _band(
        ax,
        ks,
        [np.log2(own[links["link"] == k].dropna().to_numpy()) for k in ks],
        COLORS["free"],
        "the learners' own free period / original",
        ls="--",
    )
    ax.axhline(0, color="#888888", lw=0.8)
    ax.set_xlabel("generation (link k)")
    ax.set_ylabel("log2 period ratio (median, quartiles)")
    ax.set_title("period over generations")
    ax.legend(fontsize=7, loc="best")
    panel_label(ax, "B")


def _shares_panel(ax: Any, cs: ChainSet, ks: np.ndarray) -> None:
    """C: % of chains unbroken, whose original rhythm survives, and learned successes."""
    gen = per_generation(cs)
    ax.plot(ks, 100 * gen["unbroken_share"], marker="o", color="#444444", label="unbroken")
    ax.plot(
        ks,
        100 * gen["survives_of_all"],
        marker="s",
        color=COLORS["learned"],
        label="original rhythm survives (of all chains)",
    )
    ax.plot(
        ks,
        100 * gen["success_share"],
        marker="^",
        color=COLORS["feedback"],
        label="learned success (of unbroken)",
    )
    ax.set_ylim(0, 100)
    ax.set_xlabel("generation (link k)")
    ax.set_ylabel("% of chains")
    ax.set_title(f"{cs.chains} chains")
    ax.legend(fontsize=7, loc="best")
    panel_label(ax, "C")


def plot_chains(cs: ChainSet, path: Path) -> None:
    """A: fidelity to the original rhythm over generations, against the null; B: the learned
    period over the original's, against the learners' own; C: shares of chains per link."""
    ks = np.arange(1, cs.length + 1)
    fig, axes = figure(1, 3, figsize=(14, 4.2))
    _fidelity_panel(axes[0], cs, ks)
    _period_panel(axes[1], cs, ks)
    _shares_panel(axes[2], cs, ks)
    for ax in axes:
        ax.set_xticks(ks)
    save(fig, path)


# --- societies ----------------------------------------------------------------------------------


def _diversity_panel(ax: Any, s: Any, n: int) -> None:
    """A: distinct period clusters and the mean pairwise d of the current gaits per round."""
    ax.plot(
        s["round"], s["period_clusters"], marker="o", color=COLORS["sync"], label="period clusters"
    )
    ax.set_xlabel("round")
    ax.set_ylabel("distinct period clusters", color=COLORS["sync"])
    ax.set_ylim(0, n + 1)
    ax2 = ax.twinx()
    ax2.plot(
        s["round"],
        s["mean_pairwise_d"],
        marker="s",
        color=COLORS["feedback"],
        label="mean pairwise d",
    )
    ax2.set_ylabel("mean d between current gaits", color=COLORS["feedback"])
    ax.set_title("diversity")
    panel_label(ax, "A")


def _adoption_panel(ax: Any, s: Any, n: int) -> None:
    """B: % of robots with an adopted gait, successes of the round, the largest lineage."""
    ax.plot(
        s["round"],
        100 * s["adopted"] / n,
        marker="o",
        color=COLORS["learned"],
        label="robots with an adopted gait",
    )
    ax.plot(
        s["round"][1:],
        100 * s["successes"][1:] / n,
        marker="^",
        color="#444444",
        label="learnings that succeeded this round",
    )
    ax.plot(
        s["round"],
        100 * s["largest_size"] / n,
        marker="s",
        color=COLORS["teacher"],
        ls="--",
        label="largest lineage",
    )
    ax.set_ylim(0, 100)
    ax.set_xlabel("round")
    ax.set_ylabel(f"% of the {n} robots")
    ax.set_title("adoption")
    ax.legend(fontsize=7, loc="best")
    panel_label(ax, "B")


def _lineage_panel(ax: Any, soc: Society) -> None:
    """C: the most widespread lineage of the last round: who held it when, and adoptions."""
    states = soc.states
    last = states[states["round"] == states["round"].max()]
    top = last["origin"].value_counts().sort_index().sort_values(ascending=False, kind="stable")
    origin = str(top.index[0])
    robots = list(dict.fromkeys(states.sort_values("round")["robot"]))
    y = {r: i for i, r in enumerate(robots)}
    morph = dict(zip(states["robot"], states["morphology"], strict=False))
    mine = states[states["origin"] == origin]
    ax.scatter(
        mine["round"],
        [y[r] for r in mine["robot"]],
        s=14,
        color=COLORS["learned"],
        zorder=3,
        label=f"holds a gait descended from {origin}'s",
    )
    adopt = mine[(mine["since"] == mine["round"]) & (mine["source"] == "learned")]
    for row in adopt.itertuples():
        ax.annotate(
            "",
            xy=(row.round, y[row.robot]),
            xytext=(row.round - 1, y[row.teacher]),
            arrowprops={"arrowstyle": "->", "color": "#555555", "lw": 0.7},
        )
    ax.set_yticks(range(len(robots)))
    ax.set_yticklabels(robots, fontsize=5)
    for label in ax.get_yticklabels():
        label.set_color(MORPH_COLORS.get(morph.get(label.get_text(), ""), "#000000"))
    ax.set_xlabel("round")
    ax.set_title(
        f"the most widespread lineage: {origin}'s gait\n({int(top.iloc[0])} robots at the end)"
    )
    ax.legend(fontsize=7, loc="lower right")
    if adopt.empty:
        note(ax, "no robot adopted a gait of this lineage")
    panel_label(ax, "C")


def plot_society(soc: Society, path: Path) -> None:
    """A: diversity over rounds; B: adopted gaits and successes; C: the lineage of the most
    widespread gait of the last round."""
    s = soc.summary.sort_values("round")
    n = int(s["robots"].iloc[0])
    fig, axes = figure(1, 3, figsize=(14, 4.4))
    _diversity_panel(axes[0], s, n)
    _adoption_panel(axes[1], s, n)
    _lineage_panel(axes[2], soc)
    save(fig, path)
