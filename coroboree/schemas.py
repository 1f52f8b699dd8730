"""Explicit pyarrow schemas of the store's tables, and helpers to build them.

Pair tables from the study's published data and from our own sweeps share one
schema, so one analysis reads both. Measures follow METHOD §6; the symbols of
the paper are given beside each column. Missing values are nulls.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any

import pyarrow as pa

ROBOTS = pa.schema(
    [
        pa.field("robot_id", pa.string(), nullable=False),
        pa.field("morphology", pa.string(), nullable=False),  # "quad" | "hex"
        pa.field("origin", pa.string(), nullable=False),  # "legacy" | "evolved"
        pa.field("source", pa.string()),  # file or job the genotype came from
        pa.field("run", pa.int32()),  # evolution run, when known
        pa.field("objective", pa.int32()),  # Eq. 5 objective it weights (1..4), when known
        pa.field("cpg_body", pa.list_(pa.int8()), nullable=False),
        pa.field("filter", pa.list_(pa.int8())),
        pa.field("base_period", pa.float64()),  # as published (see unit)
        pa.field("base_period_unit", pa.string()),  # "cpg" (CPG time units) | "s"
    ]
)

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


def table_from_rows(rows: Iterable[Mapping[str, Any]], schema: pa.Schema) -> pa.Table:
    """Build a table with exactly ``schema`` from dict rows; absent keys are null."""
    rows = list(rows)
    unknown = {k for r in rows for k in r} - set(schema.names)
    if unknown:
        raise ValueError(f"columns not in the schema: {sorted(unknown)}")
    columns = {name: [r.get(name) for r in rows] for name in schema.names}
    return pa.Table.from_pydict(columns, schema=schema)
