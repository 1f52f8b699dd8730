"""Issue 22 on the study's published sweep at Γ = 10, end to end: `coro import-legacy` into a
fresh store, then `coro analyze --json` and `coro sql` over the analysis job's new tables."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from tests.conftest import coro, imported_legacy

pytestmark = pytest.mark.golden


@pytest.fixture(scope="module")
def imported(legacy_dir, tmp_path_factory) -> Path:
    store = tmp_path_factory.mktemp("store")
    imported_legacy(legacy_dir, store)
    return store


@pytest.fixture(scope="module")
def inference(imported) -> dict:
    r = coro("analyze", "--store", str(imported), "--json")
    assert r.returncode == 0, r.stderr
    (sweep,) = json.loads(r.stdout)
    assert sweep["gamma"] == 10.0
    return sweep["inference"]


def test_the_decomposition_of_the_study_finding(inference):
    """The point estimates measured on the study's tables (issue 22): the selection split, the
    paired comparison on the same 648 pairs."""
    dec = inference["decomposition"]
    sel, paired, paper = dec["selection"], dec["paired"], dec["paper_test"]
    assert (sel["n_ran"], sel["n_never_ran"], sel["n_ran_without_feedback"]) == (658, 272, 10)
    assert round(sel["median_sync_ran"], 3) == 0.753
    assert round(sel["median_sync_never_ran"], 3) == 0.409
    assert paired["n"] == 648 and paired["n_improving"] == 282
    assert round(paired["mean_difference"], 3) == -0.060
    assert round(paired["share_improving"], 3) == 0.435
    assert (round(paired["median_sync"], 3), round(paired["median_learned"], 3)) == (0.756, 0.760)
    assert f"{paired['wilcoxon_p']:.1e}" == "3.2e-05"
    assert (paper["n_sync"], paper["n_learned"]) == (930, 648)
    assert round(paper["p"], 4) == 0.0018 and round(paper["median_difference"], 3) == 0.096


def test_the_intervals_of_the_study_sweep(inference):
    boot = inference["bootstrap"]
    assert (boot["draws"], boot["seed"], boot["level"]) == (2000, 0, 0.95)
    assert (boot["n_teachers"], boot["n_learners"], boot["n_pairs"]) == (31, 31, 930)
    assert boot["reason"] is None
    stats = boot["statistics"]
    assert len(stats) == 13
    for key, iv in stats.items():
        assert iv["low"] <= iv["estimate"] <= iv["high"], key
        assert iv["valid"] == 2000 and iv["reason"] is None, key
    # with robots as the unit of replication the paper's difference of medians includes zero
    diff = stats["median_difference"]
    assert diff["low"] < 0 < diff["high"] and round(diff["estimate"], 3) == 0.096
    assert round(stats["paired_mean_difference"]["estimate"], 3) == -0.060
    mixed = inference["mixed_model"]
    assert mixed["converged"] and mixed["n"] == 648
    assert mixed["low"] < mixed["fixed_effect"] < mixed["high"] < 0
    shares = (mixed["share_teacher"], mixed["share_learner"], mixed["share_residual"])
    assert sum(shares) == pytest.approx(1.0) and all(0 < s < 1 for s in shares)


def test_sql_gives_the_paired_mean(imported, inference):
    r = coro(
        "sql",
        "--store",
        str(imported),
        "--json",
        "SELECT d.paired_n, d.paired_mean_difference, i.low, i.high FROM sweep_decomposition d "
        "JOIN sweep_intervals i USING (job_key) WHERE i.statistic = 'paired_mean_difference'",
    )
    assert r.returncode == 0, r.stderr
    (row,) = json.loads(r.stdout)
    assert row["paired_n"] == 648 and round(row["paired_mean_difference"], 3) == -0.060
    stored = inference["bootstrap"]["statistics"]["paired_mean_difference"]
    assert (row["low"], row["high"]) == (stored["low"], stored["high"])


def test_the_text_carries_the_decomposition_and_the_intervals(imported):
    r = coro("analyze", "--store", str(imported), "--draws", "200", "--seed", "1")
    assert r.returncode == 0, r.stderr
    out = r.stdout
    assert "46.5 %" in out  # the statistics stay first
    assert "0.753 where feedback ran (n = 658), 0.409 where it never ran (n = 272)" in out
    assert "200 draws, seed 1" in out
    assert "paired learned − sync, mean" in out and "crossed random effects (REML)" in out
    assert out.index("within-teacher std of d(x_L, x_F)") < out.index("the finding decomposed")
