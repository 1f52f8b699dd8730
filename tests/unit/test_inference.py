"""Inference with robots as the unit of replication (issue 22): the decomposition of the
finding, the crossed teacher × learner bootstrap and the crossed random-effects model."""

from __future__ import annotations

import json
import re
import time

import numpy as np
import pandas as pd
import pytest

from coroboree.method.statistics import analysis
from coroboree.method.statistics import crossed_bootstrap as cb
from coroboree.method.statistics import crossed_model as cm
from coroboree.method.statistics import decomposition as dm
from coroboree.method.statistics import inference as inf

# --- synthetic sweeps ---------------------------------------------------------------------


def synthetic_sweep(
    n: int,
    seed: int,
    mu: float = -0.05,
    sd: tuple[float, float, float] = (0.1, 0.1, 0.1),
    never_ran: float = 0.2,
    draggers: int = 0,
) -> pd.DataFrame:
    """A pair sweep of ``n`` robots (half quad, half hex), every ordered pair once: the paired
    difference learned − sync is mu + a_teacher + b_learner + ε with the given standard
    deviations; a share ``never_ran`` of pairs has no learned stage; ``draggers`` robots have
    a mean input ≤ 0.5 (left out by the foot-dragger rule)."""
    rng = np.random.default_rng(seed)
    names = [f"{'quad' if i % 2 else 'hex'}_{i:02d}" for i in range(n)]
    a, b = rng.normal(0, sd[0], n), rng.normal(0, sd[1], n)
    t, lr = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    off = t != lr
    t, lr = t[off], lr[off]
    m = len(t)
    sync = rng.uniform(0.2, 0.9, m)
    ran = rng.uniform(size=m) >= never_ran
    learned = np.where(ran, sync + mu + a[t] + b[lr] + rng.normal(0, sd[2], m), np.nan)
    feedback = np.where(ran, rng.uniform(0.1, 2.0, m), np.nan)
    inputs = np.where(np.arange(n) < draggers, 0.3, 1.2)
    return pd.DataFrame(
        {
            "teacher": np.array(names)[t],
            "learner": np.array(names)[lr],
            "teacher_morphology": [names[i].split("_")[0] for i in t],
            "learner_morphology": [names[i].split("_")[0] for i in lr],
            "gamma": 10.0,
            "mean_input": inputs[t] + rng.uniform(-0.05, 0.05, m),
            "mean_feedback": feedback,
            "sync_stability": sync,
            "learn_stability": learned,
            "d_sync_free": rng.uniform(0.2, 1.0, m),
            "d_sync_target": rng.uniform(0.2, 1.0, m),
            "d_learn_free": np.where(ran, rng.uniform(0.2, 1.0, m), np.nan),
            "d_learn_target": np.where(ran, rng.uniform(0.2, 1.0, m), np.nan),
        }
    )


def expanded(pairs: pd.DataFrame, wt: np.ndarray, wl: np.ndarray) -> pd.DataFrame:
    """The resample with counts ``wt`` (teachers) and ``wl`` (learners) written out pair by
    pair: each drawn copy of a robot is a robot of its own."""
    grid = cb.pair_grid(pairs)
    kept = analysis.kept_pairs(pairs).set_index(["teacher", "learner"])
    rows = []
    for i, t in enumerate(grid.teachers):
        for j, lr in enumerate(grid.learners):
            if (t, lr) not in kept.index:
                continue
            for ct in range(int(wt[i])):
                for cl in range(int(wl[j])):
                    row = kept.loc[(t, lr)].to_dict()
                    rows.append({**row, "teacher": f"{t}~{ct}", "learner": f"{lr}~{cl}"})
    return pd.DataFrame(rows)


# --- the decomposition --------------------------------------------------------------------


def test_decomposition_follows_its_definitions_on_a_synthetic_sweep():
    pairs = synthetic_sweep(12, seed=1, mu=-0.2, draggers=2)
    dec = dm.decomposition(pairs)
    stats = analysis.sweep_statistics(pairs)
    kept = analysis.kept_pairs(pairs)
    assert dec["n_pairs"] == stats["n_pairs"] == 10 * 9
    paper = dec["paper_test"]
    assert paper["p"] == stats["mannwhitney_p"]
    assert paper["median_sync"] == stats["median_stability_sync"]
    assert paper["median_learned"] == stats["median_stability_learned"]
    ran = kept["d_learn_free"].notna()
    sel = dec["selection"]
    assert sel["n_ran"] == stats["feedback_ran"] == ran.sum()
    assert sel["n_ran"] + sel["n_never_ran"] == len(kept)
    assert sel["median_sync_never_ran"] == pytest.approx(kept[~ran]["sync_stability"].median())
    d = (kept["learn_stability"] - kept["sync_stability"]).dropna()
    paired = dec["paired"]
    assert paired["n"] == len(d) == paper["n_learned"]
    assert paired["mean_difference"] == pytest.approx(d.mean())
    assert paired["share_improving"] == pytest.approx((d > 0).mean())
    assert paired["n_improving"] == (d > 0).sum()
    # mu = −0.2, twice the SD of each effect: the signed-rank test sees learned < sync
    assert paired["median_difference"] < 0 and paired["wilcoxon_p"] < 0.05


# --- the vectorised bootstrap, checked against resamples written out ----------------------


def test_weighted_median_is_the_median_of_the_multiset():
    rng = np.random.default_rng(3)
    matrix = np.round(rng.uniform(size=(7, 6)), 1)  # ties on purpose
    matrix[rng.uniform(size=matrix.shape) < 0.2] = np.nan
    wt = rng.integers(0, 3, size=(40, 7)).astype(float)
    wl = rng.integers(0, 3, size=(40, 6)).astype(float)
    got = cb.weighted_median(matrix, wt, wl, chunk=7)
    for b in range(40):
        counts = np.outer(wt[b], wl[b]).astype(int)
        ok = np.isfinite(matrix)
        multiset = np.repeat(matrix[ok], counts[ok])
        if len(multiset):
            assert got[b] == pytest.approx(np.median(multiset), abs=1e-15)
        else:
            assert np.isnan(got[b])


def test_a_replicate_equals_its_resample_written_out():
    pairs = synthetic_sweep(8, seed=2, draggers=1)
    grid = cb.pair_grid(pairs)
    rng = np.random.default_rng(5)
    wt = cb.robot_counts(len(grid.teachers), 3, rng)
    wl = cb.robot_counts(len(grid.learners), 3, rng)
    reps = cb.grid_statistics(grid, wt, wl)
    for b in range(3):
        big = expanded(pairs, wt[b], wl[b])
        sync_ok, n, _ = analysis.success(big, "sync")
        learn_ok, _, n_ran = analysis.success(big, "learn")
        fed = big[(big["mean_feedback"] > 0) & big["learn_stability"].notna()]
        d = fed["learn_stability"] - fed["sync_stability"]
        wl_sync, wt_sync = analysis._within_std(big, "d_sync_free")
        wl_learn, wt_learn = analysis._within_std(big, "d_learn_free")
        want = {
            "sync_success": sync_ok / n,
            "learn_success": learn_ok / n,
            "learn_success_ran": learn_ok / n_ran,
            "median_stability_sync": big["sync_stability"].median(),
            "median_stability_learned": fed["learn_stability"].median(),
            "median_difference": fed["learn_stability"].median() - big["sync_stability"].median(),
            "paired_mean_difference": d.mean(),
            "paired_median_difference": d.median(),
            "share_improving": (d > 0).mean(),
            "within_learner_std_sync": wl_sync,
            "within_teacher_std_sync": wt_sync,
            "within_learner_std_learned": wl_learn,
            "within_teacher_std_learned": wt_learn,
        }
        for key in cb.BOOTSTRAP_KEYS:
            assert reps[key][b] == pytest.approx(want[key], rel=1e-9, abs=1e-12), key


def test_the_estimates_are_the_sweeps_own_statistics():
    pairs = synthetic_sweep(10, seed=4, draggers=1)
    boot = cb.crossed_bootstrap(pairs, draws=50, seed=0)
    stats = analysis.sweep_statistics(pairs)
    paired = dm.decomposition(pairs)["paired"]
    for key in set(cb.BOOTSTRAP_KEYS) & set(stats):
        assert boot.intervals[key].estimate == pytest.approx(stats[key], rel=1e-12), key
    assert boot.intervals["paired_mean_difference"].estimate == pytest.approx(
        paired["mean_difference"]
    )
    assert boot.intervals["share_improving"].estimate == pytest.approx(paired["share_improving"])
    assert (boot.n_teachers, boot.n_learners, boot.n_pairs) == (9, 9, 72)


def test_the_bootstrap_is_deterministic_for_a_seed():
    pairs = synthetic_sweep(10, seed=6)
    one, two = (cb.crossed_bootstrap(pairs, draws=300, seed=11) for _ in range(2))
    other = cb.crossed_bootstrap(pairs, draws=300, seed=12)
    for key in cb.BOOTSTRAP_KEYS:
        np.testing.assert_array_equal(one.replicates[key], two.replicates[key])
        assert one.intervals[key] == two.intervals[key]
    assert not np.array_equal(one.replicates["sync_success"], other.replicates["sync_success"])


def test_intervals_cover_the_truth_at_about_the_nominal_rate():
    """200 synthetic crossed designs (16 teachers × 16 learners, equal teacher, learner and
    residual variances), B = 200 each: the 95 % interval of the paired mean difference covers
    the true mean in 0.90–0.99 of them (the binomial SD of a 0.95 rate over 200 datasets is
    0.015; the pigeonhole bootstrap is slightly conservative, a percentile interval over 16
    robots slightly liberal). The interval that treats pairs as independent covers far less,
    so the test tells the crossed bootstrap from a pair-level one. About 4 s."""
    mu, hits, naive_hits = -0.05, 0, 0
    for r in range(200):
        pairs = synthetic_sweep(16, seed=1000 + r, mu=mu, never_ran=0.0)
        iv = cb.crossed_bootstrap(pairs, draws=200, seed=r).intervals["paired_mean_difference"]
        hits += iv.low <= mu <= iv.high
        d = pairs["learn_stability"] - pairs["sync_stability"]
        half = 1.96 * d.std() / np.sqrt(len(d))
        naive_hits += abs(d.mean() - mu) <= half
    assert 0.90 <= hits / 200 <= 0.99, hits
    assert naive_hits / 200 < 0.7, naive_hits


# --- the crossed random-effects model -----------------------------------------------------


def standardised_design(n: int, seed: int, sd: tuple[float, float, float], mu: float):
    """Crossed data whose realised teacher and learner effects have exactly the standard
    deviations ``sd[:2]`` (ddof 1, mean 0), so that only the residual and the estimator vary."""
    rng = np.random.default_rng(seed)

    def effects(s: float) -> np.ndarray:
        z = rng.normal(size=n)
        return s * (z - z.mean()) / z.std(ddof=1)

    a, b = effects(sd[0]), effects(sd[1])
    t, lr = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    off = t != lr
    t, lr = t[off], lr[off]
    return mu + a[t] + b[lr] + rng.normal(0, sd[2], len(t)), t, lr


@pytest.mark.parametrize("sd", [(0.1, 0.15, 0.1), (0.15, 0.05, 0.1)])
def test_the_mixed_model_recovers_known_variance_shares(sd):
    """30 × 30 robots (870 pairs). Over 20 seeds the shares' SD was 0.010–0.015 and their
    largest error 0.037 (the first design); a tolerance of 0.05 is about 3.5 SD, and far less
    than the gap between the teacher's and the learner's share, so swapped roles fail."""
    values, t, lr = standardised_design(30, seed=8, sd=sd, mu=0.05)
    fit = cm.fit_crossed(values, t, lr)
    total = sum(s * s for s in sd)
    assert fit.converged and fit.reason is None and fit.n == 870
    assert fit.share_teacher == pytest.approx(sd[0] ** 2 / total, abs=0.05)
    assert fit.share_learner == pytest.approx(sd[1] ** 2 / total, abs=0.05)
    assert fit.share_residual == pytest.approx(sd[2] ** 2 / total, abs=0.05)
    assert fit.low < 0.05 < fit.high
    assert fit.share_teacher + fit.share_learner + fit.share_residual == pytest.approx(1.0)


# --- edge cases ---------------------------------------------------------------------------


def test_no_pair_whose_feedback_ran_gives_reasons_not_a_crash():
    pairs = synthetic_sweep(8, seed=9)
    pairs["mean_feedback"] = np.nan
    pairs[["learn_stability", "d_learn_free", "d_learn_target"]] = np.nan
    result = inf.inference_summary(pairs, draws=50)
    dec = result["decomposition"]
    assert dec["paper_test"]["p"] is None and "no pair with feedback" in dec["paper_test"]["reason"]
    assert dec["paired"]["n"] == 0 and "no pair with feedback" in dec["paired"]["reason"]
    assert dec["selection"]["reason"] == "no pair's feedback ran"
    stats = result["bootstrap"]["statistics"]
    assert stats["sync_success"]["low"] is not None
    for key in ("paired_mean_difference", "median_stability_learned", "learn_success_ran"):
        assert stats[key]["estimate"] is None and stats[key]["reason"], key
    assert "no pair with feedback" in result["mixed_model"]["reason"]
    json.dumps(result, allow_nan=False)
    text = "\n".join(inf.summary_lines(result))
    assert "no pair with feedback" in text


def test_one_robot_per_morphology_gives_estimates_without_intervals():
    pairs = synthetic_sweep(2, seed=10, never_ran=0.0)
    assert set(pairs["teacher_morphology"]) == {"quad", "hex"}
    result = inf.inference_summary(pairs, draws=50)
    assert result["decomposition"]["paired"]["n"] == 2
    boot = result["bootstrap"]
    assert "too few robots to resample: 2 teacher(s) and 2 learner(s)" in boot["reason"]
    assert boot["statistics"]["sync_success"]["estimate"] is not None
    assert boot["statistics"]["sync_success"]["low"] is None
    assert "too few robots for the mixed model" in result["mixed_model"]["reason"]
    assert any("too few robots to resample" in line for line in inf.summary_lines(result))


def test_nans_are_left_out_as_the_sweep_statistics_leave_them_out():
    pairs = synthetic_sweep(10, seed=12)
    rng = np.random.default_rng(0)
    for column in ("sync_stability", "learn_stability", "d_sync_free", "mean_feedback"):
        pairs.loc[rng.uniform(size=len(pairs)) < 0.1, column] = np.nan
    boot = cb.crossed_bootstrap(pairs, draws=200, seed=0)
    stats = analysis.sweep_statistics(pairs)
    for key in set(cb.BOOTSTRAP_KEYS) & set(stats):
        assert boot.intervals[key].estimate == pytest.approx(stats[key], rel=1e-12), key
    for iv in boot.intervals.values():
        assert iv.low <= iv.high and iv.valid == 200
    paired = dm.decomposition(pairs)["paired"]
    both = analysis.kept_pairs(pairs)
    both = both[(both["mean_feedback"] > 0) & both["learn_stability"].notna()]
    assert paired["n"] == both["sync_stability"].notna().sum() < len(both)
    assert cm.crossed_model(pairs).n == paired["n"]


def test_no_kept_pair_gives_reasons():
    pairs = synthetic_sweep(6, seed=13, draggers=6)
    result = inf.inference_summary(pairs, draws=20)
    assert result["decomposition"]["n_pairs"] == 0
    assert result["decomposition"]["paper_test"]["reason"] == "no kept pair"
    assert result["bootstrap"]["reason"].startswith("too few robots to resample: 0 teacher(s)")
    assert result["mixed_model"]["fixed_effect"] is None
    inf.summary_lines(result)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda p: p.drop(columns=["mean_feedback"]), "lacks the column(s) mean_feedback"),
        (lambda p: p.assign(gamma=[5.0] + [10.0] * (len(p) - 1)), "one Γ, found [5.0, 10.0]"),
        (lambda p: pd.concat([p, p.iloc[:1]]), "is listed more than once"),
    ],
)
def test_a_table_that_is_not_one_sweep_is_refused(change, message):
    pairs = change(synthetic_sweep(4, seed=14))
    for call in (dm.decomposition, cb.crossed_bootstrap, cm.crossed_model):
        with pytest.raises(dm.InferenceError, match=re.escape(message)):
            call(pairs)


# --- golden: the study's published sweep at Γ = 10 ----------------------------------------


@pytest.fixture(scope="module")
def study_pairs(legacy_dir, tmp_path_factory) -> pd.DataFrame:
    from coroboree.api import import_legacy
    from coroboree.pipeline.legacy_import import study_pairs as read_study_pairs
    from coroboree.store.store import Store

    store = Store(tmp_path_factory.mktemp("store"))
    import_legacy(legacy_dir, store)
    return read_study_pairs(store, 10.0)


@pytest.mark.golden
def test_the_study_finding_decomposed(study_pairs):
    """Issue 22's numbers, measured on the study's published tables at Γ = 10."""
    dec = dm.decomposition(study_pairs)
    paper, sel, paired = dec["paper_test"], dec["selection"], dec["paired"]
    assert dec["n_pairs"] == 930 and (paper["n_sync"], paper["n_learned"]) == (930, 648)
    assert round(paper["p"], 4) == 0.0018
    assert (sel["n_ran"], sel["n_never_ran"]) == (658, 272)
    assert (round(sel["median_sync_ran"], 3), round(sel["median_sync_never_ran"], 3)) == (
        0.753,
        0.409,
    )
    assert sel["n_ran_without_feedback"] == 10  # 658 ran, 648 of them with mean feedback > 0
    assert paired["n"] == 648
    assert (round(paired["median_sync"], 3), round(paired["median_learned"], 3)) == (0.756, 0.760)
    assert round(paired["share_improving"], 3) == 0.435
    assert round(paired["mean_difference"], 3) == -0.060
    assert f"{paired['wilcoxon_p']:.0e}" == "3e-05" and paired["median_difference"] < 0


@pytest.mark.golden
def test_the_study_intervals(study_pairs):
    """The issue's intervals came from another seed; over 10 seeds our endpoints varied with an
    SD of 0.002–0.009, so 0.03 allows for the seed and nothing more."""
    start = time.perf_counter()
    boot = cb.crossed_bootstrap(study_pairs, draws=2000, seed=0)
    assert time.perf_counter() - start < 30  # about 0.3 s measured: seconds, not minutes
    assert (boot.n_teachers, boot.n_learners, boot.n_pairs) == (31, 31, 930)
    iv = boot.intervals
    for key, estimate, low, high in (
        ("median_difference", 0.096, -0.085, 0.238),
        ("paired_mean_difference", -0.060, -0.153, 0.018),
        ("share_improving", 0.44, 0.32, 0.55),
    ):
        assert iv[key].estimate == pytest.approx(estimate, abs=0.005), key
        assert iv[key].low == pytest.approx(low, abs=0.03), key
        assert iv[key].high == pytest.approx(high, abs=0.03), key
        assert iv[key].valid == 2000
    assert iv["median_difference"].low < 0 < iv["median_difference"].high


@pytest.mark.golden
def test_the_study_mixed_model(study_pairs):
    fit = cm.crossed_model(study_pairs)
    assert fit.converged and fit.n == 648 and (fit.n_teachers, fit.n_learners) == (31, 31)
    assert fit.low < fit.fixed_effect < fit.high
    assert 0 < fit.share_teacher < 1 and 0 < fit.share_learner < 1
    assert fit.share_teacher + fit.share_learner + fit.share_residual == pytest.approx(1.0)
    summary = inf.inference_summary(study_pairs, seed=0, draws=200)
    json.dumps(summary, allow_nan=False)
    lines = inf.summary_lines(summary)
    assert any("658" in line and "272" in line for line in lines)
