"""Two writers on different hosts, one store: every job done once, its tables as a sequential
write makes them, nothing left behind, and gc on one host leaves the other's live staging.

Each host is a spawned process told its own host name: the store asks ``socket.gethostname()``
each time it names a temp file or staging folder (``files.temp_name``), writes a done-record
(``writing.write_stage``) or judges whether a writer is gone (``gc.writer_gone``), so replacing
that function in the process is all it takes; the store needs no seam for it.
"""

from __future__ import annotations

import multiprocessing
import os
import socket
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa

from coroboree.store.store import JobSpec, Store

HOSTS = ("host-a.cluster", "host-b.cluster")
SHARED = [{"job": i} for i in range(10)]  # both hosts write these
OWN = {h: [{"job": f"{h}-{i}"} for i in range(5)] for h in HOSTS}  # one host each
RACE = SHARED[0]  # both writers stage this one, then move it into place at the same moment
ROWS = 20_000
TIMEOUT_S = 120

SPAWN = multiprocessing.get_context("spawn")  # a fresh interpreter per host, nothing inherited


def spec(params: dict[str, Any]) -> JobSpec:
    return JobSpec("demo", params)


def tables(params: dict[str, Any]) -> dict[str, pa.Table]:
    """A job's tables: a function of its parameters only (two writers compute the same)."""
    rng = np.random.default_rng(int(spec(params).key[:8], 16))
    return {
        "values": pa.table({"i": np.arange(ROWS), "x": rng.random(ROWS)}),
        "label": pa.table({"job": [str(params["job"])]}),
    }


def be(host: str) -> None:
    """Make this process believe it runs on ``host``."""
    socket.gethostname = lambda: host


# --- what runs on each "host" (a spawned process) ------------------------------------------


def write_jobs(host: str, root: str, jobs: list[dict[str, Any]], start, race, out) -> None:
    """Write ``jobs`` into the store at ``root`` as ``host``. RACE's staging folder is moved
    into place only once the other host has staged it too and found no job there: both
    renames are tried at once, and the store must keep the first. Puts, per job, (key, host
    and pid of the done-record Store.write_job returned), and how many renames of RACE failed."""
    be(host)
    real_replace = os.replace
    failed = []

    def replace(src, dst):
        if Path(src).parent.name == "tmp" and Path(src).name.startswith(spec(RACE).key):
            race.wait(TIMEOUT_S)
            try:
                return real_replace(src, dst)
            except OSError:
                failed.append(src)
                raise
        return real_replace(src, dst)

    os.replace = replace
    st = Store(root)
    start.wait(TIMEOUT_S)
    seen = []
    for params in jobs:
        rec = st.write_job(spec(params), tables(params))
        seen.append((rec.key, rec.done["host"], rec.done["pid"]))
    out.put((host, (seen, len(failed))))


def stage_and_hold(host: str, root: str, params: dict[str, Any], staged, go) -> None:
    """Stop inside Store.write_job with the job staged in tmp/ until ``go``: a live writer."""
    be(host)
    import coroboree.store.store as store_module

    real = store_module.write_stage

    def write_stage(stage, job, job_tables, info):
        state = real(stage, job, job_tables, info)
        staged.set()
        go.wait(TIMEOUT_S)
        return state

    store_module.write_stage = write_stage
    Store(root).write_job(spec(params), tables(params))


def gc_dry_runs(hosts: tuple[str, ...], root: str, gone_pid: int, out) -> None:
    """``coro gc --paths`` (a dry run) as each of ``hosts`` in turn, on which process
    ``gone_pid`` does not exist (pids of one host mean nothing on another); puts (exit code,
    output, what plan_gc frees) per host."""
    from coroboree.cli.main import app
    from typer.testing import CliRunner

    import coroboree.store.gc as gc

    real = gc.pid_alive
    gc.pid_alive = lambda pid: pid != gone_pid and real(pid)
    for host in hosts:
        be(host)
        result = CliRunner().invoke(app, ["gc", "--store", root, "--paths"])
        items = [(str(i.path), i.category) for i in gc.plan_gc(Store(root)).items]
        out.put((host, (result.exit_code, result.output, items)))


# --- the tests ------------------------------------------------------------------------------


def leftovers(root: Path) -> list[Path]:
    """Paths a writer of either host left behind: its temp files and staging folders (their
    names hold the host name), and anything in tmp/, quarantine/ or failed/."""
    stray = [p for p in root.rglob("*") if any(f".{h}." in p.name for h in HOSTS)]
    for sub in ("tmp", "quarantine", "failed"):
        stray += list((root / sub).rglob("*")) if (root / sub).exists() else []
    return stray


def test_two_hosts_write_the_same_and_different_jobs_at_once(tmp_path):
    root = tmp_path / "shared"
    start, race, out = SPAWN.Barrier(2), SPAWN.Barrier(2), SPAWN.Queue()
    writers = [
        SPAWN.Process(target=write_jobs, args=(h, str(root), SHARED + OWN[h], start, race, out))
        for h in HOSTS
    ]
    for w in writers:
        w.start()
    results = dict(out.get(timeout=TIMEOUT_S) for _ in writers)
    seen = {h: r[0] for h, r in results.items()}
    assert sorted(r[1] for r in results.values()) == [0, 1]  # RACE: one rename lost
    for w in writers:
        w.join(TIMEOUT_S)
        assert w.exitcode == 0
    pids = {h: w.pid for h, w in zip(HOSTS, writers, strict=True)}

    reference = Store(tmp_path / "sequential")
    every = SHARED + OWN[HOSTS[0]] + OWN[HOSTS[1]]
    for params in every:
        reference.write_job(spec(params), tables(params))

    st = Store(root)  # a third host reads the store
    folders = sorted(p.name for p in (root / "jobs" / "demo").glob("*/*"))
    assert folders == sorted(spec(p).key for p in every)  # each job once, nothing else
    winners = {}
    for params in every:
        job = spec(params)
        assert st.status(job, verify=True) == "done"
        rec, ref = st.record(job.kind, job.key), reference.record(job.kind, job.key)
        assert rec.done["tables"] == ref.done["tables"]  # same bytes (sha256, size, rows)
        for name in ("values", "label"):
            assert st.read_table(rec, name).equals(reference.read_table(ref, name))
        winners[job.key] = (rec.done["host"], rec.done["pid"])
        assert winners[job.key] in {(h, pids[h]) for h in HOSTS}
    for host in HOSTS:  # each writer got the job as it is on disk: the loser kept the winner's
        assert len(seen[host]) == len(SHARED) + len(OWN[host])
        for key, done_host, done_pid in seen[host]:
            assert winners[key] == (done_host, done_pid)
    for params in OWN[HOSTS[0]]:
        assert winners[spec(params).key][0] == HOSTS[0]
    assert leftovers(root) == []
    assert st.summary() == [{"kind": "demo", "done": len(every), "corrupt": 0, "failed": 0}]


def test_gc_on_another_host_leaves_a_live_writers_staging_folder(tmp_path):
    root = tmp_path / "shared"
    writer_host, other_host = HOSTS
    job = {"job": "live"}
    staged, go = SPAWN.Event(), SPAWN.Event()
    writer = SPAWN.Process(target=stage_and_hold, args=(writer_host, str(root), job, staged, go))
    writer.start()
    try:
        assert staged.wait(TIMEOUT_S)
        (stage,) = (root / "tmp").iterdir()
        assert stage.name.startswith(f"{spec(job).key}.{writer_host}.{writer.pid}.")
        out = SPAWN.Queue()
        # another host; then, as the control, the writer's own (its pid reads as gone on both)
        hosts = (other_host, writer_host)
        gc = SPAWN.Process(target=gc_dry_runs, args=(hosts, str(root), writer.pid, out))
        gc.start()
        runs = dict(out.get(timeout=TIMEOUT_S) for _ in hosts)
        gc.join(TIMEOUT_S)
        assert gc.exitcode == 0
        code, output, items = runs[other_host]
        assert code == 0 and "would be freed" in output
        assert items == [] and str(stage) not in output
        assert stage.is_dir()
        # the control: on the writer's own host a writer whose pid is gone is gone
        assert runs[writer_host][2] == [(str(stage), "staging")]
        assert str(stage) in runs[writer_host][1]
    finally:
        go.set()
        writer.join(TIMEOUT_S)
    assert writer.exitcode == 0
    assert Store(root).status(spec(job), verify=True) == "done"
    assert leftovers(root) == []
