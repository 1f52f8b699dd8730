"""Body parameters from a config's ``[bodies.quad]`` / ``[bodies.hex]`` overrides, and back to JSON.

Overrides name fields of ``QuadrupedParams`` / ``HexapodParams``; the step
sensor is a table of its own, ``[bodies.hex.sensor]``, with the fields of
``bodies.sensor.StepSensor``. Every value is checked (type, finiteness,
range) and a bad one is a ConfigError naming its key.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from typing import Any

from coroboree.errors import ConfigError
from coroboree.robot.bodies.base import BodyParams
from coroboree.robot.bodies.hexapod import HexapodParams
from coroboree.robot.bodies.mjcf import COLLISION_MODES
from coroboree.robot.bodies.quadruped import QuadrupedParams
from coroboree.robot.bodies.sensor import StepSensor

PARAM_TYPES: dict[str, type] = {"quad": QuadrupedParams, "hex": HexapodParams}


def _number(name: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ConfigError(f"{name}: expected a number, got {value!r}")
    if not math.isfinite(value):
        raise ConfigError(f"{name}: expected a finite number, got {value!r}")
    return float(value)


def _value(name: str, default: Any, value: Any) -> Any:
    """``value`` coerced to the type of ``default`` (a field's default), or a ConfigError."""
    if isinstance(default, str):
        if not isinstance(value, str):
            raise ConfigError(f"{name}: expected a string, got {value!r}")
        return value
    if isinstance(default, tuple):
        if not isinstance(value, list | tuple) or len(value) != len(default):
            raise ConfigError(f"{name}: expected a list of {len(default)} numbers")
        return tuple(_number(name, v) for v in value)
    number = _number(name, value)
    if isinstance(default, int):
        if int(number) != number:
            raise ConfigError(f"{name}: expected an integer, got {value!r}")
        return int(number)
    return number


def _replace(cls: type, defaults: Any, overrides: Mapping[str, Any], prefix: str) -> dict:
    fields = {f.name for f in dataclasses.fields(cls)}
    kwargs = {}
    for key, value in overrides.items():
        name = f"{prefix}.{key}"
        if key not in fields:
            raise ConfigError(f"{name}: unknown key")
        default = getattr(defaults, key)
        if isinstance(default, StepSensor):
            if not isinstance(value, Mapping):
                raise ConfigError(f"{name}: expected a table [{name}]")
            try:
                kwargs[key] = StepSensor(**_replace(StepSensor, default, value, name))
            except ValueError as exc:
                raise ConfigError(f"{prefix}.{exc}") from None
        else:
            kwargs[key] = _value(name, default, value)
    return kwargs


def body_params(morphology: str, overrides: Mapping[str, Any] | None = None) -> BodyParams:
    """The body parameters of ``morphology`` with ``overrides`` applied (validated)."""
    if morphology not in PARAM_TYPES:
        raise ConfigError(f"bodies.{morphology}: unknown morphology; expected quad or hex")
    cls = PARAM_TYPES[morphology]
    defaults = cls()
    kwargs = _replace(cls, defaults, overrides or {}, f"bodies.{morphology}")
    params = dataclasses.replace(defaults, **kwargs)
    if params.timestep <= 0 or params.kp <= 0 or params.friction <= 0:
        raise ConfigError(f"bodies.{morphology}: timestep, kp and friction must be positive")
    if any(v <= 0 for v in params.solref[:1]) or not all(0 < v < 1 for v in params.solimp[:2]):
        raise ConfigError(
            f"bodies.{morphology}: solref's time constant must be positive and solimp's first two values in (0, 1)"
        )
    if params.torque_limit < 0:
        raise ConfigError(
            f"bodies.{morphology}.torque_limit: must be 0 (none) or a positive torque, N·m"
        )
    if params.collision not in COLLISION_MODES:
        raise ConfigError(
            f"bodies.{morphology}.collision: expected one of {', '.join(COLLISION_MODES)}, got {params.collision!r}"
        )
    return params


#: Body fields added after job keys first held body parameters, with the value that
#: reproduces the bodies from before: at that value a field is left out of the key, so
#: every result computed before it existed keeps its key (and stays valid).
KEY_NEUTRAL: dict[str, Any] = {"collision": "all", "torque_limit": 0.0}


def params_dict(params: BodyParams, neutral: bool = False) -> dict[str, Any]:
    """Plain JSON of body parameters (for job keys); the sensor as a nested table. Fields of
    ``KEY_NEUTRAL`` at their neutral value are left out, unless ``neutral`` (every field: what
    a search over the fields reads)."""

    def plain(v: Any) -> Any:
        if isinstance(v, tuple):
            return list(v)
        if isinstance(v, dict):
            return {k: plain(x) for k, x in v.items()}
        return v

    return {
        k: plain(v)
        for k, v in dataclasses.asdict(params).items()
        if neutral or not (k in KEY_NEUTRAL and v == KEY_NEUTRAL[k])
    }


def body_from_key(morphology: str, body: Mapping[str, Any]) -> BodyParams:
    """The body parameters a job's ``params_dict`` describes (a field left out is neutral)."""
    return body_params(morphology, {**KEY_NEUTRAL, **body})


def physical(params: BodyParams) -> BodyParams:
    """The parameters with the default sensor: what the MuJoCo model is built from."""
    return dataclasses.replace(params, sensor=StepSensor())


def space_parameter(morphology: str, name: str, value: float) -> dict[str, Any]:
    """The body overrides that set one calibration parameter to ``value`` (checked).

    name: a body field (``kp``), a tuple field's element (``solref.0``) or a
    step-sensor field (``sensor.impact_force``); integer fields are rounded.
    """
    cls = PARAM_TYPES[morphology]
    defaults = cls()
    head, _, tail = name.partition(".")
    fields = {f.name for f in dataclasses.fields(cls)}
    if head not in fields:
        raise ConfigError(f"not a parameter of the {morphology} body")
    default = getattr(defaults, head)
    if isinstance(default, StepSensor):
        sensor_fields = {f.name: getattr(default, f.name) for f in dataclasses.fields(StepSensor)}
        if tail not in sensor_fields or isinstance(sensor_fields[tail], str):
            raise ConfigError(f"not a numeric parameter of the step sensor ({tail!r})")
        v = int(round(value)) if isinstance(sensor_fields[tail], int) else float(value)
        return {"sensor": {tail: v}}
    if isinstance(default, tuple):
        if not tail.isdigit() or int(tail) >= len(default):
            raise ConfigError(f"{head} has {len(default)} elements: name one as {head}.0 …")
        return {head: {int(tail): float(value)}}
    if tail or isinstance(default, str):
        raise ConfigError(f"not a numeric parameter of the {morphology} body")
    return {head: int(round(value)) if isinstance(default, int) else float(value)}


def overrides_from(morphology: str, values: Mapping[str, float]) -> dict[str, Any]:
    """Body overrides (as ``[bodies.<m>]`` takes them) setting every named parameter."""
    defaults = PARAM_TYPES[morphology]()
    out: dict[str, Any] = {}
    for name, value in sorted(values.items()):
        for key, v in space_parameter(morphology, name, value).items():
            if key == "sensor":
                out.setdefault("sensor", {}).update(v)
            elif isinstance(v, dict):
                current = list(out.get(key, getattr(defaults, key)))
                for i, x in v.items():
                    current[i] = x
                out[key] = current
            else:
                out[key] = v
    return out
