"""A MuJoCo body behind the controller ↔ physics frame interface (METHOD §0, §3).

``MujocoBody("quad")`` / ``MujocoBody("hex")`` compiles the MJCF of the
quadruped or hexapod once per process per (morphology, params) and gives each
instance its own ``MjData``. Per 15 ms frame the episode loop calls
``set_targets(actions)`` → ``advance()`` (``n_substeps`` physics steps) →
``read(obs)``.

Observation vector (``obs_size = 6 + 2·n_limbs``, float64):

====  ==========================================================================
[0]   side tilt (≈ rad): z component of the torso's left (+y body) axis;
      positive when the right side is down.
[1]   front tilt (≈ rad): z component of the torso's forward (+x body) axis;
      positive when the nose is up.
[2]   torso-centre height above the floor, m.
[3]   heading, rad: atan2 of the forward axis in the world xy plane
      (0 = start direction +x, positive = turned left, counter-clockwise).
[4]   x, [5] y: torso-centre position in the world, m (the robot starts at
      the origin facing +x, so x is forward travel, y sideways travel; +y is
      the robot's initial left).
[6:6+m]  each foot's touch reading in body order: the normal force in the
      foot site's zone, N (the largest over the frame's physics steps with
      ``sensor.sampling = "substep"``).
[6+m:]  each foot's lowest point above the floor (site height − foot
      radius), m (the lowest over the frame's steps with ``"substep"``).
====  ==========================================================================

Which readings are step events is the body's step sensor
(``params.sensor``, :mod:`coroboree.robot.bodies.sensor`).

Tilt convention, taken from the study's code (aszorko/COROBOREES, branch
Paper4, ``CPG/ControllerFuncs.py`` ``Controller.getobs`` and
``CPG/UnityInterfaceBrain.py``): Unity reports the torso's up and forward
unit vectors in its frame (x right, y up, z forward);
side tilt = up_x·fwd_z − up_z·fwd_x and front tilt = fwd_y. Mapped to our
right-handed z-up frame (Unity x → −y, y → z, z → x) the side tilt becomes
(up × fwd)_z = the z component of the body's left axis, and the front tilt
the z component of the forward axis. They are sines of the roll and pitch
angles, not angles; at the tilts that occur (< 0.1 rad) the difference is
below 0.2 %. The study's own heading, atan2(fwd_x, fwd_z) in Unity, is
positive for a right turn; ours is the usual counter-clockwise yaw.

Timing: ``read`` takes position and orientation from ``qpos`` (the state
after the last physics step) and the foot contacts from the touch sensors,
which MuJoCo evaluates at the start of the last physics step (5 ms earlier).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, NamedTuple

import mujoco
import numpy as np

from coroboree.robot.bodies import kernels
from coroboree.robot.bodies.base import BodyParams
from coroboree.robot.bodies.hexapod import LEGS as HEX_LEGS
from coroboree.robot.bodies.hexapod import HexapodParams, build_hexapod
from coroboree.robot.bodies.quadruped import LEGS as QUAD_LEGS
from coroboree.robot.bodies.quadruped import QuadrupedParams, build_quadruped
from coroboree.robot.bodies.registry import physical
from coroboree.robot.control.params import FRAME_SECONDS

#: Seconds of physics with all targets at 0 used to find the standing height.
SETTLE_SECONDS = 2.0

#: Torso flipped (up axis pointing below horizontal) or sunk below this share
#: of the standing height counts as a fall (``fallen``).
FALL_HEIGHT_FRACTION = 0.5


#: MuJoCo's warnings that mean it found a bad state and reset the data itself.
BAD_STATE_WARNINGS = np.array(
    [
        int(mujoco.mjtWarning.mjWARN_BADQPOS),
        int(mujoco.mjtWarning.mjWARN_BADQVEL),
        int(mujoco.mjtWarning.mjWARN_BADQACC),
    ],
    dtype=np.int64,
)


def _silence_mujoco_log() -> None:
    """Turn off MuJoCo's own log: by default it prints every warning and appends it to
    ``MUJOCO_LOG.TXT`` in the working directory. Its warnings still reach us, per episode,
    through each ``MjData``'s warning counters (``MujocoBody.warning_counts``,
    ``MujocoBody.instability``); its errors still raise ``mujoco.FatalError``."""
    config_type = getattr(mujoco, "MjLogConfig", None)
    if config_type is not None:  # MuJoCo >= 3.10: the default log handler's settings
        config = config_type.get()
        config.logto_file = False
        config.logto_console = False
        config.set()
    else:  # older MuJoCo: a user warning callback replaces the default printing
        mujoco.set_mju_user_warning(_ignore_warning)


def _ignore_warning(message: str) -> None:
    """The warning callback of older MuJoCo versions: the counters carry the warning."""


_silence_mujoco_log()


def warning_text(warning: int, info: int) -> str:
    """MuJoCo's own text for a warning, without its closing "The simulation is unstable." and
    full stop, e.g. "Nan, Inf or huge value in QACC at DOF 3"."""
    text = mujoco.mju_warningText(int(warning), int(info)).strip()
    text = text.removesuffix("The simulation is unstable.").strip()
    return text.removesuffix(".")


class MujocoArrays(NamedTuple):
    """What the compiled episode loop reads and writes of one body (views into its MjData).

    model_ptr, data_ptr: the C addresses of ``mjModel`` and ``mjData`` for
    ``mj_step``; qpos, qvel, sensordata, ctrl, site_xpos: MjData's arrays;
    qpos_adr: the free joint's qpos address; touch_adr: touch-sensor
    addresses and foot_site: foot site ids, body order; foot_radius (m);
    substep: whether the feet are sampled every physics step;
    n_substeps: physics steps per frame; warnings: the counts of MuJoCo's warnings (a view into MjData, int32);
    bad_warnings: the indices of the bad-state warnings among them.
    """

    model_ptr: int
    data_ptr: int
    n_substeps: int
    qpos: np.ndarray
    qvel: np.ndarray
    sensordata: np.ndarray
    ctrl: np.ndarray
    qpos_adr: int
    touch_adr: np.ndarray
    warnings: np.ndarray
    bad_warnings: np.ndarray
    site_xpos: np.ndarray
    foot_site: np.ndarray
    foot_radius: float
    substep: bool


@dataclass(frozen=True)
class _BodyKind:
    n_limbs: int
    legs: tuple[str, ...]
    joints: tuple[str, str, str]  # joint-name suffixes in action order
    params_type: type
    build: Any


_KINDS: dict[str, _BodyKind] = {
    "quad": _BodyKind(
        4,
        tuple(n for n, _, _ in QUAD_LEGS),
        ("upper", "knee", "hip"),
        QuadrupedParams,
        build_quadruped,
    ),
    "hex": _BodyKind(
        6, tuple(n for n, _, _ in HEX_LEGS), ("leg", "knee", "coxa"), HexapodParams, build_hexapod
    ),
}

# (morphology, params) -> (MjModel, standing height); one compile per process.
_MODEL_CACHE: dict[tuple[str, Any], tuple[mujoco.MjModel, list[float]]] = {}


def substeps_per_frame(timestep: float, frame: float = FRAME_SECONDS) -> int:
    """Number of physics steps per control frame; ValueError unless it is whole."""
    if timestep <= 0:
        raise ValueError(f"timestep must be positive, got {timestep}")
    n = round(frame / timestep)
    if n == 0 or abs(n * timestep - frame) > 1e-9 * frame:
        raise ValueError(
            f"the {frame} s control frame is not a whole number of {timestep} s timesteps"
        )
    return n


def _model(morphology: str, params: BodyParams) -> tuple[mujoco.MjModel, list[float]]:
    key = (morphology, physical(params))  # the sensor does not change the model
    if key not in _MODEL_CACHE:
        xml = _KINDS[morphology].build(params)
        _MODEL_CACHE[key] = (mujoco.MjModel.from_xml_string(xml), [])
    return _MODEL_CACHE[key]


class MujocoBody:
    """One simulated robot body (own ``MjData``; the ``MjModel`` is shared).

    Attributes:
        morphology: "quad" or "hex".
        n_limbs: number of legs m; the action vector has 3m entries.
        n_substeps: physics steps per 15 ms frame.
        obs_size: length of the observation vector, 6 + m.
        model, data: the MuJoCo model (shared, do not modify) and data.
        params: the QuadrupedParams / HexapodParams the model was built from.
        qpos_adr: qpos address of the free joint (x, y, z, qw, qx, qy, qz).
        touch_adr: sensordata address of each foot's touch sensor, body order.
        initial_qpos: qpos after ``reset`` (MuJoCo's qpos0).
        standing_height: torso-centre height at rest after ``SETTLE_SECONDS``
            with every joint target at 0 (the neutral pose), m. Used to
            normalise height. Default bodies: quadruped 0.215 m, hexapod
            0.161 m; while walking the torso rides at 0.9–1.0 (quadruped)
            and 1.1–1.2 (hexapod) of it.
    """

    def __init__(self, morphology: str, params: BodyParams | None = None) -> None:
        if morphology not in _KINDS:
            raise ValueError(f"unknown morphology {morphology!r}; expected 'quad' or 'hex'")
        kind = _KINDS[morphology]
        if params is None:
            params = kind.params_type()
        elif not isinstance(params, kind.params_type):
            raise TypeError(
                f"{morphology} body needs {kind.params_type.__name__}, got {type(params).__name__}"
            )
        self.morphology = morphology
        self.params = params
        self.sensor = params.sensor
        self.n_limbs = kind.n_limbs
        self.obs_size = 6 + 2 * self.n_limbs
        self.n_substeps = substeps_per_frame(params.timestep)
        self.model, standing = _model(morphology, params)
        self.data = mujoco.MjData(self.model)
        m = self.model

        # Index look-ups, once.
        self._torso = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "torso")
        root = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "root")
        self.qpos_adr = int(m.jnt_qposadr[root])
        act_names = [f"{leg}_{j}" for j in kind.joints for leg in kind.legs]
        act_ids = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, n) for n in act_names]
        if act_ids != list(range(3 * self.n_limbs)) or m.nu != 3 * self.n_limbs:
            raise RuntimeError(f"actuators are not in action order: {act_ids}")
        self.touch_adr = np.array(
            [
                m.sensor_adr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SENSOR, f"{leg}_foot")]
                for leg in kind.legs
            ],
            dtype=np.int64,
        )
        self.foot_site = np.array(
            [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, f"{leg}_foot") for leg in kind.legs],
            dtype=np.int64,
        )
        self.foot_radius = float(params.foot_radius)
        self._substep = params.sensor.sampling == "substep"
        self._acc = np.zeros(2 * self.n_limbs)
        self._acc_valid = False
        self.joint_qpos_adr = np.array(
            [m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, n)] for n in act_names]
        )
        self.initial_qpos = m.qpos0.copy()
        self._quat = self.data.qpos[self.qpos_adr + 3 : self.qpos_adr + 7]
        self._pos = self.data.qpos[self.qpos_adr : self.qpos_adr + 3]

        if not standing:
            standing.append(self._settle())
        self.standing_height = standing[0]
        self.reset()

    # -- episode interface ------------------------------------------------------------

    def reset(self) -> None:
        """Initial pose: torso at the origin facing +x, legs straight, targets 0; deterministic."""
        mujoco.mj_resetData(self.model, self.data)
        mujoco.mj_forward(self.model, self.data)
        self._acc_valid = False

    def set_targets(self, actions: np.ndarray) -> None:
        """Joint targets (3m,), rad, body order [upper/leg, knee, hip/coxa] → ``data.ctrl``."""
        self.data.ctrl[:] = actions

    def advance(self) -> None:
        """One control frame: ``n_substeps`` physics steps (with ``substep`` sampling, the feet
        are read after each)."""
        if not self._substep:
            mujoco.mj_step(self.model, self.data, nstep=self.n_substeps)
            return
        m, d = self.n_limbs, self.data
        self._acc[:m] = 0.0
        self._acc[m:] = np.inf
        for _ in range(self.n_substeps):
            mujoco.mj_step(self.model, d)
            kernels.accumulate(
                d.sensordata,
                self.touch_adr,
                d.site_xpos,
                self.foot_site,
                self.foot_radius,
                self._acc,
            )
        self._acc_valid = True

    def read(self, obs: np.ndarray) -> None:
        """Fill ``obs`` (length ``obs_size``) with the observation; see the module docstring."""
        d = self.data
        kernels.observe(
            d.qpos,
            self.qpos_adr,
            d.sensordata,
            self.touch_adr,
            d.site_xpos,
            self.foot_site,
            self.foot_radius,
            obs,
        )
        if self._acc_valid:
            obs[6:] = self._acc

    def arrays(self) -> MujocoArrays:
        """This body's arrays and C pointers for the compiled loop (the one place that reads
        the bindings' private ``_address``)."""
        d = self.data
        return MujocoArrays(
            self.model._address,
            d._address,
            self.n_substeps,
            d.qpos,
            d.qvel,
            d.sensordata,
            d.ctrl,
            self.qpos_adr,
            self.touch_adr,
            d.warning.number,
            BAD_STATE_WARNINGS,
            d.site_xpos,
            self.foot_site,
            self.foot_radius,
            self._substep,
        )

    def unstable(self) -> bool:
        """True if the physics went unstable (``bodies.kernels.unstable``: the one rule of both loops)."""
        d = self.data
        return bool(
            kernels.unstable(d.qpos, d.qvel, self.qpos_adr, d.warning.number, BAD_STATE_WARNINGS)
        )

    def warning_counts(self) -> dict[str, int]:
        """How often each of MuJoCo's warnings was raised since the last ``reset``, by its
        ``mjtWarning`` name (e.g. ``{"mjWARN_BADQACC": 1}``); only those raised."""
        w = self.data.warning
        return {
            mujoco.mjtWarning(i).name: int(w[i].number) for i in range(len(w)) if w[i].number > 0
        }

    def instability(self) -> str:
        """Why ``unstable()`` holds, in words: MuJoCo's bad-state warnings (its text with the
        last DOF it named), else the first non-finite qpos or qvel entry, else the torso height."""
        d = self.data
        raised = [
            "MuJoCo warning: " + warning_text(i, d.warning[i].lastinfo)
            for i in BAD_STATE_WARNINGS
            if d.warning[i].number > 0
        ]
        if raised:
            return "; ".join(raised)
        for name, values in (("qpos", d.qpos), ("qvel", d.qvel)):
            bad = np.flatnonzero(~np.isfinite(values))
            if len(bad):
                return f"simulation unstable: non-finite {name}[{bad[0]}]"
        z = float(d.qpos[self.qpos_adr + 2])
        if z < 0.0:
            return f"simulation unstable: torso centre below the floor (z = {z:.3g} m)"
        return "simulation unstable"

    # -- extras -----------------------------------------------------------------------

    def up_z(self) -> float:
        """z component of the torso's up axis (1 upright, < 0 flipped)."""
        _, x, y, _ = self._quat
        return 1.0 - 2.0 * (x * x + y * y)

    def fallen(self) -> bool:
        """Torso flipped (up axis below horizontal) or lower than half the standing height."""
        return self.up_z() < 0.0 or self._pos[2] < FALL_HEIGHT_FRACTION * self.standing_height

    def _settle(self) -> float:
        """Torso height after ``SETTLE_SECONDS`` at rest with all targets 0."""
        self.reset()
        steps = round(SETTLE_SECONDS / self.params.timestep)
        mujoco.mj_step(self.model, self.data, nstep=steps)
        return float(self._pos[2])
