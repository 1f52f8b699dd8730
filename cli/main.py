"""The ``coro`` command: parse, call coroboree.api, print. Nothing else lives here."""

from __future__ import annotations

import functools
import json
import sys
import traceback
from collections.abc import Callable
from pathlib import Path
from typing import Annotated, Any, TypeVar

import typer

app = typer.Typer(
    name="coro",
    help="Experiment orchestrator for social learning of gaits in robot ecosystems.",
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
)

StoreOpt = Annotated[
    Path | None,
    typer.Option(
        "--store", help="Store root (default ./store, or $CORO_STORE).", show_default=False
    ),
]
DebugOpt = Annotated[bool, typer.Option("--debug", help="Show tracebacks on errors.")]
JsonOpt = Annotated[bool, typer.Option("--json", help="Print JSON instead of a table.")]

F = TypeVar("F", bound=Callable[..., Any])


def fail(message: str) -> None:
    """Print one error line to stderr and exit 1."""
    typer.echo(f"coro: error: {message}", err=True)
    raise typer.Exit(1)


def handles_errors(func: F) -> F:
    """Turn known errors into one line and exit 1; a traceback only with --debug."""

    @functools.wraps(func)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        from coroboree.errors import CoroError
        from coroboree.genome import GenotypeError
        from coroboree.store import StoreError

        debug = bool(kwargs.get("debug"))
        try:
            return func(*args, **kwargs)
        except (typer.Exit, typer.Abort):
            raise
        except (CoroError, GenotypeError, StoreError) as exc:
            if debug:
                traceback.print_exc()
            fail(str(exc))
        except BrokenPipeError:  # the reader went away (| head): stop quietly
            sys.stderr.close()
            raise typer.Exit(0) from None
        except KeyboardInterrupt:
            typer.echo("coro: interrupted", err=True)
            raise typer.Exit(130) from None
        except Exception as exc:  # an unexpected failure still gets one line
            if debug:
                traceback.print_exc()
            fail(f"{type(exc).__name__}: {exc} (rerun with --debug for the traceback)")

    return wrapper  # type: ignore[return-value]


def _store(path: Path | None):
    from coroboree.store import Store

    return Store(path)


@app.command("import-legacy")
@handles_errors
def import_legacy(
    path: Annotated[
        Path, typer.Argument(help="The study's data folder, laid out as ../shared/legacy.")
    ],
    store: StoreOpt = None,
    debug: DebugOpt = False,
) -> None:
    """Import the study's 36 published robots and its pair sweeps into the store."""
    from coroboree import api

    st = _store(store)
    result = api.import_legacy(path, st)
    typer.echo(f"robots: {result.n_robots} ({result.robots_key[:12]})")
    for gamma, key in result.sweeps:
        typer.echo(f"pair sweep Γ={gamma:g}: {key[:12]}")
    typer.echo(
        f"{len(result.written)} job(s) written, {len(result.skipped)} already done; store {st.root}"
    )


def _fmt(value: Any, kind: str) -> str:
    if value is None:
        return "–"
    if kind == "pct":
        return f"{100 * value:.1f} %"
    if kind == "int":
        return f"{int(value)}"
    if kind == "p":
        return f"{value:.2g}"
    return f"{value:.4f}"


_ROWS = (
    ("n_robots", "robots kept (mean input > 0.5)", "int"),
    ("n_pairs", "pairs", "int"),
    ("feedback_ran", "pairs whose feedback stage ran", "int"),
    ("sync_success_count", "sync success, pairs", "int"),
    ("sync_success", "sync success, of all pairs *", "pct"),
    ("learn_success_count", "learned success, pairs", "int"),
    ("learn_success", "learned success, of all pairs *", "pct"),
    ("learn_success_ran", "learned success, of pairs that ran", "pct"),
    ("median_stability_sync", "median stability, sync", "f"),
    ("median_stability_learned", "median stability, learned (feedback > 0)", "f"),
    ("mannwhitney_p", "Mann-Whitney p, sync vs learned", "p"),
    ("within_learner_std_sync", "within-learner std of d(x_S,x_F)", "f"),
    ("within_teacher_std_sync", "within-teacher std of d(x_S,x_F)", "f"),
    ("within_learner_std_learned", "within-learner std of d(x_L,x_F) **", "f"),
    ("within_teacher_std_learned", "within-teacher std of d(x_L,x_F) **", "f"),
)


@app.command("analyze")
@handles_errors
def analyze(store: StoreOpt = None, json_out: JsonOpt = False, debug: DebugOpt = False) -> None:
    """METHOD §7's statistics for every pair sweep in the store."""
    from coroboree import api
    from coroboree.study import DENOMINATOR_NOTE, PAPER_PRINTED, WITHIN_LABEL_NOTE

    results = api.analyze(_store(store))
    if json_out:
        typer.echo(json.dumps([r.stats for r in results], indent=1))
        return
    for r in results:
        s = r.stats
        typer.echo(f"\n{r.kind}  Γ = {s['gamma']:g} s⁻¹  (job {r.key[:12]})")
        typer.echo(f"  {'measure':44s} {'ours':>10s}   paper prints")
        for key, label, kind in _ROWS:
            printed = PAPER_PRINTED.get(key)
            paper = printed[1] if printed and s["gamma"] == 10.0 else ""
            typer.echo(f"  {label:44s} {_fmt(s[key], kind):>10s}   {paper}")
    typer.echo(f"\n * {DENOMINATOR_NOTE}\n ** {WITHIN_LABEL_NOTE}")


ConfigOpt = Annotated[
    Path | None,
    typer.Option(
        "--config", help="Experiment TOML (its [bodies] overrides apply).", show_default=False
    ),
]


def _bodies(config: Path | None) -> dict:
    if config is None:
        return {}
    from coroboree.config import load_config

    return load_config(config).bodies


@app.command("sim")
@handles_errors
def sim(
    robot: Annotated[
        str, typer.Argument(help="A robot id in the store (e.g. hex_03) or a genotype JSON file.")
    ],
    seconds: Annotated[float, typer.Option(help="Duration, s.")] = 60.0,
    drive: Annotated[float, typer.Option(help="Brain-stem drive.")] = 0.5,
    direction: Annotated[
        float | None,
        typer.Option(
            help="Quadruped upper-leg offset (rad) or hexapod coxa coefficient; default 0.015 / 1.0."
        ),
    ] = None,
    seed: Annotated[int, typer.Option(help="CPG seed (the filter uses seed + 1).")] = 1,
    plot: Annotated[
        Path | None, typer.Option(help="Write joint targets, contacts and tilt to this PNG.")
    ] = None,
    video: Annotated[
        Path | None, typer.Option(help="Write an MP4 rendered offscreen (needs MUJOCO_GL).")
    ] = None,
    config: ConfigOpt = None,
    store: StoreOpt = None,
    debug: DebugOpt = False,
) -> None:
    """Run one robot freely on its MuJoCo body and print what it did."""
    import os

    if video is not None:
        os.environ.setdefault("MUJOCO_GL", "egl")
    from coroboree.robots import find_robot
    from coroboree.simulate import plot_run, render_video, simulate

    r = find_robot(_store(store), robot)
    bodies = _bodies(config)
    traj, s = simulate(r, seconds, drive, direction, seed, bodies)
    typer.echo(f"{s.robot_id} ({r.morphology}), {s.seconds:g} s, drive {drive:g}")
    typer.echo(f"  distance     {s.forward_m:+.3f} m forward, {s.sideways_m:+.3f} m sideways")
    typer.echo(f"  speed        {s.speed_m_s:.3f} m/s")
    typer.echo(f"  mean height  {s.mean_height:.3f} (of standing height)")
    typer.echo(
        f"  period       {s.period_s:.3f} s (fundamental {s.fundamental_s:.3f} s), stability {s.stability:.3f}"
    )
    typer.echo(
        f"  mean input   {s.mean_input:.3f}"
        + ("  (foot-dragger: <= 0.5)" if s.mean_input <= 0.5 else "")
    )
    typer.echo(
        "  steps/period "
        + " ".join(f"{v:.2f}" for v in s.steps_per_period)
        + "  (per foot, body order)"
    )
    if plot is not None:
        plot_run(r, traj, plot)
        typer.echo(f"plot: {plot}")
    if video is not None:
        frames = render_video(r, traj, video, bodies)
        typer.echo(f"video: {video} ({frames} frames)")


@app.command("bench")
@handles_errors
def bench(
    what: Annotated[
        str,
        typer.Argument(help="'bodies' (physics vs closed loop) or 'pairs' (the learning sweep)."),
    ] = "bodies",
    robots: Annotated[
        str,
        typer.Option(
            help="Robot ids, comma-separated (default quad_01,hex_03 from the store, else random)."
        ),
    ] = "",
    seconds: Annotated[float, typer.Option(help="Episode length, s.")] = 60.0,
    pairs: Annotated[int, typer.Option(help="With 'pairs': how many pairs to time.")] = 12,
    json_out: JsonOpt = False,
    config: ConfigOpt = None,
    store: StoreOpt = None,
    debug: DebugOpt = False,
) -> None:
    """Measure speed in one process: frames/s of physics alone and of the closed loop, and their ratio."""
    from coroboree import bench as B
    from coroboree.errors import CoroError
    from coroboree.robots import find_robot, robots_in_store

    st = _store(store)
    bodies = _bodies(config)
    if what == "bodies":
        if robots:
            chosen = [find_robot(st, r.strip()) for r in robots.split(",")]
        else:
            have = {r.robot_id: r for r in robots_in_store(st)}
            chosen = [
                have.get("quad_01") or B.demo_robot("quad"),
                have.get("hex_03") or B.demo_robot("hex"),
            ]
        results = [B.bench_body(r, int(round(seconds / 0.015)), bodies=bodies) for r in chosen]
        if json_out:
            typer.echo(json.dumps([{**r.__dict__, "ratio": r.ratio} for r in results], indent=1))
            return
        typer.echo(
            f"{'robot':10s} {'body':5s} {'physics fps':>12s} {'closed loop fps':>16s} {'ratio':>6s} {'python loop fps':>16s}"
        )
        for r in results:
            typer.echo(
                f"{r.robot_id:10s} {r.morphology:5s} {r.physics_fps:12.0f} {r.closed_loop_fps:16.0f} "
                f"{r.ratio:6.3f} {r.python_loop_fps:16.0f}"
            )
        typer.echo(
            "(one process; physics = recorded joint targets replayed; ratio = closed loop / physics)"
        )
        return
    if what == "pairs":
        from coroboree.api import robot_set
        from coroboree.config import load_config

        cfg = load_config(config) if config is not None else load_config(Path("configs/quick.toml"))
        chosen = robot_set(cfg, st, robots or "quad_01,quad_05,hex_03,hex_08")
        r = B.bench_pairs(cfg, st, chosen, pairs)
        if json_out:
            typer.echo(
                json.dumps(
                    {
                        **r.__dict__,
                        "frames_per_second": r.frames_per_second,
                        "projected_sweep_seconds": r.projected_sweep_seconds,
                    },
                    indent=1,
                )
            )
            return
        typer.echo(
            f"{r.pairs} pairs x 3 stages x {cfg.protocol.n_frames} frames in {r.seconds:.1f} s on one core: "
            f"{r.frames_per_second:.0f} frames/s, {r.seconds / r.pairs:.2f} s per pair"
        )
        typer.echo(
            f"projected: {r.sweep_pairs} pairs on {r.workers} workers in {r.projected_sweep_seconds / 60:.1f} min "
            "(the learner's free stage is its stored free run)"
        )
        return
    raise CoroError(f"unknown benchmark {what!r}; expected 'bodies' or 'pairs'")


ConfigArg = Annotated[Path, typer.Argument(help="Experiment TOML, e.g. configs/quick.toml.")]
WorkersOpt = Annotated[
    int | None, typer.Option("--workers", help="Worker processes (default: the config's).")
]
BackendOpt = Annotated[
    str | None,
    typer.Option("--backend", help="loky | dask | ray | sequential (default: the config's)."),
]
SchedulerOpt = Annotated[
    str | None,
    typer.Option("--scheduler", help="Dask scheduler address, e.g. tcp://10.0.0.5:8786."),
]
RobotsOpt = Annotated[
    str | None,
    typer.Option(
        "--robots", help="'legacy' (the study's 36 on our bodies), 'evolved', or robot ids a,b,c."
    ),
]


def _load(
    config: Path,
    store: Path | None,
    workers: int | None = None,
    backend: str | None = None,
    scheduler: str | None = None,
):
    import dataclasses
    import os

    from coroboree.config import load_config
    from coroboree.store import STORE_ENV, Store

    cfg = load_config(config)
    runner = cfg.runner
    if workers is not None:
        runner = dataclasses.replace(runner, workers=workers)
    if backend is not None:
        runner = dataclasses.replace(runner, backend=backend)
    if scheduler is not None:
        runner = dataclasses.replace(runner, scheduler=scheduler, backend=backend or "dask")
    if runner != cfg.runner:
        runner.validate("runner")
        cfg = dataclasses.replace(cfg, runner=runner)
    if store is not None:
        st = Store(store)
    elif os.environ.get(STORE_ENV):
        st = Store()
    else:
        st = Store(cfg.store or None)
    return cfg, st


def _free_table(free) -> None:
    typer.echo(
        f"{'robot':10s} {'body':5s} {'input':>7s} {'period s':>9s} {'stab':>6s} {'forward m':>10s}  steps/period per foot"
    )
    for r in free.robots:
        s = free.summaries.get(r.robot_id)
        if s is None:
            typer.echo(f"{r.robot_id:10s} {r.morphology:5s}  (failed)")
            continue
        flag = "  foot-dragger" if s["dragger"] else ""
        steps = " ".join(f"{v:.2f}" for v in s["steps_per_period"])
        typer.echo(
            f"{r.robot_id:10s} {r.morphology:5s} {s['mean_input']:7.2f} {s['period_s']:9.3f} "
            f"{s['stability']:6.3f} {s['forward_m']:10.2f}  {steps}{flag}"
        )
    typer.echo(
        f"{len(free.kept)} of {len(free.robots)} robots step (mean input > 0.5); {len(free.draggers)} foot-dragger(s) left out"
    )


def _report_failures(report, what: str) -> bool:
    for path in report.corrupt:
        typer.echo(
            f"coro: {what} job {path} was corrupt (checksum or done-record); moved to quarantine and redone",
            err=True,
        )
    for label, key, err in report.failed:
        typer.echo(f"coro: {what} {label} ({key[:12]}) failed: {err}", err=True)
    for label, key, err in report.skipped_failed:
        typer.echo(
            f"coro: {what} {label} ({key[:12]}) failed earlier and was not retried (use --resume): {err}",
            err=True,
        )
    return not report.ok


@app.command("record-free")
@handles_errors
def record_free(
    config: ConfigArg,
    robots: RobotsOpt = None,
    workers: WorkersOpt = None,
    backend: BackendOpt = None,
    scheduler: SchedulerOpt = None,
    store: StoreOpt = None,
    debug: DebugOpt = False,
) -> None:
    """Each robot's free run: its teacher signal, period, stability and mean input (foot-draggers flagged)."""
    from coroboree import api

    cfg, st = _load(config, store, workers, backend, scheduler)
    free = api.record_free(cfg, st, robots)
    _free_table(free)
    if _report_failures(free.report, "free run"):
        raise typer.Exit(1)


@app.command("pairs")
@handles_errors
def pairs(
    config: ConfigArg,
    gamma: Annotated[
        str | None,
        typer.Option("--gamma", help="Γ values in 1/s, comma-separated (default: the config's)."),
    ] = None,
    robots: RobotsOpt = None,
    resume: Annotated[
        bool, typer.Option("--resume", help="Also retry pairs that failed before.")
    ] = False,
    workers: WorkersOpt = None,
    backend: BackendOpt = None,
    scheduler: SchedulerOpt = None,
    store: StoreOpt = None,
    debug: DebugOpt = False,
) -> None:
    """Every teacher x learner pair through the learning protocol, one job per pair; done pairs are skipped."""
    from coroboree import api
    from coroboree.errors import CoroError

    cfg, st = _load(config, store, workers, backend, scheduler)
    gammas = None
    if gamma is not None:
        try:
            gammas = tuple(float(g) for g in gamma.split(",") if g.strip())
        except ValueError:
            raise CoroError(f"--gamma expects numbers like 5,10,15,20, got {gamma!r}") from None
        if not gammas:
            raise CoroError("--gamma lists no value")
    result = api.run_pairs(cfg, st, gammas, robots, resume)
    _free_table(result.free)
    bad = _report_failures(result.free.report, "free run")
    for g, rep, key in result.sweeps:
        bad |= _report_failures(rep, "pair")
        state = f"sweep {key[:12]}" if key else "sweep incomplete"
        typer.echo(
            f"Γ={g:g}: {rep.total} pairs, {rep.already_done} already done, {rep.ran} run, {len(rep.failed)} failed; {state}"
        )
    if bad:
        raise typer.Exit(1)


@app.command("learn")
@handles_errors
def learn(
    teacher: Annotated[str, typer.Argument(help="Teacher robot id (or genotype file).")],
    learner: Annotated[str, typer.Argument(help="Learner robot id (or genotype file).")],
    config: Annotated[Path, typer.Option("--config", help="Experiment TOML.")] = Path(
        "configs/quick.toml"
    ),
    gamma: Annotated[float, typer.Option("--gamma", help="LIF decay Γ, 1/s.")] = 10.0,
    plot: Annotated[
        Path | None, typer.Option("--plot", help="Write the pair's figure to this PNG.")
    ] = None,
    store: StoreOpt = None,
    debug: DebugOpt = False,
) -> None:
    """One teacher-learner pair through the protocol, with its autocorrelations, feedback, weights and threshold."""
    from coroboree import api

    cfg, st = _load(config, store)
    out = api.learn_pair(cfg, st, teacher, learner, gamma)
    row = out.row
    typer.echo(f"{row['teacher']} -> {row['learner']}  Γ={gamma:g}  status: {row['status']}")
    for k in (
        "mean_input",
        "free_period",
        "sync_period",
        "learn_period",
        "sync_stability",
        "learn_stability",
        "d_sync_free",
        "d_sync_target",
        "d_learn_free",
        "d_learn_target",
        "d_feedback_target",
        "mean_feedback",
    ):
        v = row.get(k)
        typer.echo(f"  {k:18s} {'–' if v is None else f'{v:.4f}'}")
    if row.get("weights") is not None:
        typer.echo("  weights            " + " ".join(f"{w:.3f}" for w in row["weights"]))
        typer.echo("  thresholds         " + " ".join(str(t) for t in row["thresholds"]))
    if plot is not None:
        from coroboree.report.pairplot import plot_pair

        plot_pair(out.row, out.traces, plot)
        typer.echo(f"plot: {plot}")


ResumeEvoOpt = Annotated[
    bool,
    typer.Option("--resume", help="Continue interrupted runs from their last whole generation."),
]


def _stage_line(r) -> str:
    return f"{r.stage}: {r.total} job(s), {r.already_done} already done, {r.ran} run"


@app.command("evolve")
@handles_errors
def evolve(
    config: ConfigArg,
    resume: ResumeEvoOpt = False,
    workers: WorkersOpt = None,
    backend: BackendOpt = None,
    scheduler: SchedulerOpt = None,
    store: StoreOpt = None,
    debug: DebugOpt = False,
) -> None:
    """NSGA-III locomotion runs (per morphology and run) and their final re-evaluation."""
    from coroboree import api

    cfg, st = _load(config, store, workers, backend, scheduler)
    for r in api.run_evolve(cfg, st, resume):
        typer.echo(_stage_line(r))


@app.command("select")
@handles_errors
def select(
    config: ConfigArg,
    workers: WorkersOpt = None,
    backend: BackendOpt = None,
    scheduler: SchedulerOpt = None,
    store: StoreOpt = None,
    debug: DebugOpt = False,
) -> None:
    """Eq. 5: one controller per objective from every re-evaluated run (3 or 4 per run)."""
    from coroboree import api

    cfg, st = _load(config, store, workers, backend, scheduler)
    res, rows = api.run_select(cfg, st)
    typer.echo(_stage_line(res))
    typer.echo(
        f"{'robot':14s} {'body':5s} {'run':>3s} {'obj':>3s} {'z':>3s} {'free period s':>14s}  F1..F4"
    )
    for r in rows:
        fs = " ".join(f"{v:7.3f}" for v in r["objectives"])
        note = "" if r["free_period_s"] > 0 else "  (no gait: no filter evolved)"
        typer.echo(
            f"{r['robot_id']:14s} {r['morphology']:5s} {r['run']:3d} {r['objective']:3d} {r['z']:3d} {r['free_period_s']:14.3f}  {fs}{note}"
        )


@app.command("filter-evolve")
@handles_errors
def filter_evolve(
    config: ConfigArg,
    resume: ResumeEvoOpt = False,
    workers: WorkersOpt = None,
    backend: BackendOpt = None,
    scheduler: SchedulerOpt = None,
    store: StoreOpt = None,
    debug: DebugOpt = False,
) -> None:
    """Filter evolution for entrainment for every selected robot, then the evolved robot set."""
    from coroboree import api

    cfg, st = _load(config, store, workers, backend, scheduler)
    res, ch = api.run_filter_evolve(cfg, st, resume)
    typer.echo(_stage_line(res))
    if ch.excluded:
        typer.echo("no free gait, left out: " + ", ".join(ch.excluded))
    typer.echo(f"evolved robots: {len(ch.filters)} (job {ch.robots.key[:12]})")


@app.command("run")
@handles_errors
def run(
    config: ConfigArg,
    resume: Annotated[
        bool,
        typer.Option(
            "--resume", help="Continue interrupted evolution runs and retry failed pairs."
        ),
    ] = False,
    out: Annotated[
        Path | None, typer.Option("--out", help="Report folder (default report/<config name>).")
    ] = None,
    workers: WorkersOpt = None,
    backend: BackendOpt = None,
    scheduler: SchedulerOpt = None,
    store: StoreOpt = None,
    debug: DebugOpt = False,
) -> None:
    """The whole pipeline: evolve, select, filter-evolve, record-free, pairs, analyze, report."""
    from coroboree import api

    cfg, st = _load(config, store, workers, backend, scheduler)
    result = api.run_pipeline(cfg, st, resume, out, log=typer.echo)
    _free_table(result.pairs.free)
    bad = _report_failures(result.pairs.free.report, "free run")
    for _, rep, _ in result.pairs.sweeps:
        bad |= _report_failures(rep, "pair")
    for r in result.stats:
        s = r.stats
        typer.echo(
            f"{r.kind} Γ={s['gamma']:g}: {s['n_robots']} robots, {s['n_pairs']} pairs, sync success "
            f"{_fmt(s['sync_success'], 'pct')}, learned success {_fmt(s['learn_success'], 'pct')} "
            f"({_fmt(s['learn_success_ran'], 'pct')} of {s['feedback_ran']} that ran)"
        )
    typer.echo(f"report: {result.report}")
    if bad:
        raise typer.Exit(1)


@app.command("status")
@handles_errors
def status(
    config: Annotated[
        Path | None, typer.Argument(help="Experiment TOML; without it, what the store holds.")
    ] = None,
    store: StoreOpt = None,
    debug: DebugOpt = False,
) -> None:
    """Per stage: how many jobs are done, missing, failed (or corrupt)."""
    from coroboree import api

    if config is None:
        st = _store(store)
        typer.echo(f"store {st.root}")
        typer.echo(f"{'kind':16s} {'done':>6s} {'corrupt':>8s} {'failed':>7s}")
        for row in api.store_summary(st):
            typer.echo(f"{row['kind']:16s} {row['done']:6d} {row['corrupt']:8d} {row['failed']:7d}")
        return
    cfg, st = _load(config, store)
    typer.echo(f"{cfg.name} in store {st.root}")
    typer.echo(
        f"{'stage':18s} {'jobs':>5s} {'done':>5s} {'missing':>8s} {'failed':>7s} {'corrupt':>8s}"
    )
    for row in api.pipeline_status(cfg, st):
        typer.echo(
            f"{row['stage']:18s} {row['jobs']:5d} {row['done']:5d} {row['missing']:8d} {row['failed']:7d} "
            f"{row['corrupt']:8d}  {row['note']}"
        )


@app.command("report")
@handles_errors
def report(
    store: StoreOpt = None,
    out: Annotated[
        Path, typer.Option("--out", help="Folder for index.html and its figures.")
    ] = Path("report"),
    debug: DebugOpt = False,
) -> None:
    """Write the HTML report (the study's figures and statistics) for every pair sweep in the store."""
    from coroboree.report.build import build_report

    st = _store(store)
    if not st.root.is_dir():
        from coroboree.errors import CoroError

        raise CoroError(f"the store {st.root} does not exist")
    path = build_report(st, out)
    typer.echo(f"report: {path}")


@app.command("why")
@handles_errors
def why(
    key: Annotated[str, typer.Argument(help="A job key or its first characters.")],
    store: StoreOpt = None,
    debug: DebugOpt = False,
) -> None:
    """Print a job's key ingredients (kind, parameters, input keys, versions) and its state."""
    from coroboree import api

    for entry in api.explain(_store(store), key):
        typer.echo(f"{entry['kind']} {entry['key']}: {entry['status']}")
        if entry.get("path"):
            typer.echo(f"  folder: {entry['path']}")
        if entry.get("error"):
            typer.echo("  error: " + entry["error"].strip().replace("\n", "\n  "))
        typer.echo("  key ingredients:")
        typer.echo(
            "    "
            + json.dumps(entry.get("ingredients"), indent=2, sort_keys=True).replace("\n", "\n    ")
        )
        for name, meta in (entry.get("tables") or {}).items():
            typer.echo(
                f"  table {name}: {meta['rows']} rows, {meta['bytes']} bytes, sha256 {meta['sha256'][:16]}"
            )


def main() -> None:
    """Entry point of the ``coro`` script."""
    try:
        app()
    except SystemExit as exc:
        sys.exit(exc.code)
