"""The pair fit's loss (issue 21's declared second stage): how far one split's pair outcomes on
candidate bodies are from the study's on the same split, in units of the issue's goals.

Each goal of issue 21 at Γ = 10 is a tolerance on one of ``agreement.side_measures``; a term is
the squared difference over that tolerance, so a measure exactly at its goal's edge adds 1. The
robot set is a term of its own: ``dragger_set`` per robot on the wrong side of the study's
dragger rule in the candidate's free runs (a study walker that drags or a study dragger that
steps), as in the first stage's calibration.
"""

from __future__ import annotations

import math
from typing import Any

from coroboree.method.calibration import wrong_side

#: measure → tolerance (fractions for the successes, stability units otherwise).
TOLERANCES = {
    "sync_success": 0.03,
    "learn_success_ran": 0.03,
    "median_stability_sync": 0.02,
    "median_stability_learned": 0.02,
    "paired_learned_minus_sync": 0.02,
}
#: A measure the candidate's pairs cannot give (no pair kept, no feedback ran) counts as this
#: many goals' edges.
MISSING = 100.0
DEFAULT_WEIGHTS = {**dict.fromkeys(TOLERANCES, 1.0), "dragger_set": 4.0}
TERMS = tuple(DEFAULT_WEIGHTS)
__all__ = ["DEFAULT_WEIGHTS", "MISSING", "TERMS", "TOLERANCES", "pair_fit_loss", "wrong_side"]


def pair_fit_loss(
    ours: dict[str, Any], study: dict[str, Any], n_wrong_side: int, weights: dict[str, float]
) -> tuple[float, dict[str, float]]:
    """(loss, its weighted terms) of one candidate: ``ours`` and ``study`` are the
    ``side_measures`` of the same split; ``n_wrong_side`` from :func:`wrong_side`."""
    terms: dict[str, float] = {}
    for name, tol in TOLERANCES.items():
        a, b = ours.get(name), study.get(name)
        if a is None or b is None or not (math.isfinite(a) and math.isfinite(b)):
            term = MISSING
        else:
            term = ((a - b) / tol) ** 2
        terms[name] = weights.get(name, 1.0) * term
    terms["dragger_set"] = weights.get("dragger_set", DEFAULT_WEIGHTS["dragger_set"]) * n_wrong_side
    return float(sum(terms.values())), terms
