"""d(X, Y) and the study's peak routine against reference/metrics_cases.json."""

from __future__ import annotations

import json

import numpy as np
import pytest

from coroboree.method import metrics

pytestmark = pytest.mark.golden


def test_d_and_peak_match_the_authors(reference_dir):
    cases = json.loads((reference_dir / "metrics_cases.json").read_text())
    assert len(cases) == 6
    for case in cases:
        x, y = np.array(case["x"]), np.array(case["y"])
        start = int(case["start"] * len(x))
        d = metrics.d_lags(x, y, start, case["period_frames"], include_zero=False)
        assert abs(d - case["d_xy"]) <= 1e-12
        rows = np.stack([x + 1j * np.roll(x, 5), y + 1j * np.roll(y, 3)])
        lag, height = metrics.published_autocorr_peak(rows, start, case["autocorr_mindelay"])
        assert lag == case["autocorr_peak_lag"]
        assert height == pytest.approx(case["autocorr_peak_height"], rel=1e-10)


def test_published_window_is_the_reference_rule(reference_dir):
    case = json.loads((reference_dir / "metrics_cases.json").read_text())[1]
    x, y = np.array(case["x"]), np.array(case["y"])
    # The published window: last 50 %, lags 1 .. 2 x teacher period.
    assert case["period_frames"] % 2 == 0
    d = metrics.d_metric(x, y, case["period_frames"] // 2, metrics.PUBLISHED_WINDOW)
    assert abs(d - case["d_xy"]) <= 1e-12
