"""The controller compiled with numba: the same arithmetic as ``reference.py``.

Kernels work in place and allocate nothing per frame. A frame's working values live in one
flat array, ``work`` (:class:`Layout`), limbs innermost, so that the per-limb loops run over
consecutive numbers. The numbers of limbs m and filter neurons n come in as the lengths of
the two tuples ``sizes`` (``ControllerArrays.sizes``). A tuple's length is part of its numba
type, so numba compiles and caches one kernel per layout, with m and n constants that LLVM
unrolls and vectorises. Each neuron's arithmetic, and the order of every sum, is the
reference's; ``tests/unit/test_controller_fast.py`` checks the kernels against it.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from coroboree.robot.control.params import FRAME_SECONDS, NEURON_DT


class Layout(NamedTuple):
    """Offsets into ``work`` for m limbs and n filter neurons, and its length ``size``.

    Each CPG block holds 3m values, neuron j of limb i at block + j·m + i: x, y, relu(x) (r),
    the next x (xn), the external input (ext), relu(x) at the frame's start (r0), the gates (g),
    the joint targets' derivatives (d). Then the two tilt feedbacks (afb, bfb; m each), the
    weights inside a module (w; 9, row-major), the coupling (adj; m × m). The filter's blocks
    hold n values each: x, y, relu, the next x, the gates; then its coupling (n × n), input
    weights (n) and output weights (m × n, row-major).
    """

    x: int
    y: int
    r: int
    xn: int
    ext: int
    r0: int
    g: int
    d: int
    afb: int
    bfb: int
    w: int
    adj: int
    fx: int
    fy: int
    fr: int
    fxn: int
    fg: int
    fadj: int
    finw: int
    foutw: int
    size: int


@njit(cache=True, inline="always")
def _layout(m, n):
    """The :class:`Layout` of m limbs and n filter neurons."""
    x = 0
    y = x + 3 * m
    r = y + 3 * m
    xn = r + 3 * m
    ext = xn + 3 * m
    r0 = ext + 3 * m
    g = r0 + 3 * m
    d = g + 3 * m
    afb = d + 3 * m
    bfb = afb + m
    w = bfb + m
    adj = w + 9
    fx = adj + m * m
    fy = fx + n
    fr = fy + n
    fxn = fr + n
    fg = fxn + n
    fadj = fg + n
    finw = fadj + n * n
    foutw = finw + n
    size = foutw + m * n
    return Layout(
        x, y, r, xn, ext, r0, g, d, afb, bfb, w, adj, fx, fy, fr, fxn, fg, fadj, finw, foutw, size
    )


def work_size(m: int, n: int) -> int:
    """The length of the ``work`` array for m limbs and n filter neurons."""
    return int(_layout(m, n).size)


@njit(cache=True, inline="always")
def _load(t, m, n, x, y, fx, fy, w, adj, f_adj, f_inw, f_outw):
    """Copy the states and the weights into ``work``."""
    off = _layout(m, n)
    for i in range(m):
        for j in range(3):
            t[off.x + j * m + i] = x[i, j]
            t[off.y + j * m + i] = y[i, j]
        for k in range(m):
            t[off.adj + i * m + k] = adj[i, k]
        for q in range(n):
            t[off.foutw + i * n + q] = f_outw[i, q]
    for j in range(3):
        for k in range(3):
            t[off.w + 3 * j + k] = w[j, k]
    for i in range(n):
        t[off.fx + i] = fx[i]
        t[off.fy + i] = fy[i]
        t[off.finw + i] = f_inw[i]
        for k in range(n):
            t[off.fadj + i * n + k] = f_adj[i, k]


@njit(cache=True, inline="always")
def _store(t, m, n, x, y, fx, fy):
    """Copy the states back from ``work``."""
    off = _layout(m, n)
    for i in range(m):
        for j in range(3):
            x[i, j] = t[off.x + j * m + i]
            y[i, j] = t[off.y + j * m + i]
    for i in range(n):
        fx[i] = t[off.fx + i]
        fy[i] = t[off.fy + i]


@njit(cache=True, inline="always")
def _cpg_substep(t, m, n, nr, bias, dt):
    """One Euler substep of the m limbs' Matsuoka neurons in ``work``; the external input is
    its ``ext`` rows."""
    off = _layout(m, n)
    a, b, c, x0, gam = nr[0], nr[1], nr[2], nr[3], nr[4]
    for k in range(3 * m):
        v = t[off.x + k]
        t[off.r + k] = v if v > 0.0 else 0.0
    for k in range(3 * m):
        t[off.g + k] = 1.0 / (1.0 + math.exp(c * (t[off.x + k] - x0)))
    for j in range(3):
        bj = bias[j]
        w0, w1, w2 = t[off.w + 3 * j], t[off.w + 3 * j + 1], t[off.w + 3 * j + 2]
        for i in range(m):
            s = 0.0
            s += t[off.r + i] * w0
            s += t[off.r + m + i] * w1
            s += t[off.r + 2 * m + i] * w2
            k = j * m + i
            xv = t[off.x + k]
            yv = t[off.y + k]
            dx = -xv + s - a * t[off.g + k] * yv + bj
            dy = -gam * yv + b * t[off.r + k]
            t[off.xn + k] = xv + dt * dx
            t[off.y + k] = yv + dt * dy
    for i in range(m):
        s = 0.0
        for k in range(m):
            s += t[off.adj + i * m + k] * t[off.r + 2 * m + k]
        t[off.xn + 2 * m + i] += dt * s
    for k in range(3 * m):
        t[off.x + k] = t[off.xn + k] + dt * t[off.ext + k]


@njit(cache=True, inline="always")
def _filter_substep(t, m, n, nr, bias, u, dt):
    """One Euler substep of the filter's n neurons in ``work``, input ``u``."""
    off = _layout(m, n)
    a, b, c, x0, gam = nr[0], nr[1], nr[2], nr[3], nr[4]
    for i in range(n):
        v = t[off.fx + i]
        t[off.fr + i] = v if v > 0.0 else 0.0
    for i in range(n):
        t[off.fg + i] = 1.0 / (1.0 + math.exp(c * (t[off.fx + i] - x0)))
    for i in range(n):
        xv = t[off.fx + i]
        yv = t[off.fy + i]
        dx = -xv + 0.0 - a * t[off.fg + i] * yv + bias
        dy = -gam * yv + b * t[off.fr + i]
        t[off.fxn + i] = xv + dt * dx
        t[off.fy + i] = yv + dt * dy
    for i in range(n):
        s = 0.0
        for k in range(n):
            s += t[off.fadj + i * n + k] * t[off.fr + k]
        t[off.fxn + i] += dt * s
    for i in range(n):
        t[off.fx + i] = t[off.fxn + i] + dt * (t[off.finw + i] * u)


@njit(cache=True)
def burn_in(x, y, fx, fy, sizes, w, bias, nr, adj, cdrive, f_nr, f_bias, f_adj, drive, substeps):
    """Uncoupled burn-in, in place: CPG with drive only, filter with input 0."""
    m, n = len(sizes[0]), len(sizes[1])
    off = _layout(m, n)
    t = np.zeros(off.size)
    zeros = np.zeros(n)
    _load(t, m, n, x, y, fx, fy, w, adj, f_adj, zeros, np.zeros((m, n)))
    for j in range(3):
        for i in range(m):
            t[off.ext + j * m + i] = cdrive[j] * drive
    for _ in range(substeps):
        _cpg_substep(t, m, n, nr, bias, NEURON_DT)
        _filter_substep(t, m, n, f_nr, f_bias, 0.0, NEURON_DT)
    _store(t, m, n, x, y, fx, fy)


@njit(cache=True)
def frame(
    x,
    y,
    fx,
    fy,
    sizes,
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
    work,
    record,
    relu_rec,
    fout_rec,
):
    """One 15 ms frame in place; see ``reference.frame`` for the meaning.

    sizes: ``ControllerArrays.sizes``; work: its working memory (:func:`work_size`);
    relu_rec (2, m, 3) and fout_rec (2, m) are written when ``record`` is True. The frame is
    most of the closed loop's cost beyond the physics.
    """
    m, n = len(sizes[0]), len(sizes[1])
    t = work
    off = _layout(m, n)
    _load(t, m, n, x, y, fx, fy, w, adj, f_adj, f_inw, f_outw)
    d0 = cdrive[0] * drive
    d1 = cdrive[1] * drive
    d2 = cdrive[2] * drive
    for k in range(3 * m):
        v = t[off.x + k]
        t[off.r0 + k] = v if v > 0.0 else 0.0
    for i in range(m):
        t[off.afb + i] = fb[0] * right[i] * side_tilt + fb[1] * front[i] * front_tilt
        t[off.bfb + i] = fb[2] * right[i] * side_tilt + fb[3] * front[i] * front_tilt
    for sub in range(2):
        u = u0 if sub == 0 else u1
        _filter_substep(t, m, n, f_nr, f_bias, u, NEURON_DT)
        for q in range(n):  # the filter's relu'd outputs, once per neuron
            v = t[off.fx + q] + f_outbias
            t[off.fr + q] = v if v > 0.0 else 0.0
        for i in range(m):
            s = 0.0
            for q in range(n):
                s += t[off.foutw + i * n + q] * t[off.fr + q]
            if record:
                fout_rec[sub, i] = s
            t[off.ext + i] = t[off.afb + i] + d0
            t[off.ext + m + i] = t[off.bfb + i] + d1
            t[off.ext + 2 * m + i] = s + d2
        _cpg_substep(t, m, n, nr, bias, NEURON_DT)
        if record:
            for i in range(m):
                for j in range(3):
                    v = t[off.x + j * m + i]
                    relu_rec[sub, i, j] = v if v > 0.0 else 0.0
    for k in range(3 * m):  # each joint target's derivative of the motor outputs, once
        v = t[off.x + k]
        t[off.d + k] = (t[off.r0 + k] - (v if v > 0.0 else 0.0)) / FRAME_SECONDS
    for j in range(3):
        lim = limits[j]
        a0, a1, a2 = amps[j, 0], amps[j, 1], amps[j, 2]
        for slot in range(m):
            i = body_order[slot]
            s = 0.0
            s += t[off.d + i] * a0
            s += t[off.d + m + i] * a1
            s += t[off.d + 2 * m + i] * a2
            angle = s * ramp
            if j == 2 and dir_hip != 0.0:
                angle = angle * direction
            target = 2.0 * lim * (1.0 / (1.0 + math.exp(-(2.0 * angle / lim))) - 0.5) + zeros[j]
            if j == 0 and dir_hip == 0.0:
                target = target + direction
            actions[j * m + slot] = target * signs[j, slot]
    _store(t, m, n, x, y, fx, fy)
