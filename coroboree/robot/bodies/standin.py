"""The kinematic stand-in body of ``reference/README.md``: no physics, exact sensors.

It never moves or tilts. Its foot sensor of limb i fires at frame t when
u_i(t−2) < 0 ≤ u_i(t−1), where u_i(k) is the upper-joint target of limb i sent
at frame k minus limb_sign_i · leg_zero; never in frames 0 and 1. As a
contact signal: contact_i(t) = [u_i(t−1) ≥ 0], and "in contact" before any
target was sent, so that the onset rule with no debounce gives exactly the
sensor above (``StepSensor(debounce=1)``). The authors' protocol was run on this body to make
``reference/protocol_*.npz``.
"""

from __future__ import annotations

import numpy as np

from coroboree.robot.bodies.base import HEIGHT, READINGS
from coroboree.robot.bodies.sensor import StepSensor
from coroboree.robot.genome import ControllerSpec


class StandInBody:
    """Kinematic stand-in; see the module docstring."""

    standing_height = 1.0
    sensor = StepSensor(debounce=1)

    def __init__(self, spec: ControllerSpec) -> None:
        layout = spec.layout
        self.morphology = layout.name
        self.n_limbs = layout.n_limbs
        self.obs_size = READINGS + 2 * self.n_limbs
        self._offset = np.array(layout.limb_sign_leg, dtype=float) * spec.body.leg_zero
        self._pending = np.zeros(self.n_limbs)
        self._sent = np.zeros(self.n_limbs)
        self._has_sent = False

    def reset(self) -> None:
        self._pending[:] = 0.0
        self._sent[:] = 0.0
        self._has_sent = False

    def set_targets(self, actions: np.ndarray) -> None:
        self._pending[:] = actions[: self.n_limbs] - self._offset

    def advance(self) -> None:
        self._sent[:] = self._pending
        self._has_sent = True

    def read(self, obs: np.ndarray) -> None:
        m = self.n_limbs
        obs[:READINGS] = 0.0
        obs[HEIGHT] = self.standing_height
        if self._has_sent:
            obs[READINGS : READINGS + m] = self._sent >= 0.0
        else:
            obs[READINGS : READINGS + m] = 1.0
        obs[READINGS + m :] = np.inf  # no proximity: only the contact reading counts

    def unstable(self) -> bool:
        return False

    def instability(self) -> str:
        return "stable (no physics)"

    def warning_counts(self) -> dict[str, int]:
        return {}
