"""The step-event rule on synthetic contact sequences."""

from __future__ import annotations

import numpy as np
import pytest

from coroboree.sim.episode import StepDetector


def events_of(contacts: list[int], debounce: int) -> list[int]:
    det = StepDetector(1, debounce)
    return [int(det.update(np.array([c]))[0]) for c in contacts]


def test_plain_onsets_without_debounce():
    assert events_of([0, 1, 1, 0, 1, 0, 0, 1], 1) == [0, 1, 0, 0, 1, 0, 0, 1]


def test_a_foot_down_at_the_start_does_not_step():
    assert events_of([1, 1, 0, 1], 1) == [0, 0, 0, 1]
    assert events_of([1, 1, 0, 0, 1], 2) == [0, 0, 0, 0, 1]


def test_debounce_ignores_chatter_shorter_than_the_window():
    # Lift-off of one frame (chatter) is not a new step with debounce 2; a real swing is.
    contacts = [0, 0, 1, 1, 0, 1, 1, 1, 0, 0, 0, 1, 0, 1]
    assert events_of(contacts, 2) == [0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0]
    assert events_of(contacts, 1) == [0, 0, 1, 0, 0, 1, 0, 0, 0, 0, 0, 1, 0, 1]


def test_feet_are_independent():
    det = StepDetector(3, 2)
    seq = np.array([[0, 1, 0], [0, 1, 0], [1, 1, 0], [1, 0, 1]])
    out = np.array([det.update(row).copy() for row in seq])
    np.testing.assert_array_equal(out, [[0, 0, 0], [0, 0, 0], [1, 0, 0], [0, 0, 1]])


def test_debounce_must_be_positive():
    with pytest.raises(ValueError, match="at least 1"):
        StepDetector(2, 0)
