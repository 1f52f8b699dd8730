"""Tables of the analysis of one pair sweep (METHOD §7): its statistics and per-robot
aggregates, and the finding decomposed with robots as the unit of replication (issue 22)."""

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

# --- the finding decomposed, robots as the unit of replication (method.inference) --------
# Four more tables of the analysis job, one per section of ``inference.inference_summary``
# (rows: ``inference.summary_rows``). Stabilities and their differences (learned − sync) are in
# the study's stability units (0–1); rates and shares are fractions of pairs; a null value has
# its ``reason`` (or its section's ``<prefix>_reason``). No wall times: the tables of the same
# sweep and parameters are the same bytes.
_SWEEP = [
    pa.field("sweep_kind", pa.string(), nullable=False),
    pa.field("sweep_key", pa.string(), nullable=False),
]
#: The decomposition's sections (keys of ``decomposition.decomposition``'s result) and the
#: prefixes of their columns in SWEEP_DECOMPOSITION.
DECOMPOSITION_SECTIONS = {"paper_test": "paper", "selection": "selection", "paired": "paired"}
# One row per sweep. ``reason``: why the sweep has no inference at all (its table is not one
# sweep), else null; then the paper's test (``paper_*``), the selection effect (``selection_*``:
# sync stability where the feedback stage ran vs never ran) and the paired comparison
# (``paired_*``: learned − sync on the same pairs with mean feedback > 0).
SWEEP_DECOMPOSITION = pa.schema(
    [
        *_SWEEP,
        pa.field("gamma", pa.float64()),
        pa.field("n_pairs", pa.int64()),  # kept pairs
        pa.field("reason", pa.string()),
        pa.field("paper_n_sync", pa.int64()),
        pa.field("paper_n_learned", pa.int64()),
        pa.field("paper_median_sync", pa.float64()),
        pa.field("paper_median_learned", pa.float64()),
        pa.field("paper_median_difference", pa.float64()),  # learned − sync, of the medians
        pa.field("paper_p", pa.float64()),  # Mann–Whitney U, two-sided
        pa.field("paper_reason", pa.string()),
        pa.field("selection_n_ran", pa.int64()),
        pa.field("selection_n_never_ran", pa.int64()),
        pa.field("selection_median_sync_ran", pa.float64()),
        pa.field("selection_median_sync_never_ran", pa.float64()),
        pa.field("selection_difference", pa.float64()),  # ran − never ran
        pa.field("selection_n_ran_without_feedback", pa.int64()),  # ran, mean feedback 0
        pa.field("selection_median_sync_ran_without_feedback", pa.float64()),
        pa.field("selection_reason", pa.string()),
        pa.field("paired_n", pa.int64()),
        pa.field("paired_median_sync", pa.float64()),
        pa.field("paired_median_learned", pa.float64()),
        pa.field("paired_median_difference", pa.float64()),
        pa.field("paired_mean_difference", pa.float64()),
        pa.field("paired_n_improving", pa.int64()),  # learned > sync
        pa.field("paired_share_improving", pa.float64()),
        pa.field("paired_wilcoxon_p", pa.float64()),  # signed-rank, two-sided
        pa.field("paired_reason", pa.string()),
    ]
)
# One row per sweep: how the crossed teacher × learner bootstrap was drawn. ``reason``: why
# there are no intervals (too few robots), else null.
SWEEP_BOOTSTRAP = pa.schema(
    [
        *_SWEEP,
        pa.field("draws", pa.int64(), nullable=False),
        pa.field("seed", pa.int64(), nullable=False),
        pa.field("level", pa.float64(), nullable=False),
        pa.field("n_teachers", pa.int64(), nullable=False),  # kept robots resampled
        pa.field("n_learners", pa.int64(), nullable=False),
        pa.field("n_pairs", pa.int64(), nullable=False),
        pa.field("reason", pa.string()),
    ]
)
# One row per statistic of ``crossed_bootstrap.BOOTSTRAP_STATISTICS`` (long format): the
# sweep's own value and its percentile interval at ``level`` over the ``draws_valid``
# replicates in which it is defined.
SWEEP_INTERVALS = pa.schema(
    [
        *_SWEEP,
        pa.field("statistic", pa.string(), nullable=False),
        pa.field("label", pa.string(), nullable=False),
        pa.field("estimate", pa.float64()),
        pa.field("low", pa.float64()),
        pa.field("high", pa.float64()),
        pa.field("draws_valid", pa.int64(), nullable=False),
        pa.field("level", pa.float64(), nullable=False),
        pa.field("reason", pa.string()),
    ]
)
# One row per sweep: the paired difference as μ + a_teacher + b_learner + ε (REML), μ's Wald
# interval at ``level``, the variance components (stability²) and their shares.
SWEEP_MIXED_MODEL = pa.schema(
    [
        *_SWEEP,
        pa.field("n", pa.int64(), nullable=False),
        pa.field("n_teachers", pa.int64(), nullable=False),
        pa.field("n_learners", pa.int64(), nullable=False),
        pa.field("fixed_effect", pa.float64()),
        pa.field("se", pa.float64()),
        pa.field("low", pa.float64()),
        pa.field("high", pa.float64()),
        pa.field("level", pa.float64(), nullable=False),
        pa.field("var_teacher", pa.float64()),
        pa.field("var_learner", pa.float64()),
        pa.field("var_residual", pa.float64()),
        pa.field("share_teacher", pa.float64()),
        pa.field("share_learner", pa.float64()),
        pa.field("share_residual", pa.float64()),
        pa.field("converged", pa.bool_()),
        pa.field("method", pa.string(), nullable=False),
        pa.field("warnings", pa.list_(pa.string())),  # the fit's warnings, sorted
        pa.field("reason", pa.string()),
    ]
)
