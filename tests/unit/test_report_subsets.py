"""A sweep of ours over a few of the study's robots is named for what it is: the headline says
why no verdict is drawn from it (too few robots, with the minimum), and the statistics file it
under "some of the study's robots", not "other robots"."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from coroboree.report.sweeps.stats_tables import statistics_section
from coroboree.report.sweeps.verdict import headline
from coroboree.store.record import JobRecord
from coroboree.store.sweep import Sweep, study_minimum


def _subset() -> Sweep:
    ids = ["quad_01", "quad_05", "hex_03", "hex_06"]
    pairs = pd.DataFrame(
        [{"teacher": t, "learner": u, "gamma": 10.0} for t in ids for u in ids if t != u]
    )
    rec = JobRecord(
        "pair-sweep",
        "ab" * 32,
        Path("/x"),
        {"params": {"gamma": 10.0}},
        {"info": {"config": "study"}},
    )
    return Sweep(
        rec, pairs, 10.0, {"gamma": 10.0, "n_robots": 4}, robots="the study's robots (4 of its 31)",
        study_subset=True, n_study=31,
    )  # fmt: skip


def test_the_headline_says_why_a_subset_gets_no_verdict():
    text = headline([_subset()])
    assert (
        "a sweep of 4 of the study&#x27;s 31 robots" in text
        or "a sweep of 4 of the study's 31 robots" in text
    )
    assert f"at least {study_minimum(31)} of them" in text
    assert "No sweep of ours over the study" in text and f"{study_minimum(31)} of its 31" in text


def test_the_statistics_file_a_subset_under_the_study_robots():
    html = statistics_section([_subset()])
    assert "some of the study" in html
    assert "other robots" not in html
