"""The controller compiled with numba: the same arithmetic as ``reference.py``.

Kernels work in place on preallocated arrays and allocate nothing per frame.
``tests/unit/test_controller_fast.py`` checks them against the NumPy reference.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from coroboree.robot.control.params import FRAME_SECONDS, NEURON_DT

#: Columns of the CPG's working memory ``scratch`` (m, 15): relu(x), the next x, relu(x) at
#: the frame's start, the external input, the two tilt feedbacks and the filter's output.
R, XN, R0, EXT, A_FB, B_FB, FO = 0, 3, 6, 9, 12, 13, 14


@njit(cache=True, fastmath=False, inline="always")
def _cpg_substep(x, y, w, bias, nr, adj, scratch, dt):
    """One Euler substep of the m limbs' Matsuoka neurons in place; the external input is
    ``scratch[:, EXT:EXT+3]``, the other columns are working memory."""
    a, b, c, x0, gam = nr[0], nr[1], nr[2], nr[3], nr[4]
    m = x.shape[0]
    for i in range(m):
        for j in range(3):
            v = x[i, j]
            scratch[i, R + j] = v if v > 0.0 else 0.0
    for i in range(m):
        for j in range(3):
            s = 0.0
            for k in range(3):
                s += scratch[i, R + k] * w[j, k]
            xv = x[i, j]
            gate = 1.0 / (1.0 + math.exp(c * (xv - x0)))
            dx = -xv + s - a * gate * y[i, j] + bias[j]
            dy = -gam * y[i, j] + b * scratch[i, R + j]
            scratch[i, XN + j] = xv + dt * dx
            y[i, j] = y[i, j] + dt * dy
    for i in range(m):
        s = 0.0
        for k in range(m):
            s += adj[i, k] * scratch[k, R + 2]
        scratch[i, XN + 2] += dt * s
    for i in range(m):
        for j in range(3):
            x[i, j] = scratch[i, XN + j] + dt * scratch[i, EXT + j]


@njit(cache=True, fastmath=False, inline="always")
def _filter_substep(fx, fy, nr, bias, adj, inw, u, dt, fscratch):
    """One Euler substep of the filter's n neurons in place, input ``u``; ``fscratch`` (2, n)
    is working memory."""
    a, b, c, x0, gam = nr[0], nr[1], nr[2], nr[3], nr[4]
    n = fx.shape[0]
    for i in range(n):
        v = fx[i]
        fscratch[0, i] = v if v > 0.0 else 0.0
    for i in range(n):
        xv = fx[i]
        gate = 1.0 / (1.0 + math.exp(c * (xv - x0)))
        dx = -xv + 0.0 - a * gate * fy[i] + bias
        dy = -gam * fy[i] + b * fscratch[0, i]
        fscratch[1, i] = xv + dt * dx
        fy[i] = fy[i] + dt * dy
    for i in range(n):
        s = 0.0
        for k in range(n):
            s += adj[i, k] * fscratch[0, k]
        fscratch[1, i] += dt * s
    for i in range(n):
        fx[i] = fscratch[1, i] + dt * (inw[i] * u)


@njit(cache=True)
def burn_in(x, y, fx, fy, w, bias, nr, adj, cdrive, f_nr, f_bias, f_adj, drive, substeps):
    """Uncoupled burn-in, in place: CPG with drive only, filter with input 0."""
    m = x.shape[0]
    n = fx.shape[0]
    scratch = np.zeros((m, 15))
    for i in range(m):
        for j in range(3):
            scratch[i, EXT + j] = cdrive[j] * drive
    fscratch = np.empty((2, n))
    zeros = np.zeros(n)
    for _ in range(substeps):
        _cpg_substep(x, y, w, bias, nr, adj, scratch, NEURON_DT)
        _filter_substep(fx, fy, f_nr, f_bias, f_adj, zeros, 0.0, NEURON_DT, fscratch)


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

    scratch (m, 15) and fscratch (2, n) are working memory (columns of scratch: ``R`` …
    ``FO``); relu_rec (2, m, 3) and fout_rec (2, m) are written when ``record`` is True.
    Everything is indexed in place (no array views, the substeps inlined): the frame is
    most of the closed loop's cost beyond the physics.
    """
    m = x.shape[0]
    n = fx.shape[0]
    d0 = cdrive[0] * drive
    d1 = cdrive[1] * drive
    d2 = cdrive[2] * drive
    for i in range(m):
        for j in range(3):
            v = x[i, j]
            scratch[i, R0 + j] = v if v > 0.0 else 0.0
        scratch[i, A_FB] = fb[0] * right[i] * side_tilt + fb[1] * front[i] * front_tilt
        scratch[i, B_FB] = fb[2] * right[i] * side_tilt + fb[3] * front[i] * front_tilt
    for k in range(2):
        u = u0 if k == 0 else u1
        _filter_substep(fx, fy, f_nr, f_bias, f_adj, f_inw, u, NEURON_DT, fscratch)
        for q in range(n):  # the filter's relu'd outputs, once per neuron
            v = fx[q] + f_outbias
            fscratch[0, q] = v if v > 0.0 else 0.0
        for i in range(m):
            s = 0.0
            for q in range(n):
                s += f_outw[i, q] * fscratch[0, q]
            scratch[i, FO] = s
            scratch[i, EXT] = scratch[i, A_FB] + d0
            scratch[i, EXT + 1] = scratch[i, B_FB] + d1
            scratch[i, EXT + 2] = s + d2
        _cpg_substep(x, y, w, bias, nr, adj, scratch, NEURON_DT)
        if record:
            for i in range(m):
                fout_rec[k, i] = scratch[i, FO]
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
                d = (scratch[i, R0 + q] - (v if v > 0.0 else 0.0)) / FRAME_SECONDS
                s += d * amps[j, q]
            angle = s * ramp
            if j == 2 and dir_hip != 0.0:
                angle = angle * direction
            target = 2.0 * lim * (1.0 / (1.0 + math.exp(-(2.0 * angle / lim))) - 0.5) + zeros[j]
            if j == 0 and dir_hip == 0.0:
                target = target + direction
            actions[j * m + slot] = target * signs[j, slot]
