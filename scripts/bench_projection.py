"""The paper's scale on 16, 64 and 256 workers, from measured task times and overheads.

    python scripts/bench_projection.py --validate
    python scripts/bench_projection.py --reuse-samples --out docs/figures/scale

Reads what ``scripts/bench_scale.py`` measured in the ``--scale`` folder (default
docs/figures/scale, the summaries kept in the repository; or its raw output, bench-out/scale):
``overhead_1k.json``, ``overhead_10k.json``: per-job overhead of store-writing pair jobs;
``dispatch.json``: per-task overhead of evaluation tasks; ``dispatch_serial.json``: the serial
cost per task. It times
samples of the paper's own tasks in this process (``configs/paper.toml``: locomotion
individuals of 3 evaluations × 3 stages × 10 s, filter individuals of 4 episodes × 30 s on a
study robot, pair jobs of the 60 s protocol), and projects each part of the study with the
model of :mod:`coroboree.pipeline.bench.scale_model` (one run after another, a generation waits for
its slowest evaluation). Overheads measured with up to 16 workers are used unchanged beyond 16
(an extrapolation). ``--validate`` also runs two whole paper-scale generations per body on the
local workers (``coro bench generation``'s code) and prints them beside the model's 2-worker
figure. ``--reuse-samples`` takes the task times of ``--scale``'s ``projection.json`` instead
of timing them. The model's check against the runs of cheap pair jobs needs their per-job
times, which only the raw files hold (``--scale`` itself, or ``--raw``, default
bench-out/scale); without them it repeats the check of ``--scale``'s ``projection.json``. Writes ``projection.json``, ``projection.png`` and ``store.png`` into
``--out`` (default bench-out/scale, ignored by git; docs/figures/scale for the docs' figures).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import random
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from coroboree.config import RunnerConfig, load_config
from coroboree.pipeline.backends.dask_client import DASK_BACKENDS, dask_batch
from coroboree.pipeline.bench.scale_model import (
    Chain,
    Overheads,
    Stage,
    chains_seconds,
    efficiency,
    stage_seconds,
)

REPO = Path(__file__).resolve().parents[1]
WORKERS = (2, 16, 64, 256)
MORPHOLOGIES = ("quad", "hex")


def _timed(fn, tasks) -> list[float]:
    fn(tasks[0])  # compile and build the model once
    out = []
    for t in tasks:
        start = time.perf_counter()
        fn(t)
        out.append(time.perf_counter() - start)
    return out


def task_samples(n: int, legacy: Path) -> dict[str, list[float]]:
    """Seconds per task of the paper's parts, ``n`` tasks each, on one core of this machine."""
    from coroboree.method.evolution.problems import (
        entrainment_problem,
        evaluate_entrainment,
        evaluate_locomotion,
        locomotion_problem,
    )
    from coroboree.pipeline.robotsets import study_robots
    from coroboree.robot.morphology import get_morphology
    from coroboree.store.store import Store

    paper = load_config("paper")
    rng = np.random.default_rng(7)
    out: dict[str, list[float]] = {}
    with tempfile.TemporaryDirectory() as tmp:
        robots = study_robots(Store(Path(tmp) / "store"), legacy, kept_only=False)
    for morph in MORPHOLOGIES:
        layout = get_morphology(morph)
        problem = locomotion_problem(morph, paper.evolution, 11, body=paper.body(morph))
        X = rng.integers(1, 11, (n, layout.genotype_length))
        out[f"locomotion {morph}"] = _timed(evaluate_locomotion, problem.tasks(X, 1))
        robot = next(r for r in robots if r.morphology == morph)
        filters = entrainment_problem(
            morph, robot.cpg_body, 40.0, paper.filter_evolution, 11, body=paper.body(morph)
        )
        F = rng.integers(1, 11, (n, layout.filter_genes))
        out[f"filters {morph}"] = _timed(evaluate_entrainment, filters.tasks(F, 60))
    out["pairs"] = pair_sample(n, legacy)
    return out


def pair_sample(n: int, legacy: Path) -> list[float]:
    """Seconds per pair job of the 60 s protocol (compute only), ``n`` random study pairs."""
    from coroboree.api.pairs import record_free
    from coroboree.config import config_from_dict
    from coroboree.pipeline import plan
    from coroboree.pipeline.social.pairs import compute_pair
    from coroboree.store.store import Store

    cfg = config_from_dict(
        {"name": "projection", "robots": {"source": "study", "legacy_path": str(legacy)}}
    )
    with tempfile.TemporaryDirectory() as tmp:
        store = Store(Path(tmp) / "store")
        free = record_free(cfg, store)
        specs = plan.pair_specs(cfg, free.free, 10.0)
        chosen = random.Random(0).sample(specs, min(n, len(specs)))
        return _timed(lambda p: compute_pair(p.spec, store), chosen)


def stages(samples: dict[str, list[float]]) -> list[Stage]:
    """The paper's study (configs/paper.toml) as barrier-bounded batches of measured tasks."""
    paper = load_config("paper")
    evo, filt = paper.evolution, paper.filter_evolution
    out = []
    for morph in MORPHOLOGIES:
        loco = tuple(samples[f"locomotion {morph}"])
        out.append(Stage(f"locomotion {morph}", evo.runs * evo.generations, evo.population, loco))
        scale = evo.final_evaluations / evo.evaluations  # re-evaluation: 15 evaluations each
        out.append(
            Stage(
                f"re-evaluation {morph}", evo.runs, evo.population, tuple(scale * t for t in loco)
            )
        )
        out.append(
            Stage(
                f"filters {morph}",
                evo.runs * 4 * filt.generations,
                filt.population,
                tuple(samples[f"filters {morph}"]),
            )
        )
    pairs = tuple(samples["pairs"])
    out.append(Stage("pairs (930 per Γ)", len(paper.protocol.gammas), 930, pairs, jobs=True))
    return out


def engine_chains(samples: dict[str, list[float]]) -> list[Chain]:
    """The paper's evolution as the engine runs it: every run side by side, each its
    generations, then its re-evaluation, then its four filter evolutions side by side."""
    paper = load_config("paper")
    evo, filt = paper.evolution, paper.filter_evolution
    scale = evo.final_evaluations / evo.evaluations
    out = []
    for morph in MORPHOLOGIES:
        loco = tuple(samples[f"locomotion {morph}"])
        filters = tuple(
            Chain(
                f"filter {morph} {i}",
                filt.generations,
                filt.population,
                tuple(samples[f"filters {morph}"]),
            )
            for i in range(4)
        )
        reeval = Chain(
            f"re-evaluation {morph}", 1, evo.population, tuple(scale * t for t in loco), filters
        )
        out += [
            Chain(f"locomotion {morph} run {r}", evo.generations, evo.population, loco, (reeval,))
            for r in range(1, evo.runs + 1)
        ]
    return out


def engine_seconds(
    samples: dict[str, list[float]], backend: str, workers: int, costs: Overheads
) -> tuple[float, float, float]:
    """The paper's study on the engine: the evolution's chains side by side, then every Γ's
    pairs from one pool (one batch: the free runs end before any pair is known). Returns the
    evolution's and the pairs' wall seconds and the evolution's busy share."""
    paper = load_config("paper")
    evolution, share = chains_seconds(engine_chains(samples), workers, costs)
    n = 930 * len(paper.protocol.gammas)
    pairs = batched(Stage("pairs", 1, n, tuple(samples["pairs"]), jobs=True), backend, workers)
    return evolution, stage_seconds(pairs, workers, costs), share


def batched(stage: Stage, backend: str, workers: int) -> Stage:
    """``stage`` with as many jobs per task as ``run_jobs`` puts in one on ``backend`` with
    ``workers`` (``dask_batch``; one elsewhere, and for evaluations)."""
    if not stage.jobs or backend not in DASK_BACKENDS:
        return stage
    runner = RunnerConfig(backend=backend, workers=workers)
    return dataclasses.replace(stage, per_task=dask_batch(stage.tasks, runner))


def _by_workers(rows: list[dict], backend: str, key: str) -> dict[int, float]:
    return {r["workers"]: r[key] for r in rows if r["backend"] == backend}


def _at(table: dict[int, float], workers: int) -> float:
    """The value measured at ``workers``, else at the largest measured count below it."""
    below = [w for w in table if w <= workers]
    return table[max(below)] if below else table[min(table)]


def _read(scale: Path, name: str) -> dict:
    return json.loads((scale / name).read_text())


def store_seconds(scale: Path) -> float:
    """The store's cost of one pair job (status check, atomic write, done-record, and the
    runner's own loop): the sequential run's wall beyond its jobs' compute, per job."""
    runs = _read(scale, "overhead_1k.json")["runs"]
    (seq,) = [r for r in runs if r["backend"] == "sequential"]
    return max(0.0, seq["per_job_overhead_s"])


def overheads(scale: Path) -> dict[str, dict[int, Overheads]]:
    """Per backend and worker count the model's costs: the dispatch latency and the
    machinery's CPU per task, from idle-waiting tasks at that worker count; the serial time per
    task, from zero-length tasks; the store's cost, from the sequential run. None of them comes
    from the runs of pair jobs the model is checked on."""
    tasks = _read(scale, "dispatch.json")["runs"]
    serial = _read(scale, "dispatch_serial.json")["runs"]
    store = store_seconds(scale)
    out: dict[str, dict[int, Overheads]] = {}
    for backend in ("loky", "dask", "slurm"):
        latency = _by_workers(tasks, backend, "per_task_overhead_s")
        cpu = _by_workers(tasks, backend, "cpu_per_task_s")
        ser = _by_workers(serial, backend, "wall_per_task_s")
        if not (latency and ser):
            continue
        counts = (2,) if backend == "loky" else WORKERS
        out[backend] = {
            w: Overheads(max(0.0, _at(latency, w)), _at(cpu, w), store, _at(ser, w)) for w in counts
        }
    return out


def check(
    scale: Path, costs: dict[str, dict[int, Overheads]], raw: Path | None = None
) -> tuple[list[dict], bool]:
    """The model's wall time of each measured run of cheap pair jobs (bench_scale.py overhead)
    on this machine's cores, against the measured wall. A run of a summary (no per-job times)
    takes them from the same run in ``raw``'s file of that name, else has the row that
    ``scale``'s projection.json stored for it (then the second value is True)."""
    stored = {}
    if (scale / "projection.json").exists():
        rows = _read(scale, "projection.json").get("check", [])
        stored = {(r["backend"], r["workers"], r["jobs"]): r for r in rows}
    out, reused = [], False
    for name in ("overhead_1k.json", "overhead_10k.json"):
        if not (scale / name).exists():
            continue
        data = _read(scale, name)
        for run in data["runs"]:
            backend, w = run["backend"], run["workers"]
            if backend not in costs:
                continue
            compute = run.get("compute_s") or _per_job(raw, name, run)
            if compute is None:
                if (backend, w, data["jobs"]) in stored:
                    out.append(stored[backend, w, data["jobs"]])
                    reused = True
                continue
            # the run's own jobs' compute (CPU seconds where they ran), in their order
            stage = Stage("check", 1, data["jobs"], tuple(compute), jobs=True)
            stage = batched(stage, backend, w)
            measured = costs[backend]
            c = measured[max((k for k in measured if k <= w), default=min(measured))]
            model = stage_seconds(stage, w, c, cores=data["cores"], draws=1)
            out.append(
                {
                    "backend": backend,
                    "workers": w,
                    "jobs": data["jobs"],
                    "measured_s": run["wall_s"],
                    "model_s": model,
                    "ratio": model / run["wall_s"],
                }
            )
    return out, reused


def _per_job(raw: Path | None, name: str, run: dict) -> list[float] | None:
    """The per-job compute of a summary's ``run`` from the raw file it was made from."""
    if raw is None or not (raw / name).exists():
        return None
    for r in _read(raw, name)["runs"]:
        same = all(r.get(k) == run[k] for k in ("backend", "workers", "jobs", "wall_s"))
        if same and "compute_s" in r:
            return r["compute_s"]
    return None


def _wall_ms(row: dict, cores: int) -> float:
    """A pair-job run's wall overhead per job, ms (derived for files written before the field)."""
    if "wall_overhead_per_job_s" in row:
        return 1e3 * row["wall_overhead_per_job_s"]
    return 1e3 * row["per_job_overhead_s"] / min(row["workers"], cores)


def _marker(tag: str) -> str:
    return "x" if "loud" in tag else "^" if "one per task" in tag else "s"


def figure(scale: Path, table: dict, out: Path) -> None:
    """Three panels: dispatch latency per task, pair jobs' wall overhead, the projection."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (a, b, c) = plt.subplots(1, 3, figsize=(15, 4.4))
    colours = {"loky": "C0", "dask": "C1", "slurm": "C2"}
    for name, style, tag in (
        ("dispatch_joblib.json", ":", "via joblib"),
        ("dispatch_loud.json", "--", "loud timers"),
        ("dispatch_tick200ms.json", "-.", "tick 200 ms"),
        ("dispatch.json", "-", ""),
    ):
        if not (scale / name).exists():
            continue
        rows = _read(scale, name)["runs"]
        for backend, colour in colours.items():
            pts = sorted(
                (r["workers"], 1e3 * r["per_task_overhead_s"])
                for r in rows
                if r["backend"] == backend
            )
            if pts and not (tag and backend == "loky"):
                a.plot(
                    *zip(*pts, strict=True),
                    ls=style,
                    marker="o",
                    color=colour,
                    label=f"{backend} {tag}".strip(),
                )
    a.set(
        xscale="log",
        yscale="log",
        xlabel="workers (on 2 cores)",
        ylabel="ms of a worker per task",
        title="Dispatch: 50 ms idle-waiting tasks",
    )
    a.set_xscale("log", base=2)
    a.legend(fontsize=7)
    for name, style, tag in (
        ("overhead_1k_joblib.json", ":", "1,000 jobs via joblib"),
        ("overhead_1k_loud.json", "--", "1,000 jobs, loud timers"),
        ("overhead_1k_one_per_task.json", "-.", "1,000 jobs, one per task"),
        ("overhead_1k.json", "-", "1,000 jobs"),
        ("overhead_10k_loud.json", "none", "10,000 jobs, loud timers"),
        ("overhead_10k_one_per_task.json", "none", "10,000 jobs, one per task"),
        ("overhead_10k.json", "none", "10,000 jobs"),
    ):
        if not (scale / name).exists():
            continue
        data = _read(scale, name)
        for backend, colour in colours.items():
            pts = sorted(
                (r["workers"], _wall_ms(r, data["cores"]))
                for r in data["runs"]
                if r["backend"] == backend
            )
            if pts:
                b.plot(
                    *zip(*pts, strict=True),
                    ls=style,
                    marker=_marker(tag) if style == "none" else "o",
                    ms=9 if style == "none" else 5,
                    color=colour,
                    label=f"{backend}, {tag}",
                )
    b.axhline(10, color="grey", lw=0.8, ls="--")
    b.set_ylim(0, 240)  # room for the legend above the points
    b.set_xscale("log", base=2)
    b.set(
        xlabel="workers (on 2 cores)",
        ylabel="wall ms per job beyond its compute",
        title="Cheap pair jobs (10 s protocol), store writes included",
    )
    b.legend(fontsize=7)
    for backend in ("dask", "slurm"):
        hours = table.get(backend)
        if hours:
            ws = sorted(int(w) for w in hours)
            c.plot(
                ws,
                [hours[str(w)]["total_h"] for w in ws],
                marker="o",
                color=colours[backend],
                label=f"{backend}: model",
            )
    ideal = table.get("dask") or table.get("slurm")
    if ideal:
        ws = sorted(int(w) for w in ideal)
        c.plot(
            ws,
            [ideal[str(w)]["useful_h"] for w in ws],
            ls="--",
            color="grey",
            label="no overhead, no barrier",
        )
    c.set_xscale("log", base=2)
    c.set_yscale("log")
    c.set(
        xlabel="workers (one core each)", ylabel="wall hours", title="The paper's study, projected"
    )
    c.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out, dpi=120)


def store_figure(scale: Path, out: Path) -> list[dict]:
    """µs per job of each store-wide call against the number of jobs (``status_*.json`` of
    scripts/bench_status.py), warm and cold state record; returns the rows drawn."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    runs = sorted(
        (json.loads(p.read_text()) for p in scale.glob("status_*.json")), key=lambda d: d["jobs"]
    )
    if not runs:
        return []
    rows = [
        {"jobs": d["jobs"], **c, "us_per_job": 1e6 * c["seconds"] / d["jobs"]}
        for d in runs
        for c in d["calls"]
    ]
    rows += [
        {
            "jobs": d["jobs"],
            "call": "write",
            "mode": "Store.write_job (pairs)",
            "seconds": d["write_s"]["pairs"],
            "us_per_job": 1e6 * d["write_s"]["pairs"] / d["n"],
        }
        for d in runs
        if d.get("pairs_written", d["n"]) == d["n"]  # a kept store's run wrote nothing
    ]
    fig, ax = plt.subplots(figsize=(7.5, 4.4))
    calls = ["summary", "status", "sql", "gc", "report", "write"]
    for call, mode in sorted({(r["call"], r["mode"]) for r in rows}):
        if "verify" in mode:
            continue
        pts = sorted(
            (r["jobs"], r["us_per_job"]) for r in rows if (r["call"], r["mode"]) == (call, mode)
        )
        warm = "warm" in mode or call == "write"
        folding = "folding" in mode
        ax.plot(
            *zip(*pts, strict=True),
            marker="o" if warm else ("^" if folding else "x"),
            ls="-" if warm else ("--" if folding else ":"),
            color=f"C{calls.index(call)}",
            label=f"{call}, {mode}",
        )
    ax.set(
        xscale="log",
        yscale="log",
        xlabel="done jobs in the store",
        ylabel="µs per job (flat = linear growth)",
        title="The store's calls at 1k, 10k, 100k jobs",
    )
    ax.legend(fontsize=6.5, ncol=2)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    return rows


def validate(samples: dict[str, list[float]]) -> dict[str, list[float]]:
    """Two whole paper-scale generations per body on 2 loky workers, timed."""
    from coroboree.pipeline.bench.evolution import bench_generations

    paper = load_config("paper")
    out = {}
    for morph in MORPHOLOGIES:
        g = bench_generations(morph, paper.evolution, RunnerConfig(workers=2), 2, paper.body(morph))
        out[morph] = list(g.seconds)
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--scale",
        type=Path,
        default=REPO / "docs" / "figures" / "scale",
        help="bench_scale.py's measurements (default: docs/figures/scale)",
    )
    parser.add_argument(
        "--raw",
        type=Path,
        default=REPO / "bench-out" / "scale",
        help="bench_scale.py's raw files, for the per-job times (default: bench-out/scale)",
    )
    parser.add_argument(
        "--out",
        type=Path,
        default=REPO / "bench-out" / "scale",
        help="where to write projection.json and the figures (default: bench-out/scale)",
    )
    parser.add_argument("--samples", type=int, default=40, help="tasks timed per part")
    parser.add_argument("--legacy", type=Path, default=REPO.parent / "shared" / "legacy")
    parser.add_argument("--validate", action="store_true")
    parser.add_argument(
        "--reuse-samples",
        action="store_true",
        help="the task times of the projection.json in --scale",
    )
    args = parser.parse_args(argv)
    costs = overheads(args.scale)
    t = time.perf_counter()
    if args.reuse_samples:
        samples = json.loads((args.scale / "projection.json").read_text())["samples"]
    else:
        samples = task_samples(args.samples, args.legacy)
    print(f"task samples timed in {time.perf_counter() - t:.0f} s (one core):")
    for name, s in samples.items():
        print(f"  {name:20s} mean {np.mean(s):6.3f} s, max {np.max(s):6.3f} s ({len(s)} tasks)")
    parts = stages(samples)
    table: dict[str, dict[str, dict]] = {}
    for backend, per_w in costs.items():
        table[backend] = {}
        for w, c in per_w.items():
            here = [batched(s, backend, w) for s in parts]
            secs = {s.name: stage_seconds(s, w, c) for s in here}
            useful = sum(float(np.mean(s.sample)) * s.tasks * s.batches for s in here) / w
            evolution, pairs, share = engine_seconds(samples, backend, w, c)
            table[backend][str(w)] = {
                "overheads": vars(c),
                "hours": {k: v / 3600 for k, v in secs.items()},
                "efficiency": {s.name: efficiency(s, w, c) for s in here},
                "total_h": sum(secs.values()) / 3600,
                "useful_h": useful / 3600,
                "engine": {
                    "evolution_h": evolution / 3600,
                    "pairs_h": pairs / 3600,
                    "total_h": (evolution + pairs) / 3600,
                    "evolution_busy_share": share,
                },
            }
    print(
        f"\n{'backend':8s} {'workers':>7s} {'stage by stage h':>16s} {'engine h':>8s} "
        f"{'no-overhead h':>14s} {'engine/ideal':>12s} {'loco gen s (quad/hex)':>22s} "
        f"{'sweep min':>9s}"
    )
    paper = load_config("paper")
    gens = paper.evolution.runs * paper.evolution.generations
    for backend, per_w in table.items():
        for w, row in per_w.items():
            h = row["hours"]
            gq = 3600 * h["locomotion quad"] / gens
            gh = 3600 * h["locomotion hex"] / gens
            sweep = 60 * h["pairs (930 per Γ)"] / len(paper.protocol.gammas)
            eng = row["engine"]["total_h"]
            print(
                f"{backend:8s} {w:>7s} {row['total_h']:16.2f} {eng:8.2f} {row['useful_h']:14.2f} "
                f"{eng / row['useful_h']:12.2f} {gq:10.1f} / {gh:<9.1f} {sweep:9.2f}"
            )
    checked, reused = check(args.scale, costs, args.raw)
    print("\nthe model against measured runs of cheap pair jobs on this machine:")
    if reused:
        print(f"  (as stored in {args.scale / 'projection.json'}: no per-job times in {args.raw})")
    for row in checked:
        print(
            f"  {row['backend']}:{row['workers']:<3d} {row['jobs']:>6,d} jobs: measured "
            f"{row['measured_s']:7.1f} s, model {row['model_s']:7.1f} s, ratio {row['ratio']:.2f}"
        )
    result = {"samples": samples, "projection": table, "check": checked}
    if args.validate:
        measured = validate(samples)
        result["validation"] = measured
        loky = table.get("loky", {}).get("2")
        for morph in MORPHOLOGIES:
            model = 3600 * loky["hours"][f"locomotion {morph}"] / gens if loky else float("nan")
            print(
                f"validation {morph}: measured generations {measured[morph]} s on 2 loky "
                f"workers; model {model:.1f} s"
            )
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "projection.json").write_text(json.dumps(result, indent=1) + "\n")
    figure(args.scale, table, args.out / "projection.png")
    result["store"] = store_figure(args.scale, args.out / "store.png")
    print(f"wrote {args.out / 'projection.json'}, projection.png and store.png")
    return 0


if __name__ == "__main__":
    sys.exit(main())
