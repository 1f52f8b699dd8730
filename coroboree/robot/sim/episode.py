"""One simulated run: the controller and a body exchanging 15 ms frames.

Per frame t (METHOD Appendix A): read the observation (tilts, contacts →
step events), get the filter input for the frame's two substeps (a given
series, or a callback that sees the step events — the learning protocol),
advance the controller, send its joint targets, advance the body.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from coroboree.errors import CoroError
from coroboree.robot.bodies.base import (
    FRONT_TILT,
    HEADING,
    HEIGHT,
    POS_X,
    POS_Y,
    READINGS,
    SIDE_TILT,
    Body,
)
from coroboree.robot.bodies.sensor import StepSensor, sense
from coroboree.robot.control.controller import Controller
from coroboree.robot.control.params import BURN_IN_SUBSTEPS, FRAME_SECONDS, NEURON_DT
from coroboree.seeds import derive_seed

Feedback = Callable[[int, np.ndarray], tuple[float, float]]


class SimulationError(CoroError):
    """The physics went unstable (a MuJoCo bad-state warning, NaN, or the body fell through the
    floor); the message names the cause, the robot, the stage and the frame."""


class StepDetector:
    """Step events of every foot, frame by frame, by a body's step sensor.

    ``update(readings, heights, t)`` takes one frame's touch readings (N) and
    foot heights (m) and returns the frame's events (the rules of
    :mod:`coroboree.robot.bodies.sensor`); ``contacts`` holds the frame's contact
    flags. Feet count as in contact before the first frame, so a foot
    already down at the start does not step. ``uniforms`` (N, m): the
    episode's uniform numbers of a lossy sensor.
    """

    def __init__(self, n_feet: int, sensor: StepSensor, uniforms: np.ndarray | None = None) -> None:
        self.sensor = sensor
        self._c = sensor.constants()
        self._u = np.zeros((1, n_feet)) if uniforms is None else uniforms
        self._off = np.zeros(n_feet, dtype=np.int64)
        self._pending = np.zeros(n_feet, dtype=np.int64)
        self.contacts = np.zeros(n_feet, dtype=bool)
        self.events = np.zeros(n_feet, dtype=bool)

    def update(self, readings: np.ndarray, heights: np.ndarray, t: int = 0) -> np.ndarray:
        """Feed one frame; returns this frame's events."""
        sense(
            np.asarray(readings, dtype=np.float64),
            np.asarray(heights, dtype=np.float64),
            self._c,
            self._off,
            self._pending,
            self._u[min(t, len(self._u) - 1)],
            self.contacts,
            self.events,
        )
        return self.events


@dataclass(frozen=True)
class Trajectory:
    """Arrays of one episode (N frames, m limbs; body order for feet and targets).

    events, contacts: (N, m) bool; motor: (N, m) complex, relu(A) + i·relu(B)
    of each limb's motor neurons at the end of the frame; filter_out (N, m)
    the filter's output to the CPG in the frame's last substep; filter_input
    (N, 2) the two substeps' input; actions (N, 3m) joint targets (rad);
    height (N,) normalised by the standing height; side_tilt, front_tilt,
    heading (N,) rad; x, y (N,) m. mujoco_warnings: how often each of MuJoCo's
    warnings was raised in the episode (``mjtWarning`` name → count, only those
    raised; empty for a clean run): the warnings that do not make an episode
    unstable end up here instead of in MuJoCo's log file.
    """

    events: np.ndarray
    contacts: np.ndarray
    motor: np.ndarray
    filter_out: np.ndarray
    filter_input: np.ndarray
    actions: np.ndarray
    height: np.ndarray
    side_tilt: np.ndarray
    front_tilt: np.ndarray
    heading: np.ndarray
    x: np.ndarray
    y: np.ndarray
    mujoco_warnings: dict[str, int] = field(default_factory=dict)

    @property
    def n_frames(self) -> int:
        return len(self.height)

    def impulses(self, amplitude: float = 50.0) -> np.ndarray:
        """z_raw: amplitude × number of feet with a step event, per frame."""
        return amplitude * self.events.sum(axis=1).astype(np.float64)

    def travel(self, start: int = 0, stop: int | None = None) -> tuple[float, float]:
        """(forward, sideways) displacement in m between two frames, along the heading at ``start``."""
        stop = self.n_frames - 1 if stop is None else stop
        dx, dy = self.x[stop] - self.x[start], self.y[stop] - self.y[start]
        h = self.heading[start]
        return float(dx * np.cos(h) + dy * np.sin(h)), float(-dx * np.sin(h) + dy * np.cos(h))

    def speed(self) -> np.ndarray:
        """Speed per frame, m/s (the first frame repeats the second)."""
        v = np.hypot(np.diff(self.x), np.diff(self.y)) / FRAME_SECONDS
        return np.concatenate([v[:1], v]) if len(v) else np.zeros(self.n_frames)

    def turning(self) -> np.ndarray:
        """Turning rate per frame, rad/s (positive = counter-clockwise)."""
        w = np.diff(np.unwrap(self.heading)) / FRAME_SECONDS
        return np.concatenate([w[:1], w]) if len(w) else np.zeros(self.n_frames)


def _schedule(value: float | np.ndarray, n: int, name: str) -> np.ndarray:
    arr = np.asarray(value, dtype=np.float64)
    if arr.ndim == 0:
        return np.full(n, float(arr))
    if arr.shape != (n,):
        raise ValueError(f"{name} schedule has shape {arr.shape}, expected ({n},)")
    return arr


ENGINES = ("auto", "python", "compiled")

#: An episode's stage name, or its stages as (first frame, name) pairs in frame order.
StageNames = str | Sequence[tuple[int, str]]


def stage_at(stage: StageNames, frame: int) -> str:
    """The name of the stage ``frame`` belongs to ("" when none is given)."""
    if isinstance(stage, str):
        return stage
    name = ""
    for first, label in stage:
        if frame >= first:
            name = label
    return name


def unstable_message(reason: str, label: str, stage: StageNames, frame: int) -> str:
    """The one line of a SimulationError: the cause, then robot, stage and frame."""
    name = stage_at(stage, frame)
    where = f"robot {label}" + (f", stage {name}" if name else "") + f", frame {frame}"
    return f"{reason} ({where})"


def compiled_supported(controller: Controller, body: Body, feedback: Feedback | None) -> bool:
    """Whether the compiled loop can run this episode (MuJoCo body, numba controller, LIF or no feedback)."""
    from coroboree.robot.bodies.mujoco_body import MujocoBody
    from coroboree.robot.control.lif import LIFFeedback
    from coroboree.robot.sim.compiled import mj_step_function

    return (
        controller.backend == "numba"
        and isinstance(body, MujocoBody)
        and (feedback is None or isinstance(feedback, LIFFeedback))
        and mj_step_function() is not None
    )


def run_episode(
    controller: Controller,
    body: Body,
    n_frames: int,
    *,
    seed: int,
    drive: float | np.ndarray = 0.5,
    direction: float | np.ndarray | None = None,
    ramp_frames: int = 50,
    inputs: np.ndarray | None = None,
    feedback: Feedback | None = None,
    burn_in: int = BURN_IN_SUBSTEPS,
    label: str = "robot",
    stage: StageNames = "",
    engine: str = "auto",
) -> Trajectory:
    """Run ``controller`` on ``body`` for ``n_frames`` frames and return the trajectory.

    drive, direction: constants or per-frame schedules (direction defaults to
    the morphology's forward value). inputs: the filter input per frame,
    (N,) — the second substep gets it decayed by (1 − γ·dt) — or (N, 2);
    feedback: instead, a callable (t, step events) → (u0, u1). The
    controller restarts from ``seed`` with a burn-in at the first drive value;
    a lossy step sensor draws its numbers from ``derive_seed(seed, "step-sensor")``.
    engine: "python" (the readable loop), "compiled" (MuJoCo bodies only) or
    "auto" (compiled where supported). Raises SimulationError naming the
    cause (e.g. MuJoCo's warning), the robot ``label``, the ``stage`` (a name,
    or (first frame, name) pairs) and the frame if the physics goes unstable.
    """
    if n_frames <= 0:
        raise ValueError(f"an episode needs a positive number of frames, got {n_frames}")
    if inputs is not None and feedback is not None:
        raise ValueError("give either inputs or feedback, not both")
    if engine not in ENGINES:
        raise ValueError(f"unknown engine {engine!r}; expected one of {ENGINES}")
    n, m = n_frames, body.n_limbs
    drive_s = _schedule(drive, n, "drive")
    if direction is None:
        direction = controller.spec.layout.default_direction
    dir_s = _schedule(direction, n, "direction")
    decay = 1.0 - controller.p.f_decay * NEURON_DT
    u = np.zeros((n, 2))
    if inputs is not None:
        inp = np.asarray(inputs, dtype=np.float64)
        if inp.shape == (n,):
            u[:, 0], u[:, 1] = inp, inp * decay
        elif inp.shape == (n, 2):
            u[:] = inp
        else:
            raise ValueError(f"inputs have shape {inp.shape}, expected ({n},) or ({n}, 2)")
    compiled = engine == "compiled" or (
        engine == "auto" and compiled_supported(controller, body, feedback)
    )
    if compiled and not compiled_supported(controller, body, feedback):
        raise ValueError(
            "the compiled loop needs a MuJoCo body, the numba controller and LIF or no feedback"
        )
    controller.reset(seed, float(drive_s[0]), burn_in)
    body.reset()
    uniforms = body.sensor.uniforms(n, m, derive_seed(seed, "step-sensor"))
    out = {
        "events": np.zeros((n, m), dtype=np.bool_),
        "contacts": np.zeros((n, m), dtype=np.bool_),
        "motor_re": np.zeros((n, m)),
        "motor_im": np.zeros((n, m)),
        "filter_out": np.zeros((n, m)),
        "actions": np.zeros((n, 3 * m)),
        "state": np.zeros((n, 6)),  # height, side, front, heading, x, y
    }
    if compiled:
        from coroboree.robot.sim.compiled import run_compiled

        failed = run_compiled(
            controller, body, u, drive_s, dir_s, ramp_frames, feedback, uniforms, out
        )
    else:
        failed = _python_loop(
            controller, body, u, drive_s, dir_s, ramp_frames, feedback, uniforms, out
        )
    if failed >= 0:
        raise SimulationError(unstable_message(body.instability(), label, stage, failed))
    state = out["state"]
    return Trajectory(
        events=out["events"],
        contacts=out["contacts"],
        motor=out["motor_re"] + 1j * out["motor_im"],
        filter_out=out["filter_out"],
        filter_input=u,
        actions=out["actions"],
        height=state[:, 0] / body.standing_height,
        side_tilt=state[:, 1],
        front_tilt=state[:, 2],
        heading=state[:, 3],
        x=state[:, 4],
        y=state[:, 5],
        mujoco_warnings=body.warning_counts(),
    )


def _python_loop(
    controller: Controller,
    body: Body,
    u: np.ndarray,
    drive: np.ndarray,
    direction: np.ndarray,
    ramp_frames: int,
    feedback: Feedback | None,
    uniforms: np.ndarray,
    out: dict[str, np.ndarray],
) -> int:
    """The readable loop; fills ``out`` and returns the first unstable frame, or −1."""
    n, m = len(drive), body.n_limbs
    detector = StepDetector(m, body.sensor, uniforms)
    obs = np.zeros(body.obs_size)
    for t in range(n):
        body.read(obs)
        ev = detector.update(obs[READINGS : READINGS + m], obs[READINGS + m :], t)
        out["events"][t] = ev
        out["contacts"][t] = detector.contacts
        out["state"][t] = (
            obs[HEIGHT],
            obs[SIDE_TILT],
            obs[FRONT_TILT],
            obs[HEADING],
            obs[POS_X],
            obs[POS_Y],
        )
        if feedback is not None:
            u[t] = feedback(t, ev)
        ramp = min(1.0, t / ramp_frames) if ramp_frames > 0 else 1.0
        a = controller.step(
            u[t, 0],
            u[t, 1],
            obs[SIDE_TILT],
            obs[FRONT_TILT],
            drive[t],
            direction[t],
            ramp,
            record=True,
        )
        body.set_targets(a)
        body.advance()
        if body.unstable():
            return t
        x = controller.x
        out["motor_re"][t] = np.maximum(x[:, 0], 0.0)
        out["motor_im"][t] = np.maximum(x[:, 1], 0.0)
        out["filter_out"][t] = controller.fout_rec[1]
        out["actions"][t] = a
    return -1
