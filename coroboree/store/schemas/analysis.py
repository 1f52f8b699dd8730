"""Tables of the analysis of one pair sweep (METHOD §7): its statistics and per-robot
aggregates."""

from __future__ import annotations

import pyarrow as pa

_COUNTS = {"n_robots", "n_pairs", "feedback_ran", "sync_success_count", "learn_success_count"}
# METHOD §7's statistics of one sweep (``analysis.sweep_statistics``), in the order of
# `coro analyze --json`.
STAT_KEYS = (
    "gamma",
    "n_robots",
    "n_pairs",
    "feedback_ran",
    "sync_success_count",
    "sync_success",
    "learn_success_count",
    "learn_success",
    "learn_success_ran",
    "median_stability_sync",
    "median_stability_learned",
    "mannwhitney_p",
    "within_learner_std_sync",
    "within_teacher_std_sync",
    "within_learner_std_learned",
    "within_teacher_std_learned",
)
SWEEP_STATISTICS = pa.schema(
    [
        pa.field("sweep_kind", pa.string(), nullable=False),
        pa.field("sweep_key", pa.string(), nullable=False),
        *[pa.field(k, pa.int64() if k in _COUNTS else pa.float64()) for k in STAT_KEYS],
    ]
)
# Per robot and role over its pairs with kept partners (analysis.robot_aggregates).
ROBOT_AGGREGATES = pa.schema(
    [
        pa.field("robot_id", pa.string(), nullable=False),
        pa.field("morphology", pa.string(), nullable=False),
        pa.field("role", pa.string(), nullable=False),  # "teacher" | "learner"
        pa.field("kept", pa.bool_(), nullable=False),  # passes the foot-dragger rule
        pa.field("pairs", pa.int64(), nullable=False),
        pa.field("feedback_ran", pa.int64(), nullable=False),
        pa.field("sync_success", pa.int64(), nullable=False),
        pa.field("learn_success", pa.int64(), nullable=False),
        pa.field("median_sync_stability", pa.float64()),
        pa.field("median_learn_stability", pa.float64()),  # pairs with mean feedback > 0
        pa.field("median_d_sync_free", pa.float64()),
        pa.field("median_d_learn_free", pa.float64()),
        pa.field("mean_input", pa.float64()),  # as a teacher: mean over its learners
    ]
)
