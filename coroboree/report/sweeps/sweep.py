"""A pair sweep as the report sees it: what it is, its statistics, its labels, its notes."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import pandas as pd

from coroboree.report.labels import KIND_LABELS
from coroboree.store import schemas
from coroboree.store.store import JobRecord


@dataclass
class Sweep:
    """One pair sweep as the report sees it."""

    rec: JobRecord
    pairs: pd.DataFrame
    gamma: float
    stats: dict[str, Any] | None
    notes: list[str] = field(default_factory=list)
    robots: str = ""  # which robots, in words
    study_robots: bool = False  # over the study's own robots
    pair_keys: dict[tuple[str, str], str] = field(default_factory=dict)  # ours: pair-job keys
    # the analysis job's inference (``method.inference.inference_summary``'s shape), or
    # ``{"reason": ...}`` where it could not be had; None: not handed to the report
    inference: dict[str, Any] | None = None

    @property
    def legacy(self) -> bool:
        return self.rec.kind == schemas.LEGACY_PAIRS.name

    @property
    def config(self) -> str:
        """The config that made an our sweep (from its done-record), or ''."""
        return str(self.rec.done.get("info", {}).get("config", ""))

    @property
    def learned_stage(self) -> str:
        """The sweep's learned-stage variant ("paper": the study's rule, and the study's data)."""
        protocol = self.rec.params.get("protocol")
        if not isinstance(protocol, dict):
            return "paper"
        return str(protocol.get("learned_stage", "paper"))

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
