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
