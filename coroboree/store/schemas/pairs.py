"""Tables of teacher–learner pairs (METHOD §6): the pair rows our sweeps and the study's
published data share (one analysis reads both), one pair's time series, a learned gait
as a teacher signal. The paper's symbols are given beside each column; missing values are
nulls."""

from __future__ import annotations

import pyarrow as pa

# The measures of one teacher–learner pair (METHOD §6). Periods in seconds,
# stability = autocorrelation peak height (0…1), heights normalised.
PAIR_MEASURES: dict[str, str] = {
    "mean_input": "mean of z_T",
    "mean_feedback": "mean of z_L in the self-synchronised stage",
    "free_height": "mean height, free stage",
    "sync_height": "mean height, sync stage",
    "learn_height": "mean height, learned stage",
    "free_period": "period, free stage (s)",
    "sync_period": "period, sync stage (s)",
    "learn_period": "period, learned stage (s)",
    "free_stability": "autocorrelation peak, free stage",
    "sync_stability": "autocorrelation peak, sync stage",
    "learn_stability": "autocorrelation peak, learned stage",
    "d_free_target": "d(x_F, z_T)",
    "d_sync_target": "d(x_S, z_T)",
    "d_sync_free": "d(x_S, x_F)",
    "d_learn_target": "d(x_L, z_T)",
    "d_learn_free": "d(x_L, x_F)",
    "d_learn_sync": "d(x_L, x_S)",
    "d_feedback_target": "d(z_L, z_T)",
    "learn_speed": "mean speed, learned stage (m/s)",
    "learn_turning": "mean turning rate, learned stage (rad/s)",
    "free_speed": "mean speed, free stage (m/s)",
    "free_turning": "mean turning rate, free stage (rad/s)",
    "final_threshold": "LIF threshold b at the end of the learned stage",
}

PAIRS = pa.schema(
    [
        pa.field("teacher", pa.string(), nullable=False),
        pa.field("learner", pa.string(), nullable=False),
        pa.field("teacher_morphology", pa.string(), nullable=False),
        pa.field("learner_morphology", pa.string(), nullable=False),
        pa.field("gamma", pa.float64(), nullable=False),  # LIF decay Γ, 1/s
        pa.field("status", pa.string(), nullable=False),  # "learned" | "no_delays" | "published"
        *[pa.field(name, pa.float64()) for name in PAIR_MEASURES],
        pa.field("delays_s", pa.list_(pa.list_(pa.float64()))),  # per limb, s
        pa.field("thresholds", pa.list_(pa.int32())),  # θ_i per limb
        pa.field("weights", pa.list_(pa.float64())),  # learned w_i per limb
    ]
)

# The study's file stems (singlet_adaptthreshN_<stem>.txt) and our columns.
LEGACY_MEASURES: dict[str, str] = {
    "mean_input": "mean_input",
    "mean_feedback": "mean_feedback",
    "free_height": "free_height",
    "sync_height": "sync_height",
    "learn_height": "learn_height",
    "free_period": "free_period",
    "sync_period": "sync_period",
    "learn_period": "learn_period",
    "free_autocorr": "free_stability",
    "sync_autocorr": "sync_stability",
    "learn_autocorr": "learn_stability",
    "free_target_diff": "d_free_target",
    "sync_target_diff": "d_sync_target",
    "sync_free_diff": "d_sync_free",
    "learn_target_diff": "d_learn_target",
    "learn_free_diff": "d_learn_free",
    "learn_sync_diff": "d_learn_sync",
    "feedback_target_diff": "d_feedback_target",
}


# --- one pair's time series (pair-trace) --------------------------------------------------

PAIR_TRACE = pa.schema(
    [
        pa.field("frame", pa.int32(), nullable=False),
        pa.field("z_teacher", pa.float64(), nullable=False),  # z_T
        pa.field("x_free", pa.float64(), nullable=False),  # x_F
        pa.field("x_sync", pa.float64(), nullable=False),  # x_S
        pa.field("x_learned", pa.float64()),  # x_L (null when feedback did not run)
        pa.field("z_learned", pa.float64()),  # z_L in the self-sync stage
        pa.field("weights", pa.list_(pa.float64())),  # w_i during weight learning
        pa.field("threshold", pa.float64()),  # b(t) in the self-sync stage
        pa.field("speed_free", pa.float64(), nullable=False),  # m/s
        pa.field("speed_learned", pa.float64()),
        pa.field("turning_free", pa.float64(), nullable=False),  # rad/s
        pa.field("turning_learned", pa.float64()),
    ]
)

# A learned gait as a teacher signal (a pair job's optional table, for transmission chains).
LEARNED_SIGNAL = pa.schema(
    [
        pa.field("frame", pa.int32(), nullable=False),
        pa.field("z_raw", pa.float64(), nullable=False),  # 50 × feet with a step event
        pa.field("events", pa.list_(pa.bool_()), nullable=False),  # per foot, self-sync stage
        pa.field("motor_re", pa.list_(pa.float64()), nullable=False),
        pa.field("motor_im", pa.list_(pa.float64()), nullable=False),
        pa.field("x_learned", pa.float64(), nullable=False),  # x_L: the learner's LPF step train
    ]
)
