"""The settings of the two evolutions (METHOD §4–5): frozen dataclasses the algorithm reads.

They belong to the algorithm, not to the config: ``coroboree.config`` loads the TOML sections
``[evolution]`` and ``[filter_evolution]`` into them (and re-exports them), and
``problems`` / ``operators`` read them without importing the config. Seconds are seconds of
simulated time (15 ms frames); probabilities are in [0, 1].
"""

from __future__ import annotations

from dataclasses import dataclass
from math import comb

from coroboree.errors import check_setting


@dataclass(frozen=True)
class EvolutionConfig:
    """Locomotion evolution with NSGA-III (METHOD §4).

    lateral: "paper" penalises stage 1's sideways motion in F1–F3 as Eqs. 1–3
    print it; "published" each stage's own, as the authors' code does.
    """

    runs: int = 5
    population: int = 168
    generations: int = 200
    partitions: int = 8
    evaluations: int = 3
    final_evaluations: int = 15
    crossover_prob: float = 0.7
    mutation_gene_prob: float = 0.05
    stage_seconds: float = 10.0
    ramp_frames: int = 20
    lateral: str = "paper"

    def validate(self, key: str) -> None:
        check_setting(
            self.lateral in ("paper", "published"),
            f"{key}.lateral",
            "expected 'paper' or 'published'",
        )
        check_setting(self.runs >= 1, f"{key}.runs", "must be at least 1")
        check_setting(self.generations >= 1, f"{key}.generations", "must be at least 1")
        check_setting(self.partitions >= 1, f"{key}.partitions", "must be at least 1")
        n_dirs = comb(self.partitions + 3, 3)
        check_setting(
            self.population >= n_dirs,
            f"{key}.population",
            f"{self.population} is smaller than the {n_dirs} reference directions of "
            f"{self.partitions} partitions",
        )
        check_setting(self.evaluations >= 1, f"{key}.evaluations", "must be at least 1")
        check_setting(self.final_evaluations >= 1, f"{key}.final_evaluations", "must be at least 1")
        check_setting(0 <= self.crossover_prob <= 1, f"{key}.crossover_prob", "must be in [0, 1]")
        check_setting(
            0 <= self.mutation_gene_prob <= 1, f"{key}.mutation_gene_prob", "must be in [0, 1]"
        )
        check_setting(self.stage_seconds > 0, f"{key}.stage_seconds", "must be positive")


@dataclass(frozen=True)
class FilterEvolutionConfig:
    """Filter evolution for entrainment (METHOD §5); ``seconds`` per entrainment episode,
    ``ratios``: the stimulus periods over the robot's free period."""

    population: int = 92
    generations: int = 150
    partitions: int = 12
    crossover_prob: float = 1.0
    mutation_prob: float = 1.0
    mutation_gene_prob: float = 0.05
    jitter_from: int = 50
    jitter: float = 0.02
    ratios: tuple[float, ...] = (0.618, 1.0, 1.618)
    seconds: float = 30.0

    def validate(self, key: str) -> None:
        k = len(self.ratios)
        check_setting(k >= 1, f"{key}.ratios", "must list at least one ratio")
        check_setting(self.generations >= 1, f"{key}.generations", "must be at least 1")
        n_dirs = comb(self.partitions + k - 1, k - 1)
        check_setting(
            self.population >= n_dirs,
            f"{key}.population",
            f"{self.population} is smaller than the {n_dirs} reference directions of "
            f"{self.partitions} partitions",
        )
        check_setting(0 <= self.jitter < 1, f"{key}.jitter", "must be in [0, 1)")
        check_setting(self.seconds > 0, f"{key}.seconds", "must be positive")
