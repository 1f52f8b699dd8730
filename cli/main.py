"""The ``coro`` commands: parse, call ``coroboree.api``, print with ``cli.format``. Nothing else.

Options every command shares (``--store``, ``--debug``) and those of commands
that run jobs (``--workers``, ``--backend``, ``--scheduler``) are declared
once below and added to each command by :func:`command`, which also turns
errors into one line on stderr and exit code 1 (a traceback only with
``--debug``). Typer's own usage errors exit 2.
"""

import dataclasses
import functools
import inspect
import math
import os
import sys
import traceback
from collections.abc import Callable
from pathlib import Path
from typing import Annotated, Any

import typer
from coroboree.cli import format as fmt
from coroboree.cli.progress import TqdmProgress

app = typer.Typer(
    name="coro",
    help="Experiment orchestrator for social learning of gaits in robot ecosystems.",
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
)


# --- shared options ------------------------------------------------------------------------


@dataclasses.dataclass(frozen=True)
class Options:
    """The shared options of one invocation."""

    store: Path | None = None
    debug: bool = False
    workers: int | None = None
    backend: str | None = None
    scheduler: str | None = None

    def open_store(self, cfg: Any = None):
        """--store, else $CORO_STORE, else the config's store, else ./store."""
        from coroboree.store.store import STORE_ENV, Store

        if self.store is not None:
            return Store(self.store)
        if os.environ.get(STORE_ENV) or cfg is None:
            return Store()
        return Store(cfg.store or None)

    def config(self, path: Path | None, bodies_optional: bool = False):
        """The experiment config at ``path`` (built-in defaults when None) with the runner
        options applied, and the store."""
        from coroboree.config import ExperimentConfig, load_config

        cfg = load_config(path, bodies_optional) if path is not None else ExperimentConfig()
        runner = cfg.runner
        if self.workers is not None:
            runner = dataclasses.replace(runner, workers=self.workers)
        if self.backend is not None:
            runner = dataclasses.replace(runner, backend=self.backend)
        if self.scheduler is not None:
            runner = dataclasses.replace(
                runner, scheduler=self.scheduler, backend=self.backend or "dask"
            )
        if runner != cfg.runner:
            runner.validate("runner")
            cfg = dataclasses.replace(cfg, runner=runner)
        return cfg, self.open_store(cfg)


def _option(name: str, annotation: Any) -> inspect.Parameter:
    return inspect.Parameter(
        name, inspect.Parameter.KEYWORD_ONLY, default=None, annotation=annotation
    )


SHARED = [
    _option(
        "store",
        Annotated[
            Path | None,
            typer.Option(
                "--store", help="Store root (default ./store, or $CORO_STORE).", show_default=False
            ),
        ],
    ),
    inspect.Parameter(
        "debug",
        inspect.Parameter.KEYWORD_ONLY,
        default=False,
        annotation=Annotated[bool, typer.Option("--debug", help="Show tracebacks on errors.")],
    ),
]
RUNNER = [
    _option(
        "workers",
        Annotated[
            int | None, typer.Option("--workers", help="Worker processes (default: the config's).")
        ],
    ),
    _option(
        "backend",
        Annotated[
            str | None,
            typer.Option(
                "--backend", help="loky | dask | ray | sequential (default: the config's)."
            ),
        ],
    ),
    _option(
        "scheduler",
        Annotated[
            str | None,
            typer.Option("--scheduler", help="Dask scheduler address, e.g. tcp://10.0.0.5:8786."),
        ],
    ),
]


# Ranges of the numeric options, checked before any work starts: (low, high, low included).
# Every float option must also be finite (NaN and ±inf are refused).
NUMBER_RANGES: dict[str, tuple[float, float, bool]] = {
    "seconds": (0.0, math.inf, False),
    "drive": (0.0, 2.0, False),
    "gamma": (0.0, math.inf, False),
    "workers": (1, math.inf, True),
    "pairs": (1, math.inf, True),
    "individuals": (1, math.inf, True),
    "seed": (0, math.inf, True),
    "replicates": (1, math.inf, True),
    "pair_robots": (2, math.inf, True),
    "generations": (1, math.inf, True),
}


def check_numbers(values: dict[str, Any]) -> None:
    """Raise a CoroError naming the option when a number is not finite or out of its range."""
    from coroboree.errors import CoroError

    for name, value in values.items():
        if isinstance(value, bool) or not isinstance(value, int | float):
            continue
        flag = "--" + name.replace("_", "-")
        if not math.isfinite(value):
            raise CoroError(f"{flag} must be a finite number, got {value}")
        if name in NUMBER_RANGES:
            low, high, closed = NUMBER_RANGES[name]
            if value < low or (value == low and not closed) or value > high:
                bracket = "[" if closed else "("
                upper = "∞)" if math.isinf(high) else f"{high:g}]"
                raise CoroError(f"{flag} must be in {bracket}{low:g}, {upper}, got {value:g}")


def fail(message: str) -> None:
    """Print one error line to stderr and exit 1."""
    typer.echo(f"coro: error: {message}", err=True)
    raise typer.Exit(1)


def command(name: str, *, runner: bool = False) -> Callable[[Callable[..., Any]], Any]:
    """Register ``fn(opts, ...)`` as the command ``name`` with the shared options added."""

    def deco(fn: Callable[..., Any]) -> Any:
        sig = inspect.signature(fn, eval_str=True)
        own = [p for n, p in sig.parameters.items() if n != "opts"]
        extra = (RUNNER if runner else []) + SHARED
        names = [p.name for p in extra]

        @functools.wraps(fn)
        def wrapper(**kwargs: Any) -> Any:
            opts = Options(**{n: kwargs.pop(n) for n in names})

            def checked() -> Any:
                check_numbers({**kwargs, "workers": opts.workers})
                return fn(opts, **kwargs)

            return _guarded(opts.debug, checked)

        wrapper.__signature__ = sig.replace(parameters=own + extra)  # type: ignore[attr-defined]
        wrapper.__annotations__ = {p.name: p.annotation for p in own + extra}
        return app.command(name)(wrapper)

    return deco


def _guarded(debug: bool, run: Callable[[], Any]) -> Any:
    from coroboree.errors import CoroError
    from coroboree.robot.genome import GenotypeError
    from coroboree.store.store import StoreError

    try:
        return run()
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


ConfigArg = Annotated[
    Path,
    typer.Argument(help="Experiment TOML (a path) or a built-in config's name, e.g. quick, study."),
]
ConfigOpt = Annotated[
    Path | None,
    typer.Option(
        "--config",
        help="Experiment TOML or a built-in config's name (its [bodies] and [protocol] apply; default: built-in defaults).",
        show_default=False,
    ),
]
JsonOpt = Annotated[bool, typer.Option("--json", help="Print JSON instead of a table.")]
RobotsOpt = Annotated[
    str | None,
    typer.Option(
        "--robots",
        help="'legacy' (the study's 36 on our bodies), 'study' (its 31 without its foot-draggers), 'evolved', or robot ids a,b,c.",
    ),
]
ResumeEvoOpt = Annotated[
    bool,
    typer.Option("--resume", help="Continue interrupted runs from their last whole generation."),
]
ImpulseOpt = Annotated[
    float | None,
    typer.Option(
        "--impulse", help="A sound teacher's z_raw per onset (default 50, as per step event)."
    ),
]


# --- the study's data and statistics --------------------------------------------------------


@command("import-legacy")
def import_legacy(
    opts: Options,
    path: Annotated[
        Path, typer.Argument(help="The study's data folder, laid out as ../shared/legacy.")
    ],
) -> None:
    """Import the study's 36 published robots and its pair sweeps into the store."""
    from coroboree import api

    st = opts.open_store()
    result = api.import_legacy(path, st)
    fmt.echo(f"robots: {result.n_robots} ({result.robots_key[:12]})")
    for gamma, key in result.sweeps:
        fmt.echo(f"pair sweep Γ={gamma:g}: {key[:12]}")
    fmt.echo(
        f"{len(result.written)} job(s) written, {len(result.skipped)} already done; store {st.root}"
    )


@command("analyze")
def analyze(opts: Options, json_out: JsonOpt = False) -> None:
    """METHOD §7's statistics for every pair sweep in the store."""
    import json

    from coroboree import api

    results = api.analyze(opts.open_store())
    if json_out:
        fmt.echo(json.dumps([r.stats for r in results], indent=1))
    else:
        fmt.stats_table(results)


# --- one robot ------------------------------------------------------------------------------


@command("sim")
def sim(
    opts: Options,
    robot: Annotated[
        str, typer.Argument(help="A robot id in the store (e.g. hex_03) or a genotype JSON file.")
    ],
    seconds: Annotated[float, typer.Option(help="Duration, s.")] = 60.0,
    drive: Annotated[float, typer.Option(help="Brain-stem drive.")] = 0.5,
    direction: Annotated[
        float | None,
        typer.Option(
            help="Quadruped upper-leg offset (rad) or hexapod coxa coefficient; default: the morphology's forward value."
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
) -> None:
    """Run one robot freely on its MuJoCo body and print what it did."""
    from coroboree import api

    if video is not None:
        os.environ.setdefault("MUJOCO_GL", "egl")
    cfg, st = opts.config(config)
    res = api.simulate(cfg, st, robot, seconds, drive, direction, seed)
    fmt.sim_summary(res, drive)
    if plot is not None:
        from coroboree.report.runplot import plot_run

        plot_run(res.robot, res.trajectory, plot)
        fmt.echo(f"plot: {plot}")
    if video is not None:
        from coroboree.robot.sim.video import render_video

        frames = render_video(res.robot, res.trajectory, video, res.body)
        fmt.echo(f"video: {video} ({frames} frames)")


@command("bench")
def bench(
    opts: Options,
    what: Annotated[
        str,
        typer.Argument(
            help="'bodies' (physics vs closed loop), 'pairs' (the learning sweep), 'evolve' (locomotion evaluations/s and projected evolution hours), 'generation' (whole NSGA-III generations at the config's scale, timed) or 'gaits' (gait equivalence of --physics settings)."
        ),
    ] = "bodies",
    robots: Annotated[
        str,
        typer.Option(
            help="Robot ids, comma-separated (default quad_01,hex_03 from the store, else random)."
        ),
    ] = "",
    seconds: Annotated[float, typer.Option(help="Episode length, s.")] = 60.0,
    pairs: Annotated[int, typer.Option(help="With 'pairs': how many pairs to time.")] = 12,
    individuals: Annotated[
        int, typer.Option(help="With 'evolve': random genotypes timed per body.")
    ] = 16,
    physics: Annotated[
        list[str] | None,
        typer.Option(
            help="A candidate body setting [quad.|hex.]field=value (repeat), e.g. timestep=0.0075 or collision=feet: 'bodies' and 'evolve' time it beside the config's bodies, 'gaits' checks that it keeps the gaits."
        ),
    ] = None,
    gamma: Annotated[
        float, typer.Option(help="With 'gaits': Γ of the compared pair sweeps.")
    ] = 10.0,
    generations: Annotated[
        int,
        typer.Option(
            help="With 'generation': generations timed per body (the initial population is the first)."
        ),
    ] = 2,
    replicates: Annotated[
        int, typer.Option(help="With 'gaits': replicate free runs and sweeps per side.")
    ] = 3,
    pair_robots: Annotated[
        int,
        typer.Option(
            help="With 'gaits': robots per morphology in the compared pair sweeps (5: 90 pairs)."
        ),
    ] = 5,
    json_out: JsonOpt = False,
    config: ConfigOpt = None,
) -> None:
    """Measure speed in one process (frames/s of physics alone and of the closed loop, pair
    jobs, evolution), or check that candidate body settings keep the gaits ('gaits': exit 3
    when they do not)."""
    from coroboree import api
    from coroboree.errors import CoroError

    cfg, st = opts.config(config)
    overrides = api.parse_physics(physics or [])
    if what == "bodies":
        fmt.bench_bodies(api.bench_bodies(cfg, st, robots, seconds, overrides), json_out)
    elif what == "pairs":
        fmt.bench_pairs(api.bench_pairs(cfg, st, robots, pairs), cfg.protocol.n_frames, json_out)
    elif what == "evolve":
        fmt.bench_evolve(api.bench_evolve(cfg, individuals, physics=overrides), json_out)
    elif what == "generation":
        fmt.bench_generations(api.bench_generations(cfg, generations), cfg.name, json_out)
    elif what == "gaits":
        res = api.gait_check(
            cfg,
            st,
            overrides,
            gamma,
            replicates,
            pair_robots,
            progress=TqdmProgress(),
        )
        fmt.bench_gaits(res, json_out)
        if not res.check.within_noise(res.null):
            raise typer.Exit(3)
    else:
        raise CoroError(
            f"unknown benchmark {what!r}; expected 'bodies', 'pairs', 'evolve', 'generation' or 'gaits'"
        )


# --- free runs and pairs ----------------------------------------------------------------------


@command("record-free", runner=True)
def record_free(opts: Options, config: ConfigArg, robots: RobotsOpt = None) -> None:
    """Each robot's free run: its teacher signal, period, stability and mean input (foot-draggers flagged)."""
    from coroboree import api

    cfg, st = opts.config(config)
    res = api.record_free(cfg, st, robots, TqdmProgress())
    fmt.free_tables(res)
    if fmt.report_failures(res.report, "free run"):
        raise typer.Exit(1)


@command("pairs", runner=True)
def pairs(
    opts: Options,
    config: ConfigArg,
    gamma: Annotated[
        str | None,
        typer.Option("--gamma", help="Γ values in 1/s, comma-separated (default: the config's)."),
    ] = None,
    robots: RobotsOpt = None,
    resume: Annotated[
        bool, typer.Option("--resume", help="Also retry pairs that failed before.")
    ] = False,
    teachers_wav: Annotated[
        Path | None,
        typer.Option(
            "--teachers-wav",
            help="Instead of the robots as teachers: every WAV in this folder teaches every learner of the robot set (one sound sweep per Γ).",
        ),
    ] = None,
    impulse: ImpulseOpt = None,
) -> None:
    """Every teacher x learner pair through the learning protocol, one job per pair; done pairs are skipped."""
    from coroboree import api
    from coroboree.errors import CoroError

    cfg, st = opts.config(config)
    gammas = None
    if gamma is not None:
        try:
            gammas = tuple(float(g) for g in gamma.split(",") if g.strip())
        except ValueError:
            raise CoroError(f"--gamma expects numbers like 5,10,15,20, got {gamma!r}") from None
        if not gammas:
            raise CoroError("--gamma lists no value")
    if teachers_wav is not None:
        from coroboree.cli import sound_format

        res = api.run_sound_pairs(
            cfg, st, teachers_wav, gammas, robots, resume, impulse, TqdmProgress()
        )
        if not sound_format.sound_pairs(st, res):
            raise typer.Exit(1)
        return
    result = api.run_pairs(cfg, st, gammas, robots, resume, TqdmProgress())
    fmt.free_tables(result.free)
    bad = fmt.report_failures(result.free.report, "free run")
    for s in result.sweeps:
        rep = s.report
        bad |= fmt.report_failures(rep, "pair")
        state = f"sweep {s.sweep_key[:12]}" if s.sweep_key else "sweep incomplete"
        fmt.echo(
            f"Γ={s.gamma:g}: {rep.total} pairs, {rep.already_done} already done, {rep.ran} run, {len(rep.failed)} failed; {state}"
        )
        if s.traces is not None:
            bad |= fmt.report_failures(s.traces, "trace")
            fmt.echo(f"Γ={s.gamma:g}: traces of {s.traces.total} telling pairs, {s.traces.ran} run")
    if bad:
        raise typer.Exit(1)


@command("learn")
def learn(
    opts: Options,
    teacher: Annotated[
        str,
        typer.Argument(
            help="Teacher robot id (or genotype file); with --teacher-wav, the learner."
        ),
    ],
    learner: Annotated[
        str | None,
        typer.Argument(help="Learner robot id (or genotype file)."),
    ] = None,
    config: ConfigOpt = None,
    gamma: Annotated[float, typer.Option("--gamma", help="LIF decay Γ, 1/s.")] = 10.0,
    plot: Annotated[
        Path | None, typer.Option("--plot", help="Write the pair's figure to this PNG.")
    ] = None,
    teacher_wav: Annotated[
        Path | None,
        typer.Option(
            "--teacher-wav",
            help="A WAV as the teacher (its onsets, coro listen); then give only LEARNER.",
        ),
    ] = None,
    impulse: ImpulseOpt = None,
) -> None:
    """One teacher-learner pair through the protocol, with its autocorrelations, feedback, weights and threshold."""
    from coroboree import api
    from coroboree.errors import CoroError

    cfg, st = opts.config(config)
    if teacher_wav is not None:
        if learner is not None:
            raise CoroError("with --teacher-wav give only the LEARNER")
        out = api.learn_from_sound(cfg, st, teacher_wav, teacher, gamma, impulse)
    elif learner is None:
        raise CoroError("give TEACHER and LEARNER (or --teacher-wav FILE LEARNER)")
    elif impulse is not None:
        raise CoroError("--impulse is for a sound teacher (--teacher-wav)")
    else:
        out = api.learn_pair(cfg, st, teacher, learner, gamma)
    fmt.learn_row(out.row, gamma)
    if teacher_wav is not None:
        fmt.echo(f"pair job {out.pair_key[:12]} (hear it: coro sonify {out.pair_key[:12]} --out F)")
    if plot is not None:
        from coroboree.report.pairplot import plot_pair

        plot_pair(out.row, out.traces, plot)
        fmt.echo(f"plot: {plot}")


# --- culture: chains and societies ----------------------------------------------------------


@command("chain", runner=True)
def chain(
    opts: Options,
    config: ConfigArg,
    chains: Annotated[
        int | None, typer.Option("--chains", help="How many chains (default: the config's).")
    ] = None,
    length: Annotated[
        int | None, typer.Option("--length", help="Links per chain (default: the config's).")
    ] = None,
    seed_teacher: Annotated[
        str | None,
        typer.Option(
            "--seed-teacher", help="The robot whose free gait starts every chain (default: drawn)."
        ),
    ] = None,
    resume: Annotated[
        bool, typer.Option("--resume", help="Also retry links that failed before.")
    ] = False,
    robots: RobotsOpt = None,
    seed_wav: Annotated[
        Path | None,
        typer.Option("--seed-wav", help="Start every chain from this sound (a WAV) instead."),
    ] = None,
) -> None:
    """Transmission chains: each learner's learned gait teaches the next; one job per link."""
    from coroboree import api

    cfg, st = opts.config(config)
    res = api.run_chains(
        cfg, st, chains, length, seed_teacher, resume, TqdmProgress(), robots, seed_wav
    )
    bad = False
    for rep in res.reports:
        bad |= fmt.report_failures(rep, "chain")
    done = sum(k is not None for k in res.keys)
    fmt.echo(
        f"{len(res.chains)} chains of {cfg.chain.length if length is None else length} links: "
        f"{done} stored, {res.broken} broken before their end (feedback did not run)"
    )
    for r in res.reports:
        fmt.echo(f"  {r.desc}: {r.total} jobs, {r.ran} run, {r.already_done} already done")
    if bad:
        raise typer.Exit(1)


@command("society", runner=True)
def society(
    opts: Options,
    config: ConfigArg,
    size: Annotated[
        int | None, typer.Option("--size", help="Robots (default: the config's; 0: all).")
    ] = None,
    rounds: Annotated[
        int | None, typer.Option("--rounds", help="Rounds (default: the config's).")
    ] = None,
    topology: Annotated[
        str | None, typer.Option("--topology", help="ring | random | full (default: the config's).")
    ] = None,
    resume: Annotated[
        bool, typer.Option("--resume", help="Also retry learnings that failed before.")
    ] = False,
    robots: RobotsOpt = None,
) -> None:
    """A robot society: every round each robot learns a neighbour's current gait and adopts it on success."""
    from coroboree import api

    cfg, st = opts.config(config)
    res = api.run_society(cfg, st, size, rounds, topology, resume, TqdmProgress(), robots)
    fmt.society_rounds(st, res)


# --- sound: rhythms from sound files, steps as sound -----------------------------------------


@command("listen")
def listen(
    opts: Options,
    wav: Annotated[Path, typer.Argument(help="A sound file (WAV).", metavar="FILE.wav")],
    plot: Annotated[
        Path | None,
        typer.Option("--plot", help="Write the waveform, onsets and impulse train to this PNG."),
    ] = None,
    config: ConfigOpt = None,
    impulse: ImpulseOpt = None,
) -> None:
    """A sound's onsets (librosa) as a teacher signal on the 15 ms frames: its period and stability, stored as a sound job."""
    from coroboree.cli import sound_format

    from coroboree import api

    cfg, st = opts.config(config) if config is not None else (None, opts.open_store())
    heard = api.listen(cfg, st, wav, impulse)
    sound_format.heard(heard)
    if plot is not None:
        from coroboree.report.soundplot import plot_heard

        plot_heard(heard, plot)
        fmt.echo(f"plot: {plot}")


@command("sonify")
def sonify(
    opts: Options,
    ref: Annotated[
        str,
        typer.Argument(
            help="A robot id (its free run) or a pair job's key (at least 6 characters).",
            metavar="ROBOT|PAIR-KEY",
        ),
    ],
    out: Annotated[Path, typer.Option("--out", help="The WAV to write (44.1 kHz, stereo).")],
    stage: Annotated[
        str,
        typer.Option(
            "--stage", help="For a pair: the learner's free, sync or learned stage (right channel)."
        ),
    ] = "free",
    config: ConfigOpt = None,
) -> None:
    """Step events as sound: a short hit per step, one pitch per foot; a pair's teacher on the left, its learner on the right."""
    from coroboree.cli import sound_format

    from coroboree import api

    cfg, st = opts.config(config)
    sound_format.sonified(api.sonify(cfg, st, ref, out, stage))


# --- evolution --------------------------------------------------------------------------------


@command("evolve", runner=True)
def evolve(opts: Options, config: ConfigArg, resume: ResumeEvoOpt = False) -> None:
    """NSGA-III locomotion runs (per morphology and run) and their final re-evaluation."""
    from coroboree import api

    cfg, st = opts.config(config)
    for r in api.run_evolve(cfg, st, resume, TqdmProgress()):
        fmt.echo(fmt.stage_line(r))


@command("select", runner=True)
def select(opts: Options, config: ConfigArg) -> None:
    """Eq. 5: one controller per objective from every re-evaluated run (3 or 4 per run)."""
    from coroboree import api

    cfg, st = opts.config(config)
    res, rows = api.run_select(cfg, st)
    fmt.echo(fmt.stage_line(res))
    fmt.selected_table(rows)


@command("filter-evolve", runner=True)
def filter_evolve(opts: Options, config: ConfigArg, resume: ResumeEvoOpt = False) -> None:
    """Filter evolution for entrainment for every selected robot, then the evolved robot set."""
    from coroboree import api

    cfg, st = opts.config(config)
    res, p = api.run_filter_evolve(cfg, st, resume, TqdmProgress())
    fmt.echo(fmt.stage_line(res))
    if p.excluded:
        fmt.echo("no free gait, left out: " + ", ".join(p.excluded))
    fmt.echo(f"evolved robots: {len(p.filters)} (job {p.robots.key[:12]})")


@command("calibrate", runner=True)
def calibrate(
    opts: Options,
    config: ConfigArg,
    morphology: Annotated[
        str | None,
        typer.Option("--morphology", help="quad or hex only (the other keeps its default body)."),
    ] = None,
    resume: ResumeEvoOpt = False,
    write: Annotated[
        Path | None,
        typer.Option(
            "--write",
            help="Where to write the calibrated bodies (default: the file CONFIG's bodies_from names, else calibrated.toml, beside CONFIG).",
            show_default=False,
        ),
    ] = None,
    check: Annotated[
        bool,
        typer.Option(
            "--check",
            help="Do not calibrate: measure the targets on CONFIG's bodies from the record-free runs of the study's 36 robots.",
        ),
    ] = False,
) -> None:
    """Fit each morphology's body and step sensor to the study's free-run data (CMA-ES)."""
    from coroboree import api

    if check:
        cfg, st = opts.config(config)
        fmt.calibration_check(cfg.name, api.check_calibration(cfg, st, TqdmProgress()))
        return
    cfg, st = opts.config(config, bodies_optional=True)
    own = cfg.bodies_from if cfg.bodies_from not in ("", "default") else "calibrated.toml"
    target = write if write is not None else config.parent / own
    res = api.run_calibrate(cfg, st, morphology, resume, target, TqdmProgress())
    fmt.calibration(res)


# --- the whole pipeline -------------------------------------------------------------------------


@command("init")
def init(
    opts: Options,
    folder: Annotated[Path, typer.Argument(help="Where to write the copies (created if needed).")],
    force: Annotated[bool, typer.Option("--force", help="Overwrite files already there.")] = False,
) -> None:
    """Write editable copies of the built-in configs (quick, study, paper, ...) into FOLDER."""
    from coroboree import api

    for path in api.init_configs(folder, force):
        fmt.echo(str(path))
    fmt.echo(f"then: coro run {folder / 'quick.toml'}")


@command("run", runner=True)
def run(
    opts: Options,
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
) -> None:
    """The whole pipeline: evolve, select, filter-evolve, record-free, pairs, analyze, report."""
    from coroboree import api

    cfg, st = opts.config(config)
    result = api.run_pipeline(cfg, st, resume, out, TqdmProgress())
    fmt.free_tables(result.pairs.free)
    bad = fmt.report_failures(result.pairs.free.report, "free run")
    for s in result.pairs.sweeps:
        bad |= fmt.report_failures(s.report, "pair")
        if s.traces is not None:
            bad |= fmt.report_failures(s.traces, "trace")
    for r in result.stats:
        fmt.echo(fmt.sweep_line(r))
    fmt.echo(f"report: {result.report}")
    if bad:
        raise typer.Exit(1)


@command("status")
def status(
    opts: Options,
    config: Annotated[
        Path | None, typer.Argument(help="Experiment TOML; without it, what the store holds.")
    ] = None,
    verify: Annotated[
        bool,
        typer.Option(
            "--verify",
            help="Re-hash every table (slow) instead of trusting the state record, which "
            "skips tables whose size and timestamps are unchanged since they were checked.",
        ),
    ] = False,
) -> None:
    """Per stage: how many jobs are done, missing, failed (or corrupt)."""
    from coroboree import api

    if config is None:
        st = opts.open_store()
        fmt.store_summary(st.root, st.summary(verify))
        return
    cfg, st = opts.config(config)
    fmt.pipeline_status(cfg.name, st.root, api.pipeline_status(cfg, st, verify))


@command("dag")
def dag(
    opts: Options,
    config: ConfigArg,
    dot: Annotated[bool, typer.Option("--dot", help="Print Graphviz DOT instead of text.")] = False,
) -> None:
    """The config's pipeline as a graph: stages, their jobs, and where each job's inputs come from."""
    from coroboree import api

    cfg, st = opts.config(config)
    fmt.dag(cfg.name, api.pipeline_dag(cfg, st), dot)


@command("report")
def report(
    opts: Options,
    out: Annotated[
        Path, typer.Option("--out", help="Folder for index.html and its figures.")
    ] = Path("report"),
) -> None:
    """Write the HTML report (the study's figures and statistics) for every pair sweep in the store."""
    from coroboree.errors import CoroError
    from coroboree.report.build import build_report

    st = opts.open_store()
    if not st.root.is_dir():
        raise CoroError(f"the store {st.root} does not exist")
    fmt.echo(f"report: {build_report(st, out)}")


@command("why")
def why(
    opts: Options, key: Annotated[str, typer.Argument(help="A job key or its first characters.")]
) -> None:
    """Print a job's key ingredients (kind, parameters, input keys, versions) and its state."""
    from coroboree import api

    fmt.explanation(api.explain(opts.open_store(), key))


# --- SQL over the store ---


@command("sql")
def sql(
    opts: Options,
    query: Annotated[
        str | None,
        typer.Argument(
            help='DuckDB SQL over the store\'s views, e.g. "SELECT gamma, count(*) FROM sweeps GROUP BY gamma".',
            show_default=False,
            metavar="QUERY",
        ),
    ] = None,
    schema: Annotated[
        bool, typer.Option("--schema", help="List the views, their columns and jobs instead.")
    ] = False,
    csv_out: Annotated[bool, typer.Option("--csv", help="Print CSV instead of a table.")] = False,
    json_out: JsonOpt = False,
) -> None:
    """SQL over the done jobs: one view per table kind (pair_rows, sweeps, free_runs, ...), every row with its job_key."""
    from coroboree.errors import CoroError
    from coroboree.store import sql as store_sql

    if csv_out and json_out:
        raise CoroError("--csv and --json exclude each other")
    if schema == (query is not None):
        raise CoroError("give a QUERY or --schema")
    if schema and csv_out:
        raise CoroError("--schema prints a table or --json, not --csv")
    st = opts.open_store()
    if not st.root.is_dir():
        raise CoroError(f"the store {st.root} does not exist")
    left_out: list[str] = []
    if schema:
        infos = store_sql.schema(st, left_out)
        fmt.sql_left_out(left_out)
        fmt.sql_schema(infos, json_out)
        return
    table = store_sql.query(st, query, left_out)
    fmt.sql_left_out(left_out)
    fmt.sql_result(table, "json" if json_out else "csv" if csv_out else "table")


# --- housekeeping -------------------------------------------------------------------------------


@command("gc")
def gc(
    opts: Options,
    configs: Annotated[
        list[Path] | None,
        typer.Argument(help="Experiment TOMLs whose jobs' checkpoints and copies are kept too."),
    ] = None,
    dry_run: Annotated[
        bool,
        typer.Option("--dry-run/--delete", help="Only say what would be freed (the default)."),
    ] = True,
    quarantine: Annotated[
        bool, typer.Option("--quarantine", help="Also free the corrupt folders in quarantine/.")
    ] = False,
    paths: Annotated[bool, typer.Option("--paths", help="List every path.")] = False,
) -> None:
    """Free what the store no longer needs; done jobs and failed records are never removed.

    Frees staging folders in tmp/ and stray temp files of writers that are gone (on this host: their pid is not alive; of another host: nothing changed for 24 h, as its pid cannot be checked from here; hosts that share a name must share process ids), checkpoints of evolution and calibration runs whose job is done, and with --quarantine the quarantined folders.
    """
    from coroboree import api

    cfgs = [opts.config(c)[0] for c in configs or []]
    st = opts.open_store(cfgs[0] if cfgs else None)
    plan, freed = api.collect_garbage(st, cfgs, quarantine, delete=not dry_run)
    fmt.gc_plan(plan, freed, paths)


def main() -> None:
    """Entry point of the ``coro`` script."""
    try:
        app()
    except SystemExit as exc:
        sys.exit(exc.code)
