"""The controller in plain NumPy: the readable reference (METHOD §2).

The compiled kernels in :mod:`coroboree.robot.control.fast` compute the same thing
and are tested against these functions.
"""

from __future__ import annotations

import numpy as np

from coroboree.robot.control.params import FRAME_SECONDS, NEURON_DT, ControllerArrays


def relu(v: np.ndarray) -> np.ndarray:
    return np.maximum(v, 0.0)


def sigmoid(v: np.ndarray | float) -> np.ndarray:
    with np.errstate(over="ignore"):  # exp overflow → inf → σ = 0, which is exact
        return 1.0 / (1.0 + np.exp(-v))


def neuron_substep(
    x: np.ndarray,
    y: np.ndarray,
    w: np.ndarray,
    bias: np.ndarray | float,
    neuron: np.ndarray,
    adj: np.ndarray,
    ext: np.ndarray,
    dt: float,
) -> tuple[np.ndarray, np.ndarray]:
    """One Euler substep of a layer of modules of modified Matsuoka neurons.

    x, y: (modules, k) membrane and adaptation states; the last neuron of each
    module is the one coupled to other modules through ``adj``. w: (k, k)
    weights inside a module; neuron: [a, b, c, x0, gam]; ext: (modules, k)
    external input (tilt feedback, filter output, drive). Returns new x, y.
    """
    a, b, c, x0, gam = neuron
    r = relu(x)
    dx = -x + r @ w.T - a * sigmoid(-c * (x - x0)) * y + bias
    dy = -gam * y + b * r
    x_new = x + dt * dx
    y_new = y + dt * dy
    x_new[:, -1] += dt * (adj @ r[:, -1])
    x_new += dt * ext
    return x_new, y_new


def filter_output(p: ControllerArrays, fx: np.ndarray) -> np.ndarray:
    """The filter's output to each CPG module: outw · relu(x + outbias)."""
    return p.f_outw @ relu(fx + p.f_outbias)


def burn_in(
    p: ControllerArrays,
    x: np.ndarray,
    y: np.ndarray,
    fx: np.ndarray,
    fy: np.ndarray,
    drive: float,
    substeps: int,
) -> None:
    """Run ``substeps`` uncoupled substeps in place: the CPG with drive only, the filter with input 0."""
    ext = np.tile(p.drive * drive, (p.n_limbs, 1))
    fzero = np.zeros((fx.shape[0], 1))
    fw = np.zeros((1, 1))
    fxc, fyc = fx[:, None].copy(), fy[:, None].copy()
    for _ in range(substeps):
        x[:], y[:] = neuron_substep(x, y, p.w, p.bias, p.neuron, p.adj, ext, NEURON_DT)
        fxc, fyc = neuron_substep(fxc, fyc, fw, p.f_bias, p.f_neuron, p.f_adj, fzero, NEURON_DT)
    fx[:], fy[:] = fxc[:, 0], fyc[:, 0]


def squash(angle: np.ndarray, limit: float) -> np.ndarray:
    """Soft limit: 2·limit·(σ(2·angle/limit) − 0.5), in rad."""
    return 2.0 * limit * (sigmoid(2.0 * angle / limit) - 0.5)


def frame(
    p: ControllerArrays,
    x: np.ndarray,
    y: np.ndarray,
    fx: np.ndarray,
    fy: np.ndarray,
    u0: float,
    u1: float,
    side_tilt: float,
    front_tilt: float,
    drive: float,
    direction: float,
    ramp: float,
    actions: np.ndarray,
    relu_rec: np.ndarray | None = None,
    fout_rec: np.ndarray | None = None,
) -> None:
    """Advance one 15 ms frame in place and write the joint targets.

    u0, u1: filter input for the two substeps; side_tilt, front_tilt in rad;
    drive: brain-stem drive; direction: upper-leg offset in rad (quadruped) or
    coxa coefficient (hexapod); ramp: amplitude factor in 0..1.
    actions (3m,): leg, knee, hip targets in body order, rad.
    relu_rec (2, m, 3) and fout_rec (2, m), if given, receive relu(x) and the
    filter output after each substep.
    """
    m = p.n_limbs
    afb = p.fb[0] * p.right * side_tilt + p.fb[1] * p.front * front_tilt
    bfb = p.fb[2] * p.right * side_tilt + p.fb[3] * p.front * front_tilt
    r_start = relu(x)
    fxc, fyc = fx[:, None].copy(), fy[:, None].copy()
    fw = np.zeros((1, 1))
    for k, u in enumerate((u0, u1)):
        fxc, fyc = neuron_substep(
            fxc, fyc, fw, p.f_bias, p.f_neuron, p.f_adj, p.f_inw[:, None] * u, NEURON_DT
        )
        fo = filter_output(p, fxc[:, 0])
        ext = np.stack([afb, bfb, fo], axis=1) + p.drive * drive
        x[:], y[:] = neuron_substep(x, y, p.w, p.bias, p.neuron, p.adj, ext, NEURON_DT)
        if relu_rec is not None:
            relu_rec[k] = relu(x)
        if fout_rec is not None:
            fout_rec[k] = fo
    fx[:], fy[:] = fxc[:, 0], fyc[:, 0]
    delta = (r_start - relu(x)) / FRAME_SECONDS
    for j in range(3):
        angle = (delta @ p.amps[j]) * ramp
        if j == 2 and p.dir_hip:
            angle = angle * direction
        target = squash(angle, p.limits[j]) + p.zeros[j]
        if j == 0 and not p.dir_hip:
            target = target + direction
        actions[j * m : (j + 1) * m] = target[p.body_order] * p.signs[j]
