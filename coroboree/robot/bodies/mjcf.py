"""The parts of MJCF both bodies share: the document, floor, light, actuators and sensors."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from coroboree.robot.bodies.base import BodyParams


def vec(*values: float) -> str:
    """Numbers as an MJCF attribute value."""
    return " ".join(f"{v:.6g}" for v in values)


def position_actuators(
    legs: Sequence[str],
    joints: Sequence[tuple[str, tuple[float, float]]],
    kp: float,
    torque_limit: float = 0.0,
) -> str:
    """One position servo per joint, grouped by joint (all legs of the first joint, then the next…);
    ``torque_limit`` > 0 caps each servo's torque at ± that many N·m (0: no cap)."""
    cap = (
        f' forcelimited="true" forcerange="{vec(-torque_limit, torque_limit)}"'
        if torque_limit > 0
        else ""
    )
    return "".join(
        f'\n    <position name="{leg}_{joint}" joint="{leg}_{joint}" kp="{kp:.6g}" ctrlrange="{vec(*rng)}"{cap}/>'
        for joint, rng in joints
        for leg in legs
    )


#: What touches the floor: every geom ("all"), or only the feet and the torso ("feet").
COLLISION_MODES = ("all", "feet")


def segment_contacts(collision: str) -> str:
    """MJCF attributes of a leg segment's geom (not a foot): none with ``"all"``; with
    ``"feet"`` contype/conaffinity 0, so that MuJoCo's broad phase skips it."""
    if collision not in COLLISION_MODES:
        raise ValueError(f"collision must be one of {COLLISION_MODES}, got {collision!r}")
    return "" if collision == "all" else ' contype="0" conaffinity="0"'


def touch_sensors(legs: Sequence[str]) -> str:
    """One touch sensor per foot site ``{leg}_foot``."""
    return "".join(f'\n    <touch name="{leg}_foot" site="{leg}_foot"/>' for leg in legs)


def foot(name: str, p: BodyParams, z: float) -> str:
    """A foot at ``z`` (m) below its segment's origin: the sphere and its touch site."""
    return f"""
          <geom name="{name}_foot" type="sphere" size="{p.foot_radius:.6g}"
                pos="{vec(0, 0, z)}" mass="{p.foot_mass:.6g}"/>
          <site name="{name}_foot" type="sphere" size="{1.5 * p.foot_radius:.6g}"
                pos="{vec(0, 0, z)}"/>"""


def document(
    model: str,
    p: BodyParams,
    legs: str,
    names: Sequence[str],
    joints: Sequence[tuple[str, tuple[float, float]]],
) -> str:
    """A complete MJCF model of body ``p``: options, defaults, a lit checker floor, the torso
    with its ``legs`` (MJCF bodies named by leg ``names``), one position servo per leg and
    joint (``joints``: suffix and range, in action order) and a touch sensor per foot."""
    sx, sy, sz = (s / 2 for s in p.torso_size)
    fr = f"{p.friction:.6g} 0.005 0.0001"
    actuators = position_actuators(names, joints, p.kp, p.torque_limit)
    return f"""<mujoco model="{model}">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{p.timestep:.6g}" integrator="implicitfast"/>
  <visual>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.6 0.6 0.6"/>
  </visual>
  <asset>
    <texture name="grid" type="2d" builtin="checker" width="256" height="256"
             rgb1="0.32 0.36 0.40" rgb2="0.24 0.27 0.30"/>
    <material name="floor" texture="grid" texrepeat="400 400"/>
    <material name="torso" rgba="0.85 0.45 0.15 1"/>
    <material name="limb" rgba="0.75 0.75 0.78 1"/>
  </asset>
  <default>
    <joint type="hinge" damping="{p.damping:.6g}" armature="{p.armature:.6g}"/>
    <geom contype="2" conaffinity="1" condim="3" friction="{fr}" material="limb"
          solref="{vec(*p.solref)}" solimp="{vec(*p.solimp)}"/>
    <position ctrllimited="true"/>
  </default>
  <worldbody>
    <light name="sun" directional="true" pos="0 0 5" dir="0.2 0.3 -1"/>
    <geom name="floor" type="plane" size="100 100 0.1" contype="1" conaffinity="1"
          friction="{fr}" material="floor"/>
    <body name="torso" pos="{vec(0.0, 0.0, p.initial_height)}">
      <freejoint name="root"/>
      <geom name="torso" type="box" size="{vec(sx, sy, sz)}" mass="{p.torso_mass:.6g}" material="torso"/>{legs}
    </body>
  </worldbody>
  <actuator>{actuators}
  </actuator>
  <sensor>{touch_sensors(names)}
  </sensor>
</mujoco>
"""
