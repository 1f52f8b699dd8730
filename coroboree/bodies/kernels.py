"""What a MuJoCo body senses each frame, as numba kernels shared by both episode loops.

The readable loop (``sim.episode``) reaches these through ``MujocoBody.read``
and ``StepDetector``; the compiled loop (``sim.compiled``) calls them
directly. Each rule exists once:

- :func:`observe` — the observation vector of ``bodies.base`` from MuJoCo's
  ``qpos`` and touch sensors;
- :func:`detect_steps` — step events (contact onsets after ``debounce`` frames
  without contact) from one frame of contacts;
- :func:`unstable` — when the physics has gone unstable.
"""

from __future__ import annotations

import math

from numba import njit


@njit(cache=True)
def observe(qpos, qadr, sensordata, touch_adr, obs):
    """Fill ``obs`` (6 + m): side tilt, front tilt, height (m), heading (rad), x, y (m), contacts.

    Tilts are the z components of the torso's left and forward axes (see
    ``bodies.mujoco_body``); a foot is in contact (1.0) when its touch sensor
    reads more than 0.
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
    for i in range(touch_adr.shape[0]):
        obs[6 + i] = 1.0 if sensordata[touch_adr[i]] > 0.0 else 0.0


@njit(cache=True)
def detect_steps(contacts, off, debounce, events):
    """Step events of one frame: foot i is in contact now (> 0.5) after ≥ ``debounce`` frames off.

    ``off`` (int64, per foot) counts the frames each foot has been out of
    contact and is updated in place; ``events`` (bool) receives the result.
    """
    for i in range(events.shape[0]):
        down = contacts[i] > 0.5
        events[i] = down and off[i] >= debounce
        off[i] += 1
        if down:
            off[i] = 0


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
