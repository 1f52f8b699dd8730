"""Body parameters from a config's ``[bodies.quad]`` / ``[bodies.hex]`` overrides, and back to JSON."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any

from coroboree.bodies.hexapod import HexapodParams
from coroboree.bodies.quadruped import QuadrupedParams
from coroboree.errors import ConfigError

PARAM_TYPES: dict[str, type] = {"quad": QuadrupedParams, "hex": HexapodParams}


def body_params(morphology: str, overrides: Mapping[str, Any] | None = None) -> Any:
    """The body parameters of ``morphology`` with ``overrides`` applied (validated)."""
    if morphology not in PARAM_TYPES:
        raise ConfigError(f"bodies.{morphology}: unknown morphology; expected quad or hex")
    cls = PARAM_TYPES[morphology]
    fields = {f.name: f for f in dataclasses.fields(cls)}
    defaults = cls()
    kwargs = {}
    for key, value in (overrides or {}).items():
        name = f"bodies.{morphology}.{key}"
        if key not in fields:
            raise ConfigError(f"{name}: unknown key")
        default = getattr(defaults, key)
        if isinstance(default, tuple):
            if not isinstance(value, list | tuple) or len(value) != len(default):
                raise ConfigError(f"{name}: expected a list of {len(default)} numbers")
            if not all(isinstance(v, int | float) and not isinstance(v, bool) for v in value):
                raise ConfigError(f"{name}: expected numbers")
            value = tuple(float(v) for v in value)
        elif (
            isinstance(default, bool)
            or not isinstance(value, int | float)
            or isinstance(value, bool)
        ):
            raise ConfigError(f"{name}: expected a number, got {value!r}")
        elif isinstance(default, int):
            if int(value) != value:
                raise ConfigError(f"{name}: expected an integer, got {value!r}")
            value = int(value)
        else:
            value = float(value)
        kwargs[key] = value
    params = dataclasses.replace(defaults, **kwargs)
    if params.timestep <= 0 or params.kp <= 0 or params.friction <= 0:
        raise ConfigError(f"bodies.{morphology}: timestep, kp and friction must be positive")
    return params


def params_dict(params: Any) -> dict[str, Any]:
    """Plain JSON of body parameters (for job keys)."""
    return {
        k: list(v) if isinstance(v, tuple) else v for k, v in dataclasses.asdict(params).items()
    }
