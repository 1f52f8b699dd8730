"""The store's state record: status skips the sha256 of tables that stat as when verified,
finds truncated or rewritten tables anyway, and a bad record only means hashing again."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys

import pyarrow as pa
import pytest

import coroboree.store.store as store_module
from coroboree.store.state import state_line
from coroboree.store.store import STATE_COMPACT_LINES, JobSpec, Store, StoreError, file_signature
from tests.conftest import coro

SPEC = JobSpec("demo", {"x": 1})


def _table(n: int = 50) -> pa.Table:
    return pa.table({"a": list(range(n)), "b": [0.5 * i for i in range(n)]})


@pytest.fixture
def hashes(monkeypatch) -> list[str]:
    """The files sha256_file hashes from now on."""
    seen: list[str] = []
    real = store_module.sha256_file

    def counting(path):
        seen.append(str(path))
        return real(path)

    monkeypatch.setattr(store_module, "sha256_file", counting)
    return seen


def _corrupt_in_place(path) -> None:
    """Flip one byte; size and mtime (restored with os.utime) stay the same."""
    st = os.stat(path)
    data = bytearray(path.read_bytes())
    data[len(data) // 2] ^= 0xFF
    path.write_bytes(bytes(data))
    os.utime(path, ns=(st.st_atime_ns, st.st_mtime_ns))
    assert os.stat(path).st_size == st.st_size and os.stat(path).st_mtime_ns == st.st_mtime_ns


def test_status_uses_the_record(tmp_path, hashes):
    Store(tmp_path).write_job(SPEC, {"t": _table(), "u": _table(3)})
    hashes.clear()
    assert Store(tmp_path).status(SPEC) == "done"
    assert hashes == []  # write_job recorded what it hashed
    (tmp_path / "state" / "demo.jsonl").unlink()
    assert Store(tmp_path).status(SPEC) == "done" and len(hashes) == 2
    hashes.clear()
    assert Store(tmp_path).status(SPEC) == "done"
    assert Store(tmp_path).summary()[0]["done"] == 1
    assert hashes == []
    assert Store(tmp_path).status(SPEC, verify=True) == "done" and len(hashes) == 2


def test_only_the_changed_table_is_hashed_again(tmp_path, hashes):
    rec = Store(tmp_path).write_job(SPEC, {"t": _table(), "u": _table(3)})
    path = rec.path / "u.parquet"
    path.write_bytes(path.read_bytes())  # same bytes, new mtime
    hashes.clear()
    assert Store(tmp_path).status(SPEC) == "done"
    assert hashes == [str(path)]
    hashes.clear()
    assert Store(tmp_path).status(SPEC) == "done" and hashes == []


def test_truncated_table_is_corrupt_without_verify(tmp_path):
    rec = Store(tmp_path).write_job(SPEC, {"t": _table()})
    path = rec.path / "t.parquet"
    path.write_bytes(path.read_bytes()[:-10])
    assert Store(tmp_path).status(SPEC) == "corrupt"
    assert Store(tmp_path).summary()[0]["corrupt"] == 1
    path.unlink()
    assert Store(tmp_path).status(SPEC) == "corrupt"


def test_same_size_rewrite_with_restored_mtime(tmp_path):
    rec = Store(tmp_path).write_job(SPEC, {"t": _table()})
    _corrupt_in_place(rec.path / "t.parquet")
    assert Store(tmp_path).status(SPEC, verify=True) == "corrupt"
    assert Store(tmp_path).status(SPEC) == "corrupt"  # the ctime still moved


def _hide_corruption(st: Store, rec) -> None:
    """Corrupt table t as if the flip had left its ctime alone too: the state record then
    matches the file's stat (what bit rot does)."""
    path = rec.path / "t.parquet"
    _corrupt_in_place(path)
    entry = {**st._state("demo")[SPEC.key], "key": SPEC.key}
    entry["tables"] = {"t": [*file_signature(path), rec.done["tables"]["t"]["sha256"]]}
    st._record_state("demo", entry)


def test_what_stat_cannot_see_verify_and_reading_find(tmp_path):
    """The trade-off: bytes that change with size and every timestamp unchanged are missed by
    plain status; --verify and read_table find them, and then status does too."""
    st = Store(tmp_path)
    rec = st.write_job(SPEC, {"t": _table()})
    _hide_corruption(st, rec)
    assert Store(tmp_path).status(SPEC) == "done"
    assert Store(tmp_path).status(SPEC, verify=True) == "corrupt"
    assert Store(tmp_path).status(SPEC) == "corrupt"  # --verify dropped the job's record

    st.write_job(SPEC, {"t": _table()})  # quarantines the corrupt folder, writes it anew
    rec = st.record("demo", SPEC.key)
    _hide_corruption(st, rec)
    assert Store(tmp_path).summary()[0]["corrupt"] == 0
    with pytest.raises(StoreError, match="checksum"):
        Store(tmp_path).read_table(rec, "t")
    assert Store(tmp_path).summary()[0]["corrupt"] == 1  # reading dropped it


def test_verify_from_the_command_line(tmp_path):
    st = Store(tmp_path)
    _hide_corruption(st, st.write_job(SPEC, {"t": _table()}))

    def counts(*flags: str) -> list[str]:
        r = coro("status", "--store", str(tmp_path), *flags)
        assert r.returncode == 0, r.stderr
        return r.stdout.splitlines()[-1].split()

    assert counts() == ["demo", "1", "0", "0"]
    assert counts("--verify") == ["demo", "0", "1", "0"]
    assert counts() == ["demo", "0", "1", "0"]


def test_pipeline_status_verify(tmp_path, monkeypatch):
    from coroboree import api
    from coroboree.pipeline import plan, stages

    st = Store(tmp_path)
    _hide_corruption(st, st.write_job(SPEC, {"t": _table()}))
    demo = [plan.Stage("demo", (SPEC,))]
    monkeypatch.setattr(stages, "config_stages", lambda cfg, store: demo)
    (row,) = api.pipeline_status(None, Store(tmp_path))
    assert (row["done"], row["corrupt"]) == (1, 0)
    (row,) = api.pipeline_status(None, Store(tmp_path), verify=True)
    assert (row["done"], row["corrupt"]) == (0, 1)


def test_a_worker_writing_one_job_does_not_read_the_whole_record(tmp_path, monkeypatch, hashes):
    """A worker opens a fresh Store per job: reading every line of the kind's record on each
    write made a sweep's writes quadratic in its jobs."""
    import coroboree.store.state as state_module

    for x in range(20):
        Store(tmp_path).write_job(JobSpec("demo", {"x": x}), {"t": _table(3)})
    reads: list[str] = []
    real = state_module.read_state
    monkeypatch.setattr(state_module, "read_state", lambda path: reads.append(path) or real(path))
    Store(tmp_path).write_job(JobSpec("demo", {"x": 20}), {"t": _table(3)})
    assert reads == []
    hashes.clear()
    st = Store(tmp_path)  # a reader sees the appended line: no job is hashed again
    assert all(st.status(JobSpec("demo", {"x": x})) == "done" for x in range(21))
    assert hashes == [] and len(reads) == 1


@pytest.mark.parametrize(
    "garbage",
    [
        b"\xff\xfe\x00 not text\n",
        b"0123456789abcdef {not json}\n",
        b'{"key": "abc"}\n',  # no checksum
        b'0123456789abcdef {"key": "' + SPEC.key.encode() + b'"}\n',  # a wrong one
        b"",
    ],
)
def test_a_corrupt_state_record_is_ignored(tmp_path, hashes, garbage):
    Store(tmp_path).write_job(SPEC, {"t": _table()})
    (tmp_path / "state" / "demo.jsonl").write_bytes(garbage)
    hashes.clear()
    assert Store(tmp_path).status(SPEC) == "done" and len(hashes) == 1
    hashes.clear()
    assert Store(tmp_path).status(SPEC) == "done" and hashes == []


def test_malformed_entries_with_a_valid_checksum_are_ignored(tmp_path, hashes):
    Store(tmp_path).write_job(SPEC, {"t": _table()})
    path = tmp_path / "state" / "demo.jsonl"
    for entry in (
        {"key": SPEC.key, "done": "x", "tables": [1]},
        {"key": SPEC.key, "done": None, "ingredients": {}, "tables": {"t": "zz"}},
        {"key": SPEC.key},
    ):
        path.write_text(state_line(entry))
        hashes.clear()
        assert Store(tmp_path).status(SPEC) == "done" and len(hashes) == 1


def test_an_unwritable_state_record_is_no_error(tmp_path):
    Store(tmp_path).write_job(SPEC, {"t": _table()})
    path = tmp_path / "state" / "demo.jsonl"
    path.unlink()
    path.mkdir()  # neither readable nor writable as a file
    assert Store(tmp_path).status(SPEC) == "done"
    assert Store(tmp_path).summary()[0]["done"] == 1


def test_a_long_log_is_folded_into_the_snapshot(tmp_path, hashes):
    rec = Store(tmp_path).write_job(SPEC, {"t": _table(), "u": _table(3)})
    path = tmp_path / "state" / "demo.jsonl"
    entry = Store(tmp_path)._state("demo")[SPEC.key]
    path.write_text(path.read_text() * STATE_COMPACT_LINES)
    hashes.clear()
    assert Store(tmp_path).status(SPEC) == "done" and hashes == []
    assert path.read_text() == "" and (tmp_path / "state" / "demo.npz").is_file()
    st = Store(tmp_path)  # from the snapshot alone
    assert st.status(SPEC) == "done" and hashes == []
    assert st._state("demo")[SPEC.key] == entry and len(st._state("demo")) == 1
    (rec.path / "u.parquet").write_bytes((rec.path / "u.parquet").read_bytes()[:-10])
    assert Store(tmp_path).status(SPEC) == "corrupt"


def _many(st: Store, n: int) -> list[JobSpec]:
    specs = [JobSpec("demo", {"x": x}) for x in range(n)]
    for spec in specs:
        st.write_job(spec, {"t": _table(3)})
    return specs


def test_the_log_overrides_the_snapshot(tmp_path, hashes):
    specs = _many(Store(tmp_path), STATE_COMPACT_LINES)
    assert Store(tmp_path).statuses(specs) == ["done"] * len(specs)  # folds the log
    assert (tmp_path / "state" / "demo.jsonl").read_text() == ""
    st = Store(tmp_path)
    st._forget_state("demo", specs[0].key)  # one line: the job is dropped
    hashes.clear()
    assert Store(tmp_path).statuses(specs[:2]) == ["done", "done"] and len(hashes) == 1


def test_a_second_fold_keeps_the_first_and_what_the_log_dropped_stays_dropped(tmp_path, hashes):
    first = _many(Store(tmp_path), STATE_COMPACT_LINES)
    Store(tmp_path).summary()  # the first fold
    st = Store(tmp_path)
    second = [JobSpec("demo", {"y": y}) for y in range(STATE_COMPACT_LINES)]
    for spec in second:
        st.write_job(spec, {"t": _table(3), "u": _table(2)})
    st._forget_state("demo", first[5].key)  # reads the log of 256 lines: the second fold
    assert len((tmp_path / "state" / "demo.jsonl").read_text().splitlines()) == 1
    hashes.clear()
    assert Store(tmp_path).statuses(first + second) == ["done"] * (2 * STATE_COMPACT_LINES)
    assert len(hashes) == 1 and first[5].key in hashes[0]  # only the dropped job, hashed again
    hashes.clear()
    assert Store(tmp_path).statuses(first + second) == ["done"] * (2 * STATE_COMPACT_LINES)
    assert hashes == []
    again = Store(tmp_path)._state("demo")
    assert len(again) == 2 * STATE_COMPACT_LINES
    assert set(again[second[0].key]["tables"]) == {"t", "u"}


@pytest.mark.parametrize("damage", ["garbage", "truncated", "pickle", "inconsistent"])
def test_a_bad_snapshot_is_ignored_and_never_unpickled(tmp_path, hashes, damage):
    import numpy as np

    specs = _many(Store(tmp_path), STATE_COMPACT_LINES)
    Store(tmp_path).summary()  # folds the log
    snap = tmp_path / "state" / "demo.npz"
    marker = tmp_path / "ran"
    if damage == "garbage":
        snap.write_bytes(b"not a snapshot")
    elif damage == "truncated":
        snap.write_bytes(snap.read_bytes()[:-100])
    elif damage == "pickle":

        class Planted:
            def __reduce__(self):
                return (os.system, (f"touch {marker}",))

        with open(snap, "wb") as f:
            np.savez(f, keys=np.array([Planted()], dtype=object))
    else:
        with np.load(snap) as z:
            arrays = {name: z[name] for name in z.files}
        arrays["offsets"] = arrays["offsets"][:-1]
        with open(snap, "wb") as f:
            np.savez(f, **arrays)
    hashes.clear()
    assert Store(tmp_path).statuses(specs) == ["done"] * len(specs)
    assert len(hashes) == len(specs) and not marker.exists()


def test_statuses_are_status_of_each(tmp_path):
    st = Store(tmp_path)
    specs = _many(st, STATE_COMPACT_LINES + 4)
    Store(tmp_path).summary()  # folds the log
    truncated = st.record("demo", specs[1].key).path / "t.parquet"
    truncated.write_bytes(truncated.read_bytes()[:-10])
    shutil.rmtree(st.job_dir("demo", specs[2].key))
    (st.job_dir("demo", specs[3].key) / "done.json").unlink()
    failed = JobSpec("demo", {"x": "failed"})
    st.record_failure(failed, "boom")
    mixed = [*specs[:4], failed, JobSpec("other", {"x": 0})]
    expected = ["done", "corrupt", "missing", "corrupt", "failed", "missing"]
    assert Store(tmp_path).statuses(mixed) == expected
    assert [Store(tmp_path).status(s) for s in mixed] == expected
    assert Store(tmp_path).statuses(mixed, verify=True) == expected


def test_what_the_record_does_not_stat_verify_and_reading_find(tmp_path):
    """The trade-off: the record stats a job's done.json and tables, not its key.json (coro
    never rewrites it in place); --verify, and reading the job, find an edited one."""
    st = Store(tmp_path)
    rec = st.write_job(SPEC, {"t": _table()})
    (rec.path / "key.json").write_text("{")
    assert Store(tmp_path).status(SPEC) == "done"
    assert Store(tmp_path).status(SPEC, verify=True) == "corrupt"
    with pytest.raises(StoreError):
        Store(tmp_path).record("demo", SPEC.key)


WRITER = r"""
import sys
import pyarrow as pa
from coroboree.store.store import JobSpec, Store

st = Store(sys.argv[1])
for i in range(25):
    st.write_job(JobSpec("demo", {"w": int(sys.argv[2]), "i": i}), {"t": pa.table({"a": [i]})})
"""


def test_several_writers_at_once(tmp_path, hashes):
    procs = [
        subprocess.Popen([sys.executable, "-c", WRITER, str(tmp_path), str(w)]) for w in range(4)
    ]
    assert [p.wait(timeout=120) for p in procs] == [0, 0, 0, 0]
    specs = [JobSpec("demo", {"w": w, "i": i}) for w in range(4) for i in range(25)]
    st = Store(tmp_path)
    assert [st.status(s) for s in specs] == ["done"] * 100
    assert hashes == [] and len(st._state("demo")) == 100


def test_the_snapshots_digests_are_the_scalar_digest():
    """The digests a snapshot computes with NumPy are those its check computes per stat."""
    import numpy as np

    from coroboree.store.snapshot import _digests, digest

    rng = np.random.default_rng(0)
    sigs = rng.integers(-(2**62), 2**62, size=(50, 4), dtype=np.int64)
    sigs[0] = [10261, 1797554349261223881, 1797554349261223881, 4925043]
    assert _digests(sigs) == [digest(*row) for row in sigs.tolist()]
    assert len(set(_digests(sigs))) == 50


def test_the_snapshots_temp_file_is_one_coro_gc_would_collect(tmp_path, monkeypatch):
    """A writer killed between writing the snapshot's temp file and its rename leaves a file
    that ``coro gc`` recognises by its name (``.<name>.<host>.<pid>.<hex>``)."""
    from coroboree.store import gc, state

    moved = []
    real = os.replace
    monkeypatch.setattr(state.os, "replace", lambda a, b: moved.append(a) or real(a, b))
    specs = _many(Store(tmp_path), STATE_COMPACT_LINES)
    assert Store(tmp_path).statuses(specs) == ["done"] * len(specs)
    (temp,) = [p for p in moved if str(p).endswith(tuple("0123456789abcdef")) and "npz" in str(p)]
    assert gc._TEMP.match(temp.name) and temp.name.startswith(".demo.npz.")
