"""Time ``coro status`` on a synthetic store: with and without the store's state record.

    python scripts/bench_status.py [--jobs 1200] [--store DIR]

Builds a store of ``--jobs`` pair jobs (one PAIRS row each, as ``coro pairs`` writes them),
then times ``Store.summary()`` (``coro status``) and the status of every job's spec
(``coro status CONFIG``), each on a fresh ``Store`` as a new ``coro`` process would be:

- verify: every table re-hashed, the state record ignored (``--verify``; how every call
  worked before the record);
- state record, cold: the first call without a record (it hashes and writes one);
- state record, warm: the next call (it compares os.stat with the record).

"cold" means no state record, not a cold OS file cache: the files were just written. A store
written by ``write_job`` has its record from the start; a cold one is, say, a copied store.
``--store DIR`` keeps the store (and reuses it when it already holds the jobs).
"""

from __future__ import annotations

import argparse
import dataclasses
import random
import shutil
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

from coroboree.method.social import ProtocolParams
from coroboree.store import schemas
from coroboree.store.store import JobSpec, Store, job_spec

LIMBS = {"quad": 4, "hex": 6}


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


def build(root: Path, n_jobs: int) -> list[JobSpec]:
    """``n_jobs`` pair jobs over 36 robots, Γ = 5, 10, 15, ...; returns their specs."""
    rng = random.Random(1)
    robots = [f"quad_{i:02d}" for i in range(18)] + [f"hex_{i:02d}" for i in range(18)]
    pairs = [(t, lr) for t in robots for lr in robots if t != lr]
    store = Store(root)
    specs = []
    for i in range(n_jobs):
        teacher, learner = pairs[i % len(pairs)]
        gamma = 5.0 * (1 + i // len(pairs))
        protocol = dataclasses.asdict(ProtocolParams(gamma=gamma))
        params = {
            "teacher_id": teacher,
            "learner_id": learner,
            "protocol": protocol,
            "d_window": "learned",
            "stage_seed": None,
            "teacher_signal": {"rule": "as-recorded"},
        }
        inputs = {"teacher": f"{i:064x}", "learner": f"{i + 1:064x}"}
        spec = job_spec(schemas.PAIR, params, inputs)
        specs.append(spec)
        if store.status(spec) != "done":
            row = pair_row(rng, teacher, learner, gamma)
            store.write_job(spec, {"pair": schemas.table_from_rows([row], schemas.PAIRS)})
    return specs


def timed(fn: Callable[[], object]) -> float:
    start = time.perf_counter()
    fn()
    return time.perf_counter() - start


def measure(root: Path, specs: list[JobSpec]) -> list[tuple[str, str, float]]:
    """(what, how, seconds) of summary and of every spec's status, in each mode."""

    def summary(verify: bool) -> float:
        return timed(lambda: Store(root).summary(verify))

    def status(verify: bool) -> float:
        st = Store(root)
        return timed(lambda: [st.status(s, verify) for s in specs])

    def forget() -> None:
        shutil.rmtree(root / "state", ignore_errors=True)

    out = []
    for what, fn in (("summary", summary), ("status", status)):
        forget()
        out.append((what, "verify, 1st call", fn(True)))
        out.append((what, "verify, 2nd call", fn(True)))
        forget()
        out.append((what, "state record, cold", fn(False)))
        out.append((what, "state record, warm", fn(False)))
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--jobs", type=int, default=1200, help="pair jobs in the store")
    parser.add_argument("--store", type=Path, help="keep the store here (default: a temp dir)")
    args = parser.parse_args(argv)
    root = args.store or Path(tempfile.mkdtemp(prefix="bench_status_"))
    try:
        start = time.perf_counter()
        specs = build(root, args.jobs)
        table = Store(root).job_dir(specs[0].kind, specs[0].key) / "pair.parquet"
        print(
            f"store {root}: {len(specs)} pair jobs ({table.stat().st_size} B table each), "
            f"ready in {time.perf_counter() - start:.1f} s"
        )
        counts = Store(root).summary(verify=True)
        assert counts[0]["done"] == len(specs) and counts[0]["corrupt"] == 0, counts
        print(f"{'call':8s} {'mode':20s} {'seconds':>8s} {'µs/job':>8s}")
        for what, how, seconds in measure(root, specs):
            print(f"{what:8s} {how:20s} {seconds:8.3f} {1e6 * seconds / len(specs):8.0f}")
    finally:
        if args.store is None:
            shutil.rmtree(root, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
