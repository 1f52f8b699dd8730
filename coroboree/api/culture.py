"""Transmission chains and robot societies (coro chain, coro society)."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

from coroboree.api.pairs import record_free
from coroboree.api.sound import listen_settings
from coroboree.config import ExperimentConfig
from coroboree.errors import CoroError
from coroboree.pipeline.jobs import SILENT, Progress
from coroboree.store.store import Store


def _configured(cfg: ExperimentConfig, section: str, **overrides: Any) -> ExperimentConfig:
    """``cfg`` with the given (non-None) overrides of its ``[chain]`` or ``[society]`` section."""
    from coroboree.errors import ConfigError

    given = {k: v for k, v in overrides.items() if v is not None}
    part = dataclasses.replace(getattr(cfg, section), **given)
    try:
        part.validate(section)
    except ConfigError as exc:
        raise CoroError(str(exc)) from None
    return dataclasses.replace(cfg, **{section: part})


def run_chains(
    cfg: ExperimentConfig,
    store: Store,
    chains: int | None = None,
    length: int | None = None,
    seed_teacher: str | None = None,
    resume: bool = False,
    progress: Progress = SILENT,
    source: str | None = None,
    seed_wav: Path | None = None,
) -> Any:
    """``coro chain``: the config's transmission chains (``[chain]``, overridden by the
    arguments), over the robots of its robot set that step; with ``seed_wav`` every chain
    starts from that sound (``coro listen``'s teacher signal) instead of a robot."""
    from coroboree.method import culture
    from coroboree.pipeline import culture as culture_jobs

    cfg = _configured(cfg, "chain", chains=chains, length=length, seed_teacher=seed_teacher)
    cc = cfg.chain
    free = record_free(cfg, store, source, progress)
    kept = free.kept
    teachers = [r.robot_id for r in kept]
    learners = [r.robot_id for r in kept if not cc.morphology or r.morphology == cc.morphology]
    sound_key = None
    if seed_wav is not None:
        from coroboree.pipeline.sound import listen_file, store_heard

        if cc.seed_teacher:
            raise CoroError("give either a seed teacher or a seed sound, not both")
        heard = listen_file(Path(seed_wav), listen_settings(cfg))
        sound_key = store_heard(store, heard).key
        teachers = [heard.teacher_id]
        cc = dataclasses.replace(cc, seed_teacher=heard.teacher_id)
        cfg = dataclasses.replace(cfg, chain=cc)
    elif cc.seed_teacher and cc.seed_teacher not in teachers:
        raise CoroError(
            f"the seed teacher {cc.seed_teacher!r} is not one of the robots that step: "
            + ", ".join(teachers)
        )
    try:
        plans = [
            culture.draw_chain(i, cc.seed, teachers, learners, cc.length, cc.seed_teacher)
            for i in range(cc.chains)
        ]
    except ValueError as exc:
        raise CoroError(str(exc)) from None
    return culture_jobs.run_chains(
        cfg, store, plans, free.free, free.teachers, resume, progress, sound_key
    )


def run_society(
    cfg: ExperimentConfig,
    store: Store,
    size: int | None = None,
    rounds: int | None = None,
    topology: str | None = None,
    resume: bool = False,
    progress: Progress = SILENT,
    source: str | None = None,
) -> Any:
    """``coro society``: the config's robot society (``[society]``, overridden by the
    arguments): the first ``size`` robots of its robot set that step (0: all)."""
    from coroboree.pipeline import culture as culture_jobs

    cfg = _configured(cfg, "society", size=size, rounds=rounds, topology=topology)
    free = record_free(cfg, store, source, progress)
    kept = free.kept
    n = cfg.society.size or len(kept)
    if n > len(kept):
        raise CoroError(f"a society of {n} robots needs {n} that step; {len(kept)} do")
    if n < 2:
        raise CoroError("a society needs at least two robots that step")
    return culture_jobs.run_society(cfg, store, kept[:n], free.free, resume, progress)
