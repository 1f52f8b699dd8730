"""The decoder reproduces every decoded value of the 36 published robots (manifest.json)."""

from __future__ import annotations

import numpy as np
import pytest

from coroboree.robot.genome import decode_controller

pytestmark = pytest.mark.golden


def _cases(manifest: dict):
    for case in manifest["cases"]:
        ind = manifest["individuals"][case["kind"]][case["index"]]
        yield case, decode_controller(case["kind"], ind["cpg_body"], ind["filter"])


def test_cpg_values(manifest):
    n = 0
    for case, spec in _cases(manifest):
        want = case["decoded"]["cpg"]
        nr = spec.cpg.neuron
        assert {k: getattr(nr, k) for k in want["param"]} == pytest.approx(want["param"], abs=1e-12)
        np.testing.assert_allclose(spec.cpg.adj, want["adj"], atol=1e-12)
        np.testing.assert_allclose(spec.cpg.w, want["w"], atol=1e-12)
        np.testing.assert_allclose(spec.cpg.bias, want["bias"], atol=1e-12)
        np.testing.assert_allclose(spec.cpg.drive, want["drive"], atol=1e-12)
        n += 1
    assert n == 36


def test_body_values(manifest):
    for case, spec in _cases(manifest):
        want = case["decoded"]["body"]
        b = spec.body
        for ours, theirs in [
            ("hip_zero", "hip_zero"),
            ("leg_zero", "leg_zero"),
            ("knee_zero", "knee_zero"),
            ("b_front", "B_front_fb_amp"),
            ("b_side", "B_side_fb_amp"),
            ("a_front", "A_front_fb_amp"),
            ("a_side", "A_side_fb_amp"),
        ]:
            assert getattr(b, ours) == pytest.approx(want[theirs], abs=1e-12), (case["file"], ours)
        np.testing.assert_allclose(b.leg_amp, want["leg_amp"], atol=1e-12)
        np.testing.assert_allclose(b.knee_amp, want["knee_amp"], atol=1e-12)
        np.testing.assert_allclose(b.hip_amp, want["hip_amp"], atol=1e-12)
        np.testing.assert_allclose(b.limits, want["anglimit"], atol=1e-12)
        layout = spec.layout
        assert list(layout.front) == want["frontlimb"]
        assert list(layout.right) == want["rightlimb"]
        assert list(layout.body_order) == want["limblist"]
        signs = [
            list(layout.limb_sign_leg),
            list(layout.limb_sign_knee),
            list(layout.limb_sign_hip),
        ]
        np.testing.assert_array_equal(signs, want["limbdir"])
        assert layout.direction_multiplies_hip == want["dirflip"]


def test_filter_values(manifest):
    for case, spec in _cases(manifest):
        want = case["decoded"]["filter"]
        f = spec.filter
        p = want["brain"]["param"]
        assert (f.neuron.a, f.neuron.b, f.neuron.c, f.neuron.x0, f.neuron.gam) == pytest.approx(
            (p["a"], p["b"], p["c"], p["x0"], p["gam"])
        )
        np.testing.assert_allclose(f.adj, want["brain"]["adj"], atol=1e-12)
        assert f.bias == pytest.approx(want["brain"]["bias"][0], abs=1e-12)
        np.testing.assert_allclose(f.input_weights, want["brain"]["inpc"], atol=1e-12)
        np.testing.assert_allclose(f.outw, want["outw"], atol=1e-12)
        assert f.decay == pytest.approx(want["decay"], abs=1e-12)
        assert f.out_bias == pytest.approx(want["outbias"])
