"""The crossed teacher × learner ("pigeonhole") bootstrap of one sweep (issue 22).

Robots, not pairs, are the unit of replication: a sweep's pairs share their teachers and
their learners, so each replicate resamples the kept teachers and, independently, the kept
learners with replacement, and takes every existing pair of the drawn robots. The statistics
(METHOD §7's headline ones, :data:`BOOTSTRAP_STATISTICS`) are computed for all replicates at
once from the robots' draw counts on the teacher × learner grid (:class:`PairGrid`,
:func:`grid_statistics`), with no loop over pairs.

Units: stabilities and their differences (learned − sync) in the study's stability units
(0–1); success rates and shares as fractions of pairs; within-learner and within-teacher
spreads as standard deviations of the gait distance d(·, ·); ``seconds`` is wall time.
"""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from coroboree.method.statistics.decomposition import (
    LEVEL,
    MIN_ROBOTS,
    InferenceError,
    kept_sweep,
    numeric_column,
    sample_masks,
)
from coroboree.study.paper import FOOT_DRAGGER_INPUT

#: The bootstrap's default number of draws (replicates).
DEFAULT_DRAWS = 2000
_CHUNK = 250  # replicates per block in the weighted medians (bounds memory to chunk × pairs)

#: The bootstrap's statistics: key, label, kind ("rate": shown in percent; "difference":
#: shown with its sign).
BOOTSTRAP_STATISTICS = (
    ("sync_success", "sync success, of all pairs", "rate"),
    ("learn_success", "learned success, of all pairs", "rate"),
    ("learn_success_ran", "learned success, of pairs that ran", "rate"),
    ("median_stability_sync", "median stability, sync (all pairs)", "value"),
    ("median_stability_learned", "median stability, learned (pairs with feedback)", "value"),
    ("median_difference", "learned − sync, difference of medians (the paper's)", "difference"),
    ("paired_mean_difference", "paired learned − sync, mean", "difference"),
    ("paired_median_difference", "paired learned − sync, median", "difference"),
    ("share_improving", "share of pairs with learned > sync", "rate"),
    ("within_learner_std_sync", "within-learner spread, d(x_S, x_F)", "value"),
    ("within_teacher_std_sync", "within-teacher spread, d(x_S, x_F)", "value"),
    ("within_learner_std_learned", "within-learner spread, d(x_L, x_F)", "value"),
    ("within_teacher_std_learned", "within-teacher spread, d(x_L, x_F)", "value"),
)
BOOTSTRAP_KEYS = tuple(key for key, _, _ in BOOTSTRAP_STATISTICS)

# --- the teacher × learner grid -----------------------------------------------------------


@dataclass(frozen=True)
class PairGrid:
    """A sweep's kept pairs on the teacher × learner grid.

    ``layers``: one T × L float matrix per per-pair quantity, rows teachers, columns learners.
    Indicator layers (``present``, ``sync_ok``, ``learn_ok``, ``ran``, ``improving``,
    ``paired``) are 1 or 0 (0 where there is no pair); value layers (``sync_stability``,
    ``learned_stability``, ``difference``, ``d_sync_free``, ``d_learn_free``) are NaN where a
    pair is absent or has no value. ``learned_stability`` is the paper's learned sample (pairs
    with feedback), ``difference`` learned − sync on the paired pairs.
    """

    teachers: tuple[str, ...]
    learners: tuple[str, ...]
    layers: dict[str, np.ndarray] = field(repr=False)


def pair_grid(pairs: pd.DataFrame, threshold: float = FOOT_DRAGGER_INPUT) -> PairGrid:
    """The kept pairs of a sweep as a :class:`PairGrid` (success as ``analysis.success``)."""
    kept = kept_sweep(pairs, threshold)
    teachers = tuple(sorted(str(t) for t in kept["teacher"].unique()))
    learners = tuple(sorted(str(lr) for lr in kept["learner"].unique()))
    rows = {t: i for i, t in enumerate(teachers)}
    cols = {lr: i for i, lr in enumerate(learners)}
    ti = np.array([rows[str(t)] for t in kept["teacher"]], dtype=int)
    li = np.array([cols[str(lr)] for lr in kept["learner"]], dtype=int)
    masks = sample_masks(kept)
    sync = numeric_column(kept, "sync_stability")
    learned = numeric_column(kept, "learn_stability")
    diff = (learned - sync).where(masks["paired"])
    columns = {
        "present": pd.Series(1.0, index=kept.index),
        "sync_ok": (
            numeric_column(kept, "d_sync_free") > numeric_column(kept, "d_sync_target")
        ).astype(float),
        "learn_ok": (
            numeric_column(kept, "d_learn_free") > numeric_column(kept, "d_learn_target")
        ).astype(float),
        "ran": masks["ran"].astype(float),
        "paired": masks["paired"].astype(float),
        "improving": (diff > 0).astype(float),
        "sync_stability": sync,
        "learned_stability": learned.where(masks["fed"]),
        "difference": diff,
        "d_sync_free": numeric_column(kept, "d_sync_free"),
        "d_learn_free": numeric_column(kept, "d_learn_free"),
    }
    layers = {}
    for name, values in columns.items():
        indicator = name in ("present", "sync_ok", "learn_ok", "ran", "paired", "improving")
        matrix = np.full((len(teachers), len(learners)), 0.0 if indicator else np.nan)
        matrix[ti, li] = values.to_numpy(dtype=float)
        layers[name] = matrix
    return PairGrid(teachers, learners, layers)


def _weighted_sum(matrix: np.ndarray, wt: np.ndarray, wl: np.ndarray) -> np.ndarray:
    """Σ_tl wt[b, t] · matrix[t, l] · wl[b, l] for each replicate b (matrix without NaN)."""
    return np.einsum("bl,bl->b", wt @ matrix, wl)


def _ratio(num: np.ndarray, den: np.ndarray) -> np.ndarray:
    out = np.full(num.shape, np.nan)
    np.divide(num, den, out=out, where=den > 0)
    return out


def weighted_median(
    matrix: np.ndarray, wt: np.ndarray, wl: np.ndarray, chunk: int = _CHUNK
) -> np.ndarray:
    """The median of the finite entries of ``matrix`` (T × L), entry (t, l) counted
    wt[b, t] · wl[b, l] times, for each replicate b; NaN where no entry has weight.

    Exact for integer weights (bootstrap counts): the values are sorted once; per replicate
    the cumulative weights c locate the multiset's middle elements (positions ⌊(N−1)/2⌋ and
    ⌊N/2⌋ of N; the element at position k is the first with c > k), whose mean is the median
    (``np.median`` of the resampled multiset). Vectorised over a block of replicates; O(B · P)
    for P pairs after one sort.
    """
    ti, li = np.nonzero(np.isfinite(matrix))
    values = matrix[ti, li]
    order = np.argsort(values, kind="stable")
    ti, li, values = ti[order], li[order], values[order]
    out = np.full(wt.shape[0], np.nan)
    if not len(values):
        return out
    last = len(values) - 1
    for start in range(0, wt.shape[0], chunk):
        block = slice(start, start + chunk)
        cum = np.cumsum(wt[block][:, ti] * wl[block][:, li], axis=1)
        total = cum[:, -1]
        lo = (cum <= np.floor((total - 1) / 2)[:, None]).sum(axis=1)
        hi = (cum <= np.floor(total / 2)[:, None]).sum(axis=1)
        med = 0.5 * (values[np.minimum(lo, last)] + values[np.minimum(hi, last)])
        out[block] = np.where(total > 0, med, np.nan)
    return out


def _within_spreads(
    matrix: np.ndarray, wt: np.ndarray, wl: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """(within-learner, within-teacher) spreads per replicate, as ``sweep_statistics``
    defines them (ddof 0, NaN skipped), each drawn robot counted with its multiplicity."""
    has = np.isfinite(matrix).astype(float)
    x = np.where(has > 0, matrix, 0.0)

    def spread(s0: np.ndarray, s1: np.ndarray, s2: np.ndarray, w: np.ndarray) -> np.ndarray:
        ok = s0 > 0
        mean = _ratio(s1, s0)
        var = np.where(ok, _ratio(s2, s0) - mean**2, 0.0)
        std = np.sqrt(np.clip(var, 0.0, None))
        weight = w * ok
        return _ratio((weight * std).sum(axis=1), weight.sum(axis=1))

    # per learner column: spread over the drawn teachers; averaged over the drawn learners
    learner = spread(wt @ has, wt @ x, wt @ x**2, wl)
    # per teacher row: spread over the drawn learners; averaged over the drawn teachers
    teacher = spread(wl @ has.T, wl @ x.T, wl @ (x**2).T, wt)
    return learner, teacher


def grid_statistics(grid: PairGrid, wt: np.ndarray, wl: np.ndarray) -> dict[str, np.ndarray]:
    """Each of :data:`BOOTSTRAP_KEYS` for every row of the count matrices ``wt`` (B × T) and
    ``wl`` (B × L): pair (t, l) weighs wt[b, t] · wl[b, l]. All-ones rows give the sweep's own
    values."""
    g = grid.layers
    n_pairs = _weighted_sum(g["present"], wt, wl)
    n_ran = _weighted_sum(g["ran"], wt, wl)
    n_paired = _weighted_sum(g["paired"], wt, wl)
    diff0 = np.nan_to_num(g["difference"], nan=0.0)
    med_sync = weighted_median(g["sync_stability"], wt, wl)
    med_learned = weighted_median(g["learned_stability"], wt, wl)
    wl_sync, wt_sync = _within_spreads(g["d_sync_free"], wt, wl)
    wl_learned, wt_learned = _within_spreads(g["d_learn_free"], wt, wl)
    out = {
        "sync_success": _ratio(_weighted_sum(g["sync_ok"], wt, wl), n_pairs),
        "learn_success": _ratio(_weighted_sum(g["learn_ok"], wt, wl), n_pairs),
        "learn_success_ran": _ratio(_weighted_sum(g["learn_ok"], wt, wl), n_ran),
        "median_stability_sync": med_sync,
        "median_stability_learned": med_learned,
        "median_difference": med_learned - med_sync,
        "paired_mean_difference": _ratio(_weighted_sum(diff0, wt, wl), n_paired),
        "paired_median_difference": weighted_median(g["difference"], wt, wl),
        "share_improving": _ratio(_weighted_sum(g["improving"], wt, wl), n_paired),
        "within_learner_std_sync": wl_sync,
        "within_teacher_std_sync": wt_sync,
        "within_learner_std_learned": wl_learned,
        "within_teacher_std_learned": wt_learned,
    }
    assert tuple(out) == BOOTSTRAP_KEYS
    return out


# --- the crossed bootstrap ----------------------------------------------------------------


@dataclass(frozen=True)
class Interval:
    """A statistic's value on the sweep and its percentile interval over the replicates.

    ``valid``: replicates in which the statistic is defined (a replicate may draw, e.g., no
    pair with feedback); the interval uses those. None with a ``reason`` where undefined."""

    estimate: float | None
    low: float | None
    high: float | None
    valid: int
    reason: str | None = None


@dataclass(frozen=True)
class BootstrapResult:
    """The crossed bootstrap of one sweep: per statistic of :data:`BOOTSTRAP_KEYS` an
    :class:`Interval`; ``replicates`` holds each statistic's B values (NaN where undefined);
    ``seconds``: the wall time of the replicates. ``reason`` says why there are no intervals
    (too few robots), else None."""

    draws: int
    seed: int
    level: float
    n_teachers: int
    n_learners: int
    n_pairs: int
    intervals: dict[str, Interval]
    seconds: float
    reason: str | None = None
    replicates: dict[str, np.ndarray] = field(default_factory=dict, repr=False)


def robot_counts(n: int, draws: int, rng: np.random.Generator) -> np.ndarray:
    """How often each of ``n`` robots is drawn in each of ``draws`` resamples of n robots
    with replacement (draws × n, float); each row sums to n."""
    return rng.multinomial(n, np.full(n, 1.0 / n), size=draws).astype(float)


def crossed_bootstrap(
    pairs: pd.DataFrame,
    draws: int = DEFAULT_DRAWS,
    seed: int = 0,
    level: float = LEVEL,
    threshold: float = FOOT_DRAGGER_INPUT,
) -> BootstrapResult:
    """Percentile intervals from the crossed teacher × learner ("pigeonhole") bootstrap.

    Each replicate draws the kept teachers and, independently, the kept learners with
    replacement (``numpy.random.default_rng(seed)``; teachers' counts first, then learners');
    its pairs are every existing (teacher, learner) combination of the drawn robots, counted
    with the product of their multiplicities. The statistics are computed from the count
    vectors by matrix products on the teacher × learner grid (:func:`grid_statistics`), so
    there is no loop over pairs; the foot-dragger rule is applied once, to the sweep. The
    interval is the replicates' (1 − level)/2 and (1 + level)/2 percentiles; the estimate is
    the statistic of the sweep itself. The pigeonhole bootstrap's variance is slightly
    conservative for a mean (Owen 2007: it counts the pair-level residual more than once).
    """
    if draws < 1:
        raise InferenceError(f"the bootstrap needs at least one draw, got {draws}")
    if not 0 < level < 1:
        raise InferenceError(f"the interval level must lie in (0, 1), got {level}")
    grid = pair_grid(pairs, threshold)
    n_t, n_l = len(grid.teachers), len(grid.learners)
    n_pairs = int(grid.layers["present"].sum())
    point = grid_statistics(grid, np.ones((1, n_t)), np.ones((1, n_l)))
    reason = None
    if min(n_t, n_l) < MIN_ROBOTS:
        reason = (
            f"too few robots to resample: {n_t} teacher(s) and {n_l} learner(s) kept, "
            f"robot-level intervals need at least {MIN_ROBOTS} of each"
        )
    reps: dict[str, np.ndarray] = {}
    seconds = 0.0
    if reason is None:
        start = time.perf_counter()
        rng = np.random.default_rng(seed)
        wt = robot_counts(n_t, draws, rng)
        wl = robot_counts(n_l, draws, rng)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            reps = grid_statistics(grid, wt, wl)
        seconds = time.perf_counter() - start
    tail = 50.0 * (1 - level)
    intervals = {}
    for key in BOOTSTRAP_KEYS:
        estimate = float(point[key][0])
        if not math.isfinite(estimate):
            intervals[key] = Interval(None, None, None, 0, "no pair has a value for it")
            continue
        if reason is not None:
            intervals[key] = Interval(estimate, None, None, 0, reason)
            continue
        values = reps[key][np.isfinite(reps[key])]
        if not len(values):
            intervals[key] = Interval(estimate, None, None, 0, "undefined in every replicate")
            continue
        low, high = np.percentile(values, [tail, 100.0 - tail])
        intervals[key] = Interval(estimate, float(low), float(high), len(values))
    return BootstrapResult(
        draws, seed, level, n_t, n_l, n_pairs, intervals, seconds, reason, replicates=reps
    )
