"""Tables of body calibration (``coro calibrate``): the study's free-run measures it fits,
the candidates it tried and the body it chose (JSON columns hold the bodies' overrides)."""

from __future__ import annotations

import pyarrow as pa

STUDY_FREE = pa.schema(
    [
        pa.field("robot_id", pa.string(), nullable=False),
        pa.field("morphology", pa.string(), nullable=False),
        pa.field("mean_input", pa.float64()),  # as a teacher: mean over its learners
        pa.field("free_period_s", pa.float64()),  # as a learner (the study's reported lag)
        pa.field("free_height", pa.float64()),  # as a learner, the study's own units
    ]
)
STUDY_FREE_TARGET = pa.schema(
    [
        pa.field("teacher", pa.string(), nullable=False),
        pa.field("learner", pa.string(), nullable=False),
        pa.field("d_free_target", pa.float64(), nullable=False),  # d(x_F, z_T)
    ]
)
CANDIDATES = pa.schema(
    [
        pa.field("generation", pa.int32(), nullable=False),
        pa.field("index", pa.int32(), nullable=False),
        pa.field("x", pa.list_(pa.float64()), nullable=False),  # in the unit cube of the space
        pa.field("overrides", pa.string(), nullable=False),  # JSON: the body's overrides
        pa.field("loss", pa.float64(), nullable=False),
        pa.field("terms", pa.string(), nullable=False),  # JSON: weighted loss terms
        pa.field("targets", pa.string(), nullable=False),  # JSON: the target measures reached
    ]
)
CALIBRATED = pa.schema(
    [
        pa.field("morphology", pa.string(), nullable=False),
        pa.field("overrides", pa.string(), nullable=False),  # JSON, as [bodies.<m>] takes them
        pa.field("body", pa.string(), nullable=False),  # JSON: every body parameter
        pa.field("loss", pa.float64(), nullable=False),
        pa.field("terms", pa.string(), nullable=False),
        pa.field("targets", pa.string(), nullable=False),
        pa.field("evaluations", pa.int32(), nullable=False),
    ]
)
