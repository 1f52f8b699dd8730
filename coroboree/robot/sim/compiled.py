"""The episode loop compiled with numba for MuJoCo bodies: no Python per frame.

``sim.episode.run_episode`` is the readable loop and works with any body.
For a :class:`~coroboree.robot.bodies.mujoco_body.MujocoBody` and the numba
controller it hands the whole episode to :func:`_mujoco_episode`, which calls,
frame by frame, the same kernels the readable loop reaches through its
objects — ``bodies.kernels.observe`` and ``unstable``, ``bodies.sensor.sense``,
``control.lif.lif_frame`` (the learning feedback), ``control.fast.frame``
(the controller) — and MuJoCo's C ``mj_step`` through ctypes. Nothing is
re-implemented here; ``tests/unit/test_bodies.py`` checks that both loops
give identical trajectories.

numba's on-disk cache (``cache=True``) checks only the stamp of the file that
defines a function, not of the kernels it calls: after a change to one of
those kernels, edit this file too (as the last-frame fix of ``lif_frame``, its learned-stage variants,
the view-free ``fast.frame`` and its one flat working array did), or a checkout with an old ``__pycache__`` keeps running the old kernel
here, which the equality tests of ``test_bodies.py`` then report.
"""

from __future__ import annotations

import ctypes
import glob
import os
from functools import cache

import numpy as np
from numba import njit

from coroboree.robot.bodies import kernels
from coroboree.robot.bodies.sensor import sense
from coroboree.robot.control import fast
from coroboree.robot.control.lif import idle_arrays, lif_frame

_NO_FAILURE = -1


@cache
def mj_step_function() -> ctypes._CFuncPtr | None:
    """MuJoCo's C ``mj_step(model, data)`` from the library the bindings load, or None."""
    import mujoco

    folder = os.path.dirname(mujoco.__file__)
    candidates = sorted(glob.glob(os.path.join(folder, "libmujoco.so*")))
    candidates += sorted(glob.glob(os.path.join(folder, "libmujoco*.dylib")))
    for path in candidates:
        try:
            lib = ctypes.CDLL(path)
            fn = lib.mj_step
        except (OSError, AttributeError):
            continue
        fn.argtypes = [ctypes.c_void_p, ctypes.c_void_p]
        fn.restype = None
        return fn
    return None


@njit(cache=True)
def _mujoco_episode(
    step, b, params, s, drive, direction, ramp_frames, u, use_lif, sensor, uniforms, lif, lif_c, out
):
    """Run the whole episode; returns the first unstable frame, or −1.

    b: MujocoArrays; params: ControllerArrays.kernel_args(); s: ControllerState;
    sensor: SensorConstants, uniforms (N, m) its numbers; lif, lif_c: LIFArrays
    and LIFConstants (used when ``use_lif``); out: the record arrays (events,
    contacts, motor_re, motor_im, filter_out, actions, state).
    """
    ev_out, ct_out, motor_re, motor_im, fout_out, act_out, state_out = out
    n = drive.shape[0]
    m = s.x.shape[0]
    obs = np.zeros(6 + 2 * m)
    acc = np.zeros(2 * m)
    off = np.zeros(m, dtype=np.int64)
    pending = np.zeros(m, dtype=np.int64)
    contacts = np.zeros(m, dtype=np.bool_)
    events = np.zeros(m, dtype=np.bool_)
    ui = np.zeros(2)
    for t in range(n):
        kernels.observe(
            b.qpos,
            b.qpos_adr,
            b.sensordata,
            b.touch_adr,
            b.site_xpos,
            b.foot_site,
            b.foot_radius,
            obs,
        )
        if b.substep and t > 0:
            for i in range(2 * m):
                obs[6 + i] = acc[i]
        state_out[t, 0] = obs[2]
        state_out[t, 1] = obs[0]
        state_out[t, 2] = obs[1]
        state_out[t, 3] = obs[3]
        state_out[t, 4] = obs[4]
        state_out[t, 5] = obs[5]
        sense(obs[6 : 6 + m], obs[6 + m :], sensor, off, pending, uniforms[t], contacts, events)
        for i in range(m):
            ct_out[t, i] = contacts[i]
            ev_out[t, i] = events[i]
        if use_lif:
            lif_frame(t, n, events, lif, lif_c, ui)
            u[t, 0] = ui[0]
            u[t, 1] = ui[1]
        ramp = min(1.0, t / ramp_frames) if ramp_frames > 0 else 1.0
        fast.frame(
            s.x,
            s.y,
            s.fx,
            s.fy,
            *params,
            u[t, 0],
            u[t, 1],
            obs[0],
            obs[1],
            drive[t],
            direction[t],
            ramp,
            s.actions,
            s.work,
            True,
            s.relu_rec,
            s.fout_rec,
        )
        for j in range(s.actions.shape[0]):
            b.ctrl[j] = s.actions[j]
            act_out[t, j] = s.actions[j]
        for i in range(m):
            acc[i] = 0.0
            acc[m + i] = np.inf
        for _ in range(b.n_substeps):
            step(b.model_ptr, b.data_ptr)
            if b.substep:
                kernels.accumulate(
                    b.sensordata, b.touch_adr, b.site_xpos, b.foot_site, b.foot_radius, acc
                )
        if kernels.unstable(b.qpos, b.qvel, b.qpos_adr, b.warnings, b.bad_warnings):
            return t
        for i in range(m):
            motor_re[t, i] = s.x[i, 0] if s.x[i, 0] > 0.0 else 0.0
            motor_im[t, i] = s.x[i, 1] if s.x[i, 1] > 0.0 else 0.0
            fout_out[t, i] = s.fout_rec[1, i]
    return _NO_FAILURE


def run_compiled(controller, body, u, drive, direction, ramp_frames, lif, uniforms, out) -> int:
    """Run one episode in the compiled loop; fills ``out`` and returns the failure frame (−1: none).

    controller: a numba-backend Controller already reset; body: a MujocoBody
    already reset; u (N, 2) filter input (overwritten when ``lif`` runs);
    lif: a LIFFeedback or None; uniforms (N, m): the step sensor's numbers;
    out: the episode's record arrays.
    """
    step = mj_step_function()
    if step is None:
        raise RuntimeError("MuJoCo's C library was not found for the compiled loop")
    if lif is None:
        lif_arrays, lif_consts = idle_arrays(controller.n_limbs)
    else:
        lif_arrays, lif_consts = lif.arrays(), lif.constants()
    records = (
        out["events"],
        out["contacts"],
        out["motor_re"],
        out["motor_im"],
        out["filter_out"],
        out["actions"],
        out["state"],
    )
    return int(
        _mujoco_episode(
            step,
            body.arrays(),
            controller.p.kernel_args(),
            controller.state(),
            drive,
            direction,
            int(ramp_frames),
            u,
            lif is not None,
            body.sensor.constants(),
            np.ascontiguousarray(uniforms, dtype=np.float64),
            lif_arrays,
            lif_consts,
            records,
        )
    )


@njit(cache=True)
def _replay(step, b, actions):
    for t in range(actions.shape[0]):
        for j in range(actions.shape[1]):
            b.ctrl[j] = actions[t, j]
        for _ in range(b.n_substeps):
            step(b.model_ptr, b.data_ptr)


def replay_physics(body, actions: np.ndarray) -> None:
    """Physics alone: send recorded joint targets (N, 3m) frame by frame from a reset body."""
    step = mj_step_function()
    body.reset()
    if step is None:
        import mujoco

        for a in actions:
            body.data.ctrl[:] = a
            mujoco.mj_step(body.model, body.data, nstep=body.n_substeps)
        return
    _replay(step, body.arrays(), np.ascontiguousarray(actions))
