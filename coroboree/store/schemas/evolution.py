"""Tables of the evolutions (METHOD §4–5): populations, logbooks, final populations, the
selected controllers and the chosen filters (objectives maximised)."""

from __future__ import annotations

import pyarrow as pa

POPULATION = pa.schema(
    [
        pa.field("generation", pa.int32(), nullable=False),
        pa.field("index", pa.int32(), nullable=False),
        pa.field("genes", pa.list_(pa.int8()), nullable=False),
        pa.field("objectives", pa.list_(pa.float64()), nullable=False),  # maximised
    ]
)
LOGBOOK = pa.schema(
    [
        pa.field("generation", pa.int32(), nullable=False),
        pa.field("evaluations", pa.int32(), nullable=False),
        pa.field("min", pa.list_(pa.float64()), nullable=False),
        pa.field("median", pa.list_(pa.float64()), nullable=False),
        pa.field("max", pa.list_(pa.float64()), nullable=False),
    ]
)
FINAL = pa.schema(
    [
        pa.field("index", pa.int32(), nullable=False),
        pa.field("genes", pa.list_(pa.int8()), nullable=False),
        pa.field("objectives", pa.list_(pa.float64()), nullable=False),  # F1..F4, median of k
    ]
)
SELECTED = pa.schema(
    [
        pa.field("robot_id", pa.string(), nullable=False),
        pa.field("morphology", pa.string(), nullable=False),
        pa.field("run", pa.int32(), nullable=False),
        pa.field("objective", pa.int32(), nullable=False),  # the m of Eq. 5 it weights (1..4)
        pa.field("index", pa.int32(), nullable=False),  # in the final population
        pa.field("cpg_body", pa.list_(pa.int8()), nullable=False),
        pa.field("objectives", pa.list_(pa.float64()), nullable=False),
        pa.field("z", pa.int32(), nullable=False),  # the Eq. 5 weight that separated the argmaxes
        pa.field("free_period_s", pa.float64(), nullable=False),  # 0: no periodic gait
    ]
)
CHOSEN = pa.schema(
    [
        pa.field("filter", pa.list_(pa.int8()), nullable=False),
        pa.field("scores", pa.list_(pa.float64()), nullable=False),  # one per stimulus ratio
        pa.field("mean_score", pa.float64(), nullable=False),
    ]
)
