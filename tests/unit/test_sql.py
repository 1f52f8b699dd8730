"""coro sql: DuckDB views over the done jobs only, each row with its job; empty kinds keep columns."""

from __future__ import annotations

import csv
import io
import json
import shutil
from pathlib import Path

import pytest
from coroboree.cli.main import app
from typer.testing import CliRunner

from coroboree.errors import CoroError
from coroboree.store import schemas
from coroboree.store import sql as store_sql
from coroboree.store.store import Store, job_spec
from tests.conftest import snapshot

PAIRS = [("quad_01", "hex_01"), ("quad_01", "hex_02"), ("hex_01", "quad_01")]


def _row(teacher: str, learner: str, gamma: float = 10.0) -> dict:
    return {
        "teacher": teacher,
        "learner": learner,
        "teacher_morphology": teacher[:-3],
        "learner_morphology": learner[:-3],
        "gamma": gamma,
        "status": "learned",
        "mean_input": 1.5,
        "d_sync_free": 0.4,
        "d_sync_target": 0.3,
        "d_learn_free": 0.5 if teacher == "quad_01" else 0.1,
        "d_learn_target": 0.2,
        "weights": [0.5, 1.0],
    }


def _write_pair(st: Store, teacher: str, learner: str):
    spec = job_spec(schemas.PAIR, {"teacher_id": teacher, "learner_id": learner, "gamma": 10.0})
    table = schemas.table_from_rows([_row(teacher, learner)], schemas.PAIRS)
    return spec, st.write_job(spec, {"pair": table})


def _decoy(scratch: Path, teacher: str) -> Path:
    """The folder of a complete pair job written in a scratch store (to copy where it must not
    be read)."""
    return _write_pair(Store(scratch / teacher), teacher, "hex_09")[1].path


@pytest.fixture(scope="module")
def store(tmp_path_factory) -> Store:
    """Three pair jobs and a pair sweep done; a staged, a failed, a quarantined and an
    unfinished job beside them."""
    root = tmp_path_factory.mktemp("sql") / "store"
    scratch = root.parent / "scratch"
    st = Store(root)
    for teacher, learner in PAIRS:
        _write_pair(st, teacher, learner)
    sweep = schemas.table_from_rows([_row(t, ln) for t, ln in PAIRS], schemas.PAIRS)
    st.write_job(
        job_spec(schemas.PAIR_SWEEP, {"gamma": 10.0}), {"pairs": sweep}, {"config": "test"}
    )
    shutil.copytree(_decoy(scratch, "staged"), root / "tmp" / "abc.host.1.staged")
    quarantined = _decoy(scratch, "quarantined")
    shutil.copytree(quarantined, root / "quarantine" / "jobs" / "pair" / "ab" / quarantined.name)
    unfinished = _decoy(scratch, "unfinished")
    target = st.job_dir("pair", unfinished.name)
    shutil.copytree(unfinished, target)
    (target / "done.json").unlink()
    failed = job_spec(schemas.PAIR, {"teacher_id": "failed", "learner_id": "hex_09"})
    st.record_failure(failed, "RuntimeError: boom")
    return st


def test_views_cover_the_registry():
    views = {v.name: v for v in store_sql.views()}
    for kind in schemas.KINDS.values():
        for table, schema in kind.tables.items():
            view = views[store_sql.view_name(kind.name, table)]
            assert (kind.name, table) in view.sources and view.schema.equals(schema)
    assert views["robots"].sources == (("legacy-robots", "robots"), ("robots", "robots"))
    assert views["sweeps"].sources == (("pair-sweep", "pairs"),)
    assert views["pair_rows"].sources == (("pair", "pair"),)
    assert views["free_runs"].sources == (("record-free", "summary"),)
    assert store_sql.view_name("filter-evolve", "chosen") == "filter_evolve_chosen"
    assert store_sql.JOBS_VIEW not in views


def test_only_done_jobs_with_their_keys(store):
    done = {rec.key: rec for rec in store.iter_records("pair")}
    rows = store_sql.query(store, "SELECT * FROM pair_rows ORDER BY teacher, learner").to_pylist()
    assert [(r["teacher"], r["learner"]) for r in rows] == sorted(PAIRS)
    assert {r["job_key"] for r in rows} == set(done) and len(done) == 3
    assert {r["job_kind"] for r in rows} == {"pair"}
    for r in rows:
        assert done[r["job_key"]].params["teacher_id"] == r["teacher"]
    assert rows[0]["weights"] == [0.5, 1.0]
    seen = store_sql.query(
        store, "SELECT teacher FROM pair_rows UNION ALL SELECT teacher FROM sweeps"
    ).column("teacher")
    assert not {"staged", "quarantined", "unfinished", "failed"} & set(seen.to_pylist())


def test_jobs_view_and_counts(store):
    jobs = store_sql.query(
        store, "SELECT job_kind, count(*) AS n FROM jobs GROUP BY ALL ORDER BY ALL"
    ).to_pylist()
    assert jobs == [{"job_kind": "pair", "n": 3}, {"job_kind": "pair-sweep", "n": 1}]
    info = store_sql.query(
        store, "SELECT info->>'config' AS c, params FROM jobs WHERE job_kind = 'pair-sweep'"
    ).to_pylist()
    assert info[0]["c"] == "test" and json.loads(info[0]["params"]) == {"gamma": 10.0}
    joined = store_sql.query(
        store,
        "SELECT count(*) AS n FROM sweeps JOIN jobs USING (job_kind, job_key) "
        "WHERE info->>'config' = 'test'",
    )
    assert joined.column("n").to_pylist() == [3]


def test_empty_views_have_the_registered_columns(store):
    infos = {v.name: v for v in store_sql.schema(store)}
    for view in store_sql.views():
        info = infos[view.name]
        assert info.columns == ["job_kind", "job_key", *view.schema.names], view.name
        if view.name not in ("pair_rows", "sweeps"):
            assert info.jobs == 0 and info.rows == 0
            n = store_sql.query(store, f"SELECT count(*) AS n FROM {view.name}")
            assert n.column("n").to_pylist() == [0]
    # an empty view has the same DuckDB types as a filled one of the same schema
    assert infos["legacy_pairs"].types == infos["sweeps"].types == infos["pair_rows"].types
    assert (infos["pair_rows"].jobs, infos["pair_rows"].rows) == (3, 3)
    assert (infos["sweeps"].jobs, infos["sweeps"].rows) == (1, 3)
    assert infos["jobs"].jobs == 4


def test_empty_store(tmp_path):
    st = Store(tmp_path)
    for view in store_sql.views():
        assert store_sql.query(st, f"SELECT * FROM {view.name}").num_rows == 0
    assert store_sql.query(st, "SELECT * FROM jobs").num_rows == 0


def test_truncated_table_is_left_out(tmp_path):
    st = Store(tmp_path)
    _write_pair(st, "quad_01", "hex_01")
    _, rec = _write_pair(st, "quad_02", "hex_01")
    path = rec.path / "pair.parquet"
    path.write_bytes(path.read_bytes()[:-10])
    left_out: list[str] = []
    rows = store_sql.query(st, "SELECT teacher FROM pair_rows", left_out).to_pylist()
    assert rows == [{"teacher": "quad_01"}]
    assert len(left_out) == 1 and str(path) in left_out[0]


def test_sql_errors_are_one_line(store):
    for bad in ("SELEC 1", "SELECT * FROM nope", "SELECT no_such_column FROM pair_rows"):
        with pytest.raises(CoroError) as err:
            store_sql.query(store, bad)
        assert str(err.value).startswith("SQL: ") and "\n" not in str(err.value)


# --- the command ----------------------------------------------------------------------------


def _coro(*args: str):
    return CliRunner().invoke(app, ["sql", *args])


def test_cli_table_csv_json(store):
    before = snapshot(store.root)
    q = "SELECT teacher, learner, gamma, weights, job_key FROM pair_rows ORDER BY teacher, learner"
    r = _coro("--store", str(store.root), q)
    assert r.exit_code == 0, r.output
    lines = r.stdout.splitlines()
    assert lines[0].split() == ["teacher", "learner", "gamma", "weights", "job_key"]
    assert (
        lines[2].split()[:3] == ["hex_01", "quad_01", "10"]
        and lines[-1] == f"(3 rows from store {store.root})"
    )

    r = _coro("--store", str(store.root), q, "--csv")
    assert r.exit_code == 0, r.output
    rows = list(csv.DictReader(io.StringIO(r.stdout)))
    assert [(x["teacher"], x["learner"]) for x in rows] == sorted(PAIRS)
    assert json.loads(rows[0]["weights"]) == [0.5, 1.0] and len(rows[0]["job_key"]) == 64

    r = _coro("--store", str(store.root), q, "--json")
    assert r.exit_code == 0, r.output
    records = json.loads(r.stdout)
    assert [(x["teacher"], x["learner"]) for x in records] == sorted(PAIRS)
    assert records[0]["gamma"] == 10.0 and records[0]["weights"] == [0.5, 1.0]
    assert {x["job_key"] for x in records} == {rec.key for rec in store.iter_records("pair")}
    assert snapshot(store.root) == before


def test_cli_schema(store):
    r = _coro("--store", str(store.root), "--schema")
    assert r.exit_code == 0, r.output
    assert "pair_rows  (3 job(s), 3 row(s))" in r.stdout and "free_runs  (0 job(s)" in r.stdout
    r = _coro("--store", str(store.root), "--schema", "--json")
    views = {v["view"]: v for v in json.loads(r.stdout)}
    assert views["sweeps"]["jobs"] == 1
    assert [c["name"] for c in views["free_runs"]["columns"]][:3] == [
        "job_kind",
        "job_key",
        "robot_id",
    ]


@pytest.mark.parametrize(
    "args,needle",
    [
        (["SELEC 1"], "SQL: Parser Error"),
        (["SELECT * FROM nope"], "SQL: Catalog Error"),
        ([], "give a QUERY or --schema"),
        (["--schema", "SELECT 1"], "give a QUERY or --schema"),
        (["SELECT 1", "--csv", "--json"], "--csv and --json exclude each other"),
    ],
)
def test_cli_errors_are_one_line(store, args, needle):
    r = _coro("--store", str(store.root), *args)
    assert r.exit_code == 1
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("coro: error: ") and needle in lines[0]


def test_cli_missing_store(tmp_path):
    r = _coro("--store", str(tmp_path / "nowhere"), "SELECT 1")
    assert r.exit_code == 1 and "does not exist" in r.stderr


def test_api_entry_points(store, tmp_path):
    """``api.sql_query`` / ``api.sql_schema``: what the command prints, and the store check."""
    from coroboree import api

    left_out: list[str] = []
    table = api.sql_query(store, "SELECT count(*) AS n FROM pair_rows", left_out)
    assert table.column("n").to_pylist() == [3]
    assert left_out == []
    infos = api.sql_schema(store)
    assert infos == store_sql.schema(store)
    assert infos[0].to_dict()["view"] == "jobs"
    missing = Store(tmp_path / "nowhere")
    for call in (lambda: api.sql_query(missing, "SELECT 1"), lambda: api.sql_schema(missing)):
        with pytest.raises(CoroError, match=f"^the store {missing.root} does not exist: "):
            call()
    assert api.existing_store(store) is store
