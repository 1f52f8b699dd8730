"""What a MuJoCo body senses each frame, as numba kernels shared by both episode loops.

The readable loop (``sim.episode``) reaches these through ``MujocoBody``; the
compiled loop (``sim.compiled``) calls them directly. Each rule exists once
(the step sensor's is ``bodies.sensor.sense``):

- :func:`observe` — the observation vector of ``bodies.base`` from MuJoCo's
  ``qpos``, touch sensors and foot sites;
- :func:`accumulate` — the per-physics-step foot readings of ``substep`` sampling;
- :func:`unstable` — when the physics has gone unstable.
"""

from __future__ import annotations

import math

from numba import njit


@njit(cache=True)
def observe(qpos, qadr, sensordata, touch_adr, site_xpos, foot_site, foot_radius, obs):
    """Fill ``obs`` (6 + 2m): side tilt, front tilt, height (m), heading (rad), x, y (m), then
    per foot its touch reading (N), then per foot the height of its lowest point (m).

    Tilts are the z components of the torso's left and forward axes (see
    ``bodies.mujoco_body``).
    """
    w, x, y, z = qpos[qadr + 3], qpos[qadr + 4], qpos[qadr + 5], qpos[qadr + 6]
    fwd_x = 1.0 - 2.0 * (y * y + z * z)
    fwd_y = 2.0 * (x * y + w * z)
    obs[0] = 2.0 * (y * z + w * x)  # left axis, z component
    obs[1] = 2.0 * (x * z - w * y)  # forward axis, z component
    obs[2] = qpos[qadr + 2]
    obs[3] = math.atan2(fwd_y, fwd_x)
    obs[4] = qpos[qadr]
    obs[5] = qpos[qadr + 1]
    m = touch_adr.shape[0]
    for i in range(m):
        obs[6 + i] = sensordata[touch_adr[i]]
        obs[6 + m + i] = site_xpos[foot_site[i], 2] - foot_radius


@njit(cache=True)
def accumulate(sensordata, touch_adr, site_xpos, foot_site, foot_radius, acc):
    """After one physics step: the largest touch reading and the lowest foot height so far
    this frame, per foot, in ``acc`` (2m: readings, then heights)."""
    m = touch_adr.shape[0]
    for i in range(m):
        r = sensordata[touch_adr[i]]
        h = site_xpos[foot_site[i], 2] - foot_radius
        if r > acc[i]:
            acc[i] = r
        if h < acc[m + i]:
            acc[m + i] = h


@njit(cache=True)
def unstable(qpos, qvel, qpos_adr, warnings, bad_warnings):
    """Whether the physics went unstable: a non-finite qpos or qvel, a count above 0 of any
    of MuJoCo's bad-state warnings (``warnings[bad_warnings]``: after a bad qpos, qvel or qacc
    MuJoCo resets the data itself, and its warning counters are what is left to see), or the
    torso centre below the floor."""
    for q in range(qpos.shape[0]):
        if not math.isfinite(qpos[q]):
            return True
    for q in range(qvel.shape[0]):
        if not math.isfinite(qvel[q]):
            return True
    for w in bad_warnings:
        if warnings[w] > 0:
            return True
    return qpos[qpos_adr + 2] < 0.0
