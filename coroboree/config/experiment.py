"""One experiment: every section of a config file, validated together."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

from coroboree.config.calibration import CalibrationConfig
from coroboree.config.culture import ChainConfig, SocietyConfig
from coroboree.config.pair_fit import PairFitConfig
from coroboree.config.sections import ProtocolConfig, RobotsConfig, RunnerConfig
from coroboree.errors import check_setting
from coroboree.method.evolution.settings import EvolutionConfig, FilterEvolutionConfig
from coroboree.robot.morphology import MORPHOLOGY_NAMES


@dataclass(frozen=True)
class ExperimentConfig:
    """One experiment: what runs, at what scale, where its results go."""

    name: str = "experiment"
    seed: int = 1
    store: str = ""
    robots: RobotsConfig = field(default_factory=RobotsConfig)
    protocol: ProtocolConfig = field(default_factory=ProtocolConfig)
    evolution: EvolutionConfig = field(default_factory=EvolutionConfig)
    filter_evolution: FilterEvolutionConfig = field(default_factory=FilterEvolutionConfig)
    bodies: dict[str, dict[str, Any]] = field(default_factory=dict)
    bodies_from: str = ""
    teacher_bodies_from: str = ""
    teacher_bodies: dict[str, dict[str, Any]] = field(default_factory=dict)
    calibration: CalibrationConfig = field(default_factory=CalibrationConfig)
    pair_fit: PairFitConfig = field(default_factory=PairFitConfig)
    chain: ChainConfig = field(default_factory=ChainConfig)
    society: SocietyConfig = field(default_factory=SocietyConfig)
    runner: RunnerConfig = field(default_factory=RunnerConfig)

    def validate(self, key: str = "") -> None:
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if hasattr(value, "validate"):
                value.validate(f.name)
        for morph in self.bodies:
            check_setting(
                morph in MORPHOLOGY_NAMES,
                f"bodies.{morph}",
                "expected a section [bodies.quad] or [bodies.hex]",
            )
            self.body(morph)  # unknown keys and bad values fail here, before anything runs
        for morph in self.teacher_bodies:
            check_setting(
                morph in MORPHOLOGY_NAMES, f"teacher_bodies.{morph}", "expected quad or hex"
            )
            self.teacher_body(morph)

    def body(self, morphology: str) -> Any:
        """The body parameters of ``morphology`` with this config's ``[bodies]`` overrides."""
        from coroboree.robot.bodies.registry import body_params

        return body_params(morphology, self.bodies.get(morphology))

    def teacher_body(self, morphology: str) -> Any:
        """The body a teacher of ``morphology`` runs its free run on: the config's body, unless
        ``teacher_bodies_from`` names another config's bodies (or "default")."""
        from coroboree.robot.bodies.registry import body_params

        if not self.teacher_bodies_from:
            return self.body(morphology)
        return body_params(morphology, self.teacher_bodies.get(morphology))
