"""Properties of the metrics: d(X, X) = 0, symmetry, periods of known signals, filters, delays."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from coroboree.method import metrics

signals = st.integers(0, 2**31 - 1).map(lambda s: np.random.default_rng(s).standard_normal(800))


@settings(max_examples=30, deadline=None)
@given(signals, signals, st.integers(5, 100))
def test_d_is_zero_on_itself_and_symmetric(x, y, period):
    for window in (metrics.PAPER_WINDOW, metrics.PUBLISHED_WINDOW):
        assert metrics.d_metric(x, x, period, window) == 0.0
        assert metrics.d_metric(x, y, period, window) == pytest.approx(
            metrics.d_metric(y, x, period, window), abs=1e-15
        )
        assert metrics.d_metric(x, y, period, window) >= 0.0


def test_d_separates_different_rhythms():
    t = np.arange(4000)
    a = np.sin(2 * np.pi * t / 40)
    b = np.sin(2 * np.pi * t / 40 + 1.0)  # same rhythm, other phase
    c = np.sin(2 * np.pi * t / 23)
    assert metrics.d_metric(a, b, 40) < 1e-3
    assert metrics.d_metric(a, c, 40) > 0.1


@pytest.mark.parametrize("period", [13.0, 24.5, 40.0, 77.3])
def test_period_of_a_pure_sine_within_one_frame(period):
    t = np.arange(4000)
    phase = 2 * np.pi * t / period
    rows = np.stack(
        [np.sin(phase) + 1j * np.cos(phase), np.sin(phase + 1) + 1j * np.cos(phase + 1)]
    )
    p = metrics.periodicity(rows, start=2000)
    assert abs(p.period - period) <= 1.0
    assert p.stability > 0.4
    assert abs(p.fundamental - period) <= 1.0


def test_fundamental_period_finds_the_step_cycle_inside_a_double_period():
    t = np.arange(4000)
    base = np.sin(2 * np.pi * t / 30)
    # Every other cycle a little larger: the highest peak is at 60, the cycle is 30.
    signal = base * (1 + 0.1 * np.sign(np.sin(2 * np.pi * t / 60)))
    p = metrics.periodicity(np.stack([signal + 0j]), start=1000)
    assert p.period == pytest.approx(60, abs=1)
    assert p.fundamental == pytest.approx(30, abs=1)


def test_noise_has_no_stable_period():
    rng = np.random.default_rng(0)
    rows = rng.standard_normal((4, 4000)) + 1j * rng.standard_normal((4, 4000))
    assert metrics.periodicity(rows, start=2000).stability < 0.1


def test_lowpass_is_the_exponential_kernel():
    x = np.zeros(50)
    x[3] = 50.0
    f = metrics.frame_decay(0.1)
    assert f == pytest.approx(0.03)
    y = metrics.lowpass(x, f)
    t = np.arange(50)
    want = np.where(t >= 3, f * np.exp(-f * (t - 3)) * 50.0, 0.0)
    np.testing.assert_allclose(y, want, rtol=1e-12, atol=1e-15)


def test_constant_series_has_zero_autocorrelation():
    assert not metrics.norm_autocorr(np.ones(100), 10).any()


def test_limb_delays_find_the_lag_of_a_delayed_copy():
    rng = np.random.default_rng(1)
    period = 40
    steps = -np.ones(3000)
    steps[::period] = 1.0
    z = metrics.lowpass(np.roll(np.where(steps > 0, 50.0, 0.0), 7), 0.03)
    found = metrics.limb_delays(z + 0.01 * rng.standard_normal(3000), steps, period)
    assert found.lags and found.lags[0] == 7
    assert found.height > 0


def test_limb_delays_without_any_positive_peak():
    steps = -np.ones(500)
    found = metrics.limb_delays(np.sin(np.arange(500)), steps, 30)
    assert found.lags == () and found.height == -1.0
