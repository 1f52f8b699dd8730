"""What the paper prints (Szorkovszky, Veenstra & Glette 2023), for comparison.

These are the paper's own printed values, quoted so that reports can show
them beside the values recomputed from the study's published tables and ours.
Keys follow ``analysis.STAT_KEYS``; a value the paper does not print is absent.
"""

from __future__ import annotations

PAPER_PRINTED: dict[str, tuple[float, str]] = {
    "n_robots": (31, "31 of 36 robots kept (§3.3)"),
    "sync_success": (0.435, "43.5 % of pairs (§4)"),
    "learn_success": (0.157, "15.7 % total (§4)"),
    "learn_success_ran": (0.237, "23.7 % of pairs where feedback ran (§4)"),
    "median_stability_sync": (0.66, "median 0.66 (§4)"),
    "median_stability_learned": (0.76, "median 0.76 (§4)"),
    "mannwhitney_p": (0.001, "p < 0.001 (§4)"),
    "within_learner_std_sync": (0.093, "0.093 (§4)"),
    "within_teacher_std_sync": (0.16, "0.16 (§4)"),
    "within_learner_std_learned": (0.176, "0.176 (§4)"),
    "within_teacher_std_learned": (0.087, "0.087 (§4)"),
}

PAPER_GAMMA = 10.0  # Γ (1/s) of the study's published pair tables and printed numbers

#: The study's foot-dragger rule (§3.3): a robot whose mean input as a teacher is at most this
#: (z_T per frame of its free run) barely lifts its feet; it teaches no one and is left out.
FOOT_DRAGGER_INPUT = 0.5

DENOMINATOR_NOTE = (
    "The paper's 43.5 % and 15.7 % 'of all pairs' are 432/992 and 156/992: the "
    "published analysis divided by n·(n+1) = 31·32 instead of the n·(n−1) = 930 "
    "pairs. Over 930 pairs the rates are 46.5 % and 16.8 %. The 23.7 % of pairs "
    "whose feedback ran (156/658) is printed correctly."
)

WITHIN_LABEL_NOTE = (
    "For d(x_L, x_F) the paper calls 0.176 the within-learner and 0.087 the "
    "within-teacher standard deviation. Computed from the published tables with "
    "the rule it uses for d(x_S, x_F) (within-teacher = spread over learners for "
    "a fixed teacher), the values are the other way round: within-teacher 0.176, "
    "within-learner 0.087. Both readings say the learner matters more than the teacher."
)
