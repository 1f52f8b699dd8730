"""The pair table as the sweep figures read it: columns as floats, and :class:`Skipped`."""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd


class Skipped(Exception):
    """A figure that cannot be drawn from the data; the message says why."""


def column(pairs: pd.DataFrame, name: str) -> pd.Series:
    """Column ``name`` as floats; all-NaN when the table lacks it."""
    if name not in pairs.columns:
        return pd.Series(np.nan, index=pairs.index, dtype=float)
    return pd.to_numeric(pairs[name], errors="coerce").astype(float)


def finite(values: Any) -> np.ndarray:
    """The finite values of ``values``, as a flat float array."""
    v = np.asarray(values, dtype=float)
    return v[np.isfinite(v)]
