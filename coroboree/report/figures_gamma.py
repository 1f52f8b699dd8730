"""Fig. 6B of the sweep report: learned success rates and median learned stability against
the LIF decay rate Γ (1/s), one line per kind of sweep."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from coroboree.report.figures_table import Skipped
from coroboree.report.style import COLORS, figure, panel_label, save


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
