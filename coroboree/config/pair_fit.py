"""The ``[pair_fit]`` section: issue 21's declared second stage (``coro fit-pairs``), a CMA-ES fit
of the step sensors (or any body parameter) on the study's training split of Γ = 10 pairs."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from coroboree.errors import ConfigError, check_setting


@dataclass(frozen=True)
class PairFitConfig:
    """Fitting body parameters to the study's pair outcomes of its training learners.

    start: the bodies the fit starts from and changes (a config file with ``[bodies]``
    tables, relative to this config; e.g. a first-stage ``calibrated-7ms.toml``);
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
        for name, w in self.weights.items():
            check_setting(
                name in TERMS, f"{key}.weights.{name}", f"unknown term; expected one of {TERMS}"
            )
            check_setting(
                isinstance(w, int | float)
                and not isinstance(w, bool)
                and math.isfinite(w)
                and w >= 0,
                f"{key}.weights.{name}",
                "must be a non-negative number",
            )
        for morph in ("quad", "hex"):
            self.space(morph, f"{key}.{morph}")

    def space(self, morphology: str, key: str = "") -> dict[str, tuple[float, float]]:
        """The search space of ``morphology``: parameter → (low, high), checked."""
        from coroboree.robot.bodies.registry import space_parameter

        out = {}
        for name, rng in sorted(getattr(self, morphology).items()):
            where = f"{key or 'pair_fit.' + morphology}.{name}"
            check_setting(
                isinstance(rng, list | tuple)
                and len(rng) == 2
                and all(isinstance(v, int | float) and not isinstance(v, bool) for v in rng)
                and all(math.isfinite(v) for v in rng)
                and rng[0] < rng[1],
                where,
                "expected [low, high] with low < high",
            )
            try:
                space_parameter(morphology, name, rng[0])
                space_parameter(morphology, name, rng[1])
            except ConfigError as exc:
                raise ConfigError(f"{where}: {exc}") from None
            out[name] = (float(rng[0]), float(rng[1]))
        return out
