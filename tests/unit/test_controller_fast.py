"""The compiled controller agrees with the NumPy reference to 1e-12."""

from __future__ import annotations

import numpy as np
import pytest

from coroboree.robot.control.controller import Controller, initial_state
from coroboree.robot.genome import decode_controller
from tests.conftest import random_genotypes


@pytest.mark.parametrize("morphology,seed", [("quad", 1), ("quad", 2), ("hex", 3), ("hex", 4)])
def test_numba_matches_numpy(morphology, seed):
    cb, f = random_genotypes(morphology, seed)
    spec = decode_controller(morphology, cb, f)
    fast, ref = Controller(spec, "numba"), Controller(spec, "numpy")
    for c in (fast, ref):
        c.reset(seed=seed, drive=0.6, burn_in=300)
    np.testing.assert_allclose(fast.x, ref.x, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(fast.fx, ref.fx, rtol=1e-12, atol=1e-12)
    rng = np.random.default_rng(seed)
    worst = 0.0
    for t in range(400):
        u = 20.0 * rng.random() if t % 7 == 0 else 0.0
        args = (
            u,
            0.9 * u,
            0.05 * rng.standard_normal(),
            0.05 * rng.standard_normal(),
            0.5 + 0.3 * np.sin(t / 50),
            0.8,
            min(1.0, t / 50),
        )
        a = fast.step(*args, record=True).copy()
        b = ref.step(*args, record=True)
        for ours, theirs in [
            (a, b),
            (fast.relu_rec, ref.relu_rec),
            (fast.fout_rec, ref.fout_rec),
            (fast.x, ref.x),
            (fast.y, ref.y),
        ]:
            # Relative where a random genotype's CPG runs away to large values.
            err = np.abs(ours - theirs) / np.maximum(1.0, np.abs(theirs))
            worst = max(worst, float(err.max()))
    assert worst <= 1e-12


def test_initial_state_is_seeded_per_module_in_order():
    x, y, fx, fy = initial_state(4, 6, 7)
    rng = np.random.default_rng(7)
    np.testing.assert_array_equal(x, -rng.random(12).reshape(4, 3))
    np.testing.assert_array_equal(fx, -np.random.default_rng(8).random(6))
    assert not y.any() and not fy.any()


def test_controller_without_filter_ignores_input():
    cb, _ = random_genotypes("hex", 5)
    spec = decode_controller("hex", cb, None)
    a, b = Controller(spec), Controller(spec)
    a.reset(1, 0.5, burn_in=100)
    b.reset(1, 0.5, burn_in=100)
    for t in range(50):
        np.testing.assert_array_equal(
            a.step(0.0, 0.0, 0, 0, 0.5, 1, 1), b.step(50.0, 40.0, 0, 0, 0.5, 1, 1)
        )
        assert t >= 0


def test_unknown_backend():
    cb, f = random_genotypes("quad", 1)
    with pytest.raises(ValueError, match="unknown controller backend"):
        Controller(decode_controller("quad", cb, f), "cuda")
