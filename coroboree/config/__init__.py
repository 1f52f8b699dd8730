"""Experiment configs: TOML files loaded into frozen dataclasses, validated once.

Every section and key is a field of a dataclass; an unknown key, a value of the wrong type or
out of range is a ConfigError naming the key (``protocol.gammas``), raised before anything
runs. ``configs/quick.toml`` and ``configs/paper.toml`` are the two shipped experiments.

- ``sections``: ``[runner]``, ``[robots]``, ``[protocol]``;
- ``calibration``: ``[calibration]``; ``pair_fit``: ``[pair_fit]``; ``culture``: ``[chain]``, ``[society]``;
- ``[evolution]`` and ``[filter_evolution]`` are the algorithm's own settings
  (``coroboree.method.evolution.settings``), re-exported here;
- ``experiment``: :class:`ExperimentConfig`, every section together;
- ``loading``: TOML → config (``load_config``, ``extends``, built-in configs by name).

Config sits between the method and the pipeline: it may import the science (the calibration's
loss terms, the bodies' parameters), and the pipeline, api and cli import it.
"""

from coroboree.config.calibration import CalibrationConfig
from coroboree.config.culture import MORPHOLOGY_FILTERS, TOPOLOGIES, ChainConfig, SocietyConfig
from coroboree.config.experiment import ExperimentConfig
from coroboree.config.loading import (
    PACKAGED_CONFIGS,
    config_from_dict,
    load_config,
    packaged_configs,
    resolve_config,
)
from coroboree.config.pair_fit import PairFitConfig
from coroboree.config.sections import (
    BACKENDS,
    ROBOT_SOURCES,
    TEACHER_SIGNALS,
    ProtocolConfig,
    RobotsConfig,
    RunnerConfig,
    SlurmConfig,
)
from coroboree.method.evolution.settings import EvolutionConfig, FilterEvolutionConfig

__all__ = [
    "BACKENDS",
    "MORPHOLOGY_FILTERS",
    "PACKAGED_CONFIGS",
    "ROBOT_SOURCES",
    "TEACHER_SIGNALS",
    "TOPOLOGIES",
    "CalibrationConfig",
    "ChainConfig",
    "EvolutionConfig",
    "ExperimentConfig",
    "FilterEvolutionConfig",
    "PairFitConfig",
    "ProtocolConfig",
    "RobotsConfig",
    "RunnerConfig",
    "SlurmConfig",
    "SocietyConfig",
    "config_from_dict",
    "load_config",
    "packaged_configs",
    "resolve_config",
]
