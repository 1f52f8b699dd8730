"""Tables of robots and their free runs: the robot sets (``legacy-robots``, ``robots``) and
``record-free`` (summary and per-frame trace; heights normalised, positions in m)."""

from __future__ import annotations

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

FREE_SUMMARY = pa.schema(
    [
        pa.field("robot_id", pa.string(), nullable=False),
        pa.field("morphology", pa.string(), nullable=False),
        pa.field("seed", pa.int64(), nullable=False),
        pa.field("mean_input", pa.float64()),  # mean of z_raw low-passed with the robot's own γ
        pa.field("period_s", pa.float64()),
        pa.field("fundamental_s", pa.float64()),
        pa.field("stability", pa.float64()),
        pa.field("mean_height", pa.float64()),
        pa.field("forward_m", pa.float64()),
        pa.field("sideways_m", pa.float64()),
        pa.field("speed_m_s", pa.float64()),
        pa.field("steps_per_foot", pa.list_(pa.int32())),
        pa.field("steps_per_period", pa.list_(pa.float64())),
        pa.field("dragger", pa.bool_(), nullable=False),
    ]
)

FREE_TRACE = pa.schema(
    [
        pa.field("frame", pa.int32(), nullable=False),
        pa.field("z_raw", pa.float64(), nullable=False),  # 50 × feet with a step event
        pa.field("events", pa.list_(pa.bool_()), nullable=False),  # per foot, body order
        pa.field("motor_re", pa.list_(pa.float64()), nullable=False),  # relu(A) per limb
        pa.field("motor_im", pa.list_(pa.float64()), nullable=False),  # relu(B) per limb
        pa.field("height", pa.float64(), nullable=False),  # normalised
        pa.field("x", pa.float64(), nullable=False),
        pa.field("y", pa.float64(), nullable=False),
        pa.field("heading", pa.float64(), nullable=False),
    ]
)
