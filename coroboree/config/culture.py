"""The ``[chain]`` and ``[society]`` sections (``coro chain``, ``coro society``); Γ in 1/s."""

from __future__ import annotations

from dataclasses import dataclass

from coroboree.errors import check_setting
from coroboree.robot.morphology import MORPHOLOGY_NAMES
from coroboree.study.paper import PAPER_GAMMA

TOPOLOGIES = ("ring", "random", "full")
MORPHOLOGY_FILTERS = ("", *MORPHOLOGY_NAMES)


@dataclass(frozen=True)
class ChainConfig:
    """Transmission chains (``coro chain``): ``chains`` chains of ``length`` links at Γ
    ``gamma``; link 1 learns from ``seed_teacher``'s free run (empty: one drawn per chain from
    the robots that step), link k from link k−1's learned gait; each chain's learners are drawn
    without replacement (seeded by ``seed`` and the chain's index), only of ``morphology``
    when it is set ("quad" or "hex")."""

    chains: int = 100
    length: int = 6
    gamma: float = PAPER_GAMMA
    seed_teacher: str = ""
    morphology: str = ""
    seed: int = 1

    def validate(self, key: str) -> None:
        check_setting(self.chains >= 1, f"{key}.chains", "must be at least 1")
        check_setting(self.length >= 1, f"{key}.length", "must be at least 1")
        check_setting(self.gamma > 0, f"{key}.gamma", "Γ must be positive")
        check_setting(
            self.morphology in MORPHOLOGY_FILTERS, f"{key}.morphology", "expected quad or hex"
        )
        check_setting(self.seed >= 0, f"{key}.seed", "must be at least 0")


@dataclass(frozen=True)
class SocietyConfig:
    """An open population (``coro society``): ``size`` robots (the first of the robot set that
    step; 0: all of them) over ``rounds`` rounds at Γ ``gamma``; each round every robot learns
    from one neighbour (``topology``: ring — its two neighbours on a ring in robot order;
    random — ``degree`` neighbours drawn once; full — every other robot), chosen by a seeded
    rule, and adopts the learned gait when it succeeds. ``period_tolerance``: the relative
    gap that separates two period clusters in the diversity measure."""

    size: int = 0
    rounds: int = 10
    topology: str = "random"
    degree: int = 4
    gamma: float = PAPER_GAMMA
    seed: int = 1
    period_tolerance: float = 0.05

    def validate(self, key: str) -> None:
        check_setting(
            self.size == 0 or self.size >= 2, f"{key}.size", "must be 0 (all) or at least 2"
        )
        check_setting(self.rounds >= 1, f"{key}.rounds", "must be at least 1")
        check_setting(
            self.topology in TOPOLOGIES, f"{key}.topology", f"expected one of {TOPOLOGIES}"
        )
        check_setting(self.degree >= 1, f"{key}.degree", "must be at least 1")
        check_setting(self.gamma > 0, f"{key}.gamma", "Γ must be positive")
        check_setting(self.seed >= 0, f"{key}.seed", "must be at least 0")
        check_setting(0 < self.period_tolerance < 1, f"{key}.period_tolerance", "must be in (0, 1)")
