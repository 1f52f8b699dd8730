"""MJCF builder for the short-legged quadruped (METHOD §3).

A box torso with four legs. Each leg has three hinges: a lateral hip joint
(axis along the body's forward x axis, driven to the constant ``hip_zero``),
an upper-leg pitch joint and a knee pitch joint (both about the body's
lateral y axis, driven by the CPG). Every hinge has a position servo; each
foot has a touch sensor.

World frame: z up, the robot faces +x, its left is +y. Leg order (= actuator
order within each joint group, = action order) is the study's body order
RF, LF, RH, LH. Actuators are listed as the action vector is laid out:
[0:4] upper, [4:8] knee, [8:12] hip.

Joint sign conventions (``shared/BODIES.md`` conventions 2 and 5):

* Upper and knee (defaults ``upper_sign = knee_sign = −1``): a positive
  angle swings the distal segment backward (foot towards −x), as a positive
  hexapod coxa angle does. The controller negates the upper and knee targets
  of the right legs (the study's limb-direction signs), so the right legs'
  pitch axes are flipped: the same controller value moves every foot the
  same way in the world. With the decoded zero angles (upper 0 … 0.5, knee
  −0.8 … 0) the knee points backward. Measured on the 36 published robots:
  with −1 15 of 18 quadrupeds walk towards +x (the study's forward), with +1
  only 5 (the gait is otherwise a fore–aft mirror image); mixed signs make
  17 of 18 collapse.
* Hip (lateral): mirrored between the sides so that a negative angle moves
  the foot outward (away from the body's mid-line) on both sides; the
  decoded ``hip_zero`` (−0.03 … −0.3 rad) therefore splays the legs.

Default dimensions and gains are the ones ``shared/BODIES.md`` reports as
known good on the prototype (torso 0.4 × 0.2 × 0.08 m, 6 kg; 0.1 + 0.1 m
legs; kp 10 N·m/rad; foot friction 1.5) and that our own measurement of the
18 published quadrupeds (60 s, 3 seeds) confirmed: of kp 6/8/10/14 ×
friction 1.0/1.5/2.0, kp 10 with friction 1.5 gave the most regular gaits
with the fewest falls; stiffer servos flip the body over (the upper and knee
targets swing ±1 rad at 2–5 Hz). Hips at the torso's ends (``hip_x`` 0.19 m
rather than 0.13–0.17) halve the nose-over falls and double the travel;
torso mass 4/6/8 kg, hip offset 0.02–0.06 m and foot radius 0.015–0.02 m
matter little.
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

#: Leg names in body (action) order, with fore–aft and lateral signs.
LEGS: tuple[tuple[str, int, int], ...] = (
    ("RF", +1, -1),
    ("LF", +1, +1),
    ("RH", -1, -1),
    ("LH", -1, +1),
)


@dataclass(frozen=True)
class QuadrupedParams:
    """Physical parameters of the quadruped (SI units).

    Attributes:
        torso_size: full length (x), width (y) and height (z) of the box torso, m.
        torso_mass: torso mass, kg.
        hip_x: fore–aft distance of the front and hind hip joints from the
            torso centre, m.
        hip_offset: length of the short lateral hip link from the lateral hip
            joint (at the torso's side) outward to the upper-leg pitch joint, m.
        upper_length: upper-leg segment length (pitch joint to knee), m.
        lower_length: lower-leg segment length (knee to foot centre), m.
        leg_radius: capsule radius of the leg segments, m.
        foot_radius: radius of the spherical foot, m.
        hip_mass, upper_mass, lower_mass, foot_mass: segment masses, kg.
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
        upper_range: (min, max) upper-leg joint angle, rad. Controller
            targets span leg_zero ± 1 rad (leg_zero 0 … 0.5), plus the 0.015
            rad direction offset.
        knee_range: (min, max) knee joint angle, rad (targets knee_zero ± 1,
            knee_zero −0.8 … 0).
        hip_range: (min, max) lateral hip joint angle, rad (targets −0.3 … 0).
        drop_height: clearance between the feet and the floor in the initial
            pose (all joints at 0, legs straight down), m.
        upper_sign: −1 (default): a positive upper-leg angle swings the foot
            backward (−x); +1: forward. Right legs are mirrored, so this holds
            for every leg once the controller's right-leg negation is applied.
        knee_sign: the same for the knee (−1: positive swings the foot backward).
    """

    torso_size: tuple[float, float, float] = (0.4, 0.2, 0.08)
    torso_mass: float = 6.0
    hip_x: float = 0.19
    hip_offset: float = 0.04
    upper_length: float = 0.1
    lower_length: float = 0.1
    leg_radius: float = 0.012
    foot_radius: float = 0.02
    hip_mass: float = 0.05
    upper_mass: float = 0.1
    lower_mass: float = 0.08
    foot_mass: float = 0.02
    kp: float = 10.0
    damping: float = 0.3
    armature: float = 0.01
    friction: float = 1.5
    timestep: float = 0.005
    upper_range: tuple[float, float] = (-1.6, 1.6)
    knee_range: tuple[float, float] = (-2.0, 2.0)
    hip_range: tuple[float, float] = (-0.6, 0.6)
    drop_height: float = 0.002
    upper_sign: int = -1
    knee_sign: int = -1
    solref: tuple[float, float] = (0.02, 1.0)
    solimp: tuple[float, float, float, float, float] = (0.9, 0.95, 0.001, 0.5, 2.0)
    sensor: StepSensor = StepSensor()
    collision: str = "all"
    torque_limit: float = 0.0

    @property
    def leg_drop(self) -> float:
        """Vertical distance from the hip joints to the bottom of a straight leg, m."""
        return self.upper_length + self.lower_length + self.foot_radius

    @property
    def initial_height(self) -> float:
        """Torso-centre height in the initial pose, m."""
        return self.leg_drop + self.drop_height


def _leg(name: str, fx: int, side: int, p: QuadrupedParams) -> str:
    """One leg as nested MJCF bodies. ``fx`` = +1 front / −1 hind, ``side`` = +1 left / −1 right."""
    half_w = p.torso_size[1] / 2
    # Left legs: pitch axis −y·sign; with sign −1 (+y) a positive angle swings the foot
    # to −x. Right legs flipped, undoing the controller's right-leg negation.
    upper_axis = vec(0, -side * p.upper_sign, 0)
    knee_axis = vec(0, -side * p.knee_sign, 0)
    # Lateral hip: negative angle moves the foot outward on both sides.
    lateral = vec(-side, 0, 0)
    r = p.leg_radius
    nc = segment_contacts(p.collision)
    return f"""
    <body name="{name}_hip" pos="{vec(fx * p.hip_x, side * half_w, 0)}">
      <joint name="{name}_hip" axis="{lateral}" range="{vec(*p.hip_range)}"/>
      <geom name="{name}_hip" type="capsule" size="{r:.6g}"{nc}
            fromto="{vec(0, 0, 0, 0, side * p.hip_offset, 0)}" mass="{p.hip_mass:.6g}"/>
      <body name="{name}_upper" pos="{vec(0, side * p.hip_offset, 0)}">
        <joint name="{name}_upper" axis="{upper_axis}" range="{vec(*p.upper_range)}"/>
        <geom name="{name}_upper" type="capsule" size="{r:.6g}"{nc}
              fromto="{vec(0, 0, 0, 0, 0, -p.upper_length)}" mass="{p.upper_mass:.6g}"/>
        <body name="{name}_lower" pos="{vec(0, 0, -p.upper_length)}">
          <joint name="{name}_knee" axis="{knee_axis}" range="{vec(*p.knee_range)}"/>
          <geom name="{name}_lower" type="capsule" size="{r:.6g}"{nc}
                fromto="{vec(0, 0, 0, 0, 0, -p.lower_length)}" mass="{p.lower_mass:.6g}"/>{foot(name, p, -p.lower_length)}
        </body>
      </body>
    </body>"""


def build_quadruped(params: QuadrupedParams = QuadrupedParams()) -> str:  # noqa: B008 (frozen, immutable default)
    """Return the MJCF XML of the quadruped described by ``params``.

    Names: torso body ``torso`` (free joint ``root``); per leg ``{leg}_hip``,
    ``{leg}_upper``, ``{leg}_knee`` joints and actuators, ``{leg}_foot`` site
    and touch sensor, for leg in RF, LF, RH, LH. Actuator order matches the
    action vector: all upper, then all knee, then all hip joints.
    """
    p = params
    legs = "".join(_leg(name, fx, side, p) for name, fx, side in LEGS)
    names = [name for name, _, _ in LEGS]
    return document(
        "quadruped",
        p,
        legs,
        names,
        (("upper", p.upper_range), ("knee", p.knee_range), ("hip", p.hip_range)),
    )
