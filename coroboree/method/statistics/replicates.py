"""Replicates of one sweep: the same robots, free runs and protocol, the pairs' stage seeds
changed (``[protocol] replicates``). Two sources of variation then have numbers of their own:
the robots (the crossed bootstrap's robot-level interval of one replicate) and the seeds (the
spread of a statistic over replicates). The pair-level test–retest correlation is the ceiling
of any agreement with the study's pairs: ours cannot agree with theirs better than with itself.

Units: as the statistics they spread (fractions of pairs, stability units 0–1, gait distances).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
import pandas as pd

from coroboree.method.statistics.agreement import PAIR_SPEARMAN, spearman_rho
from coroboree.method.statistics.analysis import kept_pairs
from coroboree.method.statistics.crossed_bootstrap import BOOTSTRAP_STATISTICS

#: The measures of the test–retest table: (pair column, label).
TEST_RETEST_MEASURES = (
    *((c, label.removeprefix("Spearman per pair: ")) for c, label in PAIR_SPEARMAN),
    ("d_sync_target", "d(x_S, z_T)"),
    ("d_learn_target", "d(x_L, z_T)"),
)
#: The levels of the test–retest table: per pair, and per robot (its median over its pairs).
LEVELS = ("pair", "learner", "teacher")
#: The normal quantile of a two-sided 95 % interval.
Z95 = 1.959963984540054


@dataclass(frozen=True)
class Spread:
    """One statistic over the replicates: their mean, standard deviation (ddof 1; NaN with one),
    smallest and largest value, and how many replicates define it."""

    mean: float
    sd: float
    low: float
    high: float
    n: int


def seed_spread(values: Sequence[float | None]) -> Spread:
    """The spread of one statistic over replicates (undefined values left out)."""
    v = np.array([x for x in values if x is not None and math.isfinite(x)], dtype=float)
    if not len(v):
        return Spread(math.nan, math.nan, math.nan, math.nan, 0)
    sd = float(v.std(ddof=1)) if len(v) > 1 else math.nan
    return Spread(float(v.mean()), sd, float(v.min()), float(v.max()), len(v))


def combined_interval(
    estimate: float, low: float, high: float, spread: Spread
) -> tuple[float, float, float]:
    """The replicates' mean with an interval for both sources of variation.

    ``estimate``, ``low`` and ``high``: one replicate's value and its robot-level interval
    (95 %); each side's distance from the value is added in quadrature to the seed term
    1.96 · sd / √n of the mean of n replicates, around that mean. With one replicate, or
    no spread, the robot-level interval moved to the mean."""
    seed = Z95 * spread.sd / math.sqrt(spread.n) if spread.n > 1 else 0.0
    seed = 0.0 if not math.isfinite(seed) else seed
    below = math.hypot(estimate - low, seed)
    above = math.hypot(high - estimate, seed)
    return spread.mean, spread.mean - below, spread.mean + above


def _level_values(pairs: pd.DataFrame, column: str, level: str) -> pd.Series:
    """A measure per pair (indexed by teacher, learner), or its median per robot."""
    if level == "pair":
        return pairs.set_index(["teacher", "learner"])[column]
    return pairs.groupby(level)[column].median()


def retest_correlations(
    tables: Sequence[pd.DataFrame],
    measures: Sequence[tuple[str, str]] = TEST_RETEST_MEASURES,
) -> list[dict[str, object]]:
    """Per measure and level (:data:`LEVELS`), Spearman's ρ between replicates over the pairs
    (or robots) they share, each table's kept pairs: the mean over every two replicates
    (``rho``), its smallest value (``low``), the pairs of replicates (``couples``) and the
    entries compared (``n``, the fewest). None where fewer than three entries are shared."""
    kept = [kept_pairs(t) for t in tables]
    rows = []
    for column, label in measures:
        row: dict[str, object] = {"measure": column, "label": label}
        for level in LEVELS:
            rhos, counts = [], []
            for a, b in itertools.combinations(kept, 2):
                x, y = _level_values(a, column, level), _level_values(b, column, level)
                x, y = x.align(y, join="inner")
                rho, n = spearman_rho(x, y)
                counts.append(n)
                if rho is not None:
                    rhos.append(rho)
            row[level] = _rho_cell(rhos, counts)
        rows.append(row)
    return rows


def _rho_cell(rhos: list[float], counts: list[int]) -> dict[str, Any]:
    """One cell of a correlation table: the mean ρ (None without one), the smallest, how many
    went into it and the fewest entries any of them compared."""
    return {
        "rho": float(np.mean(rhos)) if rhos else None,
        "low": float(np.min(rhos)) if rhos else None,
        "couples": len(rhos),
        "n": min(counts) if counts else 0,
    }


def _estimate(inference: dict[str, Any] | None, key: str) -> dict[str, Any] | None:
    """A bootstrap statistic of a stored inference (``estimate``, ``low``, ``high``), or None."""
    if not inference or "bootstrap" not in inference:
        return None
    return inference["bootstrap"].get("statistics", {}).get(key)


def replicate_summary(
    inferences: Sequence[dict[str, Any] | None], tables: Sequence[pd.DataFrame]
) -> dict[str, Any]:
    """The replicates of one sweep (replicate 0 first): per headline statistic
    (:data:`BOOTSTRAP_STATISTICS`) each replicate's value, their :class:`Spread`, replicate 0's
    robot-level interval and the interval for both sources (:func:`combined_interval`); and
    the test–retest table (:func:`retest_correlations`). JSON-ready."""
    stats = {}
    for key, label, _ in BOOTSTRAP_STATISTICS:
        found = [_estimate(inf, key) for inf in inferences]
        values = [None if f is None else f["estimate"] for f in found]
        spread = seed_spread(values)
        first = found[0]
        row: dict[str, Any] = {"label": label, "values": values, **asdict(spread)}
        row["robot_low"] = row["robot_high"] = row["combined_low"] = row["combined_high"] = None
        if first is not None and None not in (first["estimate"], first["low"], first["high"]):
            row["robot_low"], row["robot_high"] = first["low"], first["high"]
            _, lo, hi = combined_interval(first["estimate"], first["low"], first["high"], spread)
            row["combined_low"], row["combined_high"] = lo, hi
        stats[key] = {k: _json(v) for k, v in row.items()}
    return {
        "replicates": len(tables),
        "statistics": stats,
        "test_retest": retest_correlations(tables),
    }


def _json(v: Any) -> Any:
    """NaN as None, so that the summary is valid JSON."""
    if isinstance(v, float) and not math.isfinite(v):
        return None
    if isinstance(v, list):
        return [_json(x) for x in v]
    return v


def _num(v: Any, rate: bool) -> str:
    if v is None:
        return "–"
    return f"{100 * v:.1f} %" if rate else f"{v:+.3f}" if v < 0 else f"{v:.3f}"


def replicate_lines(summary: dict[str, Any]) -> list[str]:
    """A replicate summary as plain text: per statistic the mean over replicates, the seed
    SD, replicate 0's robot-level interval and the interval for both; then the test–retest ρ."""
    n = summary["replicates"]
    lines = [
        f"{n} replicates (stage seeds changed): mean, seed SD, robots' 95 % interval "
        "(replicate 0), robots and seeds' 95 % interval",
    ]
    kinds = {key: kind for key, _, kind in BOOTSTRAP_STATISTICS}
    for key, row in summary["statistics"].items():
        rate = kinds[key] == "rate"
        digits = 4 if key.startswith("within") else 3
        sd = (
            "–"
            if row["sd"] is None
            else f"{100 * row['sd']:.1f} pts"
            if rate
            else f"{row['sd']:.{digits}f}"
        )
        robots = f"[{_num(row['robot_low'], rate)}, {_num(row['robot_high'], rate)}]"
        both = f"[{_num(row['combined_low'], rate)}, {_num(row['combined_high'], rate)}]"
        lines.append(
            f"  {row['label']:52s} {_num(row['mean'], rate):>9s}  sd {sd:>8s}  {robots:>22s}  {both:>22s}"
        )
    lines.append(
        "test–retest, Spearman between replicates (mean over couples): pair, learner, teacher"
    )
    for row in summary["test_retest"]:
        cells = []
        for level in LEVELS:
            rho = row[level]["rho"]
            cells.append("–" if rho is None else f"{rho:+.2f}")
        lines.append(f"  {row['label']:52s} " + "  ".join(f"{c:>6s}" for c in cells))
    return lines


def agreement_with(
    tables: Sequence[pd.DataFrame],
    other: pd.DataFrame,
    measures: Sequence[tuple[str, str]] = TEST_RETEST_MEASURES,
) -> list[dict[str, Any]]:
    """Per measure and level, Spearman's ρ of each replicate with ``other`` (the study's
    sweep at the same Γ), over the pairs or robots they share: the mean over replicates, in
    the shape of :func:`retest_correlations` (``couples``: replicates with a value)."""
    per = [retest_correlations([t, other], measures) for t in tables]
    rows = []
    for i, (column, label) in enumerate(measures):
        row: dict[str, Any] = {"measure": column, "label": label}
        for level in LEVELS:
            rhos = [p[i][level]["rho"] for p in per if p[i][level]["rho"] is not None]
            row[level] = _rho_cell(rhos, [p[i][level]["n"] for p in per])
        rows.append(row)
    return rows
