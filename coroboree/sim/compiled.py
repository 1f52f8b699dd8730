"""The episode loop compiled with numba for MuJoCo bodies: no Python per frame.

``episode.run_episode`` is the readable loop and works with any body. For a
:class:`~coroboree.bodies.mujoco_body.MujocoBody` and the numba controller it
hands the whole episode to :func:`_mujoco_episode`, which reads the
observation straight from MuJoCo's arrays, detects step events, runs the
learning feedback (:class:`~coroboree.social.LIFFeedback`) and the controller
kernels, and calls MuJoCo's C ``mj_step`` through ctypes. Every step mirrors
the Python loop's arithmetic in the same order, and
``tests/unit/test_episode_compiled.py`` checks that both give identical
trajectories.
"""

from __future__ import annotations

import ctypes
import glob
import math
import os
from functools import cache

import numpy as np
from numba import njit

from coroboree.control import fast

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
def lif_frame(
    t,
    n,
    events,
    steps,
    S,
    offsets,
    offset_start,
    theta,
    w,
    kernel,
    zsub,
    weights_rec,
    threshold_rec,
    st,
    teacher,
    c,
    u,
):
    """One frame of ``LIFFeedback.__call__``; writes the filter input to u[0], u[1]."""
    out, leak, coef, gamma_dt, w_max = c[0], c[1], c[2], c[3], c[4]
    start, window, k, eta, e_mean = int(c[5]), int(c[6]), c[7], c[8], c[9]
    published, learning = c[10] != 0.0, c[11] != 0.0
    m = w.shape[0]
    for i in range(m):
        steps[t, i] = events[i]
    active = start < t < n - 1
    if active:
        for i in range(m):
            count = 0
            for q in range(offset_start[i], offset_start[i + 1]):
                o = offsets[q]
                if 0 <= o <= t and steps[t - o, i]:
                    count += 1
            if count >= theta[i]:
                S[t, i] = 1
                st[0] += max(0.0, w[i])
        if st[0] > st[1]:
            st[2] += out
            st[0] = 0.0
        else:
            st[0] *= leak
        for kk in range(2):
            zsub[2 * t + kk] = st[2]
            st[2] *= 1.0 - gamma_dt
        if not learning and t > start + window:
            total = 0.0
            for q in range(t - window + 1, t + 1):
                total += zsub[2 * q]
            mean_z = total / window
            if mean_z > k * e_mean:
                st[1] += eta * (mean_z - k * e_mean)
            elif mean_z < e_mean / k:
                if published:
                    st[1] += eta * (mean_z - e_mean / k)
                else:
                    st[1] += eta * (mean_z - e_mean) / k
            threshold_rec[t] = st[1]
    if learning:
        zt = teacher[t]
        if active:
            e = zt - zsub[2 * t]
            for j in range(m):
                for t2 in range(kernel.shape[0]):
                    if t - t2 >= 0 and S[t - t2, j]:
                        w[j] += e * coef * kernel[t2]
                w[j] = min(w[j], w_max)
            for j in range(m):
                weights_rec[t, j] = w[j]
        u[0] = zt
        u[1] = zt * (1.0 - gamma_dt)
    elif t > start:
        u[0] = zsub[2 * t]
        u[1] = zsub[2 * t + 1]
    else:
        u[0] = 0.0
        u[1] = 0.0


@njit(cache=True)
def _mujoco_episode(
    step,
    mp,
    dp,
    n_sub,
    qpos,
    qvel,
    sensordata,
    ctrl,
    qadr,
    touch_adr,
    init_qpos,
    w,
    bias,
    nr,
    adj,
    cdrive,
    front,
    right,
    fb,
    amps,
    zeros,
    limits,
    body_order,
    signs,
    dir_hip,
    f_nr,
    f_bias,
    f_adj,
    f_inw,
    f_outw,
    f_outbias,
    x,
    y,
    fx,
    fy,
    scratch,
    fscratch,
    relu_rec,
    fout_rec,
    actions,
    drive,
    direction,
    ramp_frames,
    u,
    use_lif,
    debounce,
    lif_steps,
    lif_S,
    lif_offsets,
    lif_offset_start,
    lif_theta,
    lif_w,
    lif_kernel,
    lif_zsub,
    lif_weights,
    lif_threshold,
    lif_state,
    lif_teacher,
    lif_consts,
    ev_out,
    ct_out,
    motor_re,
    motor_im,
    fout_out,
    act_out,
    state_out,
):
    """Run the whole episode; returns the first unstable frame, or −1."""
    n = drive.shape[0]
    m = x.shape[0]
    off = np.zeros(m, dtype=np.int64)
    events = np.zeros(m, dtype=np.bool_)
    ui = np.zeros(2)
    for t in range(n):
        # Observation (MujocoBody.read).
        qw, qx, qy, qz = qpos[qadr + 3], qpos[qadr + 4], qpos[qadr + 5], qpos[qadr + 6]
        fwd_x = 1.0 - 2.0 * (qy * qy + qz * qz)
        fwd_y = 2.0 * (qx * qy + qw * qz)
        side = 2.0 * (qy * qz + qw * qx)
        frontt = 2.0 * (qx * qz - qw * qy)
        state_out[t, 0] = qpos[qadr + 2]
        state_out[t, 1] = side
        state_out[t, 2] = frontt
        state_out[t, 3] = math.atan2(fwd_y, fwd_x)
        state_out[t, 4] = qpos[qadr]
        state_out[t, 5] = qpos[qadr + 1]
        # Step events (StepDetector.update).
        for i in range(m):
            down = sensordata[touch_adr[i]] > 0.0
            ct_out[t, i] = down
            events[i] = down and off[i] >= debounce
            ev_out[t, i] = events[i]
            off[i] += 1
            if down:
                off[i] = 0
        if use_lif:
            lif_frame(
                t,
                n,
                events,
                lif_steps,
                lif_S,
                lif_offsets,
                lif_offset_start,
                lif_theta,
                lif_w,
                lif_kernel,
                lif_zsub,
                lif_weights,
                lif_threshold,
                lif_state,
                lif_teacher,
                lif_consts,
                ui,
            )
            u[t, 0] = ui[0]
            u[t, 1] = ui[1]
        ramp = min(1.0, t / ramp_frames) if ramp_frames > 0 else 1.0
        fast.frame(
            x,
            y,
            fx,
            fy,
            w,
            bias,
            nr,
            adj,
            cdrive,
            front,
            right,
            fb,
            amps,
            zeros,
            limits,
            body_order,
            signs,
            dir_hip,
            f_nr,
            f_bias,
            f_adj,
            f_inw,
            f_outw,
            f_outbias,
            u[t, 0],
            u[t, 1],
            side,
            frontt,
            drive[t],
            direction[t],
            ramp,
            actions,
            scratch,
            fscratch,
            True,
            relu_rec,
            fout_rec,
        )
        for j in range(actions.shape[0]):
            ctrl[j] = actions[j]
            act_out[t, j] = actions[j]
        for _ in range(n_sub):
            step(mp, dp)
        # Instability: a non-finite state, the torso under the floor, or
        # MuJoCo's automatic reset after bad accelerations (qpos back exactly
        # at its initial value).
        bad = qpos[qadr + 2] < 0.0
        at_start = True
        for q in range(qpos.shape[0]):
            if not math.isfinite(qpos[q]):
                bad = True
            if qpos[q] != init_qpos[q]:
                at_start = False
        for q in range(qvel.shape[0]):
            if not math.isfinite(qvel[q]):
                bad = True
        if bad or at_start:
            return t
        for i in range(m):
            motor_re[t, i] = x[i, 0] if x[i, 0] > 0.0 else 0.0
            motor_im[t, i] = x[i, 1] if x[i, 1] > 0.0 else 0.0
            fout_out[t, i] = fout_rec[1, i]
    return _NO_FAILURE


def run_compiled(controller, body, u, drive, direction, ramp_frames, lif, out) -> int:
    """Run one episode in the compiled loop; fills ``out`` and returns the failure frame (−1: none).

    controller: a numba-backend Controller already reset; body: a MujocoBody
    already reset; u (N, 2) filter input (overwritten when ``lif`` runs);
    lif: a LIFFeedback or None; out: the episode's record arrays.
    """
    step = mj_step_function()
    if step is None:
        raise RuntimeError("MuJoCo's C library was not found for the compiled loop")
    p = controller.p
    d, mdl = body.data, body.model
    m = controller.n_limbs
    if lif is None:
        lif_arrays = (
            np.zeros((1, m), dtype=np.bool_),
            np.zeros((1, m), dtype=np.int8),
            np.zeros(1, dtype=np.int64),
            np.zeros(m + 1, dtype=np.int64),
            np.ones(m, dtype=np.int64),
            np.zeros(m),
            np.zeros(1),
            np.zeros(2),
            np.zeros((1, m)),
            np.zeros(1),
            np.zeros(3),
            np.zeros(1),
            np.zeros(12),
        )
    else:
        lif_arrays = (
            lif.steps,
            lif.S,
            lif.offsets,
            lif.offset_start,
            lif.theta,
            lif.w,
            lif.kernel,
            lif.zsub,
            lif.weights,
            lif.threshold,
            lif.state,
            lif.teacher,
            lif.consts(),
        )
    return int(
        _mujoco_episode(
            step,
            mdl._address,
            d._address,
            body.n_substeps,
            d.qpos,
            d.qvel,
            d.sensordata,
            d.ctrl,
            body.qpos_adr,
            np.asarray(body.touch_adr, dtype=np.int64),
            body.initial_qpos,
            *p.kernel_args(),
            controller.x,
            controller.y,
            controller.fx,
            controller.fy,
            controller._scratch,
            controller._fscratch,
            controller.relu_rec,
            controller.fout_rec,
            controller.actions,
            drive,
            direction,
            int(ramp_frames),
            u,
            lif is not None,
            int(body.debounce_frames),
            *lif_arrays,
            out["events"],
            out["contacts"],
            out["motor_re"],
            out["motor_im"],
            out["filter_out"],
            out["actions"],
            out["state"],
        )
    )


@njit(cache=True)
def _replay(step, mp, dp, n_sub, ctrl, actions):
    for t in range(actions.shape[0]):
        for j in range(actions.shape[1]):
            ctrl[j] = actions[t, j]
        for _ in range(n_sub):
            step(mp, dp)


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
    _replay(
        step,
        body.model._address,
        body.data._address,
        body.n_substeps,
        body.data.ctrl,
        np.ascontiguousarray(actions),
    )
