"""Does a learned gait keep what it learned? The statistics of one sweep that issue 24's goal
names, per learned-stage variant (``robot.control.learned_stage``).

Paired on the pairs whose feedback ran with mean feedback > 0 (``decomposition.sample_masks``):
the share of pairs whose learned gait is at least as stable as its synchronised one, with its
crossed teacher × learner interval (the robots as the unit of replication, as
``crossed_bootstrap``); the distances of the learned gait to the teacher's input and to the
learner's own free gait; and whose period the learned gait follows: Spearman's ρ of the
learned period with the teacher's free period and with the learner's own.
Stabilities 0–1, periods in s, shares as fractions of pairs.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from coroboree.method.statistics.analysis import median_or_none
from coroboree.method.statistics.crossed_bootstrap import DEFAULT_DRAWS, pair_grid, robot_counts
from coroboree.method.statistics.decomposition import (
    LEVEL,
    MIN_ROBOTS,
    kept_sweep,
    numeric_column,
    sample_masks,
)
from coroboree.study.paper import FOOT_DRAGGER_INPUT

#: The goal of issue 24 (on the study's robots, every Γ): the share of paired pairs whose
#: learned gait is at least as stable as its synchronised one, and its interval's lower bound.
GOAL_SHARE, GOAL_SHARE_LOW = 0.6, 0.5
#: Learned success among the pairs whose feedback ran: 1.5 × the study's 23.7 %.
GOAL_LEARNED_SUCCESS_RAN = 0.356


@dataclass(frozen=True)
class Keeping:
    """One sweep's keeping statistics (see the module's docstring); None where undefined.

    not_worse: share of paired pairs with learned ≥ sync stability, ``not_worse_low`` /
    ``_high`` its crossed-bootstrap interval (None with fewer than ``MIN_ROBOTS`` robots);
    paired: the number of paired pairs; median_d_learn_target, median_d_learn_free over the
    pairs that ran; rho_teacher / rho_own: Spearman's ρ of the learned period with the
    teacher's free period / the learner's; median_threshold: of the final LIF threshold;
    collapsed: share of the pairs that ran whose final threshold is ≤ 0.05."""

    paired: int
    not_worse: float | None
    not_worse_low: float | None
    not_worse_high: float | None
    median_d_learn_target: float | None
    median_d_learn_free: float | None
    rho_teacher: float | None
    rho_own: float | None
    median_threshold: float | None
    collapsed: float | None


def _column(frame: pd.DataFrame, name: str) -> pd.Series:
    """A numeric column, all NaN where the table lacks it (the study's tables lack some)."""
    if name not in frame:
        return pd.Series(np.nan, index=frame.index)
    return numeric_column(frame, name)


def spearman(a: pd.Series, b: pd.Series) -> float | None:
    """Spearman's ρ over the rows where both are positive and finite (None: fewer than 4)."""
    ok = (a > 0) & (b > 0) & np.isfinite(a) & np.isfinite(b)
    if ok.sum() < 4 or a[ok].nunique() < 2 or b[ok].nunique() < 2:
        return None
    return float(a[ok].corr(b[ok], method="spearman"))


def own_free_periods(pairs: pd.DataFrame) -> pd.Series:
    """Each robot's free period (s): the median ``free_period`` of its rows as a learner."""
    return _column(pairs, "free_period").groupby(pairs["learner"].astype(str)).median()


def not_worse_interval(
    pairs: pd.DataFrame, draws: int, seed: int, level: float, threshold: float
) -> tuple[float | None, float | None, float | None, int]:
    """The share of paired pairs with learned ≥ sync stability, its crossed-bootstrap interval
    (teachers' counts drawn first, then learners', from ``default_rng(seed)``), and the
    number of paired pairs."""
    grid = pair_grid(pairs, threshold)
    g = grid.layers
    not_worse = np.where(np.isfinite(g["difference"]), (g["difference"] >= 0).astype(float), 0.0)
    n_paired = int(g["paired"].sum())
    if n_paired == 0:
        return None, None, None, 0
    share = float(not_worse.sum() / n_paired)
    n_t, n_l = len(grid.teachers), len(grid.learners)
    if min(n_t, n_l) < MIN_ROBOTS:
        return share, None, None, n_paired
    rng = np.random.default_rng(seed)
    wt, wl = robot_counts(n_t, draws, rng), robot_counts(n_l, draws, rng)
    num = np.einsum("bl,bl->b", wt @ not_worse, wl)
    den = np.einsum("bl,bl->b", wt @ g["paired"], wl)
    ok = den > 0
    reps = num[ok] / den[ok]
    tail = 50.0 * (1 - level)
    low, high = np.percentile(reps, [tail, 100.0 - tail])
    return share, float(low), float(high), n_paired


def keeping(
    pairs: pd.DataFrame,
    draws: int = DEFAULT_DRAWS,
    seed: int = 0,
    level: float = LEVEL,
    threshold: float = FOOT_DRAGGER_INPUT,
) -> Keeping:
    """The keeping statistics of one sweep's pair table (``schemas.PAIRS`` columns)."""
    kept = kept_sweep(pairs, threshold)
    share, low, high, n_paired = not_worse_interval(kept, draws, seed, level, threshold)
    ran = kept[sample_masks(kept)["ran"]]
    own = own_free_periods(kept)
    learned = _column(ran, "learn_period")
    teacher_period = ran["teacher"].astype(str).map(own).astype(float)
    threshold_end = _column(ran, "final_threshold")
    return Keeping(
        paired=n_paired,
        not_worse=share,
        not_worse_low=low,
        not_worse_high=high,
        median_d_learn_target=median_or_none(_column(ran, "d_learn_target")),
        median_d_learn_free=median_or_none(_column(ran, "d_learn_free")),
        rho_teacher=spearman(learned, teacher_period),
        rho_own=spearman(learned, _column(ran, "free_period")),
        median_threshold=median_or_none(threshold_end),
        collapsed=float((threshold_end <= 0.05).mean()) if threshold_end.notna().any() else None,
    )


@dataclass(frozen=True)
class ChainGap:
    """At one link of a set of transmission chains: the median d(x_L,k, z_T,0) over the links
    whose feedback ran, the null's median d(x_F,k, z_T,0) over the links reached, their
    difference (below 0: the original rhythm survives beyond chance) and its interval from
    resampling the chains' original robots with replacement (all chains of a drawn robot)."""

    link: int
    chains: int
    median_d_origin: float | None
    median_d_null: float | None
    gap: float | None
    low: float | None
    high: float | None


def _gap(frame: pd.DataFrame) -> float | None:
    ran = numeric_column(frame[frame["status"] == "learned"], "d_origin").dropna()
    null = numeric_column(frame, "d_free_origin").dropna()
    if not len(ran) or not len(null):
        return None
    return float(ran.median() - null.median())


def chain_gap(
    links: pd.DataFrame,
    link: int = 3,
    draws: int = DEFAULT_DRAWS,
    seed: int = 0,
    level: float = LEVEL,
) -> ChainGap:
    """The :class:`ChainGap` at ``link`` of a chain set's links table (``schemas.CHAIN_LINKS``)."""
    at = links[links["link"] == link]
    ran = numeric_column(at[at["status"] == "learned"], "d_origin").dropna()
    null = numeric_column(at, "d_free_origin").dropna()
    gap = _gap(at)
    low = high = None
    origins = sorted(at["origin"].astype(str).unique())
    if gap is not None and len(origins) >= MIN_ROBOTS:
        groups = {o: g for o, g in at.groupby(at["origin"].astype(str))}
        rng = np.random.default_rng(seed)
        reps = []
        for _ in range(draws):
            drawn = rng.integers(0, len(origins), size=len(origins))
            value = _gap(pd.concat([groups[origins[i]] for i in drawn], ignore_index=True))
            if value is not None:
                reps.append(value)
        if reps:
            tail = 50.0 * (1 - level)
            low, high = (float(v) for v in np.percentile(reps, [tail, 100.0 - tail]))
    return ChainGap(
        link,
        int(at["chain"].nunique()),
        float(ran.median()) if len(ran) else None,
        float(null.median()) if len(null) else None,
        gap,
        low,
        high,
    )
