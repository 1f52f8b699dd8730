"""The study's statistics of a pair sweep (METHOD §7), from a pair table.

The same function serves the study's published tables and our own sweeps.
Rates use the correct denominators: n·(n−1) pairs for "of all pairs".
"""

from __future__ import annotations

import math
import warnings
from typing import Any

import numpy as np
import pandas as pd
from scipy.stats import mannwhitneyu

from coroboree.store import schemas
from coroboree.study.paper import FOOT_DRAGGER_INPUT

STAT_KEYS = schemas.STAT_KEYS  # one list, beside the statistics table's schema


def kept_robots(pairs: pd.DataFrame, threshold: float = FOOT_DRAGGER_INPUT) -> list[str]:
    """Robots whose mean input as a teacher (mean over learners) is above ``threshold``."""
    means = pairs.groupby("teacher")["mean_input"].mean()
    return sorted(str(r) for r, v in means.items() if pd.notna(v) and v > threshold)


def kept_pairs(pairs: pd.DataFrame, threshold: float = FOOT_DRAGGER_INPUT) -> pd.DataFrame:
    """Pairs whose teacher and learner are both kept, teacher ≠ learner."""
    keep = set(kept_robots(pairs, threshold))
    mask = (
        pairs["teacher"].isin(keep)
        & pairs["learner"].isin(keep)
        & (pairs["teacher"] != pairs["learner"])
    )
    return pairs[mask]


def success(pairs: pd.DataFrame, stage: str) -> tuple[int, int, int]:
    """(successes, pairs, pairs with a value) of ``stage`` ("sync" or "learn").

    Success: d(x, x_F) > d(x, z_T), i.e. the stage's gait is closer to the
    teacher's input than to the learner's own free gait (METHOD §7). A pair
    without a value (the feedback stage did not run) is not a success.
    """

    def col(name: str) -> pd.Series:
        if name not in pairs.columns:
            return pd.Series(np.nan, index=pairs.index, dtype=float)
        return pd.to_numeric(pairs[name], errors="coerce").astype(float)

    free, target = col(f"d_{stage}_free"), col(f"d_{stage}_target")
    return int((free > target).sum()), len(pairs), int(free.notna().sum())


def row_success(row: dict[str, Any], stage: str) -> bool | None:
    """:func:`success` for one pair row (a dict): None when the stage has no value."""
    free, target = row.get(f"d_{stage}_free"), row.get(f"d_{stage}_target")
    if free is None or target is None or not (math.isfinite(free) and math.isfinite(target)):
        return None
    return bool(free > target)


def _nan_to_none(v: float) -> float | None:
    return None if v is None or (isinstance(v, float) and math.isnan(v)) else float(v)


def _within_std(pairs: pd.DataFrame, column: str) -> tuple[float, float]:
    """(within-learner, within-teacher) variability of ``column``.

    The teacher × learner matrix; within-learner = mean over learners of the
    standard deviation over teachers (per column), within-teacher = mean over
    teachers of the standard deviation over learners (per row); ddof 0.
    """
    matrix = pairs.pivot_table(index="teacher", columns="learner", values=column, aggfunc="first")
    values = matrix.to_numpy(dtype=float)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        within_learner = float(np.nanmean(np.nanstd(values, axis=0)))
        within_teacher = float(np.nanmean(np.nanstd(values, axis=1)))
    return within_learner, within_teacher


def sweep_statistics(pairs: pd.DataFrame, threshold: float = FOOT_DRAGGER_INPUT) -> dict[str, Any]:
    """METHOD §7's numbers for one sweep (one Γ). Missing statistics are None."""
    gammas = pairs["gamma"].unique()
    if len(gammas) != 1:
        raise ValueError(f"a sweep holds one Γ, found {sorted(gammas)}")
    kept = kept_pairs(pairs, threshold)
    n_robots = len(kept_robots(pairs, threshold))
    n_pairs = len(kept)
    sync_ok, _, _ = success(kept, "sync")
    learn_ok, _, n_ran = success(kept, "learn")
    sync_stab = kept["sync_stability"].dropna().to_numpy(dtype=float)
    learned_sel = kept[(kept["mean_feedback"] > 0) & kept["learn_stability"].notna()]
    learn_stab = learned_sel["learn_stability"].to_numpy(dtype=float)
    p_value = None
    if len(sync_stab) and len(learn_stab):
        p_value = float(mannwhitneyu(sync_stab, learn_stab).pvalue)
    wl_sync, wt_sync = _within_std(kept, "d_sync_free")
    wl_learn, wt_learn = _within_std(kept, "d_learn_free")
    out = {
        "gamma": float(gammas[0]),
        "n_robots": n_robots,
        "n_pairs": n_pairs,
        "feedback_ran": n_ran,
        "sync_success_count": sync_ok,
        "sync_success": sync_ok / n_pairs if n_pairs else None,
        "learn_success_count": learn_ok,
        "learn_success": learn_ok / n_pairs if n_pairs else None,
        "learn_success_ran": learn_ok / n_ran if n_ran else None,
        "median_stability_sync": float(np.median(sync_stab)) if len(sync_stab) else None,
        "median_stability_learned": float(np.median(learn_stab)) if len(learn_stab) else None,
        "mannwhitney_p": p_value,
        "within_learner_std_sync": _nan_to_none(wl_sync),
        "within_teacher_std_sync": _nan_to_none(wt_sync),
        "within_learner_std_learned": _nan_to_none(wl_learn),
        "within_teacher_std_learned": _nan_to_none(wt_learn),
    }
    assert tuple(out) == STAT_KEYS
    return out


# --- per-robot aggregates -----------------------------------------------------------------

ROBOT_COLUMNS = (
    "robot_id",
    "morphology",
    "role",
    "kept",
    "pairs",
    "feedback_ran",
    "sync_success",
    "learn_success",
    "median_sync_stability",
    "median_learn_stability",
    "median_d_sync_free",
    "median_d_learn_free",
    "mean_input",
)


def median_or_none(values: pd.Series) -> float | None:
    """The median of the numeric values (others dropped), None where there are none."""
    v = pd.to_numeric(values, errors="coerce").dropna()
    return float(v.median()) if len(v) else None


def robot_aggregates(pairs: pd.DataFrame, threshold: float = FOOT_DRAGGER_INPUT) -> pd.DataFrame:
    """Per robot and role (teacher, learner): its pairs with kept partners, their successes and
    median stabilities (learned: pairs with mean feedback > 0) and, as a teacher, its mean input
    (mean over its learners). ``kept``: the robot passes the foot-dragger rule."""
    keep = set(kept_robots(pairs, threshold))
    pairs = pairs[pairs["teacher"] != pairs["learner"]]
    rows = []
    for role, other, morph in (
        ("teacher", "learner", "teacher_morphology"),
        ("learner", "teacher", "learner_morphology"),
    ):
        for robot, group in pairs.groupby(role, sort=True):
            mine = group[group[other].isin(keep)]
            fed = mine[pd.to_numeric(mine["mean_feedback"], errors="coerce") > 0]
            sync_ok, n, _ = success(mine, "sync")
            learn_ok, _, ran = success(mine, "learn")
            mean_input = None
            if role == "teacher":
                v = pd.to_numeric(group["mean_input"], errors="coerce").dropna()
                mean_input = float(v.mean()) if len(v) else None
            rows.append(
                {
                    "robot_id": str(robot),
                    "morphology": str(group[morph].iloc[0]),
                    "role": role,
                    "kept": str(robot) in keep,
                    "pairs": n,
                    "feedback_ran": ran,
                    "sync_success": sync_ok,
                    "learn_success": learn_ok,
                    "median_sync_stability": median_or_none(mine["sync_stability"]),
                    "median_learn_stability": median_or_none(fed["learn_stability"]),
                    "median_d_sync_free": median_or_none(mine["d_sync_free"]),
                    "median_d_learn_free": median_or_none(mine["d_learn_free"]),
                    "mean_input": mean_input,
                }
            )
    return pd.DataFrame(rows, columns=list(ROBOT_COLUMNS))


# --- the pairs whose time series the report shows ---------------------------------------------

TELLING_RULE = (
    "Among the pairs of kept robots, for each combination of teacher and learner morphology: "
    "the clearest learned success (the largest d(x_L, x_F) − d(x_L, z_T) of the pairs that "
    "learned), a pair that synchronised but did not learn (sync success, feedback ran, no "
    "learned success; the largest d(x_S, x_F) − d(x_S, z_T)), and a pair whose feedback never "
    "ran (no delays found; the largest d(x_S, x_F) − d(x_S, z_T)). Ties go to the first pair "
    "by teacher, then learner. Figs. 3 and 6A show the clearest learned success over all "
    "combinations (else the first pick of the list)."
)
REASONS = ("learned", "synchronised, not learned", "feedback never ran")


def telling_pairs(pairs: pd.DataFrame, threshold: float = FOOT_DRAGGER_INPUT) -> pd.DataFrame:
    """The pairs chosen by :data:`TELLING_RULE`, best first: columns reason, teacher, learner,
    teacher_morphology, learner_morphology, margin (the d difference that ranked them)."""
    columns = ["reason", "teacher", "learner", "teacher_morphology", "learner_morphology", "margin"]
    kept = kept_pairs(pairs, threshold) if len(pairs) else pairs
    if kept.empty:
        return pd.DataFrame(columns=columns)

    def num(name: str) -> pd.Series:
        return pd.to_numeric(kept[name], errors="coerce").astype(float)

    learn_margin = num("d_learn_free") - num("d_learn_target")
    sync_margin = num("d_sync_free") - num("d_sync_target")
    ran = num("d_learn_free").notna()
    candidates = {
        REASONS[0]: (learn_margin > 0, learn_margin),
        REASONS[1]: ((sync_margin > 0) & ran & ~(learn_margin > 0), sync_margin),
        REASONS[2]: (~ran, sync_margin),
    }
    picks = []
    for (tm, lm), group in kept.groupby(["teacher_morphology", "learner_morphology"], sort=True):
        for reason, (mask, margin) in candidates.items():
            sel = group.assign(margin=margin.loc[group.index])[mask.loc[group.index]]
            if sel.empty:
                continue
            sel = sel.sort_values(["teacher", "learner"], kind="stable")
            best = sel.loc[sel["margin"].fillna(-np.inf).idxmax()]
            picks.append(
                {
                    "reason": reason,
                    "teacher": best["teacher"],
                    "learner": best["learner"],
                    "teacher_morphology": tm,
                    "learner_morphology": lm,
                    "margin": None if pd.isna(best["margin"]) else float(best["margin"]),
                }
            )
    out = pd.DataFrame(picks, columns=columns)
    order = {r: i for i, r in enumerate(REASONS)}
    out["_r"] = out["reason"].map(order)
    out["_m"] = -out["margin"].astype(float).fillna(-np.inf)
    return (
        out.sort_values(["_r", "_m", "teacher", "learner"], kind="stable")
        .drop(columns=["_r", "_m"])
        .reset_index(drop=True)
    )
