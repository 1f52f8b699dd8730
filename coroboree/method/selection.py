"""Post-evolution selection by Eq. 5 (paper §3.2, METHOD §4).

F*_m = z·F_m + Σ_k F_k for m = 1 … 4: z goes 0, 1, 2, … until the four
argmaxes over individuals are distinct, or until z = ``z_max`` (100).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

Z_MAX = 100


@dataclass(frozen=True)
class Eq5Selection:
    """The selected (individual, objective m) pairs, the z they were taken at, and whether
    the argmaxes became distinct (False: z reached the limit and duplicates collapsed)."""

    picks: tuple[tuple[int, int], ...]
    z: int
    converged: bool


def eq5_argmaxes(F: np.ndarray, z: float) -> list[int]:
    """For each objective m, the individual maximising z·F_m + Σ_k F_k (the first on ties)."""
    F = np.asarray(F, dtype=np.float64)
    total = F.sum(axis=1)
    return [int(np.argmax(z * F[:, m] + total)) for m in range(F.shape[1])]


def select_eq5_details(F: np.ndarray, z_max: int = Z_MAX) -> Eq5Selection:
    """Eq. 5 with its z and convergence; see ``select_eq5``."""
    F = np.asarray(F, dtype=np.float64)
    if F.ndim != 2 or F.shape[0] == 0 or F.shape[1] == 0:
        raise ValueError(f"F must be a non-empty (individuals, objectives) matrix, got {F.shape}")
    if not np.all(np.isfinite(F)):
        raise ValueError("F holds non-finite values")
    z = 0
    best = eq5_argmaxes(F, z)
    while len(set(best)) < len(best) and z < z_max:
        z += 1
        best = eq5_argmaxes(F, z)
    picks: list[tuple[int, int]] = []
    seen: set[int] = set()
    for m, i in enumerate(best, start=1):
        if i not in seen:
            seen.add(i)
            picks.append((i, m))
    return Eq5Selection(tuple(picks), z, len(seen) == len(best))


def select_eq5(F: np.ndarray, z_max: int = Z_MAX) -> list[tuple[int, int]]:
    """Eq. 5 on objectives F (n, 4), to be maximised: [(individual index, objective m 1..4)].

    z starts at 0 and grows by 1 until the argmaxes over individuals of
    z·F_m + Σ_k F_k (m = 1 … 4) are all distinct, or z = z_max. When they
    never become distinct, duplicates collapse: an individual that is the
    argmax for several m is kept once, with the lowest such m — so a run
    gives 3 or 4 (at least 1) robots, in order of m. Ties between individuals
    go to the lowest index (numpy.argmax).
    """
    return list(select_eq5_details(F, z_max).picks)
