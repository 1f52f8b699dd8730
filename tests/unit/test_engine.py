"""The engine: jobs run when their inputs are done, a done job that nothing reads makes the plan
be read again, a failure stops only its dependents, independent runs proceed side by side, and
an interrupted run records nothing as failed."""

from __future__ import annotations

import threading
import time

import pyarrow as pa
import pytest

from coroboree.config import RunnerConfig, config_from_dict
from coroboree.pipeline import engine
from coroboree.pipeline.jobs import Job
from coroboree.pipeline.plan import Stage
from coroboree.store.store import JobSpec, Store


def spec(name: str, *after: JobSpec) -> JobSpec:
    return JobSpec("test-job", {"name": name}, {f"in{i}": a.key for i, a in enumerate(after)})


def table() -> dict[str, pa.Table]:
    return {"t": pa.table({"x": [1]})}


def cfg(backend: str = "threading", workers: int = 2):
    return config_from_dict({"name": "t", "runner": {"backend": backend, "workers": workers}})


def run(store, stages_of, compute, here=lambda s: False, **kw):
    def jobs(s: JobSpec, ctx: engine.Context) -> Job:
        return Job(s, lambda sp, st: compute(sp, st, ctx), s.params["name"])

    return engine.run_graph(kw.pop("config", cfg()), store, stages_of, jobs=jobs, here=here, **kw)


def test_later_stages_are_planned_once_their_inputs_are_done(tmp_path):
    store = Store(tmp_path / "s")
    a = spec("a")
    b = spec("b", a)
    late = spec("late", b)
    order: list[str] = []

    def stages_of(_cfg, st):  # "late" is known only once b is done (as filters after select)
        known = (late,) if st.status(b) == "done" else ()
        return [Stage("first", (a, b)), Stage("later", known, "" if known else "once b is")]

    def compute(sp, st, ctx):
        order.append(sp.params["name"])
        return table()

    res = run(store, stages_of, compute)
    assert order == ["a", "b", "late"]
    assert res.ran == {a.key, b.key, late.key}
    assert [(r.desc, r.total, r.ran) for r in res.stages] == [("first", 2, 2), ("later", 1, 1)]
    again = run(store, stages_of, compute)
    assert not again.ran and [r.already_done for r in again.stages] == [2, 1]


def test_a_failed_job_stops_its_dependents_and_nothing_else(tmp_path):
    store = Store(tmp_path / "s")
    bad, other = spec("bad"), spec("other")
    after_bad, after_other = spec("after bad", bad), spec("after other", other)

    def compute(sp, st, ctx):
        if sp.params["name"] == "bad":
            raise ValueError("no")
        return table()

    stages = [Stage("one", (bad, other)), Stage("two", (after_bad, after_other))]
    res = run(store, lambda c, s: stages, compute)
    one, two = res.stages
    assert [f[0] for f in one.failed] == ["bad"] and one.ran == 2
    assert two.ran == 1 and store.status(after_bad) == "missing"
    assert store.status(after_other) == "done" and not res.ok


def test_failed_pairs_are_retried_only_on_resume(tmp_path, monkeypatch):
    store = Store(tmp_path / "s")
    pair = JobSpec("pair", {"name": "p"})
    calls = []

    def compute(sp, st, ctx):
        calls.append(1)
        raise ValueError("boom")

    stages = [Stage("pairs", (pair,))]
    run(store, lambda c, s: stages, compute)
    res = run(store, lambda c, s: stages, compute)
    assert len(calls) == 1 and res.stages[0].skipped_failed  # not retried without resume
    run(store, lambda c, s: stages, compute, resume=True)
    assert len(calls) == 2


def test_independent_runs_proceed_side_by_side_on_one_pool(tmp_path):
    """Two evolution-like jobs in threads, each mapping three generations over the pool: their
    times overlap, and every evaluation ran on the shared pool."""
    store = Store(tmp_path / "s")
    runs = (spec("run 1"), spec("run 2"))
    spans: dict[str, tuple[float, float]] = {}
    threads: set[str] = set()

    def evaluation(x: float) -> str:
        time.sleep(x)
        return threading.current_thread().name

    def compute(sp, st, ctx):
        start = time.perf_counter()
        for _ in range(3):
            threads.update(ctx.evaluations(evaluation, [0.05, 0.05]))
        spans[sp.params["name"]] = (start, time.perf_counter())
        return table()

    run(
        store,
        lambda c, s: [Stage("evolve", runs)],
        compute,
        here=lambda s: True,
        config=cfg("threading", 4),
    )
    (s1, e1), (s2, e2) = spans["run 1"], spans["run 2"]
    assert s2 < e1 and s1 < e2  # overlapping, not one after the other
    assert threading.main_thread().name not in threads  # the pool's threads, not the runs'


def test_an_interrupted_run_records_no_failure(tmp_path):
    store = Store(tmp_path / "s")
    job = spec("long")

    def compute(sp, st, ctx):
        ctx.stop.set()  # as the loop does on Ctrl-C before the pool closes
        raise RuntimeError("the pool was closed")

    with pytest.raises(engine.Stopped):
        run(store, lambda c, s: [Stage("evolve", (job,))], compute, here=lambda s: True)
    assert store.status(job) == "missing"  # neither done nor failed: --resume starts it again


def test_the_engine_refuses_kinds_it_does_not_know(tmp_path):
    ctx = engine.Context(cfg(), Store(tmp_path / "s"), None, False, None)
    with pytest.raises(ValueError, match="does not run"):
        engine.job_for(spec("x"), ctx)


def test_a_sequential_runner_runs_the_same_graph_in_this_thread(tmp_path):
    store = Store(tmp_path / "s")
    a, b = spec("a"), spec("b")
    seen = []

    def compute(sp, st, ctx):
        seen.append(threading.current_thread() is threading.main_thread())
        return table()

    stages = [Stage("one", (a,)), Stage("two", (b,))]
    run(store, lambda c, s: stages, compute, here=lambda s: True, config=cfg("sequential", 1))
    assert seen == [True, True]
    assert RunnerConfig().backend == "loky"
