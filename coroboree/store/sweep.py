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
    learner); notes: what the report says about it.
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
        return f"{self.series}, Γ = {self.gamma:g} s⁻¹"

    @property
    def anchor(self) -> str:
        return f"{self.rec.kind}-g{self.gamma:g}-{self.rec.key[:8]}"
