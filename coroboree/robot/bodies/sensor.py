"""The step sensor: which foot contacts count as step events (METHOD §3: swing-to-stance).

A body's sensor is part of its parameters (``QuadrupedParams.sensor``,
``HexapodParams.sensor``), so it is in every job key and calibrated with the
body, per morphology, never per robot. Every rule is causal: the event of
frame t is decided from what the foot sensed up to frame t.

Per frame the body reports, per foot, its touch reading (the normal force in
the foot site's zone, N: the last physics step's, or the largest over the
frame's physics steps with ``sampling = "substep"``) and the height of the
foot's lowest point above the floor (m; the lowest over the frame's steps
with ``"substep"``). Then, per foot:

1. in contact: reading > ``contact_force``, or height < ``clearance``;
2. an onset: in contact after at least ``debounce`` frames out of contact;
3. the onset becomes an event at the first frame, within ``impact_window``
   frames from it and while the foot stays down, whose reading exceeds
   ``impact_force`` (at once when ``impact_force`` is 0);
4. that event registers with probability p = ``keep`` (× (1 − exp(−(F /
   keep_force)²)) with F the reading, when ``keep_force`` > 0), drawn from
   uniform numbers seeded by the episode: a lossy sensor that stays
   deterministic.

The defaults are the sensor the project used before it had one: contact
when the touch sensor reads anything, an onset after 2 frames off.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numba import njit

SAMPLING = ("frame", "substep")


class SensorConstants(NamedTuple):
    """The sensor's rules as the kernel reads them (see :class:`StepSensor`)."""

    debounce: int
    contact_force: float
    clearance: float
    impact_force: float
    impact_window: int
    keep: float
    keep_force: float


@dataclass(frozen=True)
class StepSensor:
    """A morphology's step sensor (see the module docstring for the rules).

    debounce: frames out of contact before an onset counts (≥ 1);
    contact_force: N; clearance: m (0: off); sampling: "frame" | "substep";
    impact_force: N (0: off); impact_window: frames (≥ 1); keep: probability
    in (0, 1]; keep_force: N (0: the probability does not depend on the force).
    """

    debounce: int = 2
    contact_force: float = 0.0
    clearance: float = 0.0
    sampling: str = "frame"
    impact_force: float = 0.0
    impact_window: int = 1
    keep: float = 1.0
    keep_force: float = 0.0

    def __post_init__(self) -> None:
        if self.debounce < 1:
            raise ValueError(f"sensor.debounce must be at least 1 frame, got {self.debounce}")
        if self.impact_window < 1:
            raise ValueError(
                f"sensor.impact_window must be at least 1 frame, got {self.impact_window}"
            )
        if self.sampling not in SAMPLING:
            raise ValueError(f"sensor.sampling must be one of {SAMPLING}, got {self.sampling!r}")
        if not 0.0 < self.keep <= 1.0:
            raise ValueError(f"sensor.keep must be in (0, 1], got {self.keep}")
        for name in ("contact_force", "clearance", "impact_force", "keep_force"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"sensor.{name} must be a non-negative number, got {value}")

    @property
    def lossy(self) -> bool:
        return self.keep < 1.0 or self.keep_force > 0.0

    def constants(self) -> SensorConstants:
        return SensorConstants(
            int(self.debounce),
            float(self.contact_force),
            float(self.clearance),
            float(self.impact_force),
            int(self.impact_window),
            float(self.keep),
            float(self.keep_force),
        )

    def uniforms(self, n_frames: int, n_feet: int, seed: int) -> np.ndarray:
        """The uniform numbers of a lossy sensor for one episode, (N, m); zeros otherwise."""
        if not self.lossy:
            return np.zeros((n_frames, n_feet))
        return np.random.default_rng(seed).random((n_frames, n_feet))


@njit(cache=True)
def sense(readings, heights, c, off, pending, u_row, contacts, events):
    """One frame of the step sensor for every foot.

    readings (m,) N and heights (m,) m of this frame; c: SensorConstants;
    off (m,) int64 frames out of contact so far and pending (m,) int64
    frames left for an onset's impact, both updated in place; u_row (m,)
    this frame's uniform numbers; contacts, events (m,) bool receive the result.
    """
    for i in range(events.shape[0]):
        down = readings[i] > c.contact_force or (c.clearance > 0.0 and heights[i] < c.clearance)
        contacts[i] = down
        if down and off[i] >= c.debounce:
            pending[i] = c.impact_window
        elif not down:
            pending[i] = 0
        event = False
        if pending[i] > 0:
            if c.impact_force <= 0.0 or readings[i] > c.impact_force:
                pending[i] = 0
                p = c.keep
                if c.keep_force > 0.0:
                    x = readings[i] / c.keep_force
                    p *= 1.0 - math.exp(-x * x)
                event = p >= 1.0 or u_row[i] < p
            else:
                pending[i] -= 1
        events[i] = event
        off[i] += 1
        if down:
            off[i] = 0
