"""The controller compiled with numba: the same arithmetic as ``reference.py``.

Kernels work in place on preallocated arrays and allocate nothing per frame.
``tests/unit/test_controller_fast.py`` checks them against the NumPy reference.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from coroboree.robot.control.params import FRAME_SECONDS, NEURON_DT


@njit(cache=True, fastmath=False)
def _cpg_substep(x, y, w, bias, nr, adj, ext, dt, r, xn):
    a, b, c, x0, gam = nr[0], nr[1], nr[2], nr[3], nr[4]
    m = x.shape[0]
    for i in range(m):
        for j in range(3):
            v = x[i, j]
            r[i, j] = v if v > 0.0 else 0.0
    for i in range(m):
        for j in range(3):
            s = 0.0
            for k in range(3):
                s += r[i, k] * w[j, k]
            xv = x[i, j]
            gate = 1.0 / (1.0 + math.exp(c * (xv - x0)))
            dx = -xv + s - a * gate * y[i, j] + bias[j]
            dy = -gam * y[i, j] + b * r[i, j]
            xn[i, j] = xv + dt * dx
            y[i, j] = y[i, j] + dt * dy
    for i in range(m):
        s = 0.0
        for k in range(m):
            s += adj[i, k] * r[k, 2]
        xn[i, 2] += dt * s
    for i in range(m):
        for j in range(3):
            x[i, j] = xn[i, j] + dt * ext[i, j]


@njit(cache=True, fastmath=False)
def _filter_substep(fx, fy, nr, bias, adj, inw, u, dt, r, xn):
    a, b, c, x0, gam = nr[0], nr[1], nr[2], nr[3], nr[4]
    n = fx.shape[0]
    for i in range(n):
        v = fx[i]
        r[i] = v if v > 0.0 else 0.0
    for i in range(n):
        xv = fx[i]
        gate = 1.0 / (1.0 + math.exp(c * (xv - x0)))
        dx = -xv + 0.0 - a * gate * fy[i] + bias
        dy = -gam * fy[i] + b * r[i]
        xn[i] = xv + dt * dx
        fy[i] = fy[i] + dt * dy
    for i in range(n):
        s = 0.0
        for k in range(n):
            s += adj[i, k] * r[k]
        xn[i] += dt * s
    for i in range(n):
        fx[i] = xn[i] + dt * (inw[i] * u)


@njit(cache=True)
def burn_in(x, y, fx, fy, w, bias, nr, adj, cdrive, f_nr, f_bias, f_adj, drive, substeps):
    """Uncoupled burn-in, in place: CPG with drive only, filter with input 0."""
    m = x.shape[0]
    n = fx.shape[0]
    ext = np.empty((m, 3))
    for i in range(m):
        for j in range(3):
            ext[i, j] = cdrive[j] * drive
    r = np.empty((m, 3))
    xn = np.empty((m, 3))
    fr = np.empty(n)
    fxn = np.empty(n)
    zeros = np.zeros(n)
    for _ in range(substeps):
        _cpg_substep(x, y, w, bias, nr, adj, ext, NEURON_DT, r, xn)
        _filter_substep(fx, fy, f_nr, f_bias, f_adj, zeros, 0.0, NEURON_DT, fr, fxn)


@njit(cache=True, fastmath=False)
def frame(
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
    u0,
    u1,
    side_tilt,
    front_tilt,
    drive,
    direction,
    ramp,
    actions,
    scratch,
    fscratch,
    record,
    relu_rec,
    fout_rec,
):
    """One 15 ms frame in place; see ``reference.frame`` for the meaning.

    scratch (m, 15) and fscratch (2, n) are working memory; relu_rec (2, m, 3)
    and fout_rec (2, m) are written when ``record`` is True.
    """
    m = x.shape[0]
    n = fx.shape[0]
    r = scratch[:, 0:3]
    xn = scratch[:, 3:6]
    r0 = scratch[:, 6:9]
    ext = scratch[:, 9:12]
    a_fb = scratch[:, 12]
    b_fb = scratch[:, 13]
    fo = scratch[:, 14]
    fr = fscratch[0]
    fxn = fscratch[1]
    for i in range(m):
        for j in range(3):
            v = x[i, j]
            r0[i, j] = v if v > 0.0 else 0.0
        a_fb[i] = fb[0] * right[i] * side_tilt + fb[1] * front[i] * front_tilt
        b_fb[i] = fb[2] * right[i] * side_tilt + fb[3] * front[i] * front_tilt
    for k in range(2):
        u = u0 if k == 0 else u1
        _filter_substep(fx, fy, f_nr, f_bias, f_adj, f_inw, u, NEURON_DT, fr, fxn)
        for i in range(m):
            s = 0.0
            for q in range(n):
                v = fx[q] + f_outbias
                s += f_outw[i, q] * (v if v > 0.0 else 0.0)
            fo[i] = s
        for i in range(m):
            ext[i, 0] = a_fb[i] + cdrive[0] * drive
            ext[i, 1] = b_fb[i] + cdrive[1] * drive
            ext[i, 2] = fo[i] + cdrive[2] * drive
        _cpg_substep(x, y, w, bias, nr, adj, ext, NEURON_DT, r, xn)
        if record:
            for i in range(m):
                fout_rec[k, i] = fo[i]
                for j in range(3):
                    v = x[i, j]
                    relu_rec[k, i, j] = v if v > 0.0 else 0.0
    for j in range(3):
        lim = limits[j]
        for slot in range(m):
            i = body_order[slot]
            s = 0.0
            for q in range(3):
                v = x[i, q]
                d = (r0[i, q] - (v if v > 0.0 else 0.0)) / FRAME_SECONDS
                s += d * amps[j, q]
            angle = s * ramp
            if j == 2 and dir_hip != 0.0:
                angle = angle * direction
            target = 2.0 * lim * (1.0 / (1.0 + math.exp(-(2.0 * angle / lim))) - 0.5) + zeros[j]
            if j == 0 and dir_hip == 0.0:
                target = target + direction
            actions[j * m + slot] = target * signs[j, slot]
