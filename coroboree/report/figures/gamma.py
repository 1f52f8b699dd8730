"""Fig. 6B of the sweep report: learned success rates and median stabilities against the LIF
decay rate Γ (1/s), one line per kind of sweep, each with its 95 % band where the sweeps'
robot-level intervals (the crossed bootstrap's) are handed in."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.legend_handler import HandlerTuple
from matplotlib.patches import Patch
from matplotlib.transforms import ScaledTranslation

from coroboree.report.figures.table import Skipped
from coroboree.report.style import COLORS, figure, panel_label, save

LEGEND_DROP_PT = 36.0  # top of a legend below its axes' bottom edge (pt): clears ticks and label
LEGEND_ROW_IN = 0.22  # height added to the figure per legend entry (in)
BAND_ALPHA = 0.15

#: (low, high) of a statistic's interval, by statistic key (``crossed_bootstrap`` keys).
Bands = Mapping[str, tuple[float | None, float | None]]


def _band(ax, g, bands: Sequence[Bands | None], key: str, color: str, scale: float = 1.0) -> bool:
    """Shade the interval of ``key`` over the Γ of ``g`` (gaps where a Γ has none); whether
    anything was shaded."""
    lo = np.full(len(g), np.nan)
    hi = np.full(len(g), np.nan)
    for i, b in enumerate(bands):
        low, high = (b or {}).get(key, (None, None))
        if low is not None and high is not None:
            lo[i], hi[i] = scale * low, scale * high
    ok = np.isfinite(lo) & np.isfinite(hi)
    if not ok.any():
        return False
    ax.fill_between(g, lo, hi, where=ok, color=color, alpha=BAND_ALPHA, lw=0, interpolate=False)
    neighbour = np.zeros(len(g), dtype=bool)
    neighbour[1:] |= ok[:-1]
    neighbour[:-1] |= ok[1:]
    alone = ok & ~neighbour  # a band needs two neighbouring Γ: a lone interval is an error bar
    if alone.any():
        ax.errorbar(
            np.asarray(g)[alone],
            0.5 * (lo + hi)[alone],
            yerr=0.5 * (hi - lo)[alone],
            fmt="none",
            ecolor=color,
            alpha=0.5,
            capsize=3,
        )
    return True


def plot_gamma(
    series: Mapping[str, Sequence[tuple[float, Mapping[str, Any]]]],
    path: Path,
    bands: Mapping[str, Sequence[Bands | None]] | None = None,
) -> None:
    """Fig. 6B: learned success rates (A) and the median sync and learned stabilities (B)
    against Γ, with 95 % bands where ``bands`` has them.

    ``series`` maps a label (one kind of sweep) to (Γ, sweep_statistics) pairs; labels with
    fewer than two Γ are left out. ``bands`` maps a label to one :data:`Bands` (or None) per
    point of its series, in the series' order. Each panel's legend sits below its axes (clear
    of the curves and of the Γ axis); the figure grows taller with the number of entries.
    """
    bands = bands or {}
    aligned = {
        k: dict(zip((g for g, _ in v), bands.get(k) or [None] * len(v), strict=True))
        for k, v in series.items()
    }
    usable = {
        k: sorted(v, key=lambda gs: gs[0]) for k, v in series.items() if len({g for g, _ in v}) >= 2
    }
    if not usable:
        raise Skipped("no kind of sweep has been run for more than one Γ")
    entries = 2 * len(usable) + 1  # two lines per kind of sweep and panel, and the band key
    fig, axes = figure(1, 2, figsize=(11, 4.2 + LEGEND_ROW_IN * entries))
    styles = ["-", "--", ":", "-."]
    any_band = False
    stability_entries: list[tuple[tuple[Any, Any], str]] = []
    for i, (label, points) in enumerate(usable.items()):
        g = [p[0] for p in points]

        def y(key: str, points=points) -> list[float]:
            return [np.nan if s.get(key) is None else float(s[key]) for _, s in points]

        ls = styles[i % len(styles)]
        pb = [aligned[label].get(gamma) for gamma in g]
        shaded = _band(axes[0], g, pb, "learn_success", COLORS["learned"], 100)
        shaded = _band(axes[0], g, pb, "learn_success_ran", COLORS["feedback"], 100) or shaded
        shaded = _band(axes[1], g, pb, "median_stability_sync", COLORS["sync"]) or shaded
        shaded = _band(axes[1], g, pb, "median_stability_learned", COLORS["learned"]) or shaded
        any_band = shaded or any_band
        axes[0].plot(
            g,
            100 * np.array(y("learn_success")),
            ls=ls,
            marker="o",
            color=COLORS["learned"],
            label=f"{label}: of all pairs",
        )
        for gamma, rate, (_, s) in zip(g, y("learn_success"), points, strict=True):
            if np.isfinite(rate) and s.get("n_robots") is not None:
                axes[0].annotate(
                    f"{s['n_robots']} r / {s.get('n_pairs', '?')} p",
                    (gamma, 100 * rate),
                    textcoords="offset points",
                    xytext=(0, -11),
                    ha="center",
                    fontsize=6,
                    color=COLORS["learned"],
                )
        axes[0].plot(
            g,
            100 * np.array(y("learn_success_ran")),
            ls=ls,
            marker="s",
            color=COLORS["feedback"],
            label=f"{label}: of pairs whose feedback ran",
        )
        (sync_line,) = axes[1].plot(
            g, y("median_stability_sync"), ls=ls, marker="s", color=COLORS["sync"]
        )
        (learned_line,) = axes[1].plot(
            g, y("median_stability_learned"), ls=ls, marker="o", color=COLORS["learned"]
        )
        # one entry per kind of sweep, both lines' samples side by side in the order named
        stability_entries.append(
            ((sync_line, learned_line), f"{label}: synchronised (all pairs) / learned")
        )
    axes[0].set_ylabel("learned success rate (%)")
    axes[0].set_title("success of feedback learning")
    rates = [v for line in axes[0].get_lines() for v in line.get_ydata() if np.isfinite(v)]
    top = max(rates + [axes[0].get_ylim()[1] if any_band else 0.0]) if rates else 0.0
    axes[0].set_ylim(0, 1.08 * top if top > 0 else None)  # headroom
    axes[1].set_ylabel("median stability (0–1)")
    axes[1].set_title("median autocorrelation peak, synchronised and learned gaits")
    for ax, letter in zip(axes, "AB", strict=True):
        ax.set_xlabel("LIF decay rate Γ (1/s)")
        below = ax.transAxes + ScaledTranslation(0, -LEGEND_DROP_PT / 72, fig.dpi_scale_trans)
        handles, names = ax.get_legend_handles_labels()
        if ax is axes[1]:
            handles = [h for h, _ in stability_entries]
            names = [n for _, n in stability_entries]
        if any_band:
            handles.append(Patch(color="0.5", alpha=2 * BAND_ALPHA))
            names.append("95 % interval (crossed teacher × learner bootstrap)")
        ax.legend(
            handles,
            names,
            handler_map={tuple: HandlerTuple(ndivide=None, pad=0.6)},
            loc="upper center",
            bbox_to_anchor=(0.5, 0.0),
            bbox_transform=below,
            borderaxespad=0,
        )
        panel_label(ax, letter)
    save(fig, path)
