"""What the CLI calls: each function takes plain arguments and a store."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from coroboree import analysis, schemas
from coroboree.errors import CoroError
from coroboree.legacy import LegacyRobot, LegacySweep, load_robots, load_sweeps
from coroboree.store import JobRecord, JobSpec, Store

LEGACY_ROBOTS = "legacy-robots"
LEGACY_PAIRS = "legacy-pairs"
PAIR_KINDS = (LEGACY_PAIRS, "pair-sweep")


@dataclass(frozen=True)
class ImportResult:
    """Which jobs an import wrote and which it found done already."""

    robots_key: str
    n_robots: int
    sweeps: tuple[tuple[float, str], ...]
    written: tuple[str, ...]
    skipped: tuple[str, ...]


def _robot_rows(robots: list[LegacyRobot]) -> list[dict[str, Any]]:
    return [
        {
            "robot_id": r.robot_id,
            "morphology": r.morphology,
            "origin": "legacy",
            "source": r.source,
            "run": r.run,
            "objective": None,
            "cpg_body": list(r.cpg_body),
            "filter": list(r.filter),
            "base_period": r.base_period,
            "base_period_unit": r.base_period_unit,
        }
        for r in robots
    ]


def _pair_rows(sweep: LegacySweep, morph: dict[str, str]) -> list[dict[str, Any]]:
    rows = []
    ids = sweep.robot_ids
    for ti, teacher in enumerate(ids):
        for li, learner in enumerate(ids):
            if ti == li:
                continue
            row: dict[str, Any] = {
                "teacher": teacher,
                "learner": learner,
                "teacher_morphology": morph[teacher],
                "learner_morphology": morph[learner],
                "gamma": sweep.gamma,
            }
            for column, matrix in sweep.matrices.items():
                row[column] = matrix[ti][li]
            row["status"] = "learned" if row.get("d_learn_free") is not None else "no_delays"
            rows.append(row)
    return rows


def legacy_robots_spec(digests: dict[str, str]) -> JobSpec:
    return JobSpec(LEGACY_ROBOTS, {"files": dict(sorted(digests.items()))})


def legacy_pairs_spec(sweep: LegacySweep, robots_key: str) -> JobSpec:
    return JobSpec(
        LEGACY_PAIRS,
        {
            "gamma": sweep.gamma,
            "sweep": sweep.sweep_number,
            "files": dict(sorted(sweep.digests.items())),
        },
        inputs={"robots": robots_key},
    )


def import_legacy(path: Path, store: Store) -> ImportResult:
    """Import the study's published robots and pair sweeps; does no work when already done."""
    robots, digests = load_robots(path)
    sweeps = load_sweeps(path, robots)
    robots_spec = legacy_robots_spec(digests)
    jobs: list[tuple[JobSpec, Any]] = [
        (robots_spec, lambda: schemas.table_from_rows(_robot_rows(robots), schemas.ROBOTS))
    ]
    morph = {r.robot_id: r.morphology for r in robots}
    sweep_keys = []
    for sweep in sweeps:
        spec = legacy_pairs_spec(sweep, robots_spec.key)
        sweep_keys.append((sweep.gamma, spec.key))
        jobs.append(
            (spec, lambda s=sweep: schemas.table_from_rows(_pair_rows(s, morph), schemas.PAIRS))
        )
    # Build every table before writing any, so a failure leaves the store as it was.
    todo = [(spec, build) for spec, build in jobs if store.status(spec) != "done"]
    built = [(spec, build()) for spec, build in todo]
    written = []
    for spec, table in built:
        name = "robots" if spec.kind == LEGACY_ROBOTS else "pairs"
        store.write_job(spec, {name: table}, info={"source": str(path)})
        written.append(spec.key)
    skipped = tuple(spec.key for spec, _ in jobs if spec.key not in written)
    return ImportResult(robots_spec.key, len(robots), tuple(sweep_keys), tuple(written), skipped)


def pair_sweeps(store: Store) -> list[tuple[JobRecord, pd.DataFrame]]:
    """Every pair sweep table in the store, with its job record."""
    out = []
    for kind in PAIR_KINDS:
        for rec in store.iter_records(kind):
            table = store.read_table(rec, "pairs", schemas.PAIRS)
            out.append((rec, table.to_pandas()))
    return out


@dataclass(frozen=True)
class SweepStats:
    """The statistics of one sweep and the job they came from."""

    kind: str
    key: str
    stats: dict[str, Any]


def analyze(store: Store) -> list[SweepStats]:
    """METHOD §7's statistics for every pair sweep in the store, ordered by kind and Γ."""
    sweeps = pair_sweeps(store)
    if not sweeps:
        raise CoroError(
            f"no pair sweeps in the store {store.root} (run 'coro import-legacy' or 'coro pairs')"
        )
    results = [SweepStats(rec.kind, rec.key, analysis.sweep_statistics(df)) for rec, df in sweeps]
    return sorted(results, key=lambda r: (r.kind, r.stats["gamma"], r.key))


# --- record-free and pairs ------------------------------------------------------------


@dataclass(frozen=True)
class FreeRunsResult:
    """The free runs of a robot set: robots, their record-free keys and summaries."""

    robots: tuple[Any, ...]
    keys: dict[str, str]
    summaries: dict[str, dict[str, Any]]
    report: Any

    @property
    def kept(self) -> list[Any]:
        return [
            r
            for r in self.robots
            if r.robot_id in self.summaries and not self.summaries[r.robot_id]["dragger"]
        ]

    @property
    def draggers(self) -> list[Any]:
        return [
            r
            for r in self.robots
            if r.robot_id in self.summaries and self.summaries[r.robot_id]["dragger"]
        ]


def robot_set(cfg: Any, store: Store, source: str | None = None) -> list[Any]:
    """The robots a config's sweep uses: 'legacy', 'evolved', or comma-separated robot ids."""
    from coroboree.robots import find_robot, robots_in_store

    source = source or cfg.robots.source
    if source == "legacy":
        robots = robots_in_store(store, (LEGACY_ROBOTS,))
        if not robots:
            import_legacy(Path(cfg.robots.legacy_path), store)
            robots = robots_in_store(store, (LEGACY_ROBOTS,))
        return robots
    if source == "evolved":
        robots = robots_in_store(store, ("robots",))
        if not robots:
            raise CoroError(
                f"no evolved robots in the store {store.root} (run 'coro evolve', 'coro select' and 'coro filter-evolve')"
            )
        return robots
    ids = [s.strip() for s in source.split(",") if s.strip()]
    if len(ids) < 2:
        raise CoroError(
            f"--robots needs 'legacy', 'evolved' or at least two robot ids, got {source!r}"
        )
    if len(set(ids)) != len(ids):
        raise CoroError(f"--robots lists a robot twice: {source!r}")
    legacy = Path(cfg.robots.legacy_path)
    if not robots_in_store(store, (LEGACY_ROBOTS,)) and legacy.is_dir():
        import_legacy(legacy, store)  # the study's robots are a pure import: make them available
    return [find_robot(store, i) for i in ids]


def record_free(
    cfg: Any, store: Store, source: str | None = None, progress: bool = True
) -> FreeRunsResult:
    """Run (or find) every robot's free run; draggers are flagged."""
    from coroboree.freerun import FreeRunSettings, compute_free, free_spec, load_free
    from coroboree.jobs import Job, run_jobs

    robots = robot_set(cfg, store, source)
    settings = FreeRunSettings(seconds=cfg.protocol.seconds, drive=cfg.protocol.drive)
    specs = {r.robot_id: free_spec(r, settings, cfg.bodies) for r in robots}
    jobs = [
        Job(specs[r.robot_id], compute_free, (specs[r.robot_id], cfg.bodies), r.robot_id)
        for r in robots
    ]
    report = run_jobs(store, jobs, cfg.runner, "record-free", retry_failed=True, progress=progress)
    summaries = {}
    for r in robots:
        rec = store.record(specs[r.robot_id].kind, specs[r.robot_id].key)
        if rec is not None:
            summaries[r.robot_id] = load_free(store, rec).summary
    return FreeRunsResult(tuple(robots), {k: s.key for k, s in specs.items()}, summaries, report)


def protocol_for(cfg: Any, gamma: float) -> Any:
    from coroboree.social import ProtocolParams

    p = cfg.protocol
    try:
        return ProtocolParams(
            n_frames=p.n_frames, gamma=gamma, homeostasis=p.homeostasis, drive=p.drive
        )
    except ValueError as exc:
        raise CoroError(str(exc)) from None


@dataclass(frozen=True)
class PairsResult:
    """What `coro pairs` did: the free runs, per Γ the pair report and the sweep key (None if incomplete)."""

    free: FreeRunsResult
    sweeps: tuple[tuple[float, Any, str | None], ...]

    @property
    def ok(self) -> bool:
        return self.free.report.ok and all(rep.ok for _, rep, _ in self.sweeps)


def pair_jobs(cfg: Any, store: Store, free: FreeRunsResult, gamma: float) -> list[Any]:
    from coroboree.jobs import Job
    from coroboree.pairs import compute_pair, pair_spec

    protocol = protocol_for(cfg, gamma)
    kept = free.kept
    root = str(store.root.resolve())
    jobs = []
    for t in kept:
        for learner in kept:
            if t.robot_id == learner.robot_id:
                continue
            spec = pair_spec(
                t.robot_id,
                free.keys[t.robot_id],
                learner.robot_id,
                free.keys[learner.robot_id],
                protocol,
                cfg.protocol.d_window,
            )
            jobs.append(
                Job(
                    spec,
                    compute_pair,
                    (root, spec, cfg.bodies),
                    f"{t.robot_id}->{learner.robot_id}",
                )
            )
    return jobs


def run_pairs(
    cfg: Any,
    store: Store,
    gammas: tuple[float, ...] | None = None,
    source: str | None = None,
    resume: bool = False,
    progress: bool = True,
) -> PairsResult:
    """The all-pairs sweep for each Γ; skips done pairs, retries failed ones only with ``resume``."""
    from coroboree.jobs import Job, run_jobs
    from coroboree.pairs import compute_sweep, sweep_spec

    gammas = tuple(gammas or cfg.protocol.gammas)
    for g in gammas:
        if not g > 0:
            raise CoroError(f"Γ must be positive, got {g}")
    free = record_free(cfg, store, source, progress)
    if len(free.kept) < 2:
        raise CoroError(
            f"fewer than two robots step (mean input > 0.5): {len(free.kept)} of {len(free.robots)}"
        )
    out = []
    for gamma in gammas:
        jobs = pair_jobs(cfg, store, free, gamma)
        rep = run_jobs(
            store, jobs, cfg.runner, f"pairs Γ={gamma:g}", retry_failed=resume, progress=progress
        )
        sweep_key = None
        if rep.ok:
            settings = {
                "protocol": jobs[0].spec.params["protocol"],
                "d_window": cfg.protocol.d_window,
            }
            spec = sweep_spec(gamma, [j.spec.key for j in jobs], settings)
            root = str(store.root.resolve())
            run_jobs(
                store,
                [Job(spec, compute_sweep, (root, spec), f"sweep Γ={gamma:g}")],
                cfg.runner,
                "sweep",
                progress=False,
            )
            if store.status(spec) == "done":
                sweep_key = spec.key
        out.append((gamma, rep, sweep_key))
    return PairsResult(free, tuple(out))


@dataclass(frozen=True)
class LearnResult:
    row: dict[str, Any]
    traces: dict[str, Any]
    pair_key: str


def learn_pair(cfg: Any, store: Store, teacher: str, learner: str, gamma: float) -> LearnResult:
    """One pair in this process; its row and traces are stored (pair and pair-trace jobs)."""
    from coroboree import schemas
    from coroboree.pairs import TRACE_KIND, pair_spec, simulate_pair, trace_table

    if not gamma > 0:
        raise CoroError(f"Γ must be positive, got {gamma}")
    if teacher == learner:
        raise CoroError(f"the teacher and the learner are the same robot ({teacher})")
    free = record_free(cfg, store, f"{teacher},{learner}", progress=False)
    if not free.report.ok:
        label, _, err = (free.report.failed + free.report.skipped_failed)[0]
        raise CoroError(f"the free run of {label} failed: {err}")
    t_id, l_id = (r.robot_id for r in free.robots)
    spec = pair_spec(
        t_id,
        free.keys[t_id],
        l_id,
        free.keys[l_id],
        protocol_for(cfg, gamma),
        cfg.protocol.d_window,
    )
    row, traces = simulate_pair(store, spec, cfg.bodies)
    if store.status(spec) != "done":
        store.write_job(
            spec,
            {"pair": schemas.table_from_rows([row], schemas.PAIRS)},
            info={"label": f"{t_id}->{l_id}"},
        )
    trace_spec = JobSpec(TRACE_KIND, {"pair": spec.key}, inputs={"pair": spec.key})
    if store.status(trace_spec) != "done":
        store.write_job(trace_spec, {"trace": trace_table(traces)})
    return LearnResult(row, traces, spec.key)


# --- status and why -------------------------------------------------------------------


def store_summary(store: Store) -> list[dict[str, Any]]:
    """Per job kind: done, corrupt and failed counts of what the store holds."""
    from coroboree.store import StoreError

    rows = []
    for kind in store.kinds():
        done = corrupt = 0
        base = store.root / "jobs" / kind
        for job in sorted(base.glob("*/*")) if base.is_dir() else []:
            try:
                rec = store.record(kind, job.name)
                if rec is None:
                    corrupt += 1
                else:
                    store.verify(rec)
                    done += 1
            except StoreError:
                corrupt += 1
        rows.append(
            {"kind": kind, "done": done, "corrupt": corrupt, "failed": len(store.failures(kind))}
        )
    return rows


def explain(store: Store, key: str) -> list[dict[str, Any]]:
    """Everything the store knows about jobs whose key starts with ``key``."""
    import json

    if len(key) < 4:
        raise CoroError("give at least 4 characters of the key")
    out = []
    for path in store.find_key(key):
        kind = path.parent.parent.name
        entry: dict[str, Any] = {"kind": kind, "key": path.name, "path": str(path)}
        try:
            entry["ingredients"] = json.loads((path / "key.json").read_text())
        except (OSError, ValueError) as exc:
            entry["ingredients"] = f"unreadable key.json: {exc}"
        spec_status = "done"
        try:
            rec = store.record(kind, path.name)
            if rec is None:
                spec_status = "corrupt (no done-record)"
            else:
                store.verify(rec)
                entry["tables"] = rec.done["tables"]
                entry["info"] = rec.done.get("info", {})
        except Exception as exc:
            spec_status = f"corrupt ({exc})"
        entry["status"] = spec_status
        out.append(entry)
    for kind in store.kinds():
        for rec in store.failures(kind):
            if str(rec.get("key", "")).startswith(key):
                out.append(
                    {
                        "kind": kind,
                        "key": rec["key"],
                        "status": "failed",
                        "error": rec.get("error", ""),
                        "ingredients": rec.get("ingredients"),
                    }
                )
    if not out:
        raise CoroError(f"no job with a key starting {key!r} in the store {store.root}")
    return out


# --- evolution ------------------------------------------------------------------------


class _Bars:
    """One tqdm bar per evolution job: evaluations done, best value per objective."""

    def __init__(self, enabled: bool) -> None:
        self.enabled = enabled
        self.bars: dict[str, Any] = {}

    def __call__(self, label: str, done: int, total: int, best: tuple[float, ...]) -> None:
        if not self.enabled:
            return
        from tqdm import tqdm

        bar = self.bars.get(label)
        if bar is None:
            bar = self.bars[label] = tqdm(
                total=total, desc=label, unit="eval", dynamic_ncols=True, disable=None
            )
        bar.total = total
        bar.n = done
        bar.set_postfix_str("best " + " ".join(f"{b:.3g}" for b in best), refresh=False)
        bar.refresh()

    def close(self) -> None:
        for bar in self.bars.values():
            bar.close()
        self.bars.clear()


@dataclass(frozen=True)
class StageResult:
    """What one in-process stage did: jobs total, already done, run now."""

    stage: str
    total: int
    already_done: int
    ran: int


def _in_process(store: Store, specs: list[JobSpec], compute: Any, stage: str) -> StageResult:
    done = 0
    ran = 0
    for spec in specs:
        if store.status(spec) == "done":
            done += 1
            continue
        try:
            tables = compute(spec)
        except CoroError:
            raise
        except Exception as exc:
            store.record_failure(spec, f"{type(exc).__name__}: {exc}")
            raise CoroError(
                f"{stage} job {spec.key[:12]} failed: {type(exc).__name__}: {exc}"
            ) from exc
        store.write_job(spec, tables, info={"stage": stage})
        store.clear_checkpoints(spec.kind, spec.key)
        ran += 1
    return StageResult(stage, len(specs), done, ran)


def run_evolve(
    cfg: Any, store: Store, resume: bool = False, progress: bool = True
) -> list[StageResult]:
    """Every evolve job of the config, then the final re-evaluation of each."""
    from coroboree import evolution_jobs as ej
    from coroboree.jobs import ordered_runner

    ch = ej.chain(cfg, store)
    bars = _Bars(progress)
    try:
        with ordered_runner(cfg.runner) as runner:
            evo = _in_process(
                store,
                list(ch.evolve),
                lambda s: ej.compute_evolve(store, s, cfg.bodies, runner, resume, bars),
                "evolve",
            )
            bars.close()
            re = _in_process(
                store,
                list(ch.reevaluate),
                lambda s: ej.compute_reevaluate(store, s, cfg.bodies, runner),
                "reevaluate",
            )
    finally:
        bars.close()
    return [evo, re]


def run_select(cfg: Any, store: Store) -> tuple[StageResult, list[dict[str, Any]]]:
    """Eq. 5 on every re-evaluated run; returns the selected robots."""
    from coroboree import evolution_jobs as ej
    from coroboree.jobs import ordered_runner

    ch = ej.chain(cfg, store)
    missing = [s for s in ch.reevaluate if store.status(s) != "done"]
    if missing:
        raise CoroError(
            f"{len(missing)} of {len(ch.reevaluate)} evolution runs are not done: run 'coro evolve' first"
        )
    with ordered_runner(cfg.runner) as runner:
        res = _in_process(
            store,
            list(ch.select),
            lambda s: ej.compute_select(store, s, cfg.bodies, runner),
            "select",
        )
    rows = []
    for s in ch.select:
        rec = store.record(ej.SELECT, s.key)
        rows += store.read_table(rec, "selected", ej.SELECTED).to_pylist()
    return res, rows


def run_filter_evolve(
    cfg: Any, store: Store, resume: bool = False, progress: bool = True
) -> tuple[StageResult, Any]:
    """Filter evolution for every selected robot with a gait, then the evolved robot set."""
    from coroboree import evolution_jobs as ej
    from coroboree.jobs import ordered_runner

    ch = ej.chain(cfg, store)
    if ch.robots is None:
        raise CoroError("not every evolution run has its selection: run 'coro select' first")
    bars = _Bars(progress)
    try:
        with ordered_runner(cfg.runner) as runner:
            res = _in_process(
                store,
                list(ch.filters),
                lambda s: ej.compute_filter(store, s, cfg.bodies, runner, resume, bars),
                "filter-evolve",
            )
    finally:
        bars.close()
    _in_process(store, [ch.robots], lambda s: ej.compute_robots(store, s), "robots")
    return res, ch


def evolved_robots(cfg: Any, store: Store) -> list[Any]:
    """This config's evolved robot set (the robots job of its chain)."""
    from coroboree import evolution_jobs as ej
    from coroboree.robots import robot_from_genes

    ch = ej.chain(cfg, store)
    rec = store.record(ej.ROBOTS, ch.robots.key) if ch.robots is not None else None
    if rec is None:
        raise CoroError(
            f"this config's evolved robots are not in the store {store.root} "
            "(run 'coro evolve', 'coro select' and 'coro filter-evolve', or 'coro run')"
        )
    rows = store.read_table(rec, "robots", schemas.ROBOTS).to_pylist()
    return [
        robot_from_genes(r["robot_id"], r["morphology"], r["cpg_body"], r["filter"], "evolved")
        for r in rows
    ]


# --- the whole pipeline -----------------------------------------------------------------


def pipeline_status(cfg: Any, store: Store) -> list[dict[str, Any]]:
    """Per stage of the config's pipeline: jobs done, missing, failed, corrupt (as far as known)."""
    from coroboree import evolution_jobs as ej
    from coroboree.freerun import FreeRunSettings, free_spec

    def count(stage: str, specs: list[JobSpec], note: str = "") -> dict[str, Any]:
        states = [store.status(s) for s in specs]
        return {
            "stage": stage,
            "jobs": len(specs),
            "done": states.count("done"),
            "missing": states.count("missing"),
            "failed": states.count("failed"),
            "corrupt": states.count("corrupt"),
            "note": note,
        }

    rows = []
    robots = None
    if cfg.robots.source == "evolved":
        ch = ej.chain(cfg, store)
        rows += [
            count("evolve", list(ch.evolve)),
            count("reevaluate", list(ch.reevaluate)),
            count("select", list(ch.select)),
        ]
        known = "" if ch.robots is not None else "known once every run is selected"
        rows.append(count("filter-evolve", list(ch.filters), known))
        rows.append(count("robots", [ch.robots] if ch.robots else [], known))
        if ch.robots is not None and store.status(ch.robots) == "done":
            robots = evolved_robots(cfg, store)
    else:
        from coroboree.robots import robots_in_store

        robots = robots_in_store(store, (LEGACY_ROBOTS,)) or None
        rows.append(
            {
                "stage": "import-legacy",
                "jobs": 1,
                "done": int(robots is not None),
                "missing": int(robots is None),
                "failed": 0,
                "corrupt": 0,
                "note": "",
            }
        )
    if robots is None:
        for stage in ("record-free", "pairs", "pair-sweep"):
            rows.append(
                {
                    "stage": stage,
                    "jobs": 0,
                    "done": 0,
                    "missing": 0,
                    "failed": 0,
                    "corrupt": 0,
                    "note": "known once the robots are",
                }
            )
        return rows
    settings = FreeRunSettings(seconds=cfg.protocol.seconds, drive=cfg.protocol.drive)
    specs = {r.robot_id: free_spec(r, settings, cfg.bodies) for r in robots}
    rows.append(count("record-free", list(specs.values())))
    if not all(store.status(s) == "done" for s in specs.values()):
        rows.append(
            {
                "stage": "pairs",
                "jobs": 0,
                "done": 0,
                "missing": 0,
                "failed": 0,
                "corrupt": 0,
                "note": "known once every free run is done",
            }
        )
        return rows
    from coroboree.freerun import load_free

    summaries = {
        rid: load_free(store, store.record(s.kind, s.key)).summary for rid, s in specs.items()
    }
    free = FreeRunsResult(tuple(robots), {k: s.key for k, s in specs.items()}, summaries, None)
    from coroboree.pairs import sweep_spec

    for gamma in cfg.protocol.gammas:
        jobs = pair_jobs(cfg, store, free, gamma)
        rows.append(count(f"pairs Γ={gamma:g}", [j.spec for j in jobs]))
        if jobs:
            settings_d = {
                "protocol": jobs[0].spec.params["protocol"],
                "d_window": cfg.protocol.d_window,
            }
            rows.append(
                count(
                    f"pair-sweep Γ={gamma:g}",
                    [sweep_spec(gamma, [j.spec.key for j in jobs], settings_d)],
                )
            )
    return rows


@dataclass(frozen=True)
class RunResult:
    stages: tuple[str, ...]
    pairs: PairsResult
    report: Path
    stats: list[SweepStats]


def run_pipeline(
    cfg: Any, store: Store, resume: bool = False, report_dir: Path | None = None, log: Any = print
) -> RunResult:
    """evolve → select → filter-evolve → record-free → pairs → analyze → report, skipping done jobs."""
    from coroboree.report.build import build_report

    lines = []
    legacy = Path(cfg.robots.legacy_path)
    if legacy.is_dir():  # the study's published sweeps, for the report's comparison
        imp = import_legacy(legacy, store)
        lines.append(f"import-legacy: {len(imp.written)} written, {len(imp.skipped)} already done")
        log(lines[-1])
    if cfg.robots.source == "evolved":
        for r in run_evolve(cfg, store, resume):
            lines.append(f"{r.stage}: {r.ran} run, {r.already_done} already done")
            log(lines[-1])
        res, _ = run_select(cfg, store)
        lines.append(f"select: {res.ran} run, {res.already_done} already done")
        log(lines[-1])
        res, ch = run_filter_evolve(cfg, store, resume)
        lines.append(
            f"filter-evolve: {res.ran} run, {res.already_done} already done; {len(ch.filters)} robots"
        )
        log(lines[-1])
    pairs = run_pairs(cfg, store, resume=resume)
    for g, rep, _key in pairs.sweeps:
        lines.append(
            f"pairs Γ={g:g}: {rep.ran} run, {rep.already_done} already done, {len(rep.failed)} failed"
        )
        log(lines[-1])
    stats = analyze(store)
    out = report_dir or Path("report") / cfg.name
    path = build_report(store, out)
    return RunResult(tuple(lines), pairs, path, stats)
