"""A controller spec turned into plain NumPy arrays, once per robot.

The arrays are what both the readable NumPy controller and the compiled one
read; nothing here changes during an episode.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from coroboree.robot.genome import ControllerSpec

# Time constants of the controller (METHOD §0).
FRAME_SECONDS = 0.015  # Δt: one physics ↔ controller exchange, s
NEURON_DT = 0.15  # dt: one Euler substep, CPG time units
SUBSTEPS = 2  # substeps per frame
BURN_IN_SUBSTEPS = 1000
RAMP_FRAMES = 50  # joint amplitude ramp in the learning protocol (20 in evolution)


def seconds_to_frames(seconds: float) -> int:
    """The number of whole control frames closest to ``seconds``."""
    return int(round(seconds / FRAME_SECONDS))


@dataclass(frozen=True, eq=False)
class ControllerArrays:
    """Arrays of one controller; m limbs, n filter neurons.

    neuron: [a, b, c, x0, gam] of the CPG neurons; w (3, 3); bias (3,);
    drive (3,); adj (m, m); front, right (m,) tilt signs by module;
    fb (4,): [a_side, a_front, b_side, b_front]; amps (3, 3): rows leg, knee,
    hip weights over (A, B, interneuron); zeros (3,) and limits (3,) of the
    leg, knee, hip targets; body_order (m,) int; signs (3, m) in body order;
    dir_hip: 1.0 when the direction multiplies the hip/coxa target, else 0.0
    (then it is an offset added to the leg target).
    Filter: f_neuron [a, b, c, x0, gam]; f_adj (n, n); f_bias (scalar as
    (1,)); f_inw (n,); f_outw (m, n); f_decay (scalar as (1,)); f_outbias.
    has_filter is False for a spec without a filter (its output is then 0).
    """

    n_limbs: int
    neuron: np.ndarray
    w: np.ndarray
    bias: np.ndarray
    drive: np.ndarray
    adj: np.ndarray
    front: np.ndarray
    right: np.ndarray
    fb: np.ndarray
    amps: np.ndarray
    zeros: np.ndarray
    limits: np.ndarray
    body_order: np.ndarray
    signs: np.ndarray
    dir_hip: float
    has_filter: bool
    f_neuron: np.ndarray
    f_adj: np.ndarray
    f_bias: float
    f_inw: np.ndarray
    f_outw: np.ndarray
    f_decay: float
    f_outbias: float

    @property
    def sizes(self) -> tuple[tuple[int, ...], tuple[int, ...]]:
        """m and n as the lengths of two tuples: the compiled kernels' layout (their numba type)."""
        return tuple(range(self.n_limbs)), tuple(range(self.f_adj.shape[0]))

    def kernel_args(self) -> tuple:
        """The parameters in the order the compiled frame kernel takes them."""
        return (
            self.sizes,
            self.w,
            self.bias,
            self.neuron,
            self.adj,
            self.drive,
            self.front,
            self.right,
            self.fb,
            self.amps,
            self.zeros,
            self.limits,
            self.body_order,
            self.signs,
            self.dir_hip,
            self.f_neuron,
            self.f_bias,
            self.f_adj,
            self.f_inw,
            self.f_outw,
            self.f_outbias,
        )


def _arr(v: object) -> np.ndarray:
    return np.ascontiguousarray(np.array(v, dtype=np.float64))


def controller_arrays(spec: ControllerSpec) -> ControllerArrays:
    """Flatten ``spec`` into the arrays the controller kernels read."""
    layout = spec.layout
    m = layout.n_limbs
    c, b, f = spec.cpg, spec.body, spec.filter
    nr = c.neuron
    if f is None:
        n = 1
        f_neuron = _arr([2.0, 0.3, 4.0, 1.0, 0.03])
        f_adj, f_inw, f_outw = np.zeros((n, n)), np.zeros(n), np.zeros((m, n))
        f_bias, f_decay, f_outbias = 0.0, 0.0, 0.0
    else:
        fn = f.neuron
        f_neuron = _arr([fn.a, fn.b, fn.c, fn.x0, fn.gam])
        f_adj, f_inw, f_outw = _arr(f.adj), _arr(f.input_weights), _arr(f.outw)
        f_bias, f_decay, f_outbias = float(f.bias), float(f.decay), float(f.out_bias)
    return ControllerArrays(
        n_limbs=m,
        neuron=_arr([nr.a, nr.b, nr.c, nr.x0, nr.gam]),
        w=_arr(c.w),
        bias=_arr(c.bias),
        drive=_arr(c.drive),
        adj=_arr(c.adj),
        front=_arr(layout.front),
        right=_arr(layout.right),
        fb=_arr([b.a_side, b.a_front, b.b_side, b.b_front]),
        amps=_arr([b.leg_amp, b.knee_amp, b.hip_amp]),
        zeros=_arr([b.leg_zero, b.knee_zero, b.hip_zero]),
        limits=_arr(b.limits),
        body_order=np.array(layout.body_order, dtype=np.int64),
        signs=_arr([layout.limb_sign_leg, layout.limb_sign_knee, layout.limb_sign_hip]),
        dir_hip=1.0 if layout.direction_multiplies_hip else 0.0,
        has_filter=f is not None,
        f_neuron=f_neuron,
        f_adj=f_adj,
        f_bias=f_bias,
        f_inw=f_inw,
        f_outw=f_outw,
        f_decay=f_decay,
        f_outbias=f_outbias,
    )
