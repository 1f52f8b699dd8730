"""The store: keys, atomic jobs, the done-record as proof, corrupt entries detected."""

from __future__ import annotations

import json

import pyarrow as pa
import pytest

from coroboree.store.store import JobSpec, Store, StoreError, canonical_json

SCHEMA = pa.schema([pa.field("a", pa.int64(), nullable=False), pa.field("b", pa.float64())])


def _table(n=3):
    return pa.Table.from_pydict(
        {"a": list(range(n)), "b": [0.5 * i for i in range(n)]}, schema=SCHEMA
    )


def test_key_is_canonical_and_sensitive():
    a = JobSpec("demo", {"x": 1, "y": [1, 2]}, {"in": "k1"})
    b = JobSpec("demo", {"y": [1, 2], "x": 1}, {"in": "k1"})
    assert a.key == b.key and len(a.key) == 64
    assert JobSpec("demo", {"x": 2, "y": [1, 2]}, {"in": "k1"}).key != a.key
    assert JobSpec("demo", {"x": 1, "y": [1, 2]}, {"in": "k2"}).key != a.key
    assert JobSpec("demo", {"x": 1, "y": [1, 2]}, {"in": "k1"}, version=2).key != a.key
    assert JobSpec("other", {"x": 1, "y": [1, 2]}, {"in": "k1"}).key != a.key
    assert a.seed() == b.seed() and a.seed("x") != a.seed("y") and 0 <= a.seed() < 2**63
    assert canonical_json({"b": 1, "a": 2}) == '{"a":2,"b":1}'


def test_write_then_read(tmp_path):
    st = Store(tmp_path / "s")
    spec = JobSpec("demo", {"x": 1})
    assert st.status(spec) == "missing"
    rec = st.write_job(spec, {"t": _table()})
    assert st.status(spec) == "done"
    assert st.read_table(rec, "t", SCHEMA).to_pydict() == _table().to_pydict()
    ingredients = json.loads((rec.path / "key.json").read_text())
    assert ingredients["params"] == {"x": 1} and ingredients["kind"] == "demo"
    assert [r.key for r in st.iter_records("demo")] == [spec.key]
    assert not list((tmp_path / "s" / "tmp").iterdir())


def test_second_writer_keeps_the_first_result(tmp_path):
    st = Store(tmp_path)
    spec = JobSpec("demo", {"x": 1})
    st.write_job(spec, {"t": _table(3)})
    rec = st.write_job(spec, {"t": _table(5)})
    assert st.read_table(rec, "t").num_rows == 3


def test_without_done_record_it_is_not_done(tmp_path):
    st = Store(tmp_path)
    spec = JobSpec("demo", {"x": 1})
    rec = st.write_job(spec, {"t": _table()})
    (rec.path / "done.json").unlink()
    assert st.record("demo", spec.key) is None
    assert st.status(spec) == "corrupt"
    assert list(st.iter_records("demo")) == []


def test_truncated_table_is_reported_with_its_path(tmp_path):
    st = Store(tmp_path)
    spec = JobSpec("demo", {"x": 1})
    rec = st.write_job(spec, {"t": _table()})
    path = rec.path / "t.parquet"
    path.write_bytes(path.read_bytes()[:-10])
    with pytest.raises(StoreError, match=str(path)):
        st.read_table(rec, "t")
    assert st.status(spec) == "corrupt"
    # Redoing the job moves the corrupt folder aside (nothing deleted) and writes anew.
    rec2 = st.write_job(spec, {"t": _table()})
    assert st.read_table(rec2, "t").num_rows == 3
    assert list((tmp_path / "quarantine").rglob("t.parquet"))


def test_same_size_corruption_is_caught_by_the_checksum(tmp_path):
    st = Store(tmp_path)
    rec = st.write_job(JobSpec("demo", {"x": 1}), {"t": _table()})
    path = rec.path / "t.parquet"
    data = bytearray(path.read_bytes())
    data[len(data) // 2] ^= 0xFF
    path.write_bytes(bytes(data))
    with pytest.raises(StoreError, match="checksum"):
        st.read_table(rec, "t")


def test_wrong_schema_is_refused(tmp_path):
    st = Store(tmp_path)
    rec = st.write_job(JobSpec("demo", {"x": 1}), {"t": _table()})
    other = pa.schema([pa.field("a", pa.int32())])
    with pytest.raises(StoreError, match="schema"):
        st.read_table(rec, "t", other)


def test_failures_are_recorded_and_cleared(tmp_path):
    st = Store(tmp_path)
    spec = JobSpec("demo", {"x": 1})
    st.record_failure(spec, "boom")
    assert st.status(spec) == "failed"
    assert st.failures("demo")[0]["error"] == "boom"
    st.write_job(spec, {"t": _table()})
    assert st.status(spec) == "done" and st.failures("demo") == []


def test_store_root_from_env(tmp_path, monkeypatch):
    monkeypatch.setenv("CORO_STORE", str(tmp_path / "env"))
    assert Store().root == tmp_path / "env"
    assert Store(tmp_path / "arg").root == tmp_path / "arg"


def test_find_records_by_key_prefix_and_kind(tmp_path):
    st = Store(tmp_path)
    a, b = JobSpec("demo", {"x": 1}), JobSpec("other", {"x": 1})
    ra, rb = st.write_job(a, {"t": _table()}), st.write_job(b, {"t": _table()})
    assert [r.key for r in st.find_records(a.key[:6])] == [a.key]
    assert [(r.kind, r.key) for r in st.find_records(a.key[:6], kind="demo")] == [("demo", a.key)]
    assert st.find_records(a.key[:6], kind="other") == []
    both = st.find_records("")  # under 2 characters: no lookup, as find_key
    assert both == []
    found = {r.kind: r for r in st.find_records(a.key[:2]) + st.find_records(b.key[:2])}
    assert found["demo"] == ra and found["other"] == rb
    # a folder without its done-record is no record; a corrupt done-record is a StoreError
    (ra.path / "done.json").unlink()
    assert st.find_records(a.key, kind="demo") == []
    (rb.path / "done.json").write_text("{")
    with pytest.raises(StoreError):
        st.find_records(b.key)


def test_a_failed_write_leaves_no_staging_folder(tmp_path):
    st = Store(tmp_path)
    bad = pa.table({"a": [1]})
    with pytest.raises(AttributeError):  # pyarrow cannot write a non-table
        st.write_job(JobSpec("demo", {"x": 1}), {"t": bad, "u": object()})  # type: ignore[dict-item]
    assert list((tmp_path / "tmp").iterdir()) == []
    assert st.find_records(JobSpec("demo", {"x": 1}).key) == []
