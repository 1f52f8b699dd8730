"""Frame by frame against the authors' controller (reference/controller_*.npz)."""

from __future__ import annotations

import numpy as np
import pytest

from coroboree.robot.control.controller import Controller
from coroboree.robot.control.params import NEURON_DT, RAMP_FRAMES
from coroboree.robot.genome import decode_controller

pytestmark = pytest.mark.golden

TOL = 1e-9


def replay(case: dict, ind: dict, ref: dict, backend: str) -> dict[str, float]:
    """Run our controller on the reference inputs; return max |error| per array."""
    spec = decode_controller(case["kind"], ind["cpg_body"], ind["filter"])
    ctl = Controller(spec, backend)
    ctl.set_state(ref["cpg_x0"], ref["filter_x0"])
    n = len(ref["filter_input"])
    m = ctl.n_limbs
    relu = np.empty((n, 2, m, 3))
    fout = np.empty((n, 2, m))
    actions = np.empty((n, ref["actions"].shape[1]))
    decay = spec.filter.decay
    for t in range(n):
        u = ref["filter_input"][t]
        a = ctl.step(
            u,
            u * (1 - decay * NEURON_DT),
            ref["side_tilt"][t],
            ref["front_tilt"][t],
            case["dc"],
            case["direction_or_tilt"],
            min(1.0, t / RAMP_FRAMES),
            record=True,
        )
        relu[t], fout[t] = ctl.relu_rec, ctl.fout_rec
        actions[t] = 0.0
        actions[t, : 3 * m] = a
    return {
        "relu_cpg_x": float(np.abs(relu - ref["relu_cpg_x"]).max()),
        "filter_to_cpg": float(np.abs(fout - ref["filter_to_cpg"]).max()),
        "actions": float(np.abs(actions - ref["actions"]).max()),
    }


@pytest.mark.parametrize("backend", ["numba", "numpy"])
def test_all_36_robots_frame_by_frame(manifest, reference_dir, backend):
    worst = {"relu_cpg_x": 0.0, "filter_to_cpg": 0.0, "actions": 0.0}
    for case in manifest["cases"]:
        ind = manifest["individuals"][case["kind"]][case["index"]]
        ref = dict(np.load(reference_dir / case["file"]))
        assert len(ref["filter_input"]) == 600
        errors = replay(case, ind, ref, backend)
        for k, v in errors.items():
            assert v <= TOL, f"{case['file']} {k}: max error {v:.3g} > {TOL}"
            worst[k] = max(worst[k], v)
    print(f"\n{backend}: max |error| over 36 robots x 600 frames: {worst}")
