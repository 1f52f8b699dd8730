"""Fig. 6B of the sweep report: learned success rates and median learned stability against
the LIF decay rate Γ (1/s), one line per kind of sweep."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.transforms import ScaledTranslation

from coroboree.report.figures_table import Skipped
from coroboree.report.style import COLORS, figure, panel_label, save

LEGEND_DROP_PT = 36.0  # top of a legend below its axes' bottom edge (pt): clears ticks and label
LEGEND_ROW_IN = 0.22  # height added to the figure per legend entry (in)


def plot_gamma(series: Mapping[str, Sequence[tuple[float, Mapping[str, Any]]]], path: Path) -> None:
    """Fig. 6B: learned success rates and median learned stability against Γ.

    ``series`` maps a label (one kind of sweep) to (Γ, sweep_statistics) pairs;
    labels with fewer than two Γ are left out. Each panel's legend sits below its axes (clear
    of the curves and of the Γ axis); the figure grows taller with the number of entries.
    """
    usable = {
        k: sorted(v, key=lambda gs: gs[0]) for k, v in series.items() if len({g for g, _ in v}) >= 2
    }
    if not usable:
        raise Skipped("no kind of sweep has been run for more than one Γ")
    entries = 2 * len(usable)  # panel A: two lines per kind of sweep
    fig, axes = figure(1, 2, figsize=(11, 4.2 + LEGEND_ROW_IN * entries))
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
    rates = [v for line in axes[0].get_lines() for v in line.get_ydata() if np.isfinite(v)]
    axes[0].set_ylim(0, 1.08 * max(rates) if rates and max(rates) > 0 else None)  # headroom
    axes[1].set_ylabel("median stability, learned (0–1)")
    axes[1].set_title("median autocorrelation peak, learned gaits")
    for ax, letter in zip(axes, "AB", strict=True):
        ax.set_xlabel("LIF decay rate Γ (1/s)")
        below = ax.transAxes + ScaledTranslation(0, -LEGEND_DROP_PT / 72, fig.dpi_scale_trans)
        ax.legend(
            loc="upper center", bbox_to_anchor=(0.5, 0.0), bbox_transform=below, borderaxespad=0
        )
        panel_label(ax, letter)
    save(fig, path)
