"""Running one robot freely on its MuJoCo body, with its summary, plot and video."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from coroboree import metrics
from coroboree.bodies.registry import make_body
from coroboree.control.controller import Controller
from coroboree.control.params import FRAME_SECONDS
from coroboree.episode import Trajectory, run_episode
from coroboree.errors import CoroError
from coroboree.robots import Robot


@dataclass(frozen=True)
class FreeRunSummary:
    """What a free run measured (units in the names)."""

    robot_id: str
    seconds: float
    forward_m: float
    sideways_m: float
    speed_m_s: float
    mean_height: float
    period_s: float
    fundamental_s: float
    stability: float
    mean_input: float
    steps_per_foot: tuple[int, ...]
    steps_per_period: tuple[float, ...]

    def as_dict(self) -> dict[str, Any]:
        return {k: list(v) if isinstance(v, tuple) else v for k, v in self.__dict__.items()}


def summarise(robot: Robot, traj: Trajectory, filter_decay: float) -> FreeRunSummary:
    """Distance, speed, height, period, stability, mean input and steps of a run."""
    n = traj.n_frames
    start = metrics.analysis_start(n)
    per = metrics.periodicity(traj.motor.T, start=start)
    fwd, side = traj.travel()
    steps = traj.events.sum(axis=0)
    cycles = (n - start) / per.period if per.period > 0 else 0.0
    late = traj.events[start:].sum(axis=0)
    z = (
        metrics.lowpass(traj.impulses(), metrics.frame_decay(filter_decay))
        if filter_decay > 0
        else np.zeros(n)
    )
    return FreeRunSummary(
        robot_id=robot.robot_id,
        seconds=n * FRAME_SECONDS,
        forward_m=fwd,
        sideways_m=side,
        speed_m_s=float(
            np.hypot(traj.x[-1] - traj.x[0], traj.y[-1] - traj.y[0]) / (n * FRAME_SECONDS)
        ),
        mean_height=float(np.mean(traj.height)),
        period_s=per.period * FRAME_SECONDS,
        fundamental_s=per.fundamental * FRAME_SECONDS,
        stability=per.stability,
        mean_input=float(np.mean(z)),
        steps_per_foot=tuple(int(s) for s in steps),
        steps_per_period=tuple(float(s / cycles) if cycles else 0.0 for s in late),
    )


def simulate(
    robot: Robot,
    seconds: float,
    drive: float,
    direction: float | None,
    seed: int,
    bodies: dict[str, Any] | None = None,
) -> tuple[Trajectory, FreeRunSummary]:
    """Run ``robot`` freely (no filter input) for ``seconds``."""
    if seconds <= 0:
        raise CoroError(f"the duration must be positive, got {seconds} s")
    n = int(round(seconds / FRAME_SECONDS))
    if n < 2:
        raise CoroError(f"{seconds} s is shorter than two 15 ms frames")
    spec = robot.spec()
    body = make_body(robot.morphology, (bodies or {}).get(robot.morphology))
    ctl = Controller(spec)
    traj = run_episode(
        ctl, body, n, seed=seed, drive=drive, direction=direction, label=robot.robot_id
    )
    decay = spec.filter.decay if spec.filter is not None else 0.0
    return traj, summarise(robot, traj, decay)


def plot_run(robot: Robot, traj: Trajectory, path: Path, window_s: float = 5.0) -> None:
    """Joint targets, foot-contact raster and tilt over the last ``window_s`` seconds, as a PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from coroboree.morphology import get_morphology

    layout = get_morphology(robot.morphology)
    m = layout.n_limbs
    names = [layout.limb_names[i] for i in layout.body_order]
    first = max(0, traj.n_frames - int(round(window_s / FRAME_SECONDS)))
    sl = slice(first, traj.n_frames)
    t = np.arange(first, traj.n_frames) * FRAME_SECONDS
    fig, axes = plt.subplots(4, 1, figsize=(10, 9), sharex=True, height_ratios=[2, 2, 1.5, 1.5])
    labels = (
        ("upper leg", "knee") if robot.morphology == "quad" else ("femur (leg)", "tibia (knee)")
    )
    for ax, j, label in zip(axes[:2], (0, 1), labels, strict=True):
        for i in range(m):
            ax.plot(t, traj.actions[sl, j * m + i], lw=1.0, label=names[i])
        ax.set_ylabel(f"{label} target (rad)")
        ax.legend(ncol=m, fontsize=7, loc="upper right")
    ax = axes[2]
    for i in range(m):
        on = traj.contacts[sl, i]
        ax.fill_between(t, i - 0.4, i + 0.4, where=on, step="post", color="0.3", lw=0)
        ev = np.flatnonzero(traj.events[sl, i])
        ax.plot(t[ev], np.full(len(ev), i), "|", color="tab:red", ms=7)
    ax.set_yticks(range(m), names)
    ax.set_ylabel("foot contact\n(red: step)")
    ax = axes[3]
    ax.plot(t, traj.side_tilt[sl], lw=1.0, label="side tilt")
    ax.plot(t, traj.front_tilt[sl], lw=1.0, label="front tilt")
    ax.set_ylabel("tilt (rad)")
    ax.set_xlabel("time (s)")
    ax.legend(fontsize=8, loc="upper right")
    fig.suptitle(
        f"{robot.robot_id} ({robot.morphology}): free run, last {t[-1] - t[0] + FRAME_SECONDS:.1f} s"
    )
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def render_video(
    robot: Robot,
    traj: Trajectory,
    path: Path,
    bodies: dict[str, Any] | None = None,
    width: int = 640,
    height: int = 480,
    every: int = 2,
) -> int:
    """Replay the run's joint targets on a fresh body and write an MP4; returns frames written.

    Needs an OpenGL backend for MuJoCo's offscreen renderer (MUJOCO_GL=egl or
    osmesa); raises CoroError in one line when there is none.
    """
    import mujoco

    try:
        import imageio_ffmpeg
    except ImportError:
        raise CoroError(
            "video needs the imageio-ffmpeg package (pip install imageio-ffmpeg)"
        ) from None
    body = make_body(robot.morphology, (bodies or {}).get(robot.morphology))
    try:
        renderer = mujoco.Renderer(body.model, height, width)
    except Exception as exc:  # MuJoCo raises FatalError or AttributeError without GL
        raise CoroError(
            f"no OpenGL backend for offscreen rendering ({type(exc).__name__}); set MUJOCO_GL=egl "
            "(Mesa's libegl1) or MUJOCO_GL=osmesa (libosmesa6) and retry"
        ) from None
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_TRACKING
    cam.trackbodyid = mujoco.mj_name2id(body.model, mujoco.mjtObj.mjOBJ_BODY, "torso")
    cam.distance, cam.elevation, cam.azimuth = 1.6, -20.0, 135.0
    fps = int(round(1.0 / (FRAME_SECONDS * every)))
    writer = imageio_ffmpeg.write_frames(
        str(path), (width, height), fps=fps, quality=7, macro_block_size=16
    )
    writer.send(None)
    body.reset()
    written = 0
    try:
        for t in range(traj.n_frames):
            body.set_targets(traj.actions[t])
            body.advance()
            if t % every == 0:
                renderer.update_scene(body.data, cam)
                writer.send(np.ascontiguousarray(renderer.render()))
                written += 1
    finally:
        writer.close()
        renderer.close()
    return written
