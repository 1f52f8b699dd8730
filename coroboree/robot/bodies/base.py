"""What every body offers the episode loop, and the observation vector's layout.

A body takes joint targets in the controller's body order, advances one
15 ms frame, and fills an observation vector:

    [SIDE_TILT, FRONT_TILT]  rad, the tilt feedback given to the controller
    HEIGHT                   torso height, m (the episode normalises it)
    HEADING                  yaw of the forward vector, rad
    POS_X, POS_Y             torso position in the world plane, m
    READINGS: READINGS + m   each foot's touch reading (N; 1.0 / 0.0 for the stand-in)
    READINGS + m: + 2m       each foot's lowest point above the floor, m

Step events (swing-to-stance transitions) come from the readings through the
body's :class:`~coroboree.robot.bodies.sensor.StepSensor` (``sim.episode.StepDetector``).
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from coroboree.robot.bodies.sensor import StepSensor

SIDE_TILT = 0
FRONT_TILT = 1
HEIGHT = 2
HEADING = 3
POS_X = 4
POS_Y = 5
READINGS = 6


class Body(Protocol):
    """The interface of the MuJoCo bodies and of the kinematic stand-in."""

    morphology: str
    n_limbs: int
    obs_size: int
    standing_height: float
    sensor: StepSensor

    def reset(self) -> None: ...

    def set_targets(self, actions: np.ndarray) -> None: ...

    def advance(self) -> None: ...

    def read(self, obs: np.ndarray) -> None: ...

    def unstable(self) -> bool: ...

    def instability(self) -> str:
        """Why ``unstable()`` holds, in one line (e.g. the MuJoCo warning)."""
        ...

    def warning_counts(self) -> dict[str, int]:
        """The physics engine's warnings since ``reset``, name → count (only those raised)."""
        ...


class BodyParams(Protocol):
    """What the quadruped's and the hexapod's parameters (``QuadrupedParams``,
    ``HexapodParams``: frozen dataclasses, SI units) have in common: the torso, the feet, the
    servos, the physics and contact settings and the step sensor; each adds its legs'
    geometry. ``registry.body_params`` makes one from a morphology's name."""

    @property
    def torso_size(self) -> tuple[float, float, float]: ...  # m

    @property
    def torso_mass(self) -> float: ...  # kg

    @property
    def leg_radius(self) -> float: ...  # m

    @property
    def foot_radius(self) -> float: ...  # m

    @property
    def foot_mass(self) -> float: ...  # kg

    @property
    def kp(self) -> float: ...  # N·m/rad

    @property
    def damping(self) -> float: ...  # N·m·s/rad

    @property
    def armature(self) -> float: ...  # kg·m²

    @property
    def friction(self) -> float: ...

    @property
    def timestep(self) -> float: ...  # s

    @property
    def drop_height(self) -> float: ...  # m

    @property
    def solref(self) -> tuple[float, float]: ...

    @property
    def solimp(self) -> tuple[float, float, float, float, float]: ...

    @property
    def sensor(self) -> StepSensor: ...

    @property
    def collision(self) -> str: ...

    @property
    def torque_limit(self) -> float: ...  # N·m, 0: none

    @property
    def initial_height(self) -> float: ...  # m, the torso centre in the initial pose
