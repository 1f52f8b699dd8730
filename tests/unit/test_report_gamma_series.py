"""Fig. 6B draws one line per kind of sweep, robot set and bodies: a store with 7-robot sweeps
at Γ = 5 and 20 and 4-robot sweeps at Γ = 10, 12 and 14 gives two lines, not one that runs
through both robot sets."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from coroboree.report.sweeps.stats_tables import gamma_series
from coroboree.store.record import JobRecord
from coroboree.store.sweep import Sweep


def _sweep(gamma: float, n: int, key: str, bodies: str = "bodies/calibrated.toml") -> Sweep:
    ids = [f"quad_{i:02d}" for i in range(n)]
    pairs = pd.DataFrame(
        [{"teacher": t, "learner": u, "gamma": gamma} for t in ids for u in ids if t != u]
    )
    done = {"info": {"config": "study", "bodies": {"from": bodies}}}
    rec = JobRecord("pair-sweep", key, Path("/x"), {"params": {"gamma": gamma}}, done)
    stats = {"learn_success": 0.3, "n_robots": n, "n_pairs": n * (n - 1)}
    return Sweep(rec, pairs, gamma, stats)


def test_a_change_of_robots_is_a_line_of_its_own():
    sweeps = [_sweep(5, 7, "a"), _sweep(20, 7, "b")]
    sweeps += [_sweep(g, 4, f"c{g}") for g in (10, 12, 14)]
    series, bands = gamma_series(sweeps)
    assert sorted(series) == ["ours: study, 4 robots", "ours: study, 7 robots"]
    assert [g for g, _ in series["ours: study, 7 robots"]] == [5, 20]
    assert [g for g, _ in series["ours: study, 4 robots"]] == [10, 12, 14]
    assert list(bands) == list(series)


def test_the_same_robots_on_other_bodies_or_another_set_of_as_many_are_apart():
    other_ids = _sweep(10, 4, "d")
    other_ids.pairs["teacher"] = other_ids.pairs["teacher"].str.replace("quad", "hex")
    sweeps = [_sweep(5, 4, "a"), _sweep(10, 4, "b"), _sweep(5, 4, "e", "bodies/other.toml")]
    series, _ = gamma_series([*sweeps, other_ids])
    assert len(series) == 3
    assert "ours: study, 4 robots (set 2)" in series
