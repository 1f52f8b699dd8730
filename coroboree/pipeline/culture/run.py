"""The culture family's runs (``coro chain``, ``coro society``): the command's overrides applied
to the config, the robots that step found (their free runs through the engine), the chains
drawn, then the jobs of ``pipeline.culture.jobs``."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

from coroboree.config import ExperimentConfig
from coroboree.errors import ConfigError, CoroError
from coroboree.method import culture
from coroboree.pipeline.culture import jobs as culture_jobs
from coroboree.pipeline.culture.jobs import ChainRun, SocietyRun
from coroboree.pipeline.jobs import SILENT, Progress
from coroboree.pipeline.social import run as social
from coroboree.pipeline.sound.jobs import listen_file, store_heard
from coroboree.pipeline.sound.run import listen_settings
from coroboree.store.store import Store


def _configured(cfg: ExperimentConfig, section: str, **overrides: Any) -> ExperimentConfig:
    """``cfg`` with the given (non-None) overrides of its ``[chain]`` or ``[society]`` section."""
    given = {k: v for k, v in overrides.items() if v is not None}
    part = dataclasses.replace(getattr(cfg, section), **given)
    try:
        part.validate(section)
    except ConfigError as exc:
        raise CoroError(str(exc)) from None
    return dataclasses.replace(cfg, **{section: part})


def _seed_sound(
    cfg: ExperimentConfig, store: Store, seed_wav: Path
) -> tuple[ExperimentConfig, str, str]:
    """The config whose chains start from the sound ``seed_wav``, its sound job's key and its
    teacher id (the sound's onsets, as ``coro listen`` hears them, stored as a job)."""
    if cfg.chain.seed_teacher:
        raise CoroError("give either a seed teacher or a seed sound, not both")
    heard = listen_file(Path(seed_wav), listen_settings(cfg))
    sound_key = store_heard(store, heard).key
    cc = dataclasses.replace(cfg.chain, seed_teacher=heard.teacher_id)
    return dataclasses.replace(cfg, chain=cc), sound_key, heard.teacher_id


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
) -> ChainRun:
    """``coro chain``: the config's transmission chains (``[chain]``, overridden by the
    arguments), over the robots of its robot set that step; with ``seed_wav`` every chain
    starts from that sound (``coro listen``'s teacher signal) instead of a robot."""
    cfg = _configured(cfg, "chain", chains=chains, length=length, seed_teacher=seed_teacher)
    cc = cfg.chain
    free = social.record_free(cfg, store, source, progress).free
    teachers = [r.robot_id for r in free.stepping]
    learners = [
        r.robot_id for r in free.stepping if not cc.morphology or r.morphology == cc.morphology
    ]
    sound_key = None
    if seed_wav is not None:
        cfg, sound_key, sound_id = _seed_sound(cfg, store, seed_wav)
        cc, teachers = cfg.chain, [sound_id]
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
        cfg, store, plans, free.learners, free.teachers, resume, progress, sound_key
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
) -> SocietyRun:
    """``coro society``: the config's robot society (``[society]``, overridden by the
    arguments): the first ``size`` robots of its robot set that step (0: all)."""
    cfg = _configured(cfg, "society", size=size, rounds=rounds, topology=topology)
    free = social.record_free(cfg, store, source, progress).free
    kept = free.stepping
    n = cfg.society.size or len(kept)
    if n > len(kept):
        raise CoroError(f"a society of {n} robots needs {n} that step; {len(kept)} do")
    if n < 2:
        raise CoroError("a society needs at least two robots that step")
    return culture_jobs.run_society(cfg, store, kept[:n], free.learners, resume, progress)
