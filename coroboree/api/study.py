"""The study's published data and the statistics of every pair sweep (coro import-legacy, coro analyze)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import pandas as pd

from coroboree.errors import CoroError
from coroboree.method.statistics.inference import DEFAULT_DRAWS
from coroboree.pipeline import analysis as analysis_jobs
from coroboree.pipeline.jobs import SILENT, Progress
from coroboree.pipeline.social import sweeps
from coroboree.store.store import JobRecord, Store

# --- analysis ---------------------------------------------------------------------------


def pair_sweeps(store: Store) -> list[tuple[JobRecord, pd.DataFrame]]:
    """Every pair sweep table in the store (the study's and ours), with its job record."""
    return sweeps.read_sweeps(store, skip_unreadable=False)[0]


@dataclass(frozen=True)
class SweepStats:
    """The statistics of one sweep, the job they came from, the config that made it (ours),
    its learned-stage variant and which robots it used (in words; ``study_robots``: over the
    study's own); and its inference (``method.inference``: the finding decomposed, the crossed
    bootstrap's intervals, the crossed random-effects model; ``{"reason": ...}`` where it could
    not be had)."""

    kind: str
    key: str
    stats: dict[str, Any]
    config: str = ""
    robots: str = ""
    study_robots: bool = False
    inference: dict[str, Any] | None = None
    learned_stage: str = "paper"
    replicate: int = 0
    replicates: dict[str, Any] | None = None

    def to_dict(self) -> dict[str, Any]:
        """What ``coro analyze --json`` prints per sweep: its statistics, its learned-stage
        variant and replicate, its inference under ``inference`` and, for replicate 0 of a
        replicated sweep, its replicates' seed spread and test–retest table under
        ``replicates``."""
        return {
            **self.stats,
            "learned_stage": self.learned_stage,
            "replicate": self.replicate,
            "inference": self.inference,
            "replicates": self.replicates,
        }


def analyze(
    store: Store, progress: Progress = SILENT, draws: int = DEFAULT_DRAWS, seed: int = 0
) -> list[SweepStats]:
    """METHOD §7's statistics and the inference (``draws`` crossed-bootstrap replicates from
    ``seed``) for every pair sweep in the store, ordered by kind, config and Γ.

    Read from each sweep's analysis job; a sweep without one gets it (run once, stored).
    """
    found, _ = sweeps.store_sweeps(store, skip_unreadable=False, progress=progress)
    if not found:
        raise CoroError(
            f"no pair sweeps in the store {store.root} (run 'coro import-legacy' or 'coro pairs')"
        )
    if (draws, seed) != (DEFAULT_DRAWS, 0):
        analysis_jobs.run_analyses(store, [sw.rec for sw in found], progress, draws, seed)
    results = []
    inferences = {
        sw.rec.key: analysis_jobs.inference_or_reason(store, sw.rec, draws, seed) for sw in found
    }
    replicated = sweeps.replicate_summaries(found, lambda sw: inferences[sw.rec.key])
    for sw in found:
        if sw.stats is None:
            why = sw.stats_error or "its analysis job is not readable"
            raise CoroError(f"the analysis of {sw.rec.kind} {sw.rec.key[:12]} failed: {why}")
        found_inference = inferences[sw.rec.key]
        results.append(
            SweepStats(
                sw.rec.kind,
                sw.rec.key,
                sw.stats,
                sw.config,
                sw.robots,
                sw.study_robots,
                found_inference,
                sw.learned_stage,
                sw.replicate,
                replicated.get(sw.rec.key),
            )
        )
    return sorted(
        results,
        key=lambda r: (r.kind, r.config, r.learned_stage, r.stats["gamma"], r.replicate, r.key),
    )


@dataclass(frozen=True)
class SweepAgreement:
    """One sweep of ours against the study's published sweep at the same Γ
    (``method.agreement``): each side's measures and the pair- and teacher-level Spearmans."""

    key: str
    config: str
    gamma: float
    result: dict[str, Any]

    def to_dict(self) -> dict[str, Any]:
        return {"key": self.key, "config": self.config, "gamma": self.gamma, **self.result}


def agreements(store: Store, split: str = "all") -> list[SweepAgreement]:
    """``coro analyze --against-study``: every sweep of ours over the study's robots against the
    study's published sweep of the same Γ (both in the store); ``split`` "train" or "test":
    only the pairs whose learner is in that split (``study.pair_split``), on both sides."""
    from coroboree.method.statistics.agreement import agreement
    from coroboree.study.pair_split import SPLITS, learner_split

    if split not in ("all", *SPLITS):
        raise CoroError(f"--split must be all, train or test, got {split!r}")

    def of_split(t: Any) -> Any:
        if split == "all":
            return t
        try:
            return t[[learner_split(str(r)) == split for r in t["learner"]]]
        except ValueError as exc:
            raise CoroError(
                f"--split: {exc} (the split is by the index of quad_NN and hex_NN)"
            ) from None

    found, _ = sweeps.read_sweeps(store, skip_unreadable=False)
    published = {
        float(t["gamma"].iloc[0]): t for rec, t in found if rec.kind == "legacy-pairs" and len(t)
    }
    if not published:
        raise CoroError(
            f"the study's published sweeps are not in the store {store.root} "
            "(run 'coro import-legacy')"
        )
    out = []
    for rec, table in found:
        if rec.kind == "legacy-pairs" or not len(table):
            continue
        gamma = float(table["gamma"].iloc[0])
        study = published.get(gamma)
        if study is None or not set(table["teacher"]) <= set(study["teacher"]):
            continue
        config = str(rec.done.get("info", {}).get("config", ""))
        result = agreement(of_split(table), of_split(study))
        out.append(SweepAgreement(rec.key, config, gamma, result))
    if not out:
        raise CoroError(
            f"no sweep of ours over the study's robots at a Γ the study published in {store.root}"
        )
    return sorted(out, key=lambda a: (a.config, a.gamma, a.key))
