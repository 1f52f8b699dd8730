"""Time the store-wide commands on a synthetic store: with and without its state record.

    python scripts/bench_status.py [--jobs 1200] [--store DIR] [--json PATH]

Builds a store as ``coro pairs`` and ``coro analyze`` leave it: ``--jobs`` pair jobs (one PAIRS
row each, written through ``Store.write_job``; 36 robots, teacher ≠ learner, Γ = 5, 10, 15, ...
in blocks of 1,260 pairs), for each Γ block the sweep job the pipeline plans
(``plan.sweep_for``) and computes (``compute_sweep``, run by ``run_gathering``), and each
sweep's analysis job (``run_analyses``, as the first ``coro report`` or ``coro analyze`` runs
it). It then times, each call on a fresh ``Store`` as a new ``coro`` process would see it:

- ``summary``: ``Store.summary()`` (``coro status``);
- ``status``: ``Store.statuses`` of every job's spec (``coro status CONFIG``);
- ``sql``: ``api.sql_query`` (``coro sql``) counting and averaging the ``pair_rows`` view;
- ``gc``: ``api.collect_garbage`` without configs, nothing deleted (``coro gc``, a dry run);
- ``report``: ``api.report.report_inputs`` (what ``coro report`` gathers before it draws).

Modes: verify (``summary`` and ``status`` only): every table re-hashed, the state record
ignored (``--verify``), first and second call; state record, cold: the ``state/`` folder removed
first; state record, folding (``summary`` and ``status`` only): the call after the cold one,
which reads the record the cold call appended line by line and folds it into its snapshot
(``coroboree.store.state``); state record, warm: with a complete, folded record (the call after
a ``coro status``). "cold"
means no state record, not a cold OS file cache: the files were just written. A store written
by ``write_job`` has its record from the start; a cold one is, say, a copied store. Imports
(DuckDB's included) are done before the first timing: a new process pays them once on top, and
so it pays numba's start where a status uses the compiled batch stat
(``coroboree.store.batch_stat``, from ``MIN_FILES`` files on): that start is timed last, in a new
process.

The pair jobs' inputs stand for the robots' record-free jobs (one made-up key per robot); those
jobs are not written, as no timed call reads them. ``--store DIR`` keeps the store (and reuses
the jobs it already holds); ``--json PATH`` writes every measurement (seconds) for other scripts.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import platform
import random
import shutil
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import pyarrow as pa

from coroboree.api.report import report_inputs
from coroboree.api.store import collect_garbage, sql_query
from coroboree.config import ExperimentConfig, RunnerConfig
from coroboree.pipeline import analysis as analysis_jobs
from coroboree.pipeline import plan
from coroboree.pipeline.jobs import Job
from coroboree.pipeline.social.pairs import compute_sweep, recorded_spec
from coroboree.pipeline.social.sweeps import run_gathering
from coroboree.robot.robot import Robot
from coroboree.store import batch_stat, schemas
from coroboree.store import sql as _sql  # noqa: F401  (DuckDB's import, paid before any timing)
from coroboree.store.store import JobRecord, JobSpec, Store

LIMBS = {"quad": 4, "hex": 6}
CONFIG = ExperimentConfig(name="bench-status")  # the defaults: d_window, stage seeds, signal
SQL = "SELECT count(*) AS pairs, avg(d_learn_free - d_learn_target) AS margin FROM pair_rows"
ROBOTS = [f"quad_{i:02d}" for i in range(18)] + [f"hex_{i:02d}" for i in range(18)]
PAIRS = [(t, lr) for t in ROBOTS for lr in ROBOTS if t != lr]  # one Γ block


def pair_row(rng: random.Random, teacher: str, learner: str, gamma: float) -> dict:
    """A plausible PAIRS row of one teacher–learner pair."""
    morph = learner.split("_")[0]
    limbs = LIMBS[morph]
    return {
        "teacher": teacher,
        "learner": learner,
        "teacher_morphology": teacher.split("_")[0],
        "learner_morphology": morph,
        "gamma": gamma,
        "status": "learned",
        **{name: rng.uniform(0.0, 1.5) for name in schemas.PAIR_MEASURES},
        "delays_s": [[rng.uniform(0.0, 0.8) for _ in range(2)] for _ in range(limbs)],
        "thresholds": [rng.randint(1, 12) for _ in range(limbs)],
        "weights": [rng.uniform(0.0, 1.5) for _ in range(limbs)],
    }


def free_key(robot_id: str) -> str:
    """The made-up record-free key of a robot (the same in all its pairs)."""
    return hashlib.sha256(f"record-free {robot_id}".encode()).hexdigest()


@dataclass(frozen=True)
class Built:
    """The store's jobs (pairs, then sweeps, then analyses), what writing them took (s) and how
    many pair jobs were written (not found in a kept store)."""

    pairs: list[JobSpec]
    sweeps: list[JobRecord]
    analyses: list[JobSpec]
    write_s: dict[str, float]
    written: int

    @property
    def specs(self) -> list[JobSpec]:
        return self.pairs + [recorded_spec(r) for r in self.sweeps] + self.analyses


def build(root: Path, n_jobs: int) -> Built:
    """``n_jobs`` pair jobs, one sweep job per Γ block and its analysis job (module doc)."""
    rng = random.Random(1)
    robots = {r: Robot(r, r.split("_")[0], (), None, "legacy") for r in ROBOTS}
    store = Store(root)
    blocks: list[tuple[float, list[plan.PairJobSpec]]] = []
    written = 0
    start = time.perf_counter()
    for first in range(0, n_jobs, len(PAIRS)):
        gamma = 5.0 * (1 + first // len(PAIRS))
        protocol = plan.protocol_for(CONFIG, gamma)
        block = PAIRS[: min(len(PAIRS), n_jobs - first)]
        # the rows of a block as one table, sliced per job (one table per row costs more)
        table = schemas.table_from_rows(
            [pair_row(rng, t, lr, gamma) for t, lr in block], schemas.PAIRS
        )
        planned = []
        for i, (t, lr) in enumerate(block):
            keys = (free_key(t), free_key(lr))
            job = plan.pair_job(CONFIG, robots[t], robots[lr], keys, protocol)
            planned.append(job)
            if store.status(job.spec) != "done":
                store.write_job(job.spec, {"pair": table.slice(i, 1)})
                written += 1
        blocks.append((gamma, planned))
    pairs_s = time.perf_counter() - start

    start = time.perf_counter()
    runner = RunnerConfig(backend="sequential")
    info = {"config": CONFIG.name, "robots": "synthetic"}
    sweeps = []
    for gamma, planned in blocks:
        job = Job(plan.sweep_for(CONFIG, gamma, planned), compute_sweep, f"Γ={gamma:g}", info)
        rec = run_gathering(store, runner, job, "sweep")
        assert rec is not None, f"the sweep of Γ={gamma:g} failed"
        sweeps.append(rec)
    sweeps_s = time.perf_counter() - start

    start = time.perf_counter()
    analysis_jobs.run_analyses(store, sweeps)
    analyses = [analysis_jobs.analysis_spec(rec) for rec in sweeps]
    analyses_s = time.perf_counter() - start
    return Built(
        [p.spec for _, planned in blocks for p in planned],
        sweeps,
        analyses,
        {"pairs": pairs_s, "sweeps": sweeps_s, "analyses": analyses_s},
        written,
    )


def timed(fn: Callable[[], object]) -> float:
    start = time.perf_counter()
    fn()
    return time.perf_counter() - start


@dataclass(frozen=True)
class Call:
    """One timed command: ``run(verify)`` on a fresh Store; ``fills`` whether it writes the
    whole state record itself; ``verify`` whether it has a ``--verify`` mode."""

    name: str
    run: Callable[[bool], float]
    fills: bool
    verify: bool


def calls(root: Path, built: Built) -> list[Call]:
    """The timed commands (module doc), each checking what it found."""
    specs = built.specs
    n_pairs, n_sweeps = len(built.pairs), len(built.sweeps)

    def summary(verify: bool) -> float:
        out: list = []
        seconds = timed(lambda: out.extend(Store(root).summary(verify)))
        assert sum(r["done"] for r in out) == len(specs), out
        assert all(r["corrupt"] == 0 for r in out), out
        return seconds

    def status(verify: bool) -> float:
        st = Store(root)
        out: list[str] = []
        seconds = timed(lambda: out.extend(st.statuses(specs, verify)))
        assert out == ["done"] * len(specs), set(out)
        return seconds

    def sql(verify: bool) -> float:
        out: list[pa.Table] = []
        seconds = timed(lambda: out.append(sql_query(Store(root), SQL)))
        assert out[0].column("pairs")[0].as_py() == n_pairs, out[0]
        return seconds

    def gc(verify: bool) -> float:
        out: list = []
        seconds = timed(lambda: out.append(collect_garbage(Store(root), [], False, False)))
        found, freed = out[0]
        assert freed is None and not found.items, found
        return seconds

    def report(verify: bool) -> float:
        out: list = []
        seconds = timed(lambda: out.append(report_inputs(Store(root))))
        sweeps = out[0].sweeps
        assert len(sweeps) == n_sweeps and all(s.stats is not None for s in sweeps), out[0]
        assert sum(len(s.pair_keys) for s in sweeps) == n_pairs
        return seconds

    return [
        Call("summary", summary, fills=True, verify=True),
        Call("status", status, fills=True, verify=True),
        Call("sql", sql, fills=False, verify=False),
        Call("gc", gc, fills=False, verify=False),
        Call("report", report, fills=False, verify=False),
    ]


def measure(root: Path, built: Built) -> list[tuple[str, str, float]]:
    """(call, mode, seconds) of every timed command in each of its modes."""

    def forget() -> None:
        shutil.rmtree(root / "state", ignore_errors=True)

    out = []
    for call in calls(root, built):
        if call.verify:
            forget()
            out.append((call.name, "verify, 1st call", call.run(True)))
            out.append((call.name, "verify, 2nd call", call.run(True)))
        forget()
        out.append((call.name, "state record, cold", call.run(False)))
        if call.fills:  # the first reader of a long log folds it into the snapshot
            out.append((call.name, "state record, folding", call.run(False)))
        else:
            Store(root).summary()  # what any coro status leaves: a complete, folded record
        out.append((call.name, "state record, warm", call.run(False)))
    return out


START = """
import time
import coroboree.cli.main  # what a coro process has imported before its store's calls
from coroboree.store import batch_stat
t = time.perf_counter()
ok = batch_stat.available()
print(ok, time.perf_counter() - t)
"""


def batch_stat_start() -> tuple[bool, float]:
    """Whether the compiled batch stat works here and what its first call costs in a new
    process (numba's start, which the status of a store of ``batch_stat.MIN_FILES`` files or
    more pays once on top of its warm time)."""
    done = subprocess.run([sys.executable, "-c", START], capture_output=True, text=True)
    ok, seconds = done.stdout.split()
    return ok == "True", float(seconds)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--jobs", type=int, default=1200, help="pair jobs in the store")
    parser.add_argument("--store", type=Path, help="keep the store here (default: a temp dir)")
    parser.add_argument("--json", type=Path, help="also write every measurement here (JSON)")
    args = parser.parse_args(argv)
    if args.jobs < 1:
        parser.error("--jobs must be at least 1")
    root = args.store or Path(tempfile.mkdtemp(prefix="bench_status_"))
    try:
        built = build(root, args.jobs)
        n_jobs = len(built.specs)
        spec = built.pairs[0]
        table = Store(root).job_dir(spec.kind, spec.key) / "pair.parquet"
        write_s = sum(built.write_s.values())
        print(
            f"store {root}: {len(built.pairs)} pair jobs ({table.stat().st_size} B table each), "
            f"{len(built.sweeps)} sweeps, {len(built.analyses)} analyses; written in "
            + ", ".join(f"{k} {v:.1f} s" for k, v in built.write_s.items())
        )
        print(f"{'call':8s} {'mode':22s} {'seconds':>8s} {'µs/job':>8s}")
        rows = []
        for what, how, seconds in measure(root, built):
            print(f"{what:8s} {how:22s} {seconds:8.3f} {1e6 * seconds / n_jobs:8.0f}")
            rows.append({"call": what, "mode": how, "seconds": seconds})
        compiled, start_s = batch_stat_start()
        print(
            f"the compiled batch stat ({'used' if compiled else 'not available'} from "
            f"{batch_stat.MIN_FILES} files): its start in a new process {start_s:.3f} s"
        )
        if args.json is not None:
            result = {
                "n": len(built.pairs),  # pair jobs
                "pair_jobs": len(built.pairs),
                "sweep_jobs": len(built.sweeps),
                "analysis_jobs": len(built.analyses),
                "jobs": n_jobs,
                "write_s": {**built.write_s, "total": write_s},
                "pairs_written": built.written,  # < pair_jobs: a kept store, write_s not a build
                "calls": rows,
                "batch_stat": {
                    "available": compiled,
                    "min_files": batch_stat.MIN_FILES,
                    "start_s": start_s,
                },
                "sql": SQL,
                "python": platform.python_version(),
                "host": platform.node(),
            }
            args.json.write_text(json.dumps(result, indent=1) + "\n", encoding="utf-8")
    finally:
        if args.store is None:
            shutil.rmtree(root, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
