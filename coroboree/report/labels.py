"""The names of the statistics and sweeps, shared by the HTML report and the terminal table."""

from __future__ import annotations

from typing import Any

from coroboree.study.paper import FOOT_DRAGGER_INPUT

STAT_LABELS: dict[str, str] = {
    "gamma": "Γ, LIF decay rate (1/s)",
    "n_robots": f"robots kept (mean input as teacher > {FOOT_DRAGGER_INPUT:g})",
    "n_pairs": "teacher–learner pairs, n·(n−1)",
    "feedback_ran": "pairs whose feedback stage ran",
    "sync_success_count": "sync successes: d(x_S,x_F) > d(x_S,z_T) (pairs)",
    "sync_success": "sync success rate, of all pairs",
    "learn_success_count": "learned successes: d(x_L,x_F) > d(x_L,z_T) (pairs)",
    "learn_success": "learned success rate, of all pairs",
    "learn_success_ran": "learned success rate, of pairs whose feedback ran",
    "median_stability_sync": "median stability, synchronised (all pairs)",
    "median_stability_learned": "median stability, learned (pairs with mean feedback > 0)",
    "mannwhitney_p": "Mann–Whitney U p, sync vs learned stability",
    "within_learner_std_sync": "within-learner std of d(x_S, x_F)",
    "within_teacher_std_sync": "within-teacher std of d(x_S, x_F)",
    "within_learner_std_learned": "within-learner std of d(x_L, x_F)",
    "within_teacher_std_learned": "within-teacher std of d(x_L, x_F)",
}
FOOTNOTES = {
    "sync_success": "a",
    "learn_success": "a",
    "within_learner_std_learned": "b",
    "within_teacher_std_learned": "b",
}


def fmt_stat(key: str, s: dict[str, Any] | None) -> str:
    """One statistic of a sweep, as the table prints it."""
    if not s or s.get(key) is None:
        return "–"
    v = s[key]
    if key == "gamma":
        return f"{v:g}"
    if key in ("sync_success", "learn_success"):
        count = s[key.replace("success", "success_count")]
        return f"{100 * v:.1f} % ({count}/{s['n_pairs']})"
    if key == "learn_success_ran":
        return f"{100 * v:.1f} % ({s['learn_success_count']}/{s['feedback_ran']})"
    if key == "mannwhitney_p":
        return f"{v:.2g}"
    if key.startswith("median"):
        return f"{v:.3f}"
    if key.startswith("within"):
        return f"{v:.4f}"
    return f"{int(v)}"
