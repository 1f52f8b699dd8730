"""The ``[calibration]`` section: fitting the bodies and step sensors with CMA-ES
(``coro calibrate``); seconds of simulated time, ranges in each parameter's own units."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from coroboree.errors import ConfigError, check_setting
from coroboree.robot.morphology import MORPHOLOGY_NAMES


@dataclass(frozen=True)
class CalibrationConfig:
    """Fitting the bodies and step sensors to the study's free-run data (``coro calibrate``).

    order, rounds: the morphologies calibrated in turn, ``rounds`` times (each
    holds the other's latest body fixed); population, generations, sigma:
    CMA-ES offspring per generation, generations, initial step in units of
    each parameter's range; seconds, evaluations: free-run length and seeds per
    robot; weights: loss-term weights over ``calibration.DEFAULT_WEIGHTS``;
    quad, hex: the search space of each, parameter → [low, high]
    (``"sensor.impact_force"`` for the step sensor, ``"solref.0"`` for a
    tuple's element; [x, x] fixes a value); the search starts from the
    default body (clipped into the space), never from the config's ``[bodies]``.
    """

    order: tuple[str, ...] = MORPHOLOGY_NAMES
    rounds: int = 1
    population: int = 10
    generations: int = 20
    sigma: float = 0.25
    seconds: float = 60.0
    evaluations: int = 1
    weights: dict[str, Any] = field(default_factory=dict)
    quad: dict[str, Any] = field(default_factory=dict)
    hex: dict[str, Any] = field(default_factory=dict)

    def validate(self, key: str) -> None:
        from coroboree.method.calibration import TERMS

        check_setting(
            len(self.order) > 0 and all(m in MORPHOLOGY_NAMES for m in self.order),
            f"{key}.order",
            "expected a list of 'quad' and 'hex'",
        )
        check_setting(self.rounds >= 1, f"{key}.rounds", "must be at least 1")
        check_setting(self.population >= 2, f"{key}.population", "must be at least 2")
        check_setting(self.generations >= 1, f"{key}.generations", "must be at least 1")
        check_setting(0 < self.sigma <= 1, f"{key}.sigma", "must be in (0, 1]")
        check_setting(self.seconds >= 10.0, f"{key}.seconds", "must be at least 10 s")
        check_setting(self.evaluations >= 1, f"{key}.evaluations", "must be at least 1")
        check_weights(self.weights, TERMS, f"{key}.weights")
        for morph in MORPHOLOGY_NAMES:
            self.space(morph, f"{key}.{morph}")

    def space(self, morphology: str, key: str = "") -> dict[str, tuple[float, float]]:
        """The search space of ``morphology``: parameter → (low, high), checked."""
        return check_space(
            morphology, getattr(self, morphology), key or f"calibration.{morphology}"
        )


def check_weights(weights: dict[str, Any], terms: tuple[str, ...], key: str) -> None:
    """Loss-term weights: each a known term and a non-negative number (``key``: the table)."""
    for name, w in weights.items():
        check_setting(name in terms, f"{key}.{name}", f"unknown term; expected one of {terms}")
        check_setting(
            isinstance(w, int | float) and not isinstance(w, bool) and math.isfinite(w) and w >= 0,
            f"{key}.{name}",
            "must be a non-negative number",
        )


def check_space(
    morphology: str, ranges: dict[str, Any], key: str, fixed: bool = True
) -> dict[str, tuple[float, float]]:
    """A search space, parameter → [low, high] of a body parameter of ``morphology``, checked
    (``fixed``: low = high fixes a value; otherwise low < high); ``key``: the table."""
    from coroboree.robot.bodies.registry import space_parameter

    out = {}
    for name, rng in sorted(ranges.items()):
        where = f"{key}.{name}"
        check_setting(
            isinstance(rng, list | tuple)
            and len(rng) == 2
            and all(isinstance(v, int | float) and not isinstance(v, bool) for v in rng)
            and all(math.isfinite(v) for v in rng)
            and (rng[0] <= rng[1] if fixed else rng[0] < rng[1]),
            where,
            "expected [low, high] with low <= high (equal: the value is fixed)"
            if fixed
            else "expected [low, high] with low < high",
        )
        try:
            space_parameter(morphology, name, rng[0])
            space_parameter(morphology, name, rng[1])
        except ConfigError as exc:
            raise ConfigError(f"{where}: {exc}") from None
        out[name] = (float(rng[0]), float(rng[1]))
    return out
