"""How closely one of our pair sweeps behaves like the study's at the same Γ, pair by pair and
robot by robot (the goals of issue 21): the held-out test of a calibration.

Both tables are pair tables with the study's columns (``teacher``, ``learner``,
``mean_input``, ``sync_stability``, ``learn_stability``, ``d_*``, ``mean_feedback``). Each
side's statistics use its own kept pairs (its own draggers out, ``analysis.kept_pairs``); the
pair-by-pair and robot-by-robot Spearman correlations use the pairs kept on both sides.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd
from scipy.stats import spearmanr

from coroboree.method.statistics.analysis import kept_pairs, kept_robots, sweep_statistics

# The rows of the agreement table: (key, label).
SIDE_MEASURES = (
    ("n_robots", "robots kept (draggers out)"),
    ("sync_success", "sync success"),
    ("learn_success_ran", "learned success, of pairs that ran"),
    ("median_stability_sync", "median stability, sync"),
    ("median_stability_learned", "median stability, learned"),
    ("paired_learned_minus_sync", "paired learned − sync (mean, pairs with feedback)"),
    ("median_sync_stability_no_feedback", "median sync stability, pairs whose feedback never ran"),
)
PAIR_SPEARMAN = (
    ("sync_stability", "Spearman per pair: sync stability"),
    ("learn_stability", "Spearman per pair: learned stability"),
    ("d_learn_free", "Spearman per pair: d(x_L, x_F)"),
)


def side_measures(pairs: pd.DataFrame) -> dict[str, Any]:
    """One sweep's measures of :data:`SIDE_MEASURES` (fractions, not percent)."""
    stats = sweep_statistics(pairs)
    kept = kept_pairs(pairs)
    ran = kept[kept["learn_stability"].notna() & (kept["mean_feedback"] > 0)]
    diff = (ran["learn_stability"] - ran["sync_stability"]).dropna()
    never = kept[kept["learn_stability"].isna()]  # no delay learned: no learned stage
    never_sync = never["sync_stability"].dropna()
    return {
        "n_robots": stats["n_robots"],
        "sync_success": stats["sync_success"],
        "learn_success_ran": stats["learn_success_ran"],
        "median_stability_sync": stats["median_stability_sync"],
        "median_stability_learned": stats["median_stability_learned"],
        "paired_learned_minus_sync": float(diff.mean()) if len(diff) else None,
        "median_sync_stability_no_feedback": float(never_sync.median())
        if len(never_sync)
        else None,
        "draggers": sorted(set(pairs["teacher"]) - set(kept_robots(pairs))),
    }


def spearman_rho(x: pd.Series, y: pd.Series) -> tuple[float | None, int]:
    """Spearman's ρ of two aligned series over the entries both have (None below three or
    when undefined), and how many entries that is."""
    ok = x.notna() & y.notna()
    if ok.sum() < 3:
        return None, int(ok.sum())
    rho = spearmanr(x[ok].to_numpy(float), y[ok].to_numpy(float)).statistic
    return (float(rho) if np.isfinite(rho) else None), int(ok.sum())


def agreement(ours: pd.DataFrame, study: pd.DataFrame) -> dict[str, Any]:
    """Our sweep against the study's: each side's measures, and the Spearman correlations
    per pair (:data:`PAIR_SPEARMAN`) and of the per-teacher median learned stability, over the
    pairs kept on both sides (with how many pairs or teachers each used)."""
    keys = ["teacher", "learner"]
    both = kept_pairs(ours).merge(kept_pairs(study), on=keys, suffixes=("_ours", "_study"))
    out: dict[str, Any] = {"ours": side_measures(ours), "study": side_measures(study)}
    # a robot that drags in our free runs is in none of our pairs: name the study's walkers
    # that our sweep lacks (a sweep of a subset of the robots lacks the rest too)
    ran = set(ours["teacher"]) | set(ours["learner"])
    out["study_walkers_missing"] = sorted(set(kept_robots(study)) - ran)
    for column, _ in PAIR_SPEARMAN:
        out[f"spearman_{column}"] = spearman_rho(both[f"{column}_ours"], both[f"{column}_study"])
    medians = both.groupby("teacher")[["learn_stability_ours", "learn_stability_study"]].median()
    out["spearman_teacher_learned_stability"] = spearman_rho(
        medians["learn_stability_ours"], medians["learn_stability_study"]
    )
    return out


def agreement_lines(result: dict[str, Any]) -> list[str]:
    """The agreement as a plain text table: measure, ours, the study's."""

    def fmt(key: str, v: Any) -> str:
        if v is None:
            return "–"
        if key in ("sync_success", "learn_success_ran"):
            return f"{100 * v:.1f} %"
        return f"{v:d}" if isinstance(v, int) else f"{v:.3f}"

    lines = [f"{'measure':56s} {'ours':>9s} {'study':>9s}"]
    for key, label in SIDE_MEASURES:
        ours, study = result["ours"][key], result["study"][key]
        lines.append(f"{label:56s} {fmt(key, ours):>9s} {fmt(key, study):>9s}")
    lines.append(f"{'draggers':56s} {','.join(result['ours']['draggers']) or '–'}")
    lines.append(f"{'':56s} study: {','.join(result['study']['draggers']) or '–'}")
    if result.get("study_walkers_missing"):
        missing = ",".join(result["study_walkers_missing"])
        lines.append(f"{'study walkers not in our sweep':56s} {missing}")
    rows = [
        *PAIR_SPEARMAN,
        ("teacher_learned_stability", "Spearman per teacher: median learned stability"),
    ]
    for column, label in rows:
        rho, n = result[f"spearman_{column}"]
        lines.append(f"{label:56s} {'–' if rho is None else f'{rho:+.2f}':>9s}  (n = {n})")
    return lines
