"""The sweep a statistic reads, its samples, and the finding decomposed (issue 22).

The lowest of the inference modules (``crossed_bootstrap`` and ``crossed_model`` import it,
``inference`` gathers all three): what every part shares, that is the columns read, the kept
pairs of one sweep (``analysis.kept_pairs``: foot-draggers out, teacher ≠ learner), the samples
below, the interval level, the robots needed for robot-level inference and
:class:`InferenceError`; and :func:`decomposition`.

Words used: the feedback stage **ran** for a pair when its learned stage has a value
(``d_learn_free`` is set; pairs without delays have none), as ``analysis.success`` counts
``feedback_ran``. A pair **with feedback** has mean feedback > 0 and a learned stability: the
paper's learned sample. The **paired** pairs are the pairs with feedback whose sync stability
is also known. Stabilities are the study's autocorrelation stability (dimensionless, 0–1).

A table that cannot be read as one sweep (missing columns, several Γ, a pair listed twice)
raises :class:`InferenceError`; a statistic without data is None with a ``reason``.
"""

from __future__ import annotations

import math
import warnings
from typing import Any

import numpy as np
import pandas as pd
from scipy.stats import wilcoxon

from coroboree.errors import CoroError
from coroboree.method.statistics.analysis import (
    kept_pairs,
    median_or_none,
    sweep_statistics,
)
from coroboree.study.paper import FOOT_DRAGGER_INPUT

#: The columns the statistics read.
REQUIRED_COLUMNS = (
    "teacher",
    "learner",
    "gamma",
    "mean_input",
    "mean_feedback",
    "sync_stability",
    "learn_stability",
    "d_sync_free",
    "d_sync_target",
    "d_learn_free",
    "d_learn_target",
)
#: Fewer kept teachers or learners than this and robot-level intervals and the mixed model
#: are not computed: n robots allow only C(2n−1, n) distinct resamples (35 for n = 4), too few
#: for a percentile interval, and a variance component needs several levels to be estimated.
MIN_ROBOTS = 5
#: The level of every interval (the bootstrap's percentiles, the mixed model's Wald interval).
LEVEL = 0.95

#: The paper's test in words (its section of :func:`decomposition`).
PAPER_TEST = "Mann–Whitney U, two-sided, on different pairs"


class InferenceError(CoroError):
    """A pair table that cannot be analysed as one sweep."""


# --- the kept pairs -----------------------------------------------------------------------


def numeric_column(frame: pd.DataFrame, column: str) -> pd.Series:
    """A column as floats (NaN where missing or not a number)."""
    return pd.to_numeric(frame[column], errors="coerce").astype(float)


def kept_sweep(pairs: pd.DataFrame, threshold: float) -> pd.DataFrame:
    """The kept pairs of a checked sweep table."""
    missing = [c for c in REQUIRED_COLUMNS if c not in pairs.columns]
    if missing:
        raise InferenceError(f"the pair table lacks the column(s) {', '.join(missing)}")
    gammas = pd.unique(pairs["gamma"])
    if len(gammas) > 1:
        raise InferenceError(f"a sweep holds one Γ, found {sorted(float(g) for g in gammas)}")
    kept = kept_pairs(pairs, threshold)
    twice = kept.duplicated(["teacher", "learner"], keep=False)
    if twice.any():
        first = kept[twice].iloc[0]
        raise InferenceError(
            f"the pair {first['teacher']} → {first['learner']} is listed more than once "
            f"({int(twice.sum())} rows are duplicates): a sweep holds each pair once"
        )
    return kept


def sample_masks(kept: pd.DataFrame) -> dict[str, pd.Series]:
    """Boolean masks over the kept pairs: ran, with feedback, paired."""
    sync = numeric_column(kept, "sync_stability")
    learned = numeric_column(kept, "learn_stability")
    ran = numeric_column(kept, "d_learn_free").notna()
    fed = (numeric_column(kept, "mean_feedback") > 0) & learned.notna()
    return {"ran": ran, "fed": fed, "paired": fed & sync.notna()}


# --- the finding, decomposed --------------------------------------------------------------


def _selection_gap(kept: pd.DataFrame, ran: pd.Series) -> str:
    """Why the selection split has no value on one side."""
    if kept.empty:
        return "no kept pair"
    if not ran.any():
        return "no pair's feedback ran"
    if ran.all():
        return "every pair's feedback ran"
    return "no sync stability on one side"


def decomposition(pairs: pd.DataFrame, threshold: float = FOOT_DRAGGER_INPUT) -> dict[str, Any]:
    """The paper's test, the selection effect and the paired comparison of one sweep.

    ``paper_test``: the study's Mann–Whitney U test (two-sided) as ``sweep_statistics`` does
    it: sync stability of all kept pairs against learned stability of the pairs with feedback,
    i.e. of different pairs. ``selection``: the median sync stability of the pairs whose
    feedback ran against those whose feedback never ran, with counts, and of the pairs that
    ran with zero mean feedback (left out of the paper's learned sample). ``paired``: on the
    pairs with feedback and both stabilities, the medians, the median and mean of learned −
    sync, the share (and count) of pairs with learned > sync, and the Wilcoxon signed-rank p
    (two-sided, scipy's default handling of zero differences). Values are plain floats and
    ints; missing ones are None, with a ``reason`` in their section.
    """
    kept = kept_sweep(pairs, threshold)
    masks = sample_masks(kept)
    sync = numeric_column(kept, "sync_stability")
    learned = numeric_column(kept, "learn_stability")
    stats = sweep_statistics(pairs, threshold) if len(kept) else None

    n_sync, n_learned = int(sync.notna().sum()), int(masks["fed"].sum())
    med_s = stats["median_stability_sync"] if stats else None
    med_l = stats["median_stability_learned"] if stats else None
    paper = {
        "test": PAPER_TEST,
        "n_sync": n_sync,
        "n_learned": n_learned,
        "median_sync": med_s,
        "median_learned": med_l,
        "median_difference": None if med_s is None or med_l is None else med_l - med_s,
        "p": stats["mannwhitney_p"] if stats else None,
        "reason": None,
    }
    if paper["p"] is None:
        paper["reason"] = (
            "no kept pair"
            if kept.empty
            else "no pair with feedback (mean > 0)"
            if not n_learned
            else "no sync stability"
        )

    ran, never = masks["ran"], ~masks["ran"]
    zero = ran & ~(numeric_column(kept, "mean_feedback") > 0)
    selection = {
        "n_ran": int(ran.sum()),
        "n_never_ran": int(never.sum()),
        "median_sync_ran": median_or_none(sync[ran]),
        "median_sync_never_ran": median_or_none(sync[never]),
        "difference": None,
        "n_ran_without_feedback": int(zero.sum()),
        "median_sync_ran_without_feedback": median_or_none(sync[zero]),
        "reason": None,
    }
    if selection["median_sync_ran"] is None or selection["median_sync_never_ran"] is None:
        selection["reason"] = _selection_gap(kept, ran)
    else:
        selection["difference"] = selection["median_sync_ran"] - selection["median_sync_never_ran"]

    both = masks["paired"]
    diff = (learned - sync)[both].to_numpy(dtype=float)
    paired: dict[str, Any] = {
        "n": int(both.sum()),
        "median_sync": median_or_none(sync[both]),
        "median_learned": median_or_none(learned[both]),
        "median_difference": float(np.median(diff)) if len(diff) else None,
        "mean_difference": float(diff.mean()) if len(diff) else None,
        "n_improving": int((diff > 0).sum()),
        "share_improving": float((diff > 0).mean()) if len(diff) else None,
        "wilcoxon_p": None,
        "reason": None,
    }
    if not len(diff):
        paired["reason"] = "no pair with feedback (mean > 0) and both stabilities"
    elif not np.any(diff != 0):
        paired["reason"] = "every paired difference is zero: no signed-rank test"
    else:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            p = float(wilcoxon(diff).pvalue)
        paired["wilcoxon_p"] = p if math.isfinite(p) else None
        if paired["wilcoxon_p"] is None:
            paired["reason"] = "the signed-rank test is undefined for these differences"
    return {
        "gamma": float(kept["gamma"].iloc[0]) if len(kept) else None,
        "n_pairs": len(kept),
        "paper_test": paper,
        "selection": selection,
        "paired": paired,
    }
