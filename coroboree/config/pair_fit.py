"""The ``[pair_fit]`` section: issue 21's declared second stage (``coro fit-pairs``), a CMA-ES fit
of the step sensors (or any body parameter) on the study's training split of Γ = 10 pairs."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from coroboree.config.calibration import check_space, check_weights
from coroboree.errors import check_setting
from coroboree.robot.morphology import MORPHOLOGY_NAMES


@dataclass(frozen=True)
class PairFitConfig:
    """Fitting body parameters to the study's pair outcomes of its training learners.

    start: the bodies the fit starts from and changes (a config file with ``[bodies]``
    tables, relative to this config; e.g. a first-stage ``../bodies/calibrated-7ms.toml``);
    start_bodies: its bodies, filled in when the config is read; robots: the study's robots
    the pairs are run on ("" for all 36, or ids a,b,c); population, generations, sigma:
    CMA-ES offspring per generation, generations and initial step (in units of each range);
    weights: loss-term weights over ``pair_fit.DEFAULT_WEIGHTS``; quad, hex: the search
    space of each morphology, parameter → [low, high], named as in ``[calibration.quad]``.
    """

    start: str = ""
    start_bodies: dict[str, dict[str, Any]] = field(default_factory=dict)
    robots: str = ""
    population: int = 6
    generations: int = 4
    sigma: float = 0.25
    weights: dict[str, Any] = field(default_factory=dict)
    quad: dict[str, Any] = field(default_factory=dict)
    hex: dict[str, Any] = field(default_factory=dict)

    def validate(self, key: str) -> None:
        from coroboree.method.pair_fit import TERMS

        check_setting(self.population >= 2, f"{key}.population", "must be at least 2")
        check_setting(self.generations >= 1, f"{key}.generations", "must be at least 1")
        check_setting(0 < self.sigma <= 1, f"{key}.sigma", "must be in (0, 1]")
        check_weights(self.weights, TERMS, f"{key}.weights")
        for morph in MORPHOLOGY_NAMES:
            self.space(morph, f"{key}.{morph}")

    def space(self, morphology: str, key: str = "") -> dict[str, tuple[float, float]]:
        """The search space of ``morphology``: parameter → (low, high), checked."""
        ranges = getattr(self, morphology)
        return check_space(morphology, ranges, key or f"pair_fit.{morphology}", fixed=False)
