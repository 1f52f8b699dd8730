"""Eq. 5 selection on hand-made objective matrices."""

from __future__ import annotations

import numpy as np
import pytest

from coroboree.method.selection import eq5_argmaxes, select_eq5, select_eq5_details


def test_z_zero_weights_every_objective_alike() -> None:
    F = np.array([[3.0, 0, 0, 0], [0, 3.0, 0, 0], [0, 0, 3.0, 0], [0, 0, 0, 3.0]])
    # z = 0: all four sums are equal, the argmax is the first row four times
    assert eq5_argmaxes(F, 0) == [0, 0, 0, 0]
    sel = select_eq5_details(F)
    assert sel.z == 1 and sel.converged
    assert select_eq5(F) == [(0, 1), (1, 2), (2, 3), (3, 4)]


def test_single_objective_is_distinct_at_z_zero() -> None:
    sel = select_eq5_details(np.array([[1.0], [2.0]]))
    assert sel.z == 0 and sel.picks == ((1, 1),)


def test_distinct_only_at_z_three() -> None:
    a = 3.8  # specialists: z·a + a; generalist: 2z + 8 → the specialists win from z = 3 on
    F = np.array(
        [
            [2.0, 2.0, 2.0, 2.0],
            [a, 0, 0, 0],
            [0, a, 0, 0],
            [0, 0, a, 0],
            [0, 0, 0, a],
        ]
    )
    for z in (0, 1, 2):
        assert eq5_argmaxes(F, z) == [0, 0, 0, 0]
    sel = select_eq5_details(F)
    assert sel.z == 3 and sel.converged
    assert list(sel.picks) == [(1, 1), (2, 2), (3, 3), (4, 4)]


def test_never_distinct_collapses_at_z_100() -> None:
    F = np.array([[5.0, 5.0, 0, 0], [0, 0, 5.0, 0], [0, 0, 0, 5.0], [1.0, 1.0, 1.0, 1.0]])
    sel = select_eq5_details(F)
    assert sel.z == 100 and not sel.converged
    # row 0 is the argmax for m = 1 and m = 2: kept once, with m = 1
    assert select_eq5(F) == [(0, 1), (1, 3), (2, 4)]


def test_two_individuals_give_at_most_two_robots() -> None:
    F = np.array([[1.0, 1.0, 0, 0], [0, 0, 1.0, 1.0]])
    assert select_eq5(F) == [(0, 1), (1, 3)]
    assert select_eq5(F, z_max=5) == [(0, 1), (1, 3)]


def test_worst_fitness_rows_are_never_picked_over_real_ones() -> None:
    F = np.array([[-1e6] * 4, [3.0, 0, 0, 0], [0, 3.0, 0, 0], [0, 0, 3.0, 0], [0, 0, 0, 3.0]])
    assert [i for i, _ in select_eq5(F)] == [1, 2, 3, 4]


def test_bad_input_is_refused() -> None:
    with pytest.raises(ValueError, match="non-finite"):
        select_eq5(np.array([[np.nan, 1, 1, 1]]))
    with pytest.raises(ValueError, match="matrix"):
        select_eq5(np.zeros(4))
