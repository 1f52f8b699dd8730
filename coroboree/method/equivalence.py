"""Gait equivalence: do two sets of body settings give the same gaits? (pure comparisons)

A change of a body's numerical settings (timestep, collision filtering, …) is
accepted without recalibration only if the free runs of the same robots on the
reference and the candidate bodies agree, per morphology, on every measure of
``FREE_MEASURES`` — Spearman correlation across robots ≥ ``SPEARMAN_MIN``
and medians within ``MEDIAN_TOLERANCE`` (relative) — no robot falls or
becomes unstable that did not before, and the pair sweeps' success counts
differ by at most ``PAIR_TOLERANCE`` pairs.

Each side is ``R`` replicates (free runs with other seeds, and a pair sweep on
each replicate's free runs); a robot's measure is its mean over the
replicates. The gaits are chaotic: any change of a job's key (and so of its
seeds) moves single runs, so the same check between two independent sets of
reference replicates (the *null*) shows how much of a difference is noise. A
measure or count that fails the fixed thresholds in the null as well passes
*within noise* when the candidate is no further from the reference than the
null is (``Equivalence.within_noise``); new falls and failures always fail.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.stats import spearmanr

SPEARMAN_MIN = 0.95
MEDIAN_TOLERANCE = 0.05
PAIR_TOLERANCE = 3

#: Free-run measures compared (summary column → label).
FREE_MEASURES: dict[str, str] = {
    "mean_input": "mean input",
    "period_s": "period, s",
    "stability": "stability",
    "forward_m": "forward travel, m",
    "steps_per_foot": "steps per foot",
}

#: Sweep statistics compared between the pair sweeps (counts of pairs).
PAIR_COUNTS: dict[str, str] = {
    "sync_success_count": "sync successes",
    "learn_success_count": "learned successes",
}


def _finite(v: Any) -> Any:
    """``v``, or None for a non-finite float (JSON has no NaN or infinity)."""
    return None if isinstance(v, float) and not math.isfinite(v) else v


def measure(summary: Mapping[str, Any], name: str) -> float:
    """One measure of a free-run summary row; steps per foot is the mean over the feet."""
    if name == "steps_per_foot":
        return float(np.mean(summary["steps_per_foot"]))
    v = summary[name]
    return float("nan") if v is None else float(v)


@dataclass(frozen=True)
class Runs:
    """One side of the check: per replicate the free-run summaries (robot id → row; a robot
    missing there failed), the robots that fell, and the pair sweep's statistics."""

    summaries: tuple[Mapping[str, Mapping[str, Any]], ...]
    falls: tuple[tuple[str, ...], ...]
    sweeps: tuple[Mapping[str, Any], ...]

    def robot_mean(self, robot_id: str, name: str) -> float:
        """The robot's measure averaged over the replicates it completed (NaN if none)."""
        values = [measure(s[robot_id], name) for s in self.summaries if robot_id in s]
        values = [v for v in values if math.isfinite(v)]
        return float(np.mean(values)) if values else math.nan

    def fell(self) -> set[str]:
        return {r for f in self.falls for r in f}

    def failed(self, robots: Sequence[str]) -> set[str]:
        return {r for r in robots for s in self.summaries if r not in s}

    def mean_count(self, name: str) -> float:
        return float(np.mean([s[name] for s in self.sweeps]))


@dataclass(frozen=True)
class MeasureCheck:
    """One measure of one morphology's free runs, reference vs candidate."""

    name: str
    morphology: str
    n: int
    spearman: float
    median_reference: float
    median_candidate: float

    @property
    def median_change(self) -> float:
        """(candidate − reference) / |reference| of the medians."""
        if self.median_reference == 0:
            return 0.0 if self.median_candidate == 0 else math.inf
        return (self.median_candidate - self.median_reference) / abs(self.median_reference)

    @property
    def passed(self) -> bool:
        return (
            math.isfinite(self.spearman)
            and self.spearman >= SPEARMAN_MIN
            and abs(self.median_change) <= MEDIAN_TOLERANCE
        )

    def within(self, null: MeasureCheck) -> bool:
        """Passed, or no worse than ``null`` (the same measure between reference replicates)
        where the null fails too."""
        if self.passed:
            return True
        if null.passed or not math.isfinite(self.spearman):
            return False
        return abs(self.median_change) <= abs(null.median_change) and self.spearman >= null.spearman

    def to_dict(self) -> dict[str, Any]:
        """The check as JSON data (non-finite numbers as None)."""
        return {
            "measure": self.name,
            "morphology": self.morphology,
            "robots": self.n,
            "spearman": _finite(self.spearman),
            "median_reference": _finite(self.median_reference),
            "median_candidate": _finite(self.median_candidate),
            "median_change": _finite(self.median_change),
            "passed": self.passed,
        }


@dataclass(frozen=True)
class CountCheck:
    """One count of the pair sweeps (mean over replicates), reference vs candidate."""

    name: str
    reference: float
    candidate: float

    @property
    def passed(self) -> bool:
        return abs(self.candidate - self.reference) <= PAIR_TOLERANCE

    def within(self, null: CountCheck) -> bool:
        """Passed, or no further from the reference than ``null`` where the null fails too."""
        if self.passed:
            return True
        return not null.passed and abs(self.candidate - self.reference) <= abs(
            null.candidate - null.reference
        )

    def to_dict(self) -> dict[str, Any]:
        """The check as JSON data (``count``: the sweep statistic's name)."""
        return {
            "count": self.name,
            "reference": self.reference,
            "candidate": self.candidate,
            "passed": self.passed,
        }


def compare_measure(
    name: str, morphology: str, robot_ids: Sequence[str], reference: Runs, candidate: Runs
) -> MeasureCheck:
    """One measure over ``robot_ids`` (robot means; robots without a finite value on either
    side are left out)."""
    a = np.array([reference.robot_mean(i, name) for i in robot_ids])
    b = np.array([candidate.robot_mean(i, name) for i in robot_ids])
    ok = np.isfinite(a) & np.isfinite(b)
    a, b = a[ok], b[ok]
    varied = len(a) >= 3 and np.ptp(a) > 0 and np.ptp(b) > 0
    return MeasureCheck(
        name,
        morphology,
        int(len(a)),
        float(spearmanr(a, b).statistic) if varied else math.nan,
        float(np.median(a)) if len(a) else math.nan,
        float(np.median(b)) if len(b) else math.nan,
    )


@dataclass(frozen=True)
class Equivalence:
    """The whole check: free-run measures per morphology, falls and failures, pair counts."""

    robots: tuple[str, ...]
    replicates: int
    measures: tuple[MeasureCheck, ...]
    falls_reference: tuple[str, ...]
    falls_candidate: tuple[str, ...]
    failed_reference: tuple[str, ...]
    failed_candidate: tuple[str, ...]
    counts: tuple[CountCheck, ...]

    @property
    def new_falls(self) -> tuple[str, ...]:
        return tuple(r for r in self.falls_candidate if r not in self.falls_reference)

    @property
    def new_failures(self) -> tuple[str, ...]:
        return tuple(r for r in self.failed_candidate if r not in self.failed_reference)

    @property
    def passed(self) -> bool:
        return (
            all(m.passed for m in self.measures)
            and all(c.passed for c in self.counts)
            and not self.new_falls
            and not self.new_failures
        )

    def within_noise(self, null: Equivalence) -> bool:
        """Every measure and count passes or is no worse than in ``null`` (see the module
        docstring); no new falls or failures."""
        return (
            all(m.within(n) for m, n in zip(self.measures, null.measures, strict=True))
            and all(c.within(n) for c, n in zip(self.counts, null.counts, strict=True))
            and not self.new_falls
            and not self.new_failures
        )

    def to_dict(self) -> dict[str, Any]:
        """The check as JSON data (``coro bench gaits --json``'s candidate and null)."""
        return {
            "equivalent": self.passed,
            "measures": [m.to_dict() for m in self.measures],
            "falls_reference": list(self.falls_reference),
            "falls_candidate": list(self.falls_candidate),
            "failed_reference": list(self.failed_reference),
            "failed_candidate": list(self.failed_candidate),
            "pairs": [k.to_dict() for k in self.counts],
        }


def compare(robots: Mapping[str, str], reference: Runs, candidate: Runs) -> Equivalence:
    """The check of ``candidate`` against ``reference`` over ``robots`` (id → morphology)."""
    ids = tuple(robots)
    by_morph = {m: [i for i in ids if robots[i] == m] for m in dict.fromkeys(robots.values())}
    return Equivalence(
        ids,
        len(reference.summaries),
        tuple(
            compare_measure(name, m, members, reference, candidate)
            for m, members in by_morph.items()
            for name in FREE_MEASURES
        ),
        tuple(sorted(reference.fell())),
        tuple(sorted(candidate.fell())),
        tuple(sorted(reference.failed(ids))),
        tuple(sorted(candidate.failed(ids))),
        tuple(
            CountCheck(name, reference.mean_count(name), candidate.mean_count(name))
            for name in PAIR_COUNTS
        ),
    )
