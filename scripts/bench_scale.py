"""The orchestration's cost at scale: per-job overhead of real pair jobs on loky, Dask on
loopback and Slurm, and the dispatch cost of idle-waiting tasks with up to 16 workers.

    python scripts/bench_scale.py overhead --jobs 1000 --runs sequential:1,loky:2,dask:16
    python scripts/bench_scale.py overhead --jobs 1000 --runs slurm:2 --slurm-node
    python scripts/bench_scale.py dispatch --tasks 1000 --runs loky:2,dask:2,dask:16,slurm:16

``overhead``: ``--jobs`` real pair jobs of the study's 36 robots (``../shared/legacy``) with
the shortest protocol the config allows (10 s per stage: about 0.13 s of compute per job on
one core), Γ = 10, 11, 12, … until there are enough, run through ``run_jobs`` (the store's
status checks, atomic writes and done-records included) once per ``BACKEND:WORKERS`` on a
fresh copy of one store that already holds the free runs. Each job's compute (the pair
simulation and its measures, ``compute_pair``) is timed where it runs, in CPU seconds of the
thread that runs it (a Dask worker's own threads are not the job's); per-job overhead is ``(wall × busy − Σ compute) / jobs`` core-seconds, with
``busy = min(workers, cores)`` (the cores the workers can keep busy), over the whole run and
over its steady part (10 %–90 % of the jobs done: no start-up, no tail; at the median job's
compute, as each worker's first job also compiles); the machine's busy
CPU over the run beyond the jobs' compute, per job, is the orchestration's and the store's
CPU alone.

``dispatch``: ``--tasks`` tasks that each sleep ``--sleep`` seconds (idle-waiting: they
use no CPU, so 16 workers fit on 2 cores) mapped through ``ordered_runner`` — the path of
the evolution's evaluations — per ``BACKEND:WORKERS``; overhead per task is
``(wall × workers − Σ sleep) / tasks`` worker-seconds.

``--slurm-node`` starts a single-node Slurm in a temporary folder for the slurm runs
(``scripts/slurm_node.py``; root and ``scripts/install_slurm.sh``); otherwise slurm runs use
the cluster that ``SLURM_CONF`` or the default configuration names. Every measurement, the
per-job times included, goes to ``--json PATH`` (default ``bench-out/scale/NAME.json``, an
ignored folder: ``dispatch``, ``dispatch_serial`` for ``--sleep 0``, ``overhead_1k``, …);
``--summary PATH`` also writes it without the per-job times, the form docs/figures/scale/ keeps.
scripts/bench_projection.py reads either form.
"""

from __future__ import annotations

import argparse
import dataclasses
import functools
import importlib.util
import json
import os
import shutil
import signal
import socket
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from coroboree.config import RunnerConfig, SlurmConfig, config_from_dict
from coroboree.pipeline.jobs import Job, Silent, ordered_runner, run_jobs
from coroboree.store.store import Store

REPO = Path(__file__).resolve().parents[1]
CORES = os.cpu_count() or 1
RAW = REPO / "bench-out" / "scale"  # the raw measurements (ignored by git)
PER_JOB = ("compute_s", "done_times_s")  # a run's per-job times: raw only


def default_name(what: str, jobs: int, sleep: float) -> str:
    """The file name of a measurement, as docs/figures/scale/ names them."""
    if what == "dispatch":
        return "dispatch.json" if sleep > 0 else "dispatch_serial.json"
    return f"overhead_{jobs // 1000}k.json" if jobs % 1000 == 0 else f"overhead_{jobs}.json"


def summary(result: dict[str, Any]) -> dict[str, Any]:
    """A measurement without its runs' per-job times (what the docs cite and the figures draw)."""
    runs = [{k: v for k, v in r.items() if k not in PER_JOB} for r in result["runs"]]
    return {**result, "runs": runs}


def _runs(text: str) -> list[tuple[str, int]]:
    out = []
    for item in text.split(","):
        backend, _, workers = item.partition(":")
        out.append((backend.strip(), int(workers or 1)))
    return out


def runner_for(backend: str, workers: int, logs: Path) -> RunnerConfig:
    """The runner of one measured run; slurm: one single-CPU job per worker on loopback."""
    slurm = SlurmConfig(
        memory="1GB",
        walltime="02:00:00",
        scheduler_host="127.0.0.1",
        log_directory=str(logs),
        start_timeout=300.0,
    )
    return RunnerConfig(backend=backend, workers=workers, slurm=slurm)


class Clock(Silent):
    """A Progress that records when each job finished (seconds since ``begin``)."""

    def __init__(self) -> None:
        self.start = 0.0
        self.times: list[float] = []

    def begin(self, desc: str, total: int, done: int) -> None:
        self.start = time.perf_counter()

    def advance(self, desc: str, failed: int) -> None:
        self.times.append(time.perf_counter() - self.start)


def pair_jobs(base: Path, legacy: Path, n: int) -> list[Job]:
    """``n`` pair jobs of the study's robots at the shortest protocol; free runs into ``base``."""
    from coroboree.api.pairs import record_free
    from coroboree.pipeline import plan
    from coroboree.pipeline.social.pairs import compute_pair

    cfg = config_from_dict(
        {
            "name": "bench-scale",
            "robots": {"source": "legacy", "legacy_path": str(legacy)},
            "protocol": {"seconds": 10.0},
        }
    )
    store = Store(base)
    free = record_free(cfg, store)
    jobs: list[Job] = []
    gamma = 10.0
    while len(jobs) < n:
        for p in plan.pair_specs(cfg, free.free, gamma):
            jobs.append(Job(p.spec, compute_pair, p.label))
        gamma += 1.0
    return jobs[:n]


def compute_timed(log: str, spec, store):
    """``compute_pair`` timed in CPU seconds of the thread that runs it (one line per job in ``log``)."""
    from coroboree.pipeline.social.pairs import compute_pair

    start = time.thread_time()
    tables = compute_pair(spec, store)
    cpu = time.thread_time() - start
    with open(os.path.join(log, f"{socket.gethostname()}.{os.getpid()}"), "a") as out:
        out.write(f"{cpu!r}\n")
    return tables


def overhead_run(base: Path, jobs: list[Job], runner: RunnerConfig, work: Path) -> dict[str, Any]:
    """One backend's run of ``jobs`` on a fresh copy of ``base``."""
    name = f"{runner.backend}-{runner.workers}"
    root, log = work / name, work / f"{name}-cpu"
    shutil.rmtree(root, ignore_errors=True)
    shutil.copytree(base, root)
    log.mkdir()
    timed = [
        dataclasses.replace(j, compute=functools.partial(compute_timed, str(log))) for j in jobs
    ]
    clock = Clock()
    cpu = busy_cpu_seconds()
    t = time.perf_counter()
    report = run_jobs(Store(root), timed, runner, "bench", progress=clock)
    wall = time.perf_counter() - t
    cpu = busy_cpu_seconds() - cpu
    assert report.ok and report.ran == len(jobs), report
    compute = [float(x) for f in log.iterdir() for x in f.read_text().split()]
    assert len(compute) == len(jobs), (len(compute), len(jobs))
    n, total = len(jobs), sum(compute)
    median = sorted(compute)[n // 2]
    busy = min(runner.workers, CORES)
    lo, hi = int(0.1 * n), int(0.9 * n)
    steady = clock.times[hi - 1] - clock.times[lo - 1]
    shutil.rmtree(root, ignore_errors=True)
    shutil.rmtree(log, ignore_errors=True)
    return {
        "backend": runner.backend,
        "workers": runner.workers,
        "jobs": n,
        "wall_s": wall,
        "first_done_s": clock.times[0],
        "compute_s": compute,
        "mean_compute_s": total / n,
        "per_job_overhead_s": (wall * busy - total) / n,
        "wall_overhead_per_job_s": (wall - total / busy) / n,
        # the median job's compute: each worker's first job also compiles (an outlier)
        "steady_per_job_overhead_s": (steady * busy - (hi - lo) * median) / (hi - lo),
        "done_times_s": clock.times,
        "cpu_per_job_beyond_compute_s": (cpu - total) / n,
        "jobs_per_s": n / wall,
    }


def _sleep(seconds: float) -> float:
    time.sleep(seconds)
    return seconds


def busy_cpu_seconds() -> float:
    """CPU seconds this machine has spent busy (all cores, every process) since boot."""
    fields = Path("/proc/stat").read_text().splitlines()[0].split()[1:]
    user, nice, system, _idle, _iowait, irq, softirq = (int(f) for f in fields[:7])
    return (user + nice + system + irq + softirq) / os.sysconf("SC_CLK_TCK")


def dispatch_run(runner: RunnerConfig, tasks: int, sleep: float) -> dict[str, Any]:
    """``tasks`` sleeping tasks through ``ordered_runner`` (warm workers first); the machine's
    busy CPU seconds over the timed part are the machinery's own (sleeping uses none)."""
    with ordered_runner(runner) as run:
        if runner.backend in ("dask", "slurm"):  # every worker (job) up before the clock starts
            from distributed import get_client

            get_client().wait_for_workers(runner.workers, timeout=300)
        run(_sleep, [0.0] * (2 * runner.workers))  # start and warm every worker
        cpu = busy_cpu_seconds()
        t = time.perf_counter()
        out = run(_sleep, [sleep] * tasks)
        wall = time.perf_counter() - t
        cpu = busy_cpu_seconds() - cpu
    assert len(out) == tasks
    return {
        "backend": runner.backend,
        "workers": runner.workers,
        "tasks": tasks,
        "sleep_s": sleep,
        "wall_s": wall,
        "per_task_overhead_s": (wall * runner.workers - tasks * sleep) / tasks,
        "wall_overhead_per_task_s": (wall - tasks * sleep / runner.workers) / tasks,
        "wall_per_task_s": wall / tasks,  # with --sleep 0: the serial cost of one task
        "cpu_per_task_s": cpu / tasks,
        "machinery_cores": cpu / wall,  # cores kept busy by scheduler, client and workers
    }


def _slurm_node(folder: Path):
    spec = importlib.util.spec_from_file_location("slurm_node", REPO / "scripts/slurm_node.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules["slurm_node"] = module
    spec.loader.exec_module(module)
    return module.slurm_node(folder, cpus=16, memory_mb=24000)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("what", choices=("overhead", "dispatch"))
    parser.add_argument("--runs", default="sequential:1,loky:2,dask:2")
    parser.add_argument("--jobs", type=int, default=1000, help="pair jobs (overhead)")
    parser.add_argument("--tasks", type=int, default=1000, help="sleeping tasks (dispatch)")
    parser.add_argument("--sleep", type=float, default=0.05, help="seconds per task (dispatch)")
    parser.add_argument("--legacy", type=Path, default=REPO.parent / "shared" / "legacy")
    parser.add_argument("--slurm-node", action="store_true", help="start a local Slurm")
    parser.add_argument(
        "--json", type=Path, help="write the measurements here (default: bench-out/scale/NAME.json)"
    )
    parser.add_argument("--summary", type=Path, help="also write them without per-job times")
    args = parser.parse_args(argv)
    args.json = args.json or RAW / default_name(args.what, args.jobs, args.sleep)
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))  # stop the local Slurm on kill
    runs = _runs(args.runs)
    work = Path(tempfile.mkdtemp(prefix="bench_scale_"))
    rows: list[dict[str, Any]] = []
    result: dict[str, Any] = {"what": args.what, "cores": CORES, "runs": rows}
    try:
        node = None
        if args.slurm_node and any(b == "slurm" for b, _ in runs):
            node = _slurm_node(work / "slurm")
            os.environ["SLURM_CONF"] = str(node.__enter__().conf)
        try:
            if args.what == "overhead":
                base = work / "base"
                t = time.perf_counter()
                jobs = pair_jobs(base, args.legacy, args.jobs)
                print(
                    f"{len(jobs)} pair jobs planned, free runs in {time.perf_counter() - t:.0f} s"
                )
                result.update(jobs=len(jobs))
                print(
                    f"{'run':12s} {'wall s':>8s} {'jobs/s':>7s} {'first s':>8s} "
                    f"{'compute ms':>10s} {'ovh ms/job':>10s} {'steady ms':>9s} {'cpu ms':>7s} "
                    f"{'wall ms':>7s}"
                )
                for backend, workers in runs:
                    r = overhead_run(base, jobs, runner_for(backend, workers, work / "logs"), work)
                    rows.append(r)
                    print(
                        f"{backend + ':' + str(workers):12s} {r['wall_s']:8.1f} "
                        f"{r['jobs_per_s']:7.1f} {r['first_done_s']:8.2f} "
                        f"{r['mean_compute_s'] * 1e3:10.1f} "
                        f"{r['per_job_overhead_s'] * 1e3:10.1f} "
                        f"{r['steady_per_job_overhead_s'] * 1e3:9.1f} "
                        f"{r['cpu_per_job_beyond_compute_s'] * 1e3:7.1f} "
                        f"{r['wall_overhead_per_job_s'] * 1e3:7.1f}"
                    )
            else:
                print(
                    f"{'run':12s} {'wall s':>8s} {'ideal s':>8s} {'ovh ms/task':>11s} "
                    f"{'cpu ms/task':>11s}"
                )
                for backend, workers in runs:
                    r = dispatch_run(
                        runner_for(backend, workers, work / "logs"), args.tasks, args.sleep
                    )
                    rows.append(r)
                    print(
                        f"{backend + ':' + str(workers):12s} {r['wall_s']:8.2f} "
                        f"{args.tasks * args.sleep / workers:8.2f} "
                        f"{r['per_task_overhead_s'] * 1e3:11.2f} {r['cpu_per_task_s'] * 1e3:11.2f}"
                    )
        finally:
            if node is not None:
                node.__exit__(None, None, None)
        for path, doc in ((args.json, result), (args.summary, summary(result))):
            if path is not None:
                path.parent.mkdir(parents=True, exist_ok=True)
                path.write_text(json.dumps(doc, indent=1) + "\n")
                print(f"wrote {path}")
    finally:
        shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
