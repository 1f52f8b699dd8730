"""The run-time sections of a config: ``[runner]`` (how jobs run, with ``[runner.slurm]`` for
Slurm worker jobs), ``[robots]`` (which robots learn) and ``[protocol]`` (the learning
protocol, METHOD §6; seconds per stage, Γ in 1/s)."""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

from coroboree.errors import check_setting
from coroboree.robot.control.params import seconds_to_frames
from coroboree.study.paper import PAPER_GAMMA

BACKENDS = ("loky", "threading", "sequential", "dask", "ray", "slurm")
ROBOT_SOURCES = ("evolved", "legacy", "study")
TEACHER_SIGNALS = ("as-recorded", "thinned")


_WALLTIME = re.compile(r"^(\d+-)?\d+(:\d{1,2}){0,2}$")
_MEMORY = re.compile(r"^\d+(\.\d+)?\s*([KMGT]i?B?)?$", re.IGNORECASE)


@dataclass(frozen=True)
class SlurmConfig:
    """Slurm worker jobs for ``backend = "slurm"`` (dask-jobqueue's SLURMCluster).

    Each Slurm job holds ``cores`` CPUs and runs that many single-threaded Dask workers, so
    ``[runner] workers`` worker processes take ``ceil(workers / cores)`` jobs. With
    ``maximum_jobs`` 0 that many jobs are kept (a lost job is replaced); otherwise the
    number of jobs adapts between ``minimum_jobs`` and ``maximum_jobs`` to the work left.
    An empty string leaves a setting to dask-jobqueue's own configuration
    (``~/.config/dask/jobqueue.yaml``) or to Slurm's defaults. ``memory`` is per job
    ("4GB"), ``walltime`` per job ("HH:MM:SS" or "D-HH:MM:SS")."""

    queue: str = ""
    account: str = ""
    cores: int = 1
    memory: str = "4GB"
    walltime: str = "04:00:00"
    job_extra_directives: tuple[str, ...] = ()
    prologue: tuple[str, ...] = ()
    worker_env: dict[str, str] = field(default_factory=dict)
    python: str = ""
    minimum_jobs: int = 0
    maximum_jobs: int = 0
    interface: str = ""
    scheduler_host: str = ""
    log_directory: str = ""
    local_directory: str = ""
    start_timeout: float = 0.0

    def validate(self, key: str) -> None:
        check_setting(self.cores >= 1, f"{key}.cores", "must be at least 1")
        check_setting(
            bool(_MEMORY.match(self.memory)),
            f"{key}.memory",
            f'expected an amount such as "4GB", got {self.memory!r}',
        )
        check_setting(
            bool(_WALLTIME.match(self.walltime)),
            f"{key}.walltime",
            f"expected HH:MM:SS or D-HH:MM:SS, got {self.walltime!r}",
        )
        check_setting(
            self.minimum_jobs >= 0 and (self.minimum_jobs == 0 or self.maximum_jobs > 0),
            f"{key}.minimum_jobs",
            "must be at least 0, and needs maximum_jobs (adaptive scaling) when it is not 0",
        )
        check_setting(
            self.maximum_jobs == 0 or self.maximum_jobs >= max(1, self.minimum_jobs),
            f"{key}.maximum_jobs",
            "must be 0 (a fixed number of jobs) or at least minimum_jobs and 1",
        )
        check_setting(self.start_timeout >= 0, f"{key}.start_timeout", "must be at least 0")
        for name, value in self.worker_env.items():
            check_setting(
                bool(re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", name)) and isinstance(value, str),
                f"{key}.worker_env.{name}",
                'expected NAME = "value" (a shell variable name and a string)',
            )


@dataclass(frozen=True)
class RunnerConfig:
    """How jobs are run: joblib backend, worker processes, Dask scheduler address, and the
    Slurm worker jobs of the slurm backend."""

    backend: str = "loky"
    workers: int = 2
    scheduler: str = ""
    slurm: SlurmConfig = field(default_factory=SlurmConfig)

    def validate(self, key: str) -> None:
        check_setting(
            self.backend in BACKENDS,
            f"{key}.backend",
            f"unknown backend {self.backend!r}; expected one of {BACKENDS}",
        )
        check_setting(self.workers >= 1, f"{key}.workers", "must be at least 1")
        check_setting(
            not (self.backend == "slurm" and self.scheduler),
            f"{key}.scheduler",
            "the slurm backend starts its own scheduler: leave scheduler empty",
        )
        self.slurm.validate(f"{key}.slurm")


@dataclass(frozen=True)
class RobotsConfig:
    """Which robots learn from each other: "evolved" (this config's evolution), "legacy" (the
    study's 36) or "study" (the study's 31: the 36 less the study's own foot-draggers).

    ``ids``: a subset of the source's robots by id (empty: all of them), so that a config
    describes a sweep of a few robots as ``coro pairs --robots`` runs it. ``legacy_path``: the
    study's data folder; empty means ``legacy/`` under the data root (``$CORO_SHARED``,
    :mod:`coroboree.study.data`). A relative path in a TOML file is read from that file's
    folder."""

    source: str = "evolved"
    legacy_path: str = ""
    ids: tuple[str, ...] = ()

    def legacy_folder(self) -> Path:
        """The study's data folder this config reads."""
        from coroboree.study.data import legacy_folder

        return Path(self.legacy_path) if self.legacy_path else legacy_folder()

    def validate(self, key: str) -> None:
        check_setting(
            self.source in ROBOT_SOURCES,
            f"{key}.source",
            f"expected one of {ROBOT_SOURCES}, got {self.source!r}",
        )
        check_setting(not self.ids or len(self.ids) >= 2, f"{key}.ids", "name at least two robots")
        twice = sorted({i for i in self.ids if self.ids.count(i) > 1})
        check_setting(not twice, f"{key}.ids", f"names {', '.join(twice)} twice")


#: The most replicates of a sweep a config may ask for.
MAX_REPLICATES = 20


@dataclass(frozen=True)
class ProtocolConfig:
    """The learning protocol (METHOD §6); seconds per stage, Γ values in 1/s; replicates: how
    many times each sweep runs, replicate k > 0 with stage seeds of its own (0 keeps the
    config's seeds)."""

    seconds: float = 60.0
    gammas: tuple[float, ...] = (PAPER_GAMMA,)
    homeostasis: str = "paper"
    d_window: str = "paper"
    drive: float = 0.5
    stage_seeds: str = "learner"
    period: str = "ours"
    teacher_signal: str = "as-recorded"
    learned_stages: tuple[str, ...] = ("paper",)
    replicates: int = 1

    def validate(self, key: str) -> None:
        from coroboree.robot.control.learned_stage import LEARNED_STAGES

        check_setting(
            type(self.replicates) is int and 1 <= self.replicates <= MAX_REPLICATES,
            f"{key}.replicates",
            f"must be a whole number from 1 to {MAX_REPLICATES}, got {self.replicates!r}",
        )

        check_setting(
            self.seconds >= 10.0,
            f"{key}.seconds",
            "must be at least 10 s (the protocol needs > 300 frames)",
        )
        check_setting(len(self.gammas) > 0, f"{key}.gammas", "must list at least one value")
        for g in self.gammas:
            check_setting(g > 0, f"{key}.gammas", f"Γ must be positive, got {g}")
        check_setting(
            self.homeostasis in ("paper", "published"),
            f"{key}.homeostasis",
            "expected 'paper' or 'published'",
        )
        check_setting(
            self.d_window in ("paper", "published"),
            f"{key}.d_window",
            "expected 'paper' or 'published'",
        )
        check_setting(0 < self.drive <= 2, f"{key}.drive", "must be in (0, 2]")
        check_setting(
            self.stage_seeds in ("learner", "pair"),
            f"{key}.stage_seeds",
            "expected 'learner' or 'pair'",
        )
        check_setting(
            self.period in ("ours", "authors"), f"{key}.period", "expected 'ours' or 'authors'"
        )
        check_setting(
            self.teacher_signal in TEACHER_SIGNALS,
            f"{key}.teacher_signal",
            f"expected one of {TEACHER_SIGNALS}",
        )
        check_setting(
            len(self.learned_stages) > 0, f"{key}.learned_stages", "must list at least one value"
        )
        for v in self.learned_stages:
            check_setting(
                v in LEARNED_STAGES,
                f"{key}.learned_stages",
                f"expected each of {LEARNED_STAGES}, got {v!r}",
            )
        check_setting(
            len(set(self.learned_stages)) == len(self.learned_stages),
            f"{key}.learned_stages",
            "lists a variant twice",
        )

    @property
    def n_frames(self) -> int:
        return seconds_to_frames(self.seconds)
