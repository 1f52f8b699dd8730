"""Configs: every bad input is one clear error naming the key."""

from __future__ import annotations

from pathlib import Path

import pytest

from coroboree.config import load_config
from coroboree.errors import ConfigError

CONFIGS = Path(__file__).resolve().parents[2] / "configs"


def write(tmp_path: Path, text: str) -> Path:
    p = tmp_path / "c.toml"
    p.write_text(text)
    return p


@pytest.mark.parametrize("name", ["quick.toml", "paper.toml"])
def test_shipped_configs_load(name):
    cfg = load_config(CONFIGS / name)
    assert cfg.protocol.n_frames == 4000


@pytest.mark.parametrize(
    "text,needle",
    [
        ("[protocol]\ngamas = [10]\n", "protocol.gamas: unknown key"),
        ("colour = 1\n", "colour: unknown key"),
        ("[protocol]\nseconds = 'long'\n", "protocol.seconds: expected a number"),
        ("[protocol]\ngammas = [10, -5]\n", "protocol.gammas: Γ must be positive"),
        ("[runner]\nworkers = 0\n", "runner.workers: must be at least 1"),
        ("[runner]\nbackend = 'spark'\n", "runner.backend: unknown backend"),
        ("[evolution]\npopulation = 100\n", "evolution.population: 100 is smaller than the 165"),
        ("[evolution]\ngenerations = 0\n", "evolution.generations: must be at least 1"),
        ("[filter_evolution]\npopulation = 50\n", "filter_evolution.population"),
        ("[evolution]\nruns = 1.5\n", "evolution.runs: expected an integer"),
        ("protocol = 3\n", "protocol: expected a table"),
        ("[bodies.octo]\nkp = 1\n", "bodies.octo"),
        ("[protocol\nseconds = 1\n", "malformed TOML"),
    ],
)
def test_bad_configs(tmp_path, text, needle):
    with pytest.raises(ConfigError, match=needle.replace("[", r"\[").replace("(", r"\(")) as err:
        load_config(write(tmp_path, text))
    assert str(err.value).startswith(str(tmp_path / "c.toml"))
    assert "\n" not in str(err.value)


def test_missing_file(tmp_path):
    with pytest.raises(ConfigError, match="config file not found"):
        load_config(tmp_path / "nope.toml")


def test_the_evolution_work_of_a_config_counts_every_episode_frame():
    """coro bench evolve projects from these frames: 10-frame stages, counted by hand."""
    from coroboree.config import EvolutionConfig, FilterEvolutionConfig
    from coroboree.pipeline.bench.evolution import evolution_frames

    evo = EvolutionConfig(
        runs=1, population=2, generations=3, evaluations=1, final_evaluations=2, stage_seconds=0.15
    )
    filt = FilterEvolutionConfig(population=2, generations=1, seconds=0.15)
    assert evolution_frames(evo, filt, morphologies=1) == {
        "locomotion": 1 * 2 * 3 * 1 * 3 * 10,
        "reevaluate": 1 * 2 * 2 * 3 * 10,
        "filters": 1 * 4 * 2 * 1 * (3 + 1) * 10,
    }
    assert sum(evolution_frames(evo, filt, morphologies=2).values()) == 2 * (180 + 120 + 320)


def test_the_evolution_sections_load_into_the_algorithms_own_settings(tmp_path):
    """[evolution] and [filter_evolution] are method.evolution.settings' dataclasses, which the
    config re-exports; the science imports them without the config."""
    from coroboree import config
    from coroboree.method.evolution import settings

    assert config.EvolutionConfig is settings.EvolutionConfig
    assert config.FilterEvolutionConfig is settings.FilterEvolutionConfig
    path = tmp_path / "evo.toml"
    path.write_text(
        "[evolution]\nruns = 2\npopulation = 200\nlateral = 'published'\n"
        "[filter_evolution]\nratios = [1.0, 2.0]\nseconds = 12\n"
    )
    cfg = load_config(path)
    assert cfg.evolution == settings.EvolutionConfig(runs=2, population=200, lateral="published")
    assert cfg.filter_evolution == settings.FilterEvolutionConfig(ratios=(1.0, 2.0), seconds=12.0)
    path.write_text("[evolution]\npopulation = 10\n")
    with pytest.raises(ConfigError, match="evolution.population: 10 is smaller than the 165"):
        load_config(path)
