"""analyze as a job, the per-robot aggregates, and the rule that picks the pairs to trace."""

from __future__ import annotations

import dataclasses

import pandas as pd
import pytest

from coroboree import api
from coroboree.method.statistics import analysis
from coroboree.pipeline import analysis as analysis_jobs
from coroboree.pipeline.social import pairs as pair_jobs
from coroboree.store import schemas
from coroboree.store.store import JobSpec, Store
from tests.unit.test_report import ROBOTS, _rows, _traces, write_sweep


def _frame(rows: list[dict]) -> pd.DataFrame:
    return schemas.table_from_rows(rows, schemas.PAIRS).to_pandas()


def test_telling_pairs_follow_the_written_rule():
    rows = _rows(10.0, ROBOTS, 1)
    df = _frame(rows)
    picks = analysis.telling_pairs(df)
    kept = analysis.kept_pairs(df)
    assert set(picks["reason"]) <= set(analysis.REASONS)
    for pick in picks.itertuples():
        combo = kept[
            (kept["teacher_morphology"] == pick.teacher_morphology)
            & (kept["learner_morphology"] == pick.learner_morphology)
        ]
        learn = combo["d_learn_free"] - combo["d_learn_target"]
        sync = combo["d_sync_free"] - combo["d_sync_target"]
        row = combo[(combo["teacher"] == pick.teacher) & (combo["learner"] == pick.learner)]
        assert len(row) == 1
        if pick.reason == "learned":
            assert pick.margin == pytest.approx(learn.max())
        elif pick.reason == "synchronised, not learned":
            allowed = (sync > 0) & combo["d_learn_free"].notna() & ~(learn > 0)
            assert allowed[row.index[0]] and pick.margin == pytest.approx(sync[allowed].max())
        else:
            assert row["d_learn_free"].isna().all()
    # one pick per reason and morphology combination at most; learned successes first
    assert not picks.duplicated(["reason", "teacher_morphology", "learner_morphology"]).any()
    assert list(picks["reason"]) == sorted(picks["reason"], key=analysis.REASONS.index)
    assert ("h1", "q2") in set(zip(picks["teacher"], picks["learner"], strict=True))  # no delays


def test_telling_pairs_leave_out_foot_draggers():
    rows = _rows(10.0, ROBOTS, 1)
    for r in rows:
        if r["teacher"] == "q1":
            r["mean_input"] = 0.1
    picks = analysis.telling_pairs(_frame(rows))
    assert "q1" not in set(picks["teacher"]) | set(picks["learner"])
    assert analysis.telling_pairs(_frame(rows).iloc[:0]).empty


def test_robot_aggregates_count_like_the_sweep():
    df = _frame(_rows(10.0, ROBOTS, 2))
    agg = analysis.robot_aggregates(df)
    stats = analysis.sweep_statistics(df)
    assert len(agg) == 2 * len(ROBOTS)
    for role in ("teacher", "learner"):
        mine = agg[agg["role"] == role]
        assert mine["sync_success"].sum() == stats["sync_success_count"]
        assert mine["learn_success"].sum() == stats["learn_success_count"]
        assert mine["feedback_ran"].sum() == stats["feedback_ran"]
        assert mine["pairs"].sum() == stats["n_pairs"]
    q1 = agg[(agg["robot_id"] == "q1") & (agg["role"] == "teacher")].iloc[0]
    as_teacher = df[df["teacher"] == "q1"]
    assert q1["mean_input"] == pytest.approx(as_teacher["mean_input"].mean())
    assert q1["median_sync_stability"] == pytest.approx(as_teacher["sync_stability"].median())


@pytest.fixture()
def two_sweeps(tmp_path) -> Store:
    store = Store(tmp_path / "store")
    write_sweep(store, _rows(10.0, ROBOTS, 1))
    write_sweep(store, _rows(20.0, ROBOTS, 2))
    return store


def _analysis_keys(store: Store) -> set[str]:
    return {r.key for r in store.iter_records(schemas.ANALYSIS.name)}


def test_analyze_stores_one_analysis_job_per_sweep_and_reads_it(two_sweeps):
    store = two_sweeps
    results = api.analyze(store)
    assert len(results) == 2 and len(_analysis_keys(store)) == 2
    for res in results:
        sweep = store.record(res.kind, res.key)
        df = store.read_table(sweep, "pairs").to_pandas()
        assert res.stats == analysis.sweep_statistics(df)
        rec = store.record(schemas.ANALYSIS.name, analysis_jobs.analysis_spec(sweep).key)
        assert rec.ingredients["inputs"] == {"sweep": sweep.key}
        robots = store.read_table(rec, "robots").to_pandas()
        pd.testing.assert_frame_equal(
            robots, analysis.robot_aggregates(df), check_dtype=False, check_like=True
        )
    # a second call computes nothing
    report = analysis_jobs.run_analyses(store, [store.record(r.kind, r.key) for r in results])
    assert report.ran == 0 and report.already_done == 2


def test_a_new_analysis_version_reruns_the_analyses_only(two_sweeps, monkeypatch):
    store = two_sweeps
    api.analyze(store)
    before = {k: {r.key for r in store.iter_records(k)} for k in ("pair", "pair-sweep")}
    old = _analysis_keys(store)
    bumped = dataclasses.replace(schemas.ANALYSIS, version=schemas.ANALYSIS.version + 1)
    monkeypatch.setattr(schemas, "ANALYSIS", bumped)
    monkeypatch.setitem(schemas.KINDS, bumped.name, bumped)
    api.analyze(store)
    new = _analysis_keys(store) - old
    assert len(new) == 2
    assert before == {k: {r.key for r in store.iter_records(k)} for k in ("pair", "pair-sweep")}


def test_a_trace_job_refuses_a_rerun_that_differs_from_the_stored_pair(tmp_path, monkeypatch):
    store = Store(tmp_path / "store")
    row = _rows(10.0, ROBOTS, 1)[0]
    spec = JobSpec("pair", {"teacher_id": row["teacher"], "learner_id": row["learner"]}, {}, 2)
    store.write_job(spec, {"pair": schemas.table_from_rows([row], schemas.PAIRS)})
    trace = pair_jobs.trace_spec(spec.key)
    monkeypatch.setattr(pair_jobs, "simulate_pair", lambda s, st: (dict(row), _traces(50)))
    assert set(pair_jobs.compute_trace(trace, store)) == {"trace"}
    changed = {**row, "sync_stability": row["sync_stability"] + 1e-9}
    monkeypatch.setattr(pair_jobs, "simulate_pair", lambda s, st: (changed, _traces(50)))
    with pytest.raises(RuntimeError, match="sync_stability"):
        pair_jobs.compute_trace(trace, store)
