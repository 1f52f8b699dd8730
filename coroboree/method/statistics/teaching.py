"""What makes a good teacher: per teacher its teaching outcome over its learners, per teacher
properties of its signal that its free run alone gives, and the rank correlation of each
property with each outcome over the teachers, with an interval from resampling teachers.

An analysis of data, not a fit: nothing here is tuned, and the same functions read the study's
published pairs and ours. The study published, per robot, its mean input as a teacher, its
free period, stability and height; the step events behind a signal are ours alone (the free
run's trace), so the properties made from them have no column for the study.

Units: periods in s, stabilities 0–1, heights as each side normalises them (ranks compared
only), d(·, ·) the gait distance, rates as fractions of pairs.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
import pandas as pd
from scipy.stats import rankdata

from coroboree.method.statistics.analysis import kept_pairs

#: Per teacher, over its learners (kept pairs): (column, label, better when higher).
OUTCOMES = (
    ("sync_success", "sync success", True),
    ("learn_success_ran", "learned success, of pairs that ran", True),
    ("learn_stability", "median learned stability", True),
    ("d_sync_target", "median d(x_S, z_T)", False),
)
#: Properties both sides have, from the pair tables: (column, label).
PAIR_PROPERTIES = (
    ("mean_input", "mean input as a teacher"),
    ("free_period", "free period (s)"),
    ("free_stability", "free-gait stability"),
    ("free_height", "free height (rank)"),
)
#: Properties of the step events of a free run (ours only): (column, label).
EVENT_PROPERTIES = (
    ("step_cv", "step-interval CV (0: metronomic)"),
    ("feet_stepping", "feet that step"),
    ("phase_clustering", "phase clustering of steps in a period"),
    ("steps_per_period", "step events per period"),
)
#: A foot steps when it makes at least this many step events in the free run.
MIN_FOOT_EVENTS = 5
DRAWS = 2000
LEVEL = 0.95


def teacher_outcomes(pairs: pd.DataFrame) -> pd.DataFrame:
    """Per kept teacher (index) its :data:`OUTCOMES` over its kept learners: sync success rate,
    learned success rate of the pairs whose feedback ran, median learned stability of those
    pairs, median d(x_S, z_T); and ``learners``, how many."""
    kept = kept_pairs(pairs)
    rows = {}
    for teacher, df in kept.groupby("teacher"):
        sync = df["d_sync_free"] > df["d_sync_target"]
        ran = df[df["learn_stability"].notna() & (df["mean_feedback"] > 0)]
        learned = ran["d_learn_free"] > ran["d_learn_target"]
        rows[str(teacher)] = {
            "sync_success": float(sync.mean()),
            "learn_success_ran": float(learned.mean()) if len(ran) else math.nan,
            "learn_stability": float(ran["learn_stability"].median()) if len(ran) else math.nan,
            "d_sync_target": float(df["d_sync_target"].median()),
            "learners": len(df),
        }
    return pd.DataFrame.from_dict(rows, orient="index")


def pair_properties(pairs: pd.DataFrame) -> pd.DataFrame:
    """Per robot (index) the :data:`PAIR_PROPERTIES` its rows give: its mean input as a teacher
    (mean over its learners), and its free period, stability and height (the free stage of
    the pairs it learns in: its own free run; median over them)."""
    out = pd.DataFrame({"mean_input": pairs.groupby("teacher")["mean_input"].mean()})
    own = pairs.groupby("learner")[["free_period", "free_stability", "free_height"]].median()
    return out.join(own, how="outer").rename(index=str)


def event_properties(events: np.ndarray, period_frames: float) -> dict[str, float]:
    """:data:`EVENT_PROPERTIES` of one free run's step events (frames × feet, booleans) at its
    period (frames): the coefficient of variation of the intervals between frames with an
    event, the feet with at least :data:`MIN_FOOT_EVENTS` events, the vector strength of the
    event frames at the period (1: every event at one phase, 0: spread evenly), and the
    events per period."""
    ev = np.asarray(events, dtype=bool)
    any_frame = np.flatnonzero(ev.any(axis=1))
    gaps = np.diff(any_frame)
    cv = float(gaps.std() / gaps.mean()) if len(gaps) > 1 else math.nan
    feet = int((ev.sum(axis=0) >= MIN_FOOT_EVENTS).sum())
    clustering, per_period = math.nan, math.nan
    if period_frames > 0 and math.isfinite(period_frames):
        weights = ev.sum(axis=1)[any_frame]  # events per frame with one
        if weights.sum():
            phases = np.exp(2j * np.pi * any_frame / period_frames)
            clustering = float(abs((weights * phases).sum()) / weights.sum())
        per_period = float(ev.sum() / len(ev) * period_frames)
    return {
        "step_cv": cv,
        "feet_stepping": float(feet),
        "phase_clustering": clustering,
        "steps_per_period": per_period,
    }


def _spearman_rows(x: np.ndarray, y: np.ndarray) -> float:
    """Spearman's ρ of two vectors without NaN (NaN when either is constant)."""
    rx, ry = rankdata(x), rankdata(y)
    sx, sy = rx.std(), ry.std()
    if sx == 0 or sy == 0:
        return math.nan
    return float(((rx - rx.mean()) * (ry - ry.mean())).mean() / (sx * sy))


def correlation(
    prop: pd.Series, outcome: pd.Series, draws: int = DRAWS, seed: int = 0
) -> dict[str, Any]:
    """Spearman's ρ of a property with an outcome over the teachers both have, and its
    percentile interval (:data:`LEVEL`) over ``draws`` resamples of those teachers with
    replacement; ``n``: the teachers. None where fewer than five teachers."""
    both = pd.concat([prop, outcome], axis=1, join="inner").dropna()
    n = len(both)
    if n < 5:
        return {"rho": None, "low": None, "high": None, "n": n}
    x, y = both.iloc[:, 0].to_numpy(float), both.iloc[:, 1].to_numpy(float)
    rho = _spearman_rows(x, y)
    rng = np.random.default_rng(seed)
    reps = np.array([_spearman_rows(x[i], y[i]) for i in rng.integers(0, n, size=(draws, n))])
    reps = reps[np.isfinite(reps)]
    tail = (1 - LEVEL) / 2
    low, high = np.quantile(reps, [tail, 1 - tail]) if len(reps) else (math.nan, math.nan)
    return {
        "rho": None if not math.isfinite(rho) else rho,
        "low": float(low) if math.isfinite(low) else None,
        "high": float(high) if math.isfinite(high) else None,
        "n": n,
    }


def property_table(
    outcomes: pd.DataFrame,
    properties: pd.DataFrame,
    names: Sequence[tuple[str, str]],
    draws: int = DRAWS,
    seed: int = 0,
) -> dict[str, dict[str, dict[str, Any]]]:
    """Per property of ``names`` and per outcome of :data:`OUTCOMES`: :func:`correlation` over
    the teachers (properties the table lacks get ρ None)."""
    out: dict[str, dict[str, dict[str, Any]]] = {}
    for column, _ in names:
        out[column] = {}
        for key, _, _ in OUTCOMES:
            if column not in properties or key not in outcomes:
                out[column][key] = {"rho": None, "low": None, "high": None, "n": 0}
                continue
            out[column][key] = correlation(properties[column], outcomes[key], draws, seed)
    return out
