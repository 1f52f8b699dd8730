"""The compiled batch stat (``store.batch_stat``) and the status check that uses it for a large
store: the same signatures as ``os.stat``, the same verdicts as the Python loop."""

from __future__ import annotations

import os
import shutil
import sys

import numpy as np
import pyarrow as pa
import pytest

from coroboree.store import batch_stat
from coroboree.store.files import file_signature
from coroboree.store.store import STATE_COMPACT_LINES, JobSpec, Store

linux_only = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="statx is Linux's")


@linux_only
def test_available_on_linux():
    """Where the project is tested the compiled path must work, not fall back unseen."""
    assert batch_stat.available()


@linux_only
def test_signatures_are_os_stat_s(tmp_path):
    (tmp_path / "a").write_bytes(b"x" * 1000)
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "b é.parquet").write_bytes(b"")
    os.utime(tmp_path / "a", ns=(5, 1_234_567_891_011_121_314))
    fd = os.open(tmp_path, os.O_RDONLY | os.O_DIRECTORY)
    try:
        names = ["a", "sub/b é.parquet", "missing", "sub", "a"]
        got = batch_stat.signatures(np.array([fd, fd, fd, fd, -100]), names)
    finally:
        os.close(fd)
    assert got[0].tolist() == file_signature(tmp_path / "a")
    assert got[1].tolist() == file_signature(tmp_path / "sub" / "b é.parquet")
    assert got[2, 0] == -1  # cannot be statted
    assert got[3].tolist() == file_signature(tmp_path / "sub")
    assert got[4, 0] == -1  # "a" relative to the working folder, which has none
    with pytest.raises(ValueError, match="one folder per name"):
        batch_stat.signatures(np.array([fd]), ["a", "b"])


def test_signatures_over_several_threads_fill_every_row(tmp_path, monkeypatch):
    if not batch_stat.available():
        pytest.skip("no statx here")
    monkeypatch.setattr(batch_stat, "_CHUNK", 7)
    for i in range(50):
        (tmp_path / f"f{i}").write_bytes(b"y" * i)
    names = [f"f{i}" for i in range(50)] + ["nope"]
    fd = os.open(tmp_path, os.O_RDONLY | os.O_DIRECTORY)
    try:
        got = batch_stat.signatures(np.full(len(names), fd), names)
    finally:
        os.close(fd)
    assert got[:50].tolist() == [file_signature(tmp_path / n) for n in names[:50]]
    assert got[50, 0] == -1


def _table(n: int) -> pa.Table:
    return pa.table({"a": list(range(n))})


def _damaged_store(root) -> list[JobSpec]:
    """A folded store of jobs, then one of each kind of change the status must see."""
    st = Store(root)
    specs = [JobSpec("demo", {"x": x}) for x in range(STATE_COMPACT_LINES + 20)]
    for n, spec in enumerate(specs):
        st.write_job(spec, {"t": _table(3)} if n % 2 else {"t": _table(3), "u": _table(4)})
    assert Store(root).statuses(specs) == ["done"] * len(specs)  # folds the log
    path = lambda n, name: st.job_dir("demo", specs[n].key) / name  # noqa: E731
    path(1, "t.parquet").write_bytes(path(1, "t.parquet").read_bytes()[:-10])  # truncated
    os.utime(path(2, "u.parquet"), ns=(1, 2))  # touched: same bytes
    shutil.copy(path(4, "u.parquet"), root / "copy")
    os.replace(root / "copy", path(4, "u.parquet"))  # same bytes, another file
    path(6, "done.json").unlink()
    shutil.rmtree(st.job_dir("demo", specs[8].key))
    Store(root)._forget_state("demo", specs[10].key)  # the log drops it: hashed again
    shutil.rmtree(st.job_dir("demo", specs[12].key).parent)  # a whole shard folder
    return [*specs, JobSpec("demo", {"x": "never run"})]


def test_the_batched_check_gives_the_loops_verdicts(tmp_path, monkeypatch):
    if not batch_stat.available():
        pytest.skip("no statx here")
    specs = _damaged_store(tmp_path)
    keys = [s.key for s in specs]
    base = os.path.join(tmp_path, "jobs", "demo", "")
    loop = Store(tmp_path)._states.entries("demo").holds_many(keys, base)
    monkeypatch.setattr(batch_stat, "MIN_FILES", 0)
    calls = []
    real = batch_stat.signatures
    monkeypatch.setattr(batch_stat, "signatures", lambda *a: calls.append(1) or real(*a))
    batched = Store(tmp_path)._states.entries("demo").holds_many(keys, base)
    assert calls == [1]
    assert batched == loop
    gone = {s.key[:2] for s in specs[12:13]}
    not_held = {1, 2, 4, 6, 8, 10, len(specs) - 1}
    not_held |= {n for n, s in enumerate(specs) if s.key[:2] in gone}
    assert [n for n, ok in enumerate(batched) if not ok] == sorted(not_held)
    # and what statuses makes of them, the batched check as the loop
    with_batch = Store(tmp_path).statuses(specs)
    monkeypatch.setattr(batch_stat, "MIN_FILES", 10**9)
    assert with_batch == Store(tmp_path).statuses(specs)
    assert with_batch[1] == "corrupt" and with_batch[2] == with_batch[4] == "done"  # re-hashed
    assert with_batch[6] == "corrupt" and with_batch[8] == "missing"


def test_a_small_status_never_starts_the_compiled_loop(tmp_path, monkeypatch):
    specs = [JobSpec("demo", {"x": x}) for x in range(STATE_COMPACT_LINES)]
    st = Store(tmp_path)
    for spec in specs:
        st.write_job(spec, {"t": _table(2)})
    monkeypatch.setattr(batch_stat, "signatures", lambda *a: pytest.fail("compiled loop"))
    assert Store(tmp_path).statuses(specs) == ["done"] * len(specs)
    assert Store(tmp_path).statuses(specs) == ["done"] * len(specs)  # from the snapshot
