"""One matplotlib style for every figure."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402

COLORS = {
    "teacher": "#444444",
    "free": "#1f77b4",
    "sync": "#ff7f0e",
    "learned": "#2ca02c",
    "feedback": "#9467bd",
}

RC = {
    "figure.dpi": 110,
    "savefig.dpi": 110,
    "font.size": 9,
    "axes.titlesize": 10,
    "axes.labelsize": 9,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "legend.fontsize": 8,
    "legend.frameon": False,
}


def figure(*args, **kwargs):
    """plt.subplots under the project's style."""
    with plt.rc_context(RC):
        return plt.subplots(*args, **kwargs)


def save(fig, path) -> None:
    with plt.rc_context(RC):
        fig.tight_layout()
        fig.savefig(path)
    plt.close(fig)


# --- additions for the sweep report ------------------------------------------------

MORPH_COLORS = {"quad": "#8c2d04", "hex": "#08519c"}
MISSING_COLOR = "#cfcfcf"  # no value (NaN): neutral, outside every colour map used
DIAGONAL_COLOR = "#ffffff"  # self-pairs, never tested
STAGE_LABELS = {"free": "free", "sync": "synchronised", "learned": "learned"}
D_RANGE = (1e-3, 1.0)  # colour range of d(·,·) matrices (paper Fig. 2)


def colormap(name: str = "viridis"):
    """A copy of a matplotlib colour map whose NaN colour is ``MISSING_COLOR``."""
    return matplotlib.colormaps[name].with_extremes(bad=MISSING_COLOR)


def note(ax, text: str) -> None:
    """Write ``text`` in the middle of an empty panel and hide its axes."""
    ax.text(
        0.5,
        0.5,
        text,
        ha="center",
        va="center",
        wrap=True,
        transform=ax.transAxes,
        fontsize=9,
        color="0.3",
    )
    ax.set_xticks([])
    ax.set_yticks([])
    for spine in ax.spines.values():
        spine.set_visible(False)


def panel_label(ax, label: str) -> None:
    """The paper's bold panel letter, above the top left corner and clear of the title."""
    ax.annotate(
        label,
        xy=(0.0, 1.0),
        xycoords="axes fraction",
        xytext=(-30, 8),
        textcoords="offset points",
        ha="right",
        va="bottom",
        fontsize=13,
        fontweight="bold",
    )
