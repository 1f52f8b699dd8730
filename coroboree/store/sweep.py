"""A pair sweep as read from the store: its record, its table, its Γ, what its analysis job
stored and its robot set in words. One class for the analysis (``coro analyze``) and the report,
which adds its notes and the sweep's pair-job keys."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import pandas as pd

from coroboree.store import schemas
from coroboree.store.record import JobRecord

#: The sweep kinds in words, as the report and the analysis name them.
KIND_LABELS = {
    schemas.LEGACY_PAIRS.name: "the study's published data",
    schemas.PAIR_SWEEP.name: "our sweep",
}


#: Columns of a pair row that only the two free runs decide (the same in every replicate).
FREE_RUN_COLUMNS = ("mean_input", "free_stability", "free_period")


def study_minimum(n_study: int) -> int:
    """The fewest of the study's ``n_study`` kept robots a sweep of ours must have to be
    compared with the study (two thirds): fewer make a subset, described but not judged."""
    return (2 * n_study) // 3


def sweep_learned_stage(rec: JobRecord) -> str:
    """A sweep's learned-stage variant, from its parameters ("paper" when they name none: the
    paper's rule, and the study's own data)."""
    protocol = rec.params.get("protocol")
    return str(protocol.get("learned_stage", "paper")) if isinstance(protocol, dict) else "paper"


@dataclass(frozen=True)
class Sweep:
    """One pair sweep of the store (the study's or ours).

    gamma: Γ (1/s) from its table, else its parameters; stats: the analysis job's statistics
    (``analysis.STAT_KEYS``), None when the job failed or is unreadable, ``stats_error`` then
    its recorded error ('' if none); robots: the robot set in words; study_robots: whether it is
    over the study's own robots; inference: the analysis job's inference
    (``method.statistics.inference.inference_summary``'s shape) or ``{"reason": ...}`` where it
    could not be had, None when not gathered; pair_keys: ours, the pair-job key per (teacher,
    learner); notes: what the report says about it; study_subset: ours over fewer of the
    study's robots than a comparison with the study needs (:func:`study_minimum`); n_study:
    the study's kept robots, where known.
    """

    rec: JobRecord
    pairs: pd.DataFrame
    gamma: float
    stats: dict[str, Any] | None
    stats_error: str = ""
    robots: str = ""
    study_robots: bool = False
    inference: dict[str, Any] | None = None
    pair_keys: dict[tuple[str, str], str] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)
    study_subset: bool = False
    n_study: int = 0

    @property
    def legacy(self) -> bool:
        return self.rec.kind == schemas.LEGACY_PAIRS.name

    @property
    def config(self) -> str:
        """The config that made a sweep of ours (from its done-record), or ''."""
        return str(self.rec.done.get("info", {}).get("config", ""))

    @property
    def learned_stage(self) -> str:
        return sweep_learned_stage(self.rec)

    @property
    def bodies(self) -> dict[str, Any]:
        """What a sweep of ours noted of its bodies (``from``, ``timestep`` per morphology);
        {} for the study's and for sweeps stored before it was noted."""
        found = self.rec.done.get("info", {}).get("bodies")
        return found if isinstance(found, dict) else {}

    @property
    def replicate(self) -> int:
        """Which replicate of its sweep this is (``[protocol] replicates``; 0: the first)."""
        return int(self.rec.params.get("replicate", 0))

    @property
    def replicate_of(self) -> tuple[object, ...]:
        """What every replicate of one sweep shares: its kind, config, parameters but the
        replicate, and its free runs (each pair's mean input and free stability, which only
        the free runs decide); sweeps of ours with equal values are replicates."""
        params = {k: v for k, v in self.rec.params.items() if k != "replicate"}
        free = [c for c in FREE_RUN_COLUMNS if c in self.pairs]
        rows = self.pairs[["teacher", "learner", *free]].astype(str)
        fingerprint = tuple(sorted(map(tuple, rows.to_numpy().tolist())))
        return (self.rec.kind, self.config, repr(sorted(params.items())), fingerprint)

    @property
    def series(self) -> str:
        """What the sweep is, across Γ: the study's data, or ours by config (and by
        learned-stage variant where it is not the paper's)."""
        if self.legacy:
            return KIND_LABELS[self.rec.kind]
        ours = f"ours: {self.config}" if self.config else KIND_LABELS.get(self.rec.kind, "ours")
        variant = self.learned_stage
        return ours if variant == "paper" else f"{ours}, learned stage {variant}"

    @property
    def label(self) -> str:
        again = f", replicate {self.replicate}" if self.replicate else ""
        return f"{self.series}, Γ = {self.gamma:g} s⁻¹{again}"

    @property
    def anchor(self) -> str:
        return f"{self.rec.kind}-g{self.gamma:g}-{self.rec.key[:8]}"


def replicate_sets(sweeps: list[Sweep]) -> list[list[Sweep]]:
    """The sweeps of ours that are replicates of one another (:attr:`Sweep.replicate_of`), two
    or more to a set, each set by replicate and the sets in the order of their first sweep."""
    sets: dict[tuple[object, ...], list[Sweep]] = {}
    for s in sweeps:
        if not s.legacy:
            sets.setdefault(s.replicate_of, []).append(s)
    return [
        sorted(group, key=lambda s: (s.replicate, s.rec.key))
        for group in sets.values()
        if len({s.replicate for s in group}) > 1
    ]
