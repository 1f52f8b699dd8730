"""The inference in the analysis job (issue 22): its tables, their SQL views, `coro analyze`'s
lines and --json, and the sweeps where it cannot be computed."""

from __future__ import annotations

import copy
import json

import numpy as np
import pandas as pd
import pytest

from coroboree import api
from coroboree.method.statistics import decomposition as dm
from coroboree.method.statistics import inference as inf
from coroboree.pipeline import analysis as analysis_jobs
from coroboree.store import schemas
from coroboree.store import sql as store_sql
from coroboree.store.store import JobRecord, JobSpec, Store
from tests.conftest import coro
from tests.unit.test_inference import synthetic_sweep
from tests.unit.test_report import ROBOTS, _rows, write_sweep

NEW_VIEWS = {
    "sweep_decomposition": schemas.SWEEP_DECOMPOSITION,
    "sweep_bootstrap": schemas.SWEEP_BOOTSTRAP,
    "sweep_intervals": schemas.SWEEP_INTERVALS,
    "sweep_mixed_model": schemas.SWEEP_MIXED_MODEL,
}


def _write_sweep_table(store: Store, pairs: pd.DataFrame) -> JobRecord:
    """A pair-sweep job holding ``pairs`` (no pair jobs behind it: the analysis reads only the
    sweep's table)."""
    frame = pairs.assign(status="learned")
    rows = frame.astype(object).where(frame.notna(), None)
    spec = JobSpec("pair-sweep", {"gamma": float(pairs["gamma"].iloc[0])})
    table = schemas.table_from_rows(rows.to_dict("records"), schemas.PAIRS)
    return store.write_job(spec, {"pairs": table})


@pytest.fixture(scope="module")
def analysed(tmp_path_factory) -> tuple[Store, JobRecord, pd.DataFrame]:
    """A 12-robot synthetic sweep (two of them foot-draggers) and its analysis, stored."""
    store = Store(tmp_path_factory.mktemp("inference") / "store")
    pairs = synthetic_sweep(12, seed=21, mu=-0.1, draggers=2)
    rec = _write_sweep_table(store, pairs)
    api.analyze(store)
    return store, rec, store.read_table(rec, "pairs").to_pandas()


def _without_times(summary: dict) -> dict:
    """``summary`` as the tables keep it: no wall times."""
    out = copy.deepcopy(summary)
    out["bootstrap"]["seconds"] = None
    out["mixed_model"]["seconds"] = None
    return out


def test_the_analysis_tables_hold_the_inference_as_computed(analysed):
    store, rec, pairs = analysed
    spec = analysis_jobs.analysis_spec(rec)
    assert (spec.params["bootstrap_draws"], spec.params["bootstrap_seed"]) == (2000, 0)
    job = store.record(schemas.ANALYSIS.name, spec.key)
    assert set(schemas.ANALYSIS.tables) <= set(job.done["tables"])
    for table in analysis_jobs.INFERENCE_TABLES:
        assert store.read_table(job, table).schema.equals(schemas.ANALYSIS.tables[table])
    assert tuple(analysis_jobs.INFERENCE_TABLES) == inf.TABLES
    stored = analysis_jobs.inference_summary(store, rec)
    assert stored == _without_times(inf.inference_summary(pairs, seed=0, draws=2000))
    intervals = store.read_table(job, "intervals").to_pylist()
    assert [r["statistic"] for r in intervals] == list(inf.BOOTSTRAP_KEYS)
    for r in intervals:
        assert r["low"] <= r["estimate"] <= r["high"] and r["draws_valid"] == 2000, r
    # the decomposition is the sweep's own
    (row,) = store.read_table(job, "decomposition").to_pylist()
    paired = dm.decomposition(pairs)["paired"]
    assert row["paired_n"] == paired["n"] == 90 - row["selection_n_never_ran"]
    assert row["paired_mean_difference"] == paired["mean_difference"]


def test_draws_and_seed_are_part_of_the_key(analysed):
    store, rec, pairs = analysed
    keys = {analysis_jobs.analysis_spec(rec, d, s).key for d, s in [(2000, 0), (50, 0), (50, 1)]}
    assert len(keys) == 3
    (result,) = api.analyze(store, draws=50, seed=1)
    boot = result.inference["bootstrap"]
    assert (boot["draws"], boot["seed"]) == (50, 1)
    assert result.inference == _without_times(inf.inference_summary(pairs, seed=1, draws=50))
    assert result.to_dict()["inference"] == result.inference
    assert list(result.to_dict())[: len(schemas.STAT_KEYS)] == list(schemas.STAT_KEYS)
    assert result.to_dict()["learned_stage"] == "paper"
    # the default analysis is still there, and read as before
    (default,) = api.analyze(store)
    assert default.inference["bootstrap"]["draws"] == 2000


def test_sql_views_of_the_inference(analysed):
    store, rec, pairs = analysed
    views = {v.name: v for v in store_sql.views()}
    for name, schema in NEW_VIEWS.items():
        assert views[name].schema.equals(schema), name
    infos = {i.name: i for i in store_sql.schema(store)}
    for name, schema in NEW_VIEWS.items():
        assert infos[name].columns == ["job_kind", "job_key", *schema.names], name
        assert infos[name].jobs == len(list(store.iter_records(schemas.ANALYSIS.name)))
    assert infos["sweep_intervals"].rows == infos["sweep_intervals"].jobs * len(inf.BOOTSTRAP_KEYS)
    got = store_sql.query(
        store,
        "SELECT d.paired_mean_difference AS mean, i.low, i.high FROM sweep_decomposition d "
        "JOIN sweep_intervals i USING (job_key) JOIN sweep_bootstrap b USING (job_key) "
        f"WHERE i.statistic = 'paired_mean_difference' AND b.draws = 2000 "
        f"AND d.sweep_key = '{rec.key}'",
    ).to_pylist()
    (row,) = got
    assert row["mean"] == pytest.approx(dm.decomposition(pairs)["paired"]["mean_difference"])
    assert row["low"] < row["mean"] < row["high"]


@pytest.fixture(scope="module")
def degenerate(tmp_path_factory) -> Store:
    """Two sweeps the inference has little to say about: four robots and no feedback stage
    run (Γ = 10); and a table that lists a pair twice (Γ = 20)."""
    store = Store(tmp_path_factory.mktemp("degenerate") / "store")
    write_sweep(store, _rows(10.0, ROBOTS, 1, feedback=False))
    twice = synthetic_sweep(6, seed=3).assign(gamma=20.0)
    _write_sweep_table(store, pd.concat([twice, twice.iloc[:1]], ignore_index=True))
    return store


def test_degenerate_sweeps_print_their_reasons(degenerate):
    r = coro("analyze", "--store", str(degenerate.root), "--draws", "100")
    assert r.returncode == 0, r.stderr
    assert "Traceback" not in r.stdout + r.stderr
    out = r.stdout
    assert "no pair with feedback (mean > 0) and both stabilities" in out
    assert "no pair's feedback ran" in out
    assert "too few robots to resample: 4 teacher(s) and 4 learner(s)" in out
    assert "crossed random effects, learned − sync: –  [no pair with feedback (mean > 0)" in out
    assert "the finding decomposed, with intervals: not computed (the pair" in out
    assert "is listed more than once" in out
    # the statistics are still there for both sweeps
    assert out.count("robots kept (mean input as teacher > 0.5)") == 2

    r = coro("analyze", "--store", str(degenerate.root), "--json", "--draws", "100")
    assert r.returncode == 0, r.stderr
    no_feedback, twice = json.loads(r.stdout)
    inference = no_feedback["inference"]
    assert inference["reason"] is None
    assert inference["decomposition"]["paired"]["n"] == 0
    assert inference["bootstrap"]["draws"] == 100 and inference["bootstrap"]["reason"]
    assert inference["mixed_model"]["fixed_effect"] is None
    assert "listed more than once" in twice["inference"]["reason"]
    assert twice["inference"]["decomposition"] is None
    assert twice["n_pairs"] == 31  # the statistics read the table as it is

    r = coro("analyze", "--store", str(degenerate.root), "--draws", "0")
    assert r.returncode == 2 and "expected a whole number ≥ 1, got '0'" in r.stderr


def test_no_wall_time_is_stored(analysed):
    """The tables of the same sweep and parameters are the same bytes (the regression check
    compares them): computing the analysis twice gives equal tables."""
    store, rec, _ = analysed
    spec = analysis_jobs.analysis_spec(rec)
    one, two = (analysis_jobs.compute_analysis(spec, store) for _ in range(2))
    for table in one:
        assert one[table].equals(two[table]), table
    assert not any("seconds" in s.names for s in analysis_jobs.INFERENCE_TABLES.values())
    assert np.isfinite(one["mixed_model"].column("fixed_effect")[0].as_py())


@pytest.mark.parametrize(
    "pairs",
    [
        synthetic_sweep(8, seed=9).assign(mean_feedback=np.nan, learn_stability=np.nan),
        synthetic_sweep(2, seed=10, never_ran=0.0),  # one robot per morphology
        synthetic_sweep(6, seed=13, draggers=6),  # no kept pair
    ],
    ids=["no feedback", "two robots", "no kept pair"],
)
def test_the_rows_of_a_degenerate_sweep_fit_the_schemas_and_read_back(pairs):
    summary = inf.inference_summary(pairs, draws=30)
    rows = inf.summary_rows(summary)
    sweep = {"sweep_kind": "pair-sweep", "sweep_key": "k"}
    tables = {
        t: schemas.table_from_rows([{**sweep, **r} for r in rows[t]], schema)
        for t, schema in analysis_jobs.INFERENCE_TABLES.items()
    }
    back = inf.summary_from_rows({t: table.to_pylist() for t, table in tables.items()})
    assert back == _without_times(summary)
    assert inf.summary_lines(back) == inf.summary_lines(_without_times(summary))


def test_a_sweep_without_inference_reads_back_as_its_reason():
    rows = inf.summary_rows(inf.not_computed("a pair is listed twice"))
    assert rows["decomposition"] == [{"reason": "a pair is listed twice"}]
    assert all(rows[t] == [] for t in inf.TABLES[1:])
    back = inf.summary_from_rows(rows)
    assert back["reason"] == "a pair is listed twice" and back["bootstrap"] is None
    (line,) = inf.summary_lines(back)
    assert "not computed (a pair is listed twice)" in line
