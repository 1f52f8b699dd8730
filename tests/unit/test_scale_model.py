"""The scale model: list-scheduling makespans, the generation barrier and the serial bound."""

from __future__ import annotations

import pytest

from coroboree.pipeline.bench.scale_model import (
    Chain,
    Overheads,
    Stage,
    batch_seconds,
    chains_seconds,
    efficiency,
    makespan,
    stage_seconds,
)


def test_makespan_hands_tasks_in_order_to_the_first_free_worker():
    assert makespan([3.0, 1.0, 1.0, 1.0], 2) == 3.0  # 1+1+1 on one worker while 3 runs
    assert makespan([1.0, 1.0, 3.0], 2) == 4.0  # the 3 starts late: order matters
    assert makespan([2.0] * 10, 5) == 4.0
    assert makespan([2.0] * 10, 100) == 2.0  # more workers than tasks: the slowest task
    assert makespan([], 4) == 0.0
    with pytest.raises(ValueError, match="workers"):
        makespan([1.0], 0)


def test_a_generation_waits_for_its_slowest_task_however_many_workers():
    tasks = [0.1] * 167 + [2.0]
    assert batch_seconds(tasks, 256, Overheads(0.0)) == pytest.approx(2.0)
    assert batch_seconds(tasks, 256, Overheads(0.05)) == pytest.approx(2.05)


def test_the_serial_cost_bounds_a_batch_from_below():
    assert batch_seconds([0.01] * 1000, 256, Overheads(0.0, serial_s=0.002)) == pytest.approx(2.0)


def test_workers_that_share_cores_are_bounded_by_all_the_cpu_work():
    costs = Overheads(per_task_s=0.001, cpu_per_task_s=0.004, store_s=0.006)
    tasks = [0.1] * 1000
    alone = batch_seconds(tasks, 16, costs, jobs=True)  # 16 cores: latency-bound
    assert alone == pytest.approx(1000 / 16 * 0.107, rel=0.01)
    shared = batch_seconds(tasks, 16, costs, jobs=True, cores=2)
    assert shared == pytest.approx(1000 * (0.1 + 0.004 + 0.006) / 2)
    assert batch_seconds(tasks, 16, costs, jobs=False, cores=2) == pytest.approx(1000 * 0.104 / 2)
    busy = Overheads(per_task_s=0.001, cpu_per_task_s=0.004, background_cores=0.5)
    assert batch_seconds(tasks, 16, busy, cores=2) == pytest.approx(1000 * 0.104 / 1.5)
    assert batch_seconds(tasks, 16, busy) == pytest.approx(63 * 0.101)  # own cores: latency


def test_workers_beyond_the_population_are_idle():
    stage = Stage("gen", batches=10, tasks=168, sample=(0.25,))
    costs = Overheads(per_task_s=0.0)
    assert stage_seconds(stage, 168, costs) == pytest.approx(2.5)
    assert stage_seconds(stage, 256, costs) == pytest.approx(2.5)
    assert efficiency(stage, 168, costs) == pytest.approx(1.0)
    assert efficiency(stage, 256, costs) == pytest.approx(168 / 256)


def test_jobs_pay_the_store_and_evaluations_only_the_dispatch():
    costs = Overheads(per_task_s=0.01, store_s=0.1)
    evals = Stage("e", batches=1, tasks=4, sample=(1.0,))
    jobs = Stage("j", batches=1, tasks=4, sample=(1.0,), jobs=True)
    assert stage_seconds(evals, 4, costs) == pytest.approx(1.01)
    assert stage_seconds(jobs, 4, costs) == pytest.approx(1.11)


def test_a_spread_of_task_times_costs_more_than_their_mean_at_the_barrier():
    costs = Overheads(per_task_s=0.0)
    even = Stage("even", batches=1, tasks=64, sample=(1.0,))
    spread = Stage("spread", batches=1, tasks=64, sample=(0.2, 1.0, 1.8))
    assert stage_seconds(spread, 64, costs) > stage_seconds(even, 64, costs)
    assert stage_seconds(spread, 64, costs, seed=3) == stage_seconds(spread, 64, costs, seed=3)


def test_jobs_batched_into_tasks_share_the_per_task_costs_not_the_store_cost():
    costs = Overheads(per_task_s=0.004, cpu_per_task_s=0.004, store_s=0.002, serial_s=0.001)
    jobs = [0.1] * 800
    one, eight = (batch_seconds(jobs, 16, costs, jobs=True, cores=2, per_task=k) for k in (1, 8))
    assert one == pytest.approx((80 + 800 * (0.004 + 0.002)) / 2)  # CPU-bound on 2 cores
    assert eight == pytest.approx((80 + 800 * (0.0005 + 0.002)) / 2)
    serial = Overheads(0.0, serial_s=0.002)
    assert batch_seconds([0.0] * 800, 256, serial, per_task=8) == pytest.approx(0.2)
    stage = Stage("pairs", 1, 800, (0.1,), jobs=True, per_task=8)
    assert stage_seconds(stage, 16, costs, cores=2, draws=1) == pytest.approx(eight)


def test_chains_side_by_side_fill_the_workers_that_one_chain_leaves_idle():
    one = Chain("run", 10, 4, (1.0,))  # a generation of 4 tasks: 8 workers are half idle
    alone, share = chains_seconds([one], 8, Overheads(0.0))
    assert alone == 10.0 and share == 0.5
    both, share = chains_seconds([one, Chain("other", 10, 4, (1.0,))], 8, Overheads(0.0))
    assert both == 10.0 and share == 1.0


def test_a_chain_waits_for_its_own_slowest_task_not_for_the_others():
    slow = Chain("slow", 2, 1, (5.0,))
    fast = Chain("fast", 5, 1, (1.0,), then=(Chain("filters", 2, 2, (1.0,)),))
    wall, _ = chains_seconds([slow, fast], 3, Overheads(0.0))
    assert wall == 10.0  # the slow chain's 2 × 5 s; the fast one and its children end at 7 s


def test_the_scheduler_spaces_the_starts_of_tasks():
    wall, _ = chains_seconds([Chain("run", 1, 10, (0.0,))], 10, Overheads(0.0, serial_s=0.5))
    assert wall == pytest.approx(5.0)
