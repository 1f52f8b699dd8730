"""The learning protocol on the kinematic stand-in body against reference/protocol_*.npz."""

from __future__ import annotations

import json

import numpy as np
import pytest

from coroboree.method.social import ProtocolParams, run_pair, sensors_of
from coroboree.robot.bodies.standin import StandInBody
from coroboree.robot.control.controller import Controller
from coroboree.robot.genome import decode_controller

pytestmark = pytest.mark.golden

TOL = 1e-9


def _cases(reference_dir):
    return json.loads((reference_dir / "protocol_cases.json").read_text())


def _run_case(reference_dir, manifest, index: int, homeostasis: str):
    """Our protocol on the stand-in body for reference case ``index``: (case, ref arrays, run)."""
    case = _cases(reference_dir)[index]
    ref = np.load(reference_dir / case["file"])
    kind, idx = case["learner"]
    ind = manifest["individuals"][kind][idx]
    spec = decode_controller(kind, ind["cpg_body"], ind["filter"])
    params = ProtocolParams(n_frames=case["nframes"], homeostasis=homeostasis)
    run = run_pair(
        Controller(spec),
        StandInBody(spec),
        ref["teacher_z_raw"],
        case["seed"],
        params,
        direction=case["tilt_learner"],
        sync_period=case["learner_sync_period_frames"],
    )
    return case, ref, run


def _same_feedback(fb, ref_zsub):
    """z_L equal to the authors' at every substep but the last frame's two, which their code
    left at 0 (its preallocated trace; the neuron is off at t = N−1); ours holds z_L there,
    decaying from the frame before."""
    np.testing.assert_allclose(fb.zsub[:-2], ref_zsub[:-2], rtol=0, atol=TOL)
    assert list(ref_zsub[-2:]) == [0.0, 0.0]
    carried = fb.zsub[-3] * (1.0 - fb.gamma_dt)
    assert list(fb.zsub[-2:]) == [carried, carried * (1.0 - fb.gamma_dt)]


@pytest.mark.parametrize("index", range(10))
def test_protocol_case(reference_dir, manifest, index):
    case, ref, run = _run_case(reference_dir, manifest, index, "published")
    assert np.abs(run.z_teacher - ref["learner_input"]).max() <= TOL
    np.testing.assert_array_equal(sensors_of(run.free.trajectory).T, ref["free_sensors"])
    np.testing.assert_array_equal(sensors_of(run.sync.trajectory).T, ref["sync_sensors"])
    if "delays_s" not in case:
        assert run.delays is None and run.learning is None and run.selfsync is None
        return
    d = run.delays
    assert d is not None
    assert [[round(lag * 0.015, 9) for lag in lags] for lags in d.lags] == [
        [round(v, 9) for v in limb] for limb in case["delays_s"]
    ]
    assert list(d.thresholds) == case["n_thresh"]
    np.testing.assert_allclose(d.heights, case["peak_heights"], rtol=0, atol=TOL)
    wl, ss = run.learning.feedback, run.selfsync.feedback
    np.testing.assert_array_equal(sensors_of(run.learning.trajectory).T, ref["wl_sensors"])
    np.testing.assert_array_equal(wl.S.T, ref["wl_S"])
    np.testing.assert_allclose(
        wl.weights.T, ref["wl_weights_vs_time"], rtol=0, atol=TOL
    )  # NaNs must match
    _same_feedback(wl, ref["wl_feedback"])
    np.testing.assert_allclose(wl.w, case["final_weights"], rtol=0, atol=TOL)
    np.testing.assert_array_equal(sensors_of(run.selfsync.trajectory).T, ref["ss_sensors"])
    np.testing.assert_array_equal(ss.S.T, ref["ss_S"])
    _same_feedback(ss, ref["ss_feedback"])
    np.testing.assert_allclose(ss.threshold, ref["ss_threshold_vs_time"], rtol=0, atol=TOL)


def test_the_paper_homeostasis_rule_differs_from_the_published_one(reference_dir, manifest):
    """Eq. 11 of the paper and the authors' code disagree below E/k; both are selectable."""
    out = {}
    for rule in ("paper", "published"):
        _, _, run = _run_case(reference_dir, manifest, 0, rule)
        out[rule] = run.selfsync.feedback.threshold
    lowered = np.nanmin(out["published"]) < 1.0
    assert lowered, "this case should drive the threshold down (feedback below E/k)"
    assert not np.allclose(out["paper"], out["published"], equal_nan=True)
