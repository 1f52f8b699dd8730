"""The replication section of the report: our sweeps over the study's robots against its tables.

For a sweep of ours over the study's robots (Γ = 10, the one Γ whose pair
tables the study published): per published per-pair measure the ECDF of ours
beside the study's with their Kolmogorov–Smirnov distance; per robot, scatter
plots of ours against the study's (teacher mean input, a teacher's and a
learner's median sync stability, the free period) with Spearman's ρ; and a
headline table with one column per sweep (the study, each of our sweeps over
its robots) for every Γ.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from scipy.stats import ks_2samp, spearmanr

from coroboree.method.statistics import analysis
from coroboree.report.style import COLORS, figure, note, save
from coroboree.robot.morphology import MORPHOLOGY_NAMES
from coroboree.store import schemas

#: The study's published per-pair measures compared as distributions (heights are in the
#: study's own units, so they are compared by rank in the per-robot plots, not here).
MEASURES: dict[str, str] = {
    k: v
    for k, v in schemas.PAIR_MEASURES.items()
    if k in schemas.LEGACY_MEASURES.values() and not k.endswith("_height")
}


def robot_ids(pairs: pd.DataFrame) -> set[str]:
    return set(pairs["teacher"].astype(str)) | set(pairs["learner"].astype(str))


def _values(pairs: pd.DataFrame, column: str) -> np.ndarray:
    if column not in pairs:
        return np.array([])
    v = pd.to_numeric(pairs[column], errors="coerce").to_numpy(dtype=float)
    return v[np.isfinite(v)]


def ks_rows(ours: pd.DataFrame, study: pd.DataFrame) -> list[dict[str, Any]]:
    """Per measure: n and median of each, and the KS distance (None when a side is empty)."""
    a, b = analysis.kept_pairs(ours), analysis.kept_pairs(study)
    rows = []
    for column, label in MEASURES.items():
        x, y = _values(a, column), _values(b, column)
        ks = float(ks_2samp(x, y).statistic) if len(x) and len(y) else None
        rows.append(
            {
                "measure": column,
                "label": label,
                "n_ours": len(x),
                "n_study": len(y),
                "median_ours": float(np.median(x)) if len(x) else None,
                "median_study": float(np.median(y)) if len(y) else None,
                "ks": ks,
            }
        )
    return rows


def plot_ecdfs(ours: pd.DataFrame, study: pd.DataFrame, path: Path, label: str) -> None:
    """One panel per measure: the ECDF of ours and of the study's, KS distance in the title."""
    rows = ks_rows(ours, study)
    a, b = analysis.kept_pairs(ours), analysis.kept_pairs(study)
    cols = 5
    nrows = int(np.ceil(len(rows) / cols))
    fig, axes = figure(nrows, cols, figsize=(14, 2.6 * nrows))
    for ax, row in zip(axes.flat, rows, strict=False):
        x, y = _values(a, row["measure"]), _values(b, row["measure"])
        if not len(x) or not len(y):
            note(ax, f"{row['label']}: no values")
            continue
        log = row["measure"].startswith("d_") and min(x.min(), y.min()) >= 0
        for v, color, name in ((y, COLORS["teacher"], "study"), (x, COLORS["learned"], label)):
            s = np.sort(v)
            if log:
                s = np.maximum(s, 1e-5)
            ax.step(
                s, np.arange(1, len(s) + 1) / len(s), where="post", color=color, lw=1.3, label=name
            )
        if log:
            ax.set_xscale("log")
        ax.set_title(f"{row['label']}\nKS {row['ks']:.2f}", fontsize=8)
        ax.set_ylim(0, 1)
    for ax in list(axes.flat)[len(rows) :]:
        ax.set_visible(False)
    axes.flat[0].legend(loc="lower right", fontsize=7)
    save(fig, path)


def per_robot(pairs: pd.DataFrame) -> pd.DataFrame:
    """Per robot: mean input as a teacher, median sync stability as a teacher and as a
    learner, free period and free height as a learner (medians over its pairs)."""
    kept = analysis.kept_pairs(pairs)

    def by(who: str, column: str, how: str) -> pd.Series:
        v = pd.to_numeric(kept[column], errors="coerce") if column in kept else None
        if v is None:
            return pd.Series(dtype=float)
        return v.groupby(kept[who].astype(str)).agg(how)

    return pd.DataFrame(
        {
            "teacher_mean_input": by("teacher", "mean_input", "mean"),
            "teacher_sync_stability": by("teacher", "sync_stability", "median"),
            "learner_sync_stability": by("learner", "sync_stability", "median"),
            "free_period": by("learner", "free_period", "median"),
            "free_height": by("learner", "free_height", "median"),
        }
    )


ROBOT_PANELS = (
    ("teacher_mean_input", "a teacher's mean input"),
    ("teacher_sync_stability", "a teacher's median sync stability"),
    ("learner_sync_stability", "a learner's median sync stability"),
    ("free_period", "free period (s)"),
    ("free_height", "free height (ranks: other units)"),
)


def robot_spearman(ours: pd.DataFrame, study: pd.DataFrame) -> dict[str, dict[str, float | None]]:
    """Per per-robot measure and morphology ("quad", "hex", "all"): Spearman of ours vs the study's."""
    a, b = per_robot(ours), per_robot(study)
    common = a.index.intersection(b.index)
    out: dict[str, dict[str, float | None]] = {}
    for column, _ in ROBOT_PANELS:
        out[column] = {}
        for morph in (*MORPHOLOGY_NAMES, "all"):
            ids = [r for r in common if morph == "all" or r.startswith(morph + "_")]
            x, y = a.loc[ids, column].to_numpy(float), b.loc[ids, column].to_numpy(float)
            ok = np.isfinite(x) & np.isfinite(y)
            rho = spearmanr(x[ok], y[ok]).statistic if ok.sum() >= 3 else None
            out[column][morph] = None if rho is None or not np.isfinite(rho) else float(rho)
    return out


def plot_robots(ours: pd.DataFrame, study: pd.DataFrame, path: Path, label: str) -> None:
    """Scatter plots per robot of ours against the study's, coloured by morphology."""
    from coroboree.report.style import MORPH_COLORS

    a, b = per_robot(ours), per_robot(study)
    common = a.index.intersection(b.index)
    rho = robot_spearman(ours, study)
    fig, axes = figure(1, len(ROBOT_PANELS), figsize=(16, 3.4))
    for ax, (column, title) in zip(axes, ROBOT_PANELS, strict=True):
        for morph in MORPHOLOGY_NAMES:
            ids = [r for r in common if r.startswith(morph + "_")]
            x, y = b.loc[ids, column], a.loc[ids, column]
            if column == "free_height":
                x, y = x.rank(), y.rank()
            ax.scatter(x, y, s=14, color=MORPH_COLORS[morph], label=morph)
        r = rho[column]
        fmt = lambda v: "–" if v is None else f"{v:+.2f}"  # noqa: E731
        ax.set_title(f"{title}\nρ quad {fmt(r['quad'])}, hex {fmt(r['hex'])}", fontsize=8)
        ax.set_xlabel("the study")
        ax.set_ylabel(label)
    axes[0].legend(fontsize=7)
    save(fig, path)
