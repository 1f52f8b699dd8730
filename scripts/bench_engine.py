"""The engine's overlap, measured: the quick config's evolution stage by stage against the engine.

    python scripts/bench_engine.py [--workers 16] [--seed 0] [--out FILE.json]

Both runs go to one Dask LocalCluster of ``--workers`` single-threaded workers. Their
evaluations sleep (so that 16 workers fit on 2 cores) for times drawn from the measured
task times of ``docs/figures/scale/projection.json``, scaled to the quick config's simulated
seconds; the graph is the quick config's: 2 runs per morphology of 16 generations of 20, a
re-evaluation and a selection per run, then the filter evolutions of its robots (8 generations
of 16; 10 robots, as the quick config selects). Each job is a job of the engine in a store of
its own; its compute maps its generations over the pool, as the evolution jobs do.

- before: what ``coro run`` did until the engine — the stages in turn, in each its jobs one
  after the other, each generation one ``map`` over the pool;
- engine: ``pipeline.engine.run_graph`` over the same jobs, the filter jobs planned once their
  run's selection is done.

Prints the wall time of each and the share of worker time the evaluations kept busy.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pyarrow as pa

from coroboree.config import RunnerConfig, config_from_dict
from coroboree.pipeline import engine
from coroboree.pipeline.backends.pool import open_pool
from coroboree.pipeline.jobs import Job
from coroboree.pipeline.plan import Stage
from coroboree.store.store import JobSpec, Store

REPO = Path(__file__).resolve().parents[1]
FILTERS = {("quad", 1): 3, ("quad", 2): 2, ("hex", 1): 3, ("hex", 2): 2}  # 10 robots


def sleep(seconds: float) -> float:
    time.sleep(seconds)
    return seconds


def graph(seed: int) -> tuple[list[list[JobSpec]], dict[str, list[list[float]]]]:
    """The quick config's evolution as stages of specs (evolve, reevaluate, select, filters)
    and each job's generations of task times (s)."""
    samples = json.loads((REPO / "docs/figures/scale/projection.json").read_text())["samples"]
    rng = np.random.default_rng(seed)
    loco_scale = (2 * 3 * 5.0) / (3 * 3 * 10.0)  # quick's 2 × 3 × 5 s against the paper's
    filter_scale = 15.0 / 30.0
    stages: list[list[JobSpec]] = [[], [], [], []]
    work: dict[str, list[list[float]]] = {}

    def job(stage: int, name: str, gens: int, tasks: int, sample: str, scale: float, after):
        spec = JobSpec(f"bench-{stage}", {"name": name}, {} if after is None else {"in": after.key})
        draw = np.asarray(samples[sample]) * scale
        work[spec.key] = [list(rng.choice(draw, tasks)) for _ in range(gens)]
        stages[stage].append(spec)
        return spec

    for (morph, run), n_filters in FILTERS.items():
        loco = f"locomotion {morph}"
        evolve = job(0, f"evolve {morph} {run}", 16, 20, loco, loco_scale, None)
        reeval = job(1, f"reevaluate {morph} {run}", 1, 20, loco, loco_scale * 2.5, evolve)
        select = job(2, f"select {morph} {run}", 1, 4, loco, 2 * loco_scale, reeval)
        for i in range(n_filters):
            job(3, f"filter {morph} {run} {i}", 8, 16, f"filters {morph}", filter_scale, select)
    return stages, work


def compute(work: list[list[float]], runner):
    def run(spec: JobSpec, store: Store) -> dict[str, pa.Table]:
        for generation in work:
            runner(sleep, generation)
        return {"done": pa.table({"x": [1]})}

    return run


def before(stages, work, pool) -> float:
    start = time.perf_counter()
    for stage in stages:
        for spec in stage:
            compute(work[spec.key], pool.map)(spec, None)
    return time.perf_counter() - start


def with_engine(stages, work, runner: RunnerConfig, store: Path, pool) -> float:
    cfg = config_from_dict({"name": "bench", "runner": vars(runner) | {"slurm": {}}})
    st = Store(store)

    def planner(_cfg, store: Store) -> list[Stage]:
        selected = {s.key for s in stages[2] if store.status(s) == "done"}
        filters = tuple(s for s in stages[3] if s.inputs["in"] in selected)
        return [Stage(f"stage {i}", tuple(specs)) for i, specs in enumerate(stages[:3])] + [
            Stage("filters", filters)
        ]

    def jobs(spec: JobSpec, ctx: engine.Context) -> Job:
        return Job(spec, compute(work[spec.key], ctx.evaluations), spec.params["name"])

    start = time.perf_counter()
    engine.run_graph(cfg, st, planner, jobs=jobs, here=lambda spec: True, pool=pool)
    return time.perf_counter() - start


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=16)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path)
    args = parser.parse_args(argv)
    stages, work = graph(args.seed)
    busy = sum(sum(sum(g) for g in w) for w in work.values())
    tasks = sum(sum(len(g) for g in w) for w in work.values())
    runner = RunnerConfig(backend="dask", workers=args.workers)
    print(f"{tasks} evaluations, {busy:.1f} worker-seconds of sleep, {args.workers} Dask workers")
    rows = {}
    # one cluster for both, its workers up and warm
    with tempfile.TemporaryDirectory() as tmp, open_pool(runner) as pool:
        pool.map(sleep, [0.01] * (4 * args.workers))
        rows["before"] = before(stages, work, pool)
        rows["engine"] = with_engine(stages, work, runner, Path(tmp) / "store", pool)
    out = {}
    for name, wall in rows.items():
        out[name] = {"wall_s": wall, "busy_share": busy / (args.workers * wall)}
        print(
            f"{name:7s} wall {wall:6.1f} s, workers busy {100 * busy / (args.workers * wall):5.1f} %"
        )
    print(f"ideal (no barrier, no overhead): {busy / args.workers:.1f} s")
    if args.out:
        doc = {"workers": args.workers, "evaluations": tasks, "busy_s": busy, "runs": out}
        args.out.write_text(json.dumps(doc, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
