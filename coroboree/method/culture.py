"""Cultural transmission of gaits beyond one pair: transmission chains and open societies.

Pure functions of seeds, robot lists and measures; the jobs that run the pairs
are in ``pipeline.culture``.

- A **chain** starts from one robot's free gait; its learners are drawn without
  replacement; link k learns from link k−1's learned gait. A link whose
  feedback stage did not run has no learned gait: the chain is broken there.
- A **society** is N robots on a graph; in every round each robot learns from
  one neighbour's current gait (its free gait or the learned gait it adopted)
  and adopts what it learned when it succeeds, d(x_L, x_F) > d(x_L, z_T).
  Rounds update synchronously: a round is a function of the previous round's
  state, the graph and the seed only.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from coroboree.method import metrics
from coroboree.seeds import derive_seed

# --- chains -----------------------------------------------------------------------------------


@dataclass(frozen=True)
class ChainPlan:
    """One chain: its index, the robot whose free gait starts it, and its learners in order."""

    index: int
    teacher: str
    learners: tuple[str, ...]


def draw_chain(
    index: int,
    seed: int,
    teachers: Sequence[str],
    learners: Sequence[str],
    length: int,
    seed_teacher: str = "",
) -> ChainPlan:
    """Chain ``index``: its seed teacher (``seed_teacher``, else one of ``teachers``) and
    ``length`` learners drawn without replacement from ``learners`` (never the seed teacher),
    from a generator seeded by (seed, "chain", index)."""
    rng = np.random.default_rng(derive_seed(seed, "chain", index))
    teacher = seed_teacher or teachers[int(rng.integers(len(teachers)))]
    pool = [r for r in learners if r != teacher]
    if length > len(pool):
        raise ValueError(
            f"a chain of {length} links needs {length} learners, {len(pool)} can learn"
        )
    order = rng.permutation(len(pool))[:length]
    return ChainPlan(index, teacher, tuple(pool[i] for i in order))


# --- societies ----------------------------------------------------------------------------------


def neighbours(n: int, topology: str, degree: int, seed: int) -> tuple[tuple[int, ...], ...]:
    """Each robot's neighbours (indices): ring — the two beside it; full — every other; random —
    ``degree`` others drawn once per robot (seeded), the graph then made symmetric."""
    if n < 2:
        raise ValueError("a society needs at least two robots")
    if topology == "ring":
        return tuple(tuple(sorted({(i - 1) % n, (i + 1) % n} - {i})) for i in range(n))
    if topology == "full":
        return tuple(tuple(j for j in range(n) if j != i) for i in range(n))
    if topology == "random":
        rng = np.random.default_rng(derive_seed(seed, "society-graph", n, degree))
        links: list[set[int]] = [set() for _ in range(n)]
        for i in range(n):
            others = [j for j in range(n) if j != i]
            for j in rng.choice(others, size=min(degree, n - 1), replace=False):
                links[i].add(int(j))
                links[int(j)].add(i)
        return tuple(tuple(sorted(s)) for s in links)
    raise ValueError(f"unknown topology {topology!r}")


def choose_teachers(graph: Sequence[Sequence[int]], seed: int, round_index: int) -> list[int]:
    """Whom each robot learns from in round ``round_index``: one of its neighbours, uniformly,
    from a generator seeded by (seed, "society-round", round)."""
    rng = np.random.default_rng(derive_seed(seed, "society-round", round_index))
    return [int(nb[int(rng.integers(len(nb)))]) for nb in graph]


@dataclass(frozen=True)
class Gait:
    """A robot's current gait: its own free gait, or one it adopted.

    source: "own" | "learned"; gait_key: the job holding it (record-free or pair);
    teacher: whom it was learned from ("" for own); origin: the robot whose free gait
    is at the root of its lineage; hops: how many learnings since that root;
    since: the round it was adopted (0 for own).
    """

    robot: str
    source: str
    gait_key: str
    teacher: str
    origin: str
    hops: int
    since: int
    period_s: float
    stability: float


@dataclass(frozen=True)
class Outcome:
    """What one robot's learning in a round gave: the pair job, whether it learned (succeeded),
    and the learned gait's period and stability."""

    pair_key: str
    success: bool
    period_s: float | None = None
    stability: float | None = None


def next_state(
    state: Sequence[Gait], teachers: Sequence[int], outcomes: Sequence[Outcome], round_index: int
) -> list[Gait]:
    """The society after one round: a robot that succeeded adopts the gait it learned from
    ``teachers[i]`` (whose lineage it joins, one hop further); the others keep theirs."""
    out = []
    for gait, t, res in zip(state, teachers, outcomes, strict=True):
        if not res.success:
            out.append(gait)
            continue
        src = state[t]
        out.append(
            replace(
                gait,
                source="learned",
                gait_key=res.pair_key,
                teacher=src.robot,
                origin=src.origin,
                hops=src.hops + 1,
                since=round_index,
                period_s=float(res.period_s) if res.period_s is not None else np.nan,
                stability=float(res.stability) if res.stability is not None else np.nan,
            )
        )
    return out


def period_clusters(periods: Sequence[float], tolerance: float) -> int:
    """How many clusters the periods form: sorted, a new cluster starts where a period exceeds
    the previous one by more than ``tolerance`` (relative). NaNs are left out."""
    p = np.sort(np.asarray([v for v in periods if np.isfinite(v) and v > 0], dtype=float))
    if len(p) == 0:
        return 0
    return int(1 + np.sum(p[1:] / p[:-1] - 1 > tolerance))


def mean_pairwise_d(
    signals: Sequence[np.ndarray], periods: Sequence[int], window: metrics.DWindow
) -> float:
    """The mean of d(x_a, x_b) over ordered pairs a ≠ b of gait signals, each with the lag
    range of b's period (frames), as d(x, z_T) uses the teacher's."""
    values = [
        metrics.d_metric(signals[a], signals[b], max(1, int(periods[b])), window)
        for a in range(len(signals))
        for b in range(len(signals))
        if a != b
    ]
    return float(np.mean(values)) if values else float("nan")
