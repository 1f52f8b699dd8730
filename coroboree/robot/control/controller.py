"""A running controller: a frozen spec plus the mutable state of one episode.

``Controller(spec)`` compiles the spec to arrays once; ``reset(seed, drive)``
makes the seeded initial state and runs the burn-in; ``step(...)`` advances
one frame and returns the joint targets. ``backend="numpy"`` runs the
readable reference, ``"numba"`` (the default) the compiled kernels.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from coroboree.robot.control import reference
from coroboree.robot.control.params import (
    BURN_IN_SUBSTEPS,
    SUBSTEPS,
    ControllerArrays,
    controller_arrays,
)
from coroboree.robot.genome import FILTER_NEURONS, ControllerSpec

BACKENDS = ("numba", "numpy")


def initial_state(n_limbs: int, n_filter: int, seed: int) -> tuple[np.ndarray, ...]:
    """Seeded initial state (Appendix A): x = −U(0,1), y = 0.

    The CPG draws 3 values per module, module after module, from
    ``default_rng(seed)``; the filter draws one per neuron from
    ``default_rng(seed + 1)``. Returns x (m, 3), y (m, 3), fx (n,), fy (n,).
    """
    rng = np.random.default_rng(seed)
    x = np.empty((n_limbs, 3))
    for i in range(n_limbs):
        x[i] = -rng.random(3)
    frng = np.random.default_rng(seed + 1)
    fx = np.empty(n_filter)
    for i in range(n_filter):
        fx[i] = -frng.random(1)[0]
    return x, np.zeros((n_limbs, 3)), fx, np.zeros(n_filter)


class ControllerState(NamedTuple):
    """The arrays one episode's frames update, in the order the compiled kernel takes them:
    x, y (m, 3) CPG states; fx, fy (n,) filter states; work the kernels' working memory
    (``fast.work_size``); relu_rec (2, m, 3) and fout_rec (2, m) per-substep records; actions (3m,)."""

    x: np.ndarray
    y: np.ndarray
    fx: np.ndarray
    fy: np.ndarray
    work: np.ndarray
    relu_rec: np.ndarray
    fout_rec: np.ndarray
    actions: np.ndarray


class Controller:
    """The CPG + filter controller of one robot.

    Attributes after ``reset``: x, y (m, 3) CPG states; fx, fy (n,) filter
    states; actions (3m,) the last joint targets in body order (rad).
    """

    def __init__(self, spec: ControllerSpec, backend: str = "numba") -> None:
        if backend not in BACKENDS:
            raise ValueError(f"unknown controller backend {backend!r}; expected one of {BACKENDS}")
        self.spec = spec
        self.backend = backend
        self.p: ControllerArrays = controller_arrays(spec)
        m = self.p.n_limbs
        self.n_limbs = m
        self.n_filter = FILTER_NEURONS if spec.filter is not None else 1
        self.actions = np.zeros(3 * m)
        self.relu_rec = np.zeros((SUBSTEPS, m, 3))
        self.fout_rec = np.zeros((SUBSTEPS, m))
        self.x, self.y, self.fx, self.fy = initial_state(m, self.n_filter, 0)
        self.work = np.zeros(0)  # the compiled kernels' working memory
        if backend == "numba":
            from coroboree.robot.control import fast

            self._fast = fast
            p = self.p
            self.work = np.zeros(fast.work_size(m, self.n_filter))
            self._cpg_args = (p.sizes, p.w, p.bias, p.neuron, p.adj, p.drive)
            self._frame_params = p.kernel_args()

    def set_state(self, x: np.ndarray, fx: np.ndarray) -> None:
        """Set membrane states directly (adaptation states start at 0)."""
        self.x = np.array(x, dtype=np.float64).reshape(self.n_limbs, 3).copy()
        self.y = np.zeros_like(self.x)
        self.fx = np.array(fx, dtype=np.float64).reshape(self.n_filter).copy()
        self.fy = np.zeros_like(self.fx)

    def reset(self, seed: int, drive: float, burn_in: int = BURN_IN_SUBSTEPS) -> None:
        """Seeded initial state, then ``burn_in`` uncoupled substeps at ``drive``."""
        self.x, self.y, self.fx, self.fy = initial_state(self.n_limbs, self.n_filter, seed)
        if burn_in <= 0:
            return
        p = self.p
        if self.backend == "numba":
            self._fast.burn_in(
                self.x,
                self.y,
                self.fx,
                self.fy,
                *self._cpg_args,
                p.f_neuron,
                p.f_bias,
                p.f_adj,
                float(drive),
                int(burn_in),
            )
        else:
            reference.burn_in(p, self.x, self.y, self.fx, self.fy, float(drive), int(burn_in))

    def step(
        self,
        u0: float,
        u1: float,
        side_tilt: float,
        front_tilt: float,
        drive: float,
        direction: float,
        ramp: float,
        record: bool = False,
    ) -> np.ndarray:
        """Advance one frame; returns ``self.actions`` (3m,), rad, body order.

        u0, u1: filter input for the two substeps. With ``record`` the relu'd
        CPG outputs and the filter output of both substeps go to
        ``relu_rec`` and ``fout_rec``.
        """
        if self.backend == "numba":
            self._fast.frame(
                self.x,
                self.y,
                self.fx,
                self.fy,
                *self._frame_params,
                u0,
                u1,
                side_tilt,
                front_tilt,
                drive,
                direction,
                ramp,
                self.actions,
                self.work,
                record,
                self.relu_rec,
                self.fout_rec,
            )
        else:
            reference.frame(
                self.p,
                self.x,
                self.y,
                self.fx,
                self.fy,
                u0,
                u1,
                side_tilt,
                front_tilt,
                drive,
                direction,
                ramp,
                self.actions,
                self.relu_rec if record else None,
                self.fout_rec if record else None,
            )
        return self.actions

    def state(self) -> ControllerState:
        """The current state arrays (replaced by ``reset``: ask again after it)."""
        return ControllerState(
            self.x,
            self.y,
            self.fx,
            self.fy,
            self.work,
            self.relu_rec,
            self.fout_rec,
            self.actions,
        )

    def motor_signal(self) -> np.ndarray:
        """Per-limb complex motor signal relu(A) + i·relu(B) of the current state, (m,)."""
        r = np.maximum(self.x, 0.0)
        return r[:, 0] + 1j * r[:, 1]
