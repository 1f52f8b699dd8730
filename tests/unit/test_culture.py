"""Chains and societies: the seeded draws, the graph, the round update, the diversity measures."""

from __future__ import annotations

import numpy as np
import pytest

from coroboree.method import culture

ROBOTS = [f"r{i}" for i in range(8)]


def test_a_chain_draws_learners_without_replacement_and_never_its_seed_teacher():
    plans = [culture.draw_chain(i, 7, ROBOTS, ROBOTS, 5) for i in range(20)]
    for p in plans:
        assert len(set(p.learners)) == 5 and p.teacher not in p.learners
    assert plans[3] == culture.draw_chain(3, 7, ROBOTS, ROBOTS, 5)  # seeded by (seed, index)
    assert len({p.learners for p in plans}) > 10  # chains differ
    fixed = culture.draw_chain(0, 7, ROBOTS, ROBOTS, 3, seed_teacher="r2")
    assert fixed.teacher == "r2" and "r2" not in fixed.learners
    quads = culture.draw_chain(0, 7, ROBOTS, ROBOTS[:4], 3)
    assert set(quads.learners) <= set(ROBOTS[:4])
    with pytest.raises(ValueError, match="needs 8 learners"):
        culture.draw_chain(0, 7, ROBOTS, ROBOTS, 8)


@pytest.mark.parametrize("topology", ["ring", "random", "full"])
def test_graphs_are_symmetric_without_self_loops(topology):
    g = culture.neighbours(10, topology, 3, seed=5)
    assert len(g) == 10
    for i, nb in enumerate(g):
        assert i not in nb and len(nb) >= 1
        for j in nb:
            assert i in g[j]
    if topology == "ring":
        assert g[0] == (1, 9)
    if topology == "full":
        assert all(len(nb) == 9 for nb in g)
    assert g == culture.neighbours(10, topology, 3, seed=5)


def test_teachers_are_neighbours_and_a_function_of_seed_and_round():
    g = culture.neighbours(12, "random", 2, seed=1)
    t1 = culture.choose_teachers(g, 3, 1)
    assert all(t in g[i] for i, t in enumerate(t1))
    assert t1 == culture.choose_teachers(g, 3, 1)
    assert any(culture.choose_teachers(g, 3, r) != t1 for r in range(2, 6))


def _gait(robot: str, period: float = 0.5) -> culture.Gait:
    return culture.Gait(robot, "own", f"free-{robot}", "", robot, 0, 0, period, 0.9)


def test_a_round_adopts_on_success_and_joins_the_teachers_lineage():
    state = [_gait("a", 0.5), _gait("b", 0.7), _gait("c", 0.9)]
    # b already carries a's gait
    state[1] = culture.Gait("b", "learned", "p-ab", "a", "a", 1, 1, 0.52, 0.8)
    outcomes = [
        culture.Outcome("p-ca", False),
        culture.Outcome("p-cb", False),
        culture.Outcome("p-bc", True, 0.55, 0.7),
    ]
    after = culture.next_state(state, [2, 2, 1], outcomes, 2)
    assert after[0] == state[0] and after[1] == state[1]  # no success: unchanged
    c = after[2]
    assert (c.source, c.gait_key, c.teacher, c.origin, c.hops, c.since) == (
        "learned",
        "p-bc",
        "b",
        "a",
        2,
        2,
    )
    assert (c.period_s, c.stability) == (0.55, 0.7)
    # a pure function: the same inputs give the same state, the inputs are not changed
    assert culture.next_state(state, [2, 2, 1], outcomes, 2) == after
    assert state[2] == _gait("c", 0.9)


def test_period_clusters_split_at_relative_gaps():
    assert culture.period_clusters([0.50, 0.51, 0.52, 0.70, 0.71, 1.4], 0.05) == 3
    assert culture.period_clusters([0.5] * 6, 0.05) == 1
    assert culture.period_clusters([np.nan, 0.5], 0.05) == 1
    assert culture.period_clusters([], 0.05) == 0


def test_mean_pairwise_d_is_zero_for_identical_gaits_and_positive_otherwise():
    from coroboree.method import metrics

    t = np.arange(4000) * 0.015
    a = 10 + np.sin(2 * np.pi * t / 0.5)
    b = 10 + np.sin(2 * np.pi * t / 0.8)
    w = metrics.PAPER_WINDOW
    assert culture.mean_pairwise_d([a, a.copy()], [33, 33], w) == pytest.approx(0.0)
    assert culture.mean_pairwise_d([a, b], [33, 53], w) > 0.01
