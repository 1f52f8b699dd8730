"""MJCF builder for the 18-DOF hexapod (METHOD §3).

A box torso with three legs per side. Each leg has a horizontal coxa joint
(vertical axis: swings the leg fore and aft) at the torso's side, a coxa
link, then two vertical joints (horizontal axes along the body's x axis:
raise and lower the leg) — the femur joint ("leg" target) and the tibia
joint ("knee" target). In the zero pose the coxa and femur point straight
out sideways and the tibia hangs straight down. Every hinge has a position
servo; each foot has a touch sensor.

World frame: z up, the robot faces +x, its left is +y. Leg order (= action
order) is the study's: L front, L middle, L hind, R front, R middle, R hind
(names LF, LM, LH, RF, RM, RH). Actuators follow the action vector: [0:6]
femur ("leg"), [6:12] tibia ("knee"), [12:18] coxa.

Joint sign conventions (``shared/BODIES.md`` conventions 1, 3 and 4; the
hexapod's limb-direction signs are all +1):

* Coxa: mirrored between the sides, so that a positive angle moves the foot
  backward (towards −x) on both sides; with the vertical joints below this
  walks forward at direction +1.
* Femur and tibia: mirrored between the sides, so that a positive angle
  rotates the distal part downward (the femur tip moves down) on both sides.
  Both vertical joints turn the same way, so equal angles move the leg as one
  rigid piece.

Default dimensions and gains follow ``shared/BODIES.md`` (torso 0.5 × 0.2 ×
0.08 m, 2 kg, 3.26 kg in all; coxa 0.05, femur 0.10, tibia 0.15 m; kp 10–15
N·m/rad; foot friction 1.0–1.5). Our measurement of the 18 published
hexapods (60 s, 3 seeds, kp 10/12/15 × friction 1.0/1.5) found every
combination stepping regularly without falls; kp sets the speed (median
forward travel 16–26 m in 60 s), so kp 12 and friction 1.2 sit mid-range.
Turning the tibia the opposite way (``tibia_sign = −1``) keeps all stepping
but only 7 of 18 regularly. Feet slip 0.04–0.14 m/s in stance at body
speeds of 0.2–0.8 m/s: the gait walks rather than skids.
"""

from __future__ import annotations

from dataclasses import dataclass

from coroboree.robot.bodies.mjcf import (
    document,
    foot,
    segment_contacts,
    vec,
)
from coroboree.robot.bodies.sensor import StepSensor

#: Leg names in body (action) order with fore–aft position index (+1 front,
#: 0 middle, −1 hind) and side (+1 left, −1 right).
LEGS: tuple[tuple[str, int, int], ...] = (
    ("LF", +1, +1),
    ("LM", 0, +1),
    ("LH", -1, +1),
    ("RF", +1, -1),
    ("RM", 0, -1),
    ("RH", -1, -1),
)


@dataclass(frozen=True)
class HexapodParams:
    """Physical parameters of the hexapod (SI units).

    Attributes:
        torso_size: full length (x), width (y) and height (z) of the box torso, m.
        torso_mass: torso mass, kg.
        leg_spacing: fore–aft distance between neighbouring coxa joints
            (front and hind legs at ±leg_spacing from the centre), m.
        coxa_length: coxa link length (coxa joint to femur joint), m.
        femur_length: femur length (femur joint to tibia joint), m.
        tibia_length: tibia length (tibia joint to foot centre), m.
        leg_radius: capsule radius of the leg segments, m.
        foot_radius: radius of the spherical foot, m.
        coxa_mass, femur_mass, tibia_mass, foot_mass: segment masses, kg.
        kp: position-servo gain, N·m/rad (same for every joint).
        damping: joint damping, N·m·s/rad.
        armature: joint armature (reflected rotor inertia), kg·m².
        friction: sliding friction coefficient of feet, legs, torso and floor
            (MuJoCo takes the larger of the two geoms'), dimensionless.
        timestep: physics timestep, s; the 15 ms control frame must be a
            whole number of timesteps.
        solref, solimp: MuJoCo's contact softness of every geom (timeconst s,
            damping ratio; impedance d0, d_width, width m, midpoint, power);
            the defaults are MuJoCo's own.
        sensor: the step sensor of the feet (``bodies.sensor.StepSensor``).
        collision: what touches the floor: "all" (every geom) or "feet" (only
            the feet and the torso; leg segments pass through it). The legs
            never touch each other in either mode.
        torque_limit: the largest torque a joint's servo gives, N·m (0: none;
            then kp alone sets it).
        femur_range, tibia_range: (min, max) angle of the vertical joints,
            rad (targets span zero ± 0.5 rad, zero −0.135 … 0.135).
        coxa_range: (min, max) coxa angle, rad (targets ±0.3).
        drop_height: clearance between the feet and the floor in the initial
            (all-zero) pose, m.
        tibia_sign: +1: a positive tibia ("knee") angle turns the same way
            as a positive femur angle (distal part down); −1: the opposite way.
    """

    torso_size: tuple[float, float, float] = (0.5, 0.2, 0.08)
    torso_mass: float = 2.0
    leg_spacing: float = 0.2
    coxa_length: float = 0.05
    femur_length: float = 0.10
    tibia_length: float = 0.15
    leg_radius: float = 0.01
    foot_radius: float = 0.015
    coxa_mass: float = 0.05
    femur_mass: float = 0.08
    tibia_mass: float = 0.07
    foot_mass: float = 0.01
    kp: float = 12.0
    damping: float = 0.3
    armature: float = 0.01
    friction: float = 1.2
    timestep: float = 0.005
    femur_range: tuple[float, float] = (-0.9, 0.9)
    tibia_range: tuple[float, float] = (-0.9, 0.9)
    coxa_range: tuple[float, float] = (-0.6, 0.6)
    drop_height: float = 0.002
    tibia_sign: int = 1
    solref: tuple[float, float] = (0.02, 1.0)
    solimp: tuple[float, float, float, float, float] = (0.9, 0.95, 0.001, 0.5, 2.0)
    sensor: StepSensor = StepSensor()
    collision: str = "all"
    torque_limit: float = 0.0

    @property
    def initial_height(self) -> float:
        """Torso-centre height in the initial pose, m."""
        return self.tibia_length + self.foot_radius + self.drop_height


def _leg(name: str, fx: int, side: int, p: HexapodParams) -> str:
    """One leg as nested MJCF bodies at fore–aft index ``fx``, side ``side`` (+1 left)."""
    half_w = p.torso_size[1] / 2
    r = p.leg_radius
    nc = segment_contacts(p.collision)
    # Coxa about +z on the left, −z on the right: positive moves the foot backward.
    coxa_axis = vec(0, 0, side)
    # Vertical joints about −x on the left, +x on the right: positive moves the tip down.
    vert_axis = vec(-side, 0, 0)
    tibia_axis = vec(-side * p.tibia_sign, 0, 0)
    return f"""
    <body name="{name}_coxa" pos="{vec(fx * p.leg_spacing, side * half_w, 0)}">
      <joint name="{name}_coxa" axis="{coxa_axis}" range="{vec(*p.coxa_range)}"/>
      <geom name="{name}_coxa" type="capsule" size="{r:.6g}"{nc}
            fromto="{vec(0, 0, 0, 0, side * p.coxa_length, 0)}" mass="{p.coxa_mass:.6g}"/>
      <body name="{name}_femur" pos="{vec(0, side * p.coxa_length, 0)}">
        <joint name="{name}_leg" axis="{vert_axis}" range="{vec(*p.femur_range)}"/>
        <geom name="{name}_femur" type="capsule" size="{r:.6g}"{nc}
              fromto="{vec(0, 0, 0, 0, side * p.femur_length, 0)}" mass="{p.femur_mass:.6g}"/>
        <body name="{name}_tibia" pos="{vec(0, side * p.femur_length, 0)}">
          <joint name="{name}_knee" axis="{tibia_axis}" range="{vec(*p.tibia_range)}"/>
          <geom name="{name}_tibia" type="capsule" size="{r:.6g}"{nc}
                fromto="{vec(0, 0, 0, 0, 0, -p.tibia_length)}" mass="{p.tibia_mass:.6g}"/>{foot(name, p, -p.tibia_length)}
        </body>
      </body>
    </body>"""


def build_hexapod(params: HexapodParams = HexapodParams()) -> str:  # noqa: B008 (frozen, immutable default)
    """Return the MJCF XML of the hexapod described by ``params``.

    Names: torso body ``torso`` (free joint ``root``); per leg ``{leg}_leg``
    (femur), ``{leg}_knee`` (tibia) and ``{leg}_coxa`` joints and actuators,
    ``{leg}_foot`` site and touch sensor, for leg in LF, LM, LH, RF, RM, RH.
    Actuator order matches the action vector: all femur, all tibia, all coxa.
    """
    p = params
    legs = "".join(_leg(name, fx, side, p) for name, fx, side in LEGS)
    names = [name for name, _, _ in LEGS]
    return document(
        "hexapod",
        p,
        legs,
        names,
        (("leg", p.femur_range), ("knee", p.tibia_range), ("coxa", p.coxa_range)),
    )
