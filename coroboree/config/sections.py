"""The run-time sections of a config: ``[runner]`` (how jobs run), ``[robots]`` (which robots
learn) and ``[protocol]`` (the learning protocol, METHOD §6; seconds per stage, Γ in 1/s)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from coroboree.errors import check_setting
from coroboree.robot.control.params import seconds_to_frames

BACKENDS = ("loky", "threading", "sequential", "dask", "ray")
ROBOT_SOURCES = ("evolved", "legacy", "study")
TEACHER_SIGNALS = ("as-recorded", "thinned")


@dataclass(frozen=True)
class RunnerConfig:
    """How jobs are run: joblib backend, worker processes, Dask scheduler address."""

    backend: str = "loky"
    workers: int = 2
    scheduler: str = ""

    def validate(self, key: str) -> None:
        check_setting(
            self.backend in BACKENDS,
            f"{key}.backend",
            f"unknown backend {self.backend!r}; expected one of {BACKENDS}",
        )
        check_setting(self.workers >= 1, f"{key}.workers", "must be at least 1")


@dataclass(frozen=True)
class RobotsConfig:
    """Which robots learn from each other: "evolved" (this config's evolution), "legacy" (the
    study's 36) or "study" (the study's 31: the 36 less the study's own foot-draggers).

    ``legacy_path``: the study's data folder; empty means ``legacy/`` under the data root
    (``$CORO_SHARED``, :mod:`coroboree.study.data`). A relative path in a TOML file is read
    from that file's folder."""

    source: str = "evolved"
    legacy_path: str = ""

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


@dataclass(frozen=True)
class ProtocolConfig:
    """The learning protocol (METHOD §6); seconds per stage, Γ values in 1/s."""

    seconds: float = 60.0
    gammas: tuple[float, ...] = (10.0,)
    homeostasis: str = "paper"
    d_window: str = "paper"
    drive: float = 0.5
    stage_seeds: str = "learner"
    period: str = "ours"
    teacher_signal: str = "as-recorded"

    def validate(self, key: str) -> None:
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

    @property
    def n_frames(self) -> int:
        return seconds_to_frames(self.seconds)
