"""coro gc: frees what writers that are gone left behind and checkpoints of done jobs, never a
done job, a failed record, a live writer's folder or (without --quarantine) quarantine."""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import time
from pathlib import Path

import pyarrow as pa
import pytest

from coroboree.store.gc import (
    CHECKPOINTS,
    FOREIGN_AGE_S,
    QUARANTINE,
    STAGING,
    TEMP_FILE,
    GcItem,
    GcPlan,
    apply_gc,
    pid_alive,
    plan_gc,
)
from coroboree.store.store import JobSpec, Store, StoreError
from tests.conftest import assert_one_line_error, coro, snapshot

HOST = socket.gethostname()

# A writer that stops inside Store.write_job, its staging folder written, until told to go on.
SLOW_WRITER = r"""
import sys
import pyarrow as pa
import pyarrow.parquet as pq
from coroboree.store.store import JobSpec, Store

real = pq.write_table

def slow(table, where, **kwargs):
    real(table, where, **kwargs)
    print("staged", flush=True)
    sys.stdin.readline()

pq.write_table = slow
Store(sys.argv[1]).write_job(JobSpec("demo", {"live": 1}), {"t": pa.table({"a": [1, 2, 3]})})
print("done", flush=True)
"""


def _table() -> pa.Table:
    return pa.table({"a": [1, 2, 3]})


def dead_pid() -> int:
    """The pid of a process that has exited."""
    child = subprocess.Popen([sys.executable, "-c", "pass"])
    child.wait()
    assert not pid_alive(child.pid)
    return child.pid


def staging(root: Path, key: str, host: str, pid: int) -> Path:
    """A staging folder as Store.write_job names it, with a table in it."""
    path = root / "tmp" / f"{key}.{host}.{pid}.0123abcd"
    path.mkdir(parents=True)
    (path / "t.parquet").write_bytes(b"x" * 100)
    return path


def set_age(path: Path, seconds: float) -> None:
    then = time.time() - seconds
    for p in [path, *path.rglob("*")]:
        os.utime(p, (then, then))


@pytest.fixture
def store(tmp_path) -> tuple[Store, dict[str, Path]]:
    """A store with a done job (and its leftover checkpoints), an unfinished job's checkpoints,
    a failed record, a dead writer's staging folder and stray temp files."""
    st = Store(tmp_path / "s")
    done = JobSpec("demo", {"x": 1})
    rec = st.write_job(done, {"t": _table()})
    unfinished = JobSpec("demo", {"x": 2})
    failed = JobSpec("demo", {"x": 3})
    st.record_failure(failed, "boom")
    st.write_checkpoint("demo", done.key, "gen_00001.parquet", b"c" * 300)
    st.write_checkpoint("demo", unfinished.key, "gen_00001.parquet", b"c" * 200)
    pid = dead_pid()
    paths = {
        "job": rec.path,
        "failed": st.failed_path("demo", failed.key),
        "done_checkpoints": st.checkpoint_dir("demo", done.key),
        "open_checkpoints": st.checkpoint_dir("demo", unfinished.key),
        "dead_stage": staging(st.root, unfinished.key, HOST, pid),
        "dead_temp": st.failed_path("demo", failed.key).with_name(
            f".{failed.key}.json.{HOST}.{pid}.89abcdef"
        ),
        "dead_checkpoint_temp": st.checkpoint_dir("demo", unfinished.key)
        / f".gen_00002.parquet.{HOST}.{pid}.01234567",
    }
    paths["dead_temp"].write_text("{")
    paths["dead_checkpoint_temp"].write_bytes(b"p" * 50)
    return st, paths


def test_what_gc_frees(store):
    st, paths = store
    plan = plan_gc(st)
    found = {(i.category, i.path) for i in plan.items}
    assert found == {
        (STAGING, paths["dead_stage"]),
        (TEMP_FILE, paths["dead_temp"]),
        (TEMP_FILE, paths["dead_checkpoint_temp"]),
        (CHECKPOINTS, paths["done_checkpoints"]),
    }
    sizes = {i.path: i.bytes for i in plan.items}
    assert sizes[paths["dead_stage"]] == 100 and sizes[paths["done_checkpoints"]] == 300
    assert plan.total_bytes == 100 + 1 + 50 + 300


def test_gc_never_touches_done_jobs_or_failed_records(store):
    st, paths = store
    jobs_before = snapshot(st.root / "jobs")
    failed_before = paths["failed"].read_bytes()
    freed = apply_gc(plan_gc(st, include_quarantine=True))
    assert freed == 451
    assert snapshot(st.root / "jobs") == jobs_before
    assert paths["failed"].read_bytes() == failed_before
    assert st.status(JobSpec("demo", {"x": 1}), verify=True) == "done"
    assert st.status(JobSpec("demo", {"x": 3})) == "failed"
    # checkpoints of the done job go, the unfinished job's stay (its stray temp file goes)
    assert not paths["done_checkpoints"].exists()
    assert (paths["open_checkpoints"] / "gen_00001.parquet").read_bytes() == b"c" * 200
    assert not paths["dead_checkpoint_temp"].exists()
    assert not paths["dead_stage"].exists() and not paths["dead_temp"].exists()
    assert plan_gc(st, include_quarantine=True).items == ()


def test_dry_run_deletes_nothing(store):
    st, _ = store
    before = snapshot(st.root)
    plan = plan_gc(st, include_quarantine=True)
    assert plan.items
    assert snapshot(st.root) == before


def test_a_live_writer_keeps_its_staging_folder_a_dead_ones_goes(tmp_path):
    root = tmp_path / "s"
    child = subprocess.Popen(
        [sys.executable, "-c", SLOW_WRITER, str(root)],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        assert child.stdout.readline().strip() == "staged"
        (stage,) = (root / "tmp").iterdir()
        assert stage.name.split(".")[-2] == str(child.pid)
        dead = staging(root, "ab" * 32, HOST, dead_pid())
        plan = plan_gc(Store(root))
        assert [i.path for i in plan.items] == [dead]
        apply_gc(plan)
        assert stage.is_dir() and (stage / "t.parquet").exists() and not dead.exists()
        child.stdin.write("go\n")
        child.stdin.flush()
        assert child.stdout.readline().strip() == "done"
    finally:
        child.stdin.close()
        child.wait(timeout=60)
    assert child.returncode == 0
    assert Store(root).status(JobSpec("demo", {"live": 1}), verify=True) == "done"
    assert list((root / "tmp").iterdir()) == []


def test_another_hosts_folder_goes_only_when_old(tmp_path):
    st = Store(tmp_path)
    fresh = staging(st.root, "cd" * 32, "elsewhere.example.org", 1)
    old = staging(st.root, "ef" * 32, "elsewhere.example.org", 1)
    set_age(old, FOREIGN_AGE_S + 60)
    # almost as old, but one file changed recently: the writer may still be at it
    busy = staging(st.root, "01" * 32, "elsewhere.example.org", 1)
    set_age(busy, FOREIGN_AGE_S + 60)
    os.utime(busy / "t.parquet")
    assert [i.path for i in plan_gc(st).items] == [old]
    assert fresh.exists() and busy.exists()


def test_live_temp_files_stay(tmp_path):
    st = Store(tmp_path)
    folder = st.root / "state"
    folder.mkdir(parents=True)
    live = folder / f".demo.jsonl.{HOST}.{os.getpid()}.0badcafe"
    dead = folder / f".demo.jsonl.{HOST}.{dead_pid()}.0badcafe"
    other = folder / f".demo.jsonl.{HOST}x.{dead_pid()}.0badcafe"  # another host's name
    for p in (live, dead, other):
        p.write_text("x")
    assert [i.path for i in plan_gc(st).items] == [dead]


def test_quarantine_only_with_the_flag(tmp_path):
    st = Store(tmp_path)
    spec = JobSpec("demo", {"x": 1})
    rec = st.write_job(spec, {"t": _table()})
    path = rec.path / "t.parquet"
    path.write_bytes(path.read_bytes()[:-5])
    st.write_job(spec, {"t": _table()})  # moves the corrupt folder to quarantine/
    (moved,) = (st.root / "quarantine" / "jobs" / "demo" / spec.key[:2]).iterdir()
    assert plan_gc(st).items == ()
    plan = plan_gc(st, include_quarantine=True)
    assert [(i.category, i.path) for i in plan.items] == [(QUARANTINE, moved)]
    assert plan.items[0].key == spec.key
    apply_gc(plan)
    assert not moved.exists() and st.status(spec, verify=True) == "done"


def test_what_a_config_names_is_kept(store):
    st, paths = store
    keep = frozenset({JobSpec("demo", {"x": 1}).key})
    plan = plan_gc(st, keep=keep)
    assert paths["done_checkpoints"] in {i.path for i in plan.kept}
    assert paths["done_checkpoints"] not in {i.path for i in plan.items}
    apply_gc(plan)
    assert paths["done_checkpoints"].exists()


def test_apply_refuses_anything_outside_its_folders(store):
    st, paths = store
    before = snapshot(st.root)
    for bad in (
        GcItem(paths["job"], CHECKPOINTS, 0),
        GcItem(paths["failed"], TEMP_FILE, 0),
        GcItem(st.root / "tmp", STAGING, 0),
        GcItem(paths["dead_stage"], QUARANTINE, 0),
    ):
        plan = GcPlan(st.root, (GcItem(paths["dead_stage"], STAGING, 100), bad))
        with pytest.raises(StoreError, match="refuses"):
            apply_gc(plan)
    assert snapshot(st.root) == before


def test_cli(store, tmp_path):
    st, paths = store
    root = str(st.root)
    before = snapshot(st.root)
    r = coro("gc", "--store", root, "--paths")
    assert r.returncode == 0, r.stderr
    assert "would be freed" in r.stdout and str(paths["dead_stage"]) in r.stdout
    assert "never removed" in r.stdout
    assert snapshot(st.root) == before
    r = coro("gc", "--delete", "--store", root)
    assert r.returncode == 0, r.stderr
    assert "4 item(s) deleted, 451 B freed" in r.stdout
    assert not paths["dead_stage"].exists() and paths["job"].is_dir()
    assert_one_line_error(coro("gc", "--store", str(tmp_path / "nope")), "does not exist")
    assert_one_line_error(coro("gc", str(tmp_path / "none.toml"), "--store", root), "none.toml")
    assert coro("gc", "--frobnicate").returncode == 2
