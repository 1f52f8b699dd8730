"""The job runner: done jobs are never recomputed, failures are recorded and retried on request."""

from __future__ import annotations

import pyarrow as pa
import pytest

from coroboree.config import RunnerConfig
from coroboree.errors import CoroError
from coroboree.pipeline.jobs import Job, run_jobs
from coroboree.store.store import JobSpec, Store

CALLS: list[int] = []
SEQ = RunnerConfig(backend="sequential", workers=1)


def square(spec: JobSpec, store: Store) -> dict[str, pa.Table]:
    x = spec.params["x"]
    CALLS.append(x)
    if x < 0:
        raise ValueError(f"negative input {x}")
    return {"t": pa.table({"x": [x], "x2": [x * x]})}


def jobs_for(values):
    return [Job(JobSpec("square", {"x": v}), square, f"x={v}") for v in values]


def test_done_jobs_are_not_run_again(tmp_path):
    CALLS.clear()
    st = Store(tmp_path)
    rep = run_jobs(st, jobs_for([1, 2, 3]), SEQ, "t")
    assert (rep.total, rep.already_done, rep.ran, rep.ok) == (3, 0, 3, True)
    rep = run_jobs(st, jobs_for([1, 2, 3, 4]), SEQ, "t")
    assert (rep.total, rep.already_done, rep.ran) == (4, 3, 1)
    assert CALLS == [1, 2, 3, 4]


def test_a_failure_is_recorded_the_others_finish_and_only_it_is_retried(tmp_path):
    CALLS.clear()
    st = Store(tmp_path)
    rep = run_jobs(st, jobs_for([1, -2, 3]), SEQ, "t")
    assert rep.ran == 3 and len(rep.failed) == 1 and not rep.ok
    label, key, err = rep.failed[0]
    assert label == "x=-2" and "negative input -2" in err
    assert st.failures("square")[0]["key"] == key
    CALLS.clear()
    rep = run_jobs(st, jobs_for([1, -2, 3]), SEQ, "t", retry_failed=False)
    assert CALLS == [] and len(rep.skipped_failed) == 1
    rep = run_jobs(st, jobs_for([1, -2, 3]), SEQ, "t", retry_failed=True)
    assert CALLS == [-2] and len(rep.failed) == 1


def test_parallel_workers_write_their_own_results(tmp_path):
    st = Store(tmp_path)
    rep = run_jobs(st, jobs_for(range(6)), RunnerConfig(backend="loky", workers=2), "t")
    assert rep.ok and rep.ran == 6
    rows = sorted(st.read_table(r, "t").to_pylist()[0]["x2"] for r in st.iter_records("square"))
    assert rows == [0, 1, 4, 9, 16, 25]


def test_a_corrupt_result_is_redone(tmp_path):
    CALLS.clear()
    st = Store(tmp_path)
    run_jobs(st, jobs_for([5]), SEQ, "t")
    (path,) = list(tmp_path.rglob("t.parquet"))
    path.write_bytes(b"garbage")
    rep = run_jobs(st, jobs_for([5]), SEQ, "t")
    assert rep.ran == 1 and CALLS == [5, 5]
    (rec,) = list(st.iter_records("square"))
    assert st.read_table(rec, "t").to_pylist()[0]["x2"] == 25


def test_dask_local_cluster_gives_the_same_tables_as_loky(tmp_path):
    pytest.importorskip("dask.distributed")
    values = list(range(5))
    loky, dask = Store(tmp_path / "loky"), Store(tmp_path / "dask")
    assert run_jobs(loky, jobs_for(values), RunnerConfig(backend="loky", workers=2), "t").ok
    rep = run_jobs(dask, jobs_for(values), RunnerConfig(backend="dask", workers=2), "t")
    assert rep.ok and rep.ran == 5

    def tables(st):
        return {r.key: st.read_table(r, "t").to_pylist() for r in st.iter_records("square")}

    assert tables(loky) == tables(dask)


def test_unreachable_dask_scheduler_is_one_clear_error(tmp_path):
    pytest.importorskip("dask.distributed")
    runner = RunnerConfig(backend="dask", workers=2, scheduler="tcp://127.0.0.1:9")
    with pytest.raises(CoroError, match="cannot reach the Dask scheduler at tcp://127.0.0.1:9"):
        run_jobs(Store(tmp_path), jobs_for([1, 2]), runner, "t")


def test_a_lost_worker_is_told_from_a_failed_job():
    from coroboree.pipeline.jobs import worker_lost

    class ActorDiedError(RuntimeError):  # the name is what Ray raises
        pass

    class SubclassOfIt(ActorDiedError):
        pass

    assert worker_lost(ActorDiedError("gone")) and worker_lost(SubclassOfIt())
    try:
        try:
            raise ActorDiedError("gone")
        except ActorDiedError as inner:
            raise RuntimeError("wrapped") from inner
    except RuntimeError as outer:
        assert worker_lost(outer)
    assert not worker_lost(ValueError("a job's own error"))


def test_must_succeed_names_the_first_failure():
    from coroboree.pipeline.jobs import RunReport, must_succeed

    ok = RunReport(2, 1, 1, (), (), desc="evolve")
    assert must_succeed(ok) is ok
    bad = RunReport(2, 0, 2, (("a", "0123456789abcdef", "ValueError: x"),), (), desc="evolve")
    with pytest.raises(CoroError, match="^evolve job 0123456789ab failed: ValueError: x$"):
        must_succeed(bad)


def _slow_identity(x: int) -> int:
    import time

    time.sleep(0.01)
    return x


def test_dask_calls_are_all_run_with_a_bounded_number_in_flight():
    pytest.importorskip("dask.distributed")
    import joblib
    from distributed import Client, LocalCluster

    from coroboree.pipeline.backends.dask_client import DaskMap, dask_window

    cluster = LocalCluster(n_workers=1, threads_per_worker=2, processes=False)
    with cluster, Client(cluster) as client:
        par = DaskMap(client, window=3)
        seen = []
        for x in par(joblib.delayed(_slow_identity)(i) for i in range(20)):
            seen.append(x)
            assert len(client.futures) <= 3 + 1  # the window, and the one just handed back
        assert sorted(seen) == list(range(20))
    slurm = RunnerConfig(backend="slurm", workers=2).slurm
    assert dask_window(RunnerConfig(backend="dask", workers=2), 2) == 16
    assert dask_window(RunnerConfig(backend="dask", workers=16), 16) == 64
    adaptive = RunnerConfig(backend="slurm", slurm=type(slurm)(maximum_jobs=10, cores=4))
    assert dask_window(adaptive, 2) == 160


def test_dask_tasks_hold_several_cheap_jobs_when_there_are_many():
    from coroboree.pipeline.backends.dask_client import DASK_BATCH, dask_batch

    dask16 = RunnerConfig(backend="dask", workers=16)
    assert dask_batch(10_000, dask16) == DASK_BATCH == 8
    assert dask_batch(1_000, dask16) == 3  # at least 16 tasks per worker
    assert dask_batch(255, dask16) == 1
    assert dask_batch(90, RunnerConfig(backend="dask", workers=2)) == 2
    slurm = RunnerConfig(backend="slurm", workers=2).slurm
    adaptive = RunnerConfig(backend="slurm", slurm=type(slurm)(maximum_jobs=10, cores=4))
    assert dask_batch(1_000, adaptive) == 1  # counted against the 40 workers it may get


def test_a_batch_run_again_computes_only_the_jobs_it_had_not_written(tmp_path):
    from coroboree.pipeline.jobs import execute_batch

    CALLS.clear()
    st = Store(tmp_path)
    jobs = jobs_for([1, 2, 3, 4])
    execute_batch(str(tmp_path), jobs[:2], set())  # the batch's first try, lost after two jobs
    assert CALLS == [1, 2]
    out = execute_batch(str(tmp_path), jobs, set())
    assert CALLS == [1, 2, 3, 4] and [s for _, s, _ in out] == ["done"] * 4
    (path,) = st.job_dir("square", jobs[0].spec.key).glob("t.parquet")
    path.write_bytes(b"garbage")  # corrupt when the run was planned: computed again
    execute_batch(str(tmp_path), jobs[:2], {jobs[0].spec.key})
    assert CALLS == [1, 2, 3, 4, 1]
    assert [st.status(j.spec) for j in jobs] == ["done"] * 4


def test_dask_runs_batches_of_jobs_to_the_same_tables_as_loky(tmp_path):
    pytest.importorskip("dask.distributed")
    from coroboree.pipeline.backends.dask_client import dask_batch

    values = list(range(-1, 69))  # x = -1 fails
    runner = RunnerConfig(backend="dask", workers=2)
    assert dask_batch(len(values), runner) == 2
    loky, dask = Store(tmp_path / "loky"), Store(tmp_path / "dask")
    run_jobs(loky, jobs_for(values), RunnerConfig(backend="loky", workers=2), "t")
    rep = run_jobs(dask, jobs_for(values), runner, "t")
    assert rep.ran == 70 and [f[0] for f in rep.failed] == ["x=-1"]

    def tables(st):
        return {r.key: st.read_table(r, "t").to_pylist() for r in st.iter_records("square")}

    assert len(tables(dask)) == 69 and tables(loky) == tables(dask)


def _imported(name: str) -> tuple[bool, str]:
    import multiprocessing
    import sys

    return name in sys.modules, multiprocessing.current_process().name


def test_local_cluster_workers_are_forked_with_the_job_modules_imported():
    """The forkserver imported the job families (culture is imported by nothing here)."""
    pytest.importorskip("dask.distributed")
    import multiprocessing

    import joblib

    from coroboree.pipeline.jobs import parallel

    if "forkserver" not in multiprocessing.get_all_start_methods():
        pytest.skip("no forkserver on this platform")
    with parallel(RunnerConfig(backend="dask", workers=2), 2) as par:
        got = list(
            par(joblib.delayed(_imported)("coroboree.pipeline.culture.jobs") for _ in range(2))
        )
    assert [imported for imported, _ in got] == [True, True]
