"""An MP4 of a run, rendered with MuJoCo's offscreen renderer (``coro sim --video``)."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

from coroboree.errors import CoroError
from coroboree.robot.bodies.base import BodyParams
from coroboree.robot.control.params import FRAME_SECONDS
from coroboree.robot.robot import Robot
from coroboree.robot.sim.episode import Trajectory


def render_video(
    robot: Robot,
    traj: Trajectory,
    path: Path,
    body_params: BodyParams,
    width: int = 640,
    height: int = 480,
    every: int = 2,
    on_frame: Callable[[], None] | None = None,
) -> int:
    """Replay the run's joint targets on a fresh body (``body_params``) and write an MP4;
    returns the frames written (one per ``every`` control frames; ``on_frame`` hears each).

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
    from coroboree.robot.bodies.mujoco_body import MujocoBody

    body = MujocoBody(robot.morphology, body_params)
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
                if on_frame is not None:
                    on_frame()
    finally:
        writer.close()
        renderer.close()
    return written
