"""z_L holds its value at every frame of a feedback stage, the last one too (issue 12, item 10).

The authors' code ran the LIF neuron for 100 < t < N−1 and left the last frame
of its preallocated feedback trace at 0: z_L dropped to 0 at the stage's last
frame, the self-sync filter heard 0 there, and the pair's mean feedback and
d(z_L, z_T) counted that 0.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from coroboree.method.social import Delays, LIFFeedback, ProtocolParams, pair_measures, run_pair
from coroboree.robot.bodies.standin import StandInBody
from coroboree.robot.control.controller import Controller
from coroboree.robot.control.lif import lif_frame
from coroboree.robot.genome import decode_controller

N = 400
PARAMS = ProtocolParams(n_frames=N)
DELAYS = Delays(((3,), (5, 12)), (0.5, 0.4), (1, 1))


def _events() -> np.ndarray:
    t = np.arange(N)
    return np.stack([t % 9 == 0, t % 11 == 4], axis=1)


def _feedback(learning: bool) -> LIFFeedback:
    return LIFFeedback(
        DELAYS,
        np.array([1.2, 0.9]),
        1.3,
        PARAMS,
        teacher=np.full(N, 8.0) if learning else None,
        teacher_mean=None if learning else 8.0,
    )


def _run_reference(fb: LIFFeedback) -> np.ndarray:
    events = _events()
    return np.array([fb(t, events[t]) for t in range(N)])


def _run_kernel(fb: LIFFeedback) -> np.ndarray:
    events, a, c = _events(), fb.arrays(), fb.constants()
    u, out = np.zeros(2), np.zeros((N, 2))
    for t in range(N):
        lif_frame(t, N, events[t], a, c, u)
        out[t] = u
    return out


@pytest.mark.parametrize("learning", [False, True])
@pytest.mark.parametrize("run", [_run_reference, _run_kernel])
def test_the_last_frame_of_the_feedback_trace_is_filled(learning, run):
    fb = _feedback(learning)
    u = run(fb)
    z, decay = fb.zsub, 1.0 - fb.gamma_dt
    assert z[-3] > 0.0
    assert z[-2] == z[-3] * decay and z[-1] == z[-2] * decay, "z_L dropped at the last frame"
    assert not z[: 2 * (PARAMS.feedback_start + 1)].any()  # off until feedback_start, as before
    # the neuron, learning and homeostasis stay off at t = N−1 (Appendix A)
    assert not fb.S[-1].any()
    assert np.isnan(fb.threshold[-1]) and np.isnan(fb.weights[-1]).all()
    if not learning:  # self-sync: the filter hears z_L in the last frame too
        assert tuple(u[-1]) == (z[-2], z[-1])
    else:
        assert tuple(u[-1]) == (8.0, 8.0 * decay)


def test_both_implementations_agree():
    for learning in (False, True):
        a, b = _feedback(learning), _feedback(learning)
        assert np.array_equal(_run_reference(a), _run_kernel(b))
        for name in ("zsub", "S", "w", "state"):
            assert np.array_equal(getattr(a, name), getattr(b, name)), name


def test_the_pair_measures_see_the_last_frame(manifest, reference_dir):
    """On the stand-in body, the stored z_L trace has no 0 at its end and the mean feedback is
    its plain mean."""
    case = json.loads((reference_dir / "protocol_cases.json").read_text())[0]
    ref = np.load(reference_dir / case["file"])
    kind, idx = case["learner"]
    ind = manifest["individuals"][kind][idx]
    spec = decode_controller(kind, ind["cpg_body"], ind["filter"])
    params = ProtocolParams(n_frames=case["nframes"], homeostasis="published")
    run = run_pair(
        Controller(spec),
        StandInBody(spec),
        ref["teacher_z_raw"],
        case["seed"],
        params,
        direction=case["tilt_learner"],
        sync_period=case["learner_sync_period_frames"],
    )
    assert run.selfsync is not None
    row, traces = pair_measures(run, 20, spec.filter.decay, "paper", params.gamma)
    z_l = traces["z_learned"]
    assert z_l[-2] > 0.0 and z_l[-1] == run.selfsync.feedback.zsub[-2] > 0.0
    assert row["mean_feedback"] == float(np.mean(z_l))
    # the self-sync filter heard z_L at the last frame (it heard 0 before)
    u = run.selfsync.trajectory.filter_input
    assert tuple(u[-1]) == tuple(run.selfsync.feedback.zsub[-2:])
