"""Tables of transmission chains and societies (``coro chain``, ``coro society``); periods
in s."""

from __future__ import annotations

import pyarrow as pa

# One row per link of a chain. d_origin = d(x_L,k, z_T,0): the learned gait against the
# chain's original rhythm; d_free_origin = d(x_F,k, z_T,0): the learner's own free gait against
# it (the null); d_teacher = d(x_L,k, z_T,k); d_free = d(x_L,k, x_F,k). Periods in s.
CHAIN_LINKS = pa.schema(
    [
        pa.field("chain", pa.int32(), nullable=False),
        pa.field("link", pa.int32(), nullable=False),  # 1 … length
        pa.field("origin", pa.string(), nullable=False),  # the robot whose free gait starts it
        pa.field("teacher", pa.string(), nullable=False),
        pa.field("learner", pa.string(), nullable=False),
        pa.field("learner_morphology", pa.string(), nullable=False),
        pa.field("pair_key", pa.string(), nullable=False),
        pa.field("status", pa.string(), nullable=False),  # "learned" | "broken"
        pa.field("success", pa.bool_(), nullable=False),  # d(x_L, x_F) > d(x_L, z_T)
        pa.field("sync_success", pa.bool_(), nullable=False),
        pa.field("mean_feedback", pa.float64()),
        pa.field("d_origin", pa.float64()),
        pa.field("d_free_origin", pa.float64(), nullable=False),
        pa.field("d_teacher", pa.float64()),
        pa.field("d_free", pa.float64()),
        pa.field("learn_period_s", pa.float64()),
        pa.field("learn_stability", pa.float64()),
        pa.field("origin_period_s", pa.float64(), nullable=False),
        pa.field("learner_free_period_s", pa.float64(), nullable=False),
    ]
)

# A society after one round: each robot's current gait (coroboree.method.culture.Gait) and what it
# did this round (null in round 0).
SOCIETY_STATE = pa.schema(
    [
        pa.field("round", pa.int32(), nullable=False),
        pa.field("robot", pa.string(), nullable=False),
        pa.field("morphology", pa.string(), nullable=False),
        pa.field("source", pa.string(), nullable=False),  # "own" | "learned"
        pa.field("gait_key", pa.string(), nullable=False),  # record-free or pair job
        pa.field("teacher", pa.string(), nullable=False),  # whom the gait came from ("" own)
        pa.field("origin", pa.string(), nullable=False),  # root of its lineage
        pa.field("hops", pa.int32(), nullable=False),
        pa.field("since", pa.int32(), nullable=False),  # round adopted (0: own)
        pa.field("period_s", pa.float64()),
        pa.field("stability", pa.float64()),
        pa.field("learned_from", pa.string()),  # this round's teacher
        pa.field("pair_key", pa.string()),  # this round's pair job
        pa.field("success", pa.bool_()),  # this round's learning succeeded
    ]
)
SOCIETY_SUMMARY = pa.schema(
    [
        pa.field("round", pa.int32(), nullable=False),
        pa.field("robots", pa.int32(), nullable=False),
        pa.field("period_clusters", pa.int32(), nullable=False),
        pa.field("mean_pairwise_d", pa.float64()),  # mean d between current gaits
        pa.field("adopted", pa.int32(), nullable=False),  # robots with a learned gait
        pa.field("successes", pa.int32(), nullable=False),  # learnings that succeeded this round
        pa.field("largest_origin", pa.string(), nullable=False),  # most widespread lineage
        pa.field("largest_size", pa.int32(), nullable=False),
    ]
)
