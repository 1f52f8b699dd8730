"""``coro bench``: speed in one process, and the gait check of candidate body settings.

A Typer sub-app: ``coro bench physics|pairs|evolve|generation|gaits``, each with the options
that apply to it; ``coro bench`` alone is ``coro bench physics`` (and ``bodies``, its old
name, still works). The name may also follow options (``coro bench --config paper evolve``),
as when ``coro bench`` was one command taking the name as an argument.
"""

from __future__ import annotations

from typing import Annotated, Any

import typer
from coroboree.cli.app import (
    ConfigOpt,
    JsonOpt,
    Options,
    UsageError,
    app,
    command,
    with_shared_options,
)
from coroboree.cli.commands import bench_output as out
from coroboree.cli.progress import TqdmProgress
from typer.core import TyperGroup

from coroboree.study.paper import PAPER_GAMMA

UNKNOWN = "unknown benchmark {!r}; expected 'bodies', 'pairs', 'evolve', 'generation' or 'gaits'"


class NameAnywhere(TyperGroup):
    """A group whose sub-command name may come after options: those before it are handed to
    the sub-command; a name it does not know is a usage error (one line, exit 2)."""

    def parse_args(self, ctx: Any, args: list[str]) -> list[str]:
        return super().parse_args(ctx, name_first(args, self._value_options()))

    def _value_options(self) -> set[str]:
        params = [*self.params, *(p for c in self.commands.values() for p in c.params)]
        return {
            name
            for p in params
            if p.param_type_name == "option" and not p.is_flag and not p.count
            for name in (*p.opts, *p.secondary_opts)
        }

    def resolve_command(self, ctx: Any, args: list[str]) -> Any:
        name = args[0] if args else ""
        if name and name not in self.commands and not name.startswith("-"):
            raise UsageError(UNKNOWN.format(name), ctx)
        return super().resolve_command(ctx, args)


def name_first(args: list[str], value_options: set[str]) -> list[str]:
    """``args`` with the first positional word (the sub-command's name) moved to the front;
    ``value_options`` are the options that take the next word as their value."""
    i = 0
    while i < len(args):
        word = args[i]
        if word == "--":
            return args
        if word.startswith("-") and len(word) > 1:
            i += 2 if word in value_options else 1
            continue
        return [word, *args[:i], *args[i + 1 :]]
    return args


bench_app = typer.Typer(cls=NameAnywhere, no_args_is_help=False)

Robots = Annotated[
    str,
    typer.Option(
        help="Robot ids, comma-separated (default quad_01,hex_03 from the store, else random)."
    ),
]
Seconds = Annotated[float, typer.Option(help="Episode length, s.")]
Physics = Annotated[
    list[str] | None,
    typer.Option(
        help="A candidate body setting [quad.|hex.]field=value (repeat), e.g. timestep=0.0075 or collision=feet: timed beside the config's bodies."
    ),
]


def _bench(
    opts: Options,
    ctx: typer.Context,
    robots: Robots = "",
    seconds: Seconds = 60.0,
    physics: Physics = None,
    json_out: JsonOpt = False,
    config: ConfigOpt = None,
) -> None:
    """Measure speed in one process, or check that candidate body settings keep the gaits.

    Frames/s of the physics alone and of the closed loop, pair jobs, evolution; 'gaits' exits
    3 when the candidate settings do not keep the gaits. Without a COMMAND: the physics
    benchmark (coro bench physics)."""
    if ctx.invoked_subcommand is None:
        bench_physics(opts, robots, seconds, physics, json_out, config)


bench_app.callback(invoke_without_command=True)(with_shared_options(_bench))
app.add_typer(bench_app, name="bench")


def bench_physics(
    opts: Options,
    robots: Robots = "",
    seconds: Seconds = 60.0,
    physics: Physics = None,
    json_out: JsonOpt = False,
    config: ConfigOpt = None,
) -> None:
    """Frames/s of the physics alone (recorded joint targets replayed) and of the closed loop, per robot; with --physics also on the candidate bodies."""
    from coroboree import api

    cfg, st = opts.config(config)
    overrides = api.parse_physics(physics or [])
    out.bench_bodies(api.bench_bodies(cfg, st, robots, seconds, overrides), json_out)


command("physics", on=bench_app)(bench_physics)
command("bodies", on=bench_app, hidden=True)(bench_physics)


@command("pairs", on=bench_app)
def bench_pairs(
    opts: Options,
    robots: Annotated[
        str,
        typer.Option(
            help="Robot ids, comma-separated, or a robot set as in coro pairs (default quad_01,quad_05,hex_03,hex_08)."
        ),
    ] = "",
    pairs: Annotated[int, typer.Option(help="How many pairs to time.")] = 12,
    json_out: JsonOpt = False,
    config: ConfigOpt = None,
) -> None:
    """Pair jobs timed on one core, projected to the config's whole sweep on its workers."""
    from coroboree import api

    cfg, st = opts.config(config)
    out.bench_pairs(api.bench_pairs(cfg, st, robots, pairs), cfg.protocol.n_frames, json_out)


@command("evolve", on=bench_app)
def bench_evolve(
    opts: Options,
    individuals: Annotated[int, typer.Option(help="Random genotypes timed per body.")] = 16,
    physics: Physics = None,
    json_out: JsonOpt = False,
    config: ConfigOpt = None,
) -> None:
    """Locomotion evaluations/s per body and the projected hours of whole evolutions."""
    from coroboree import api

    cfg, _ = opts.config(config)
    overrides = api.parse_physics(physics or [])
    out.bench_evolve(api.bench_evolve(cfg, individuals, physics=overrides), json_out)


@command("generation", on=bench_app)
def bench_generation(
    opts: Options,
    generations: Annotated[
        int,
        typer.Option(help="Generations timed per body (the initial population is the first)."),
    ] = 2,
    json_out: JsonOpt = False,
    config: ConfigOpt = None,
) -> None:
    """Whole NSGA-III generations at the config's scale, timed (seconds per generation)."""
    from coroboree import api

    cfg, _ = opts.config(config)
    out.bench_generations(api.bench_generations(cfg, generations), cfg.name, json_out)


@command("gaits", on=bench_app)
def bench_gaits(
    opts: Options,
    physics: Annotated[
        list[str] | None,
        typer.Option(
            help="A candidate body setting [quad.|hex.]field=value (repeat), e.g. timestep=0.0075 or collision=feet: checked that it keeps the gaits."
        ),
    ] = None,
    gamma: Annotated[float, typer.Option(help="Γ of the compared pair sweeps.")] = PAPER_GAMMA,
    replicates: Annotated[int, typer.Option(help="Replicate free runs and sweeps per side.")] = 3,
    pair_robots: Annotated[
        int,
        typer.Option(help="Robots per morphology in the compared pair sweeps (5: 90 pairs)."),
    ] = 5,
    json_out: JsonOpt = False,
    config: ConfigOpt = None,
) -> None:
    """The gait-equivalence check of --physics settings: free runs and pair sweeps on the config's bodies and on the candidate's, beside a null of reference replicates (exit 3 when the candidate does not keep the gaits)."""
    from coroboree import api

    cfg, st = opts.config(config)
    overrides = api.parse_physics(physics or [])
    res = api.gait_check(
        cfg, st, overrides, gamma, replicates, pair_robots, progress=TqdmProgress()
    )
    out.bench_gaits(res, json_out)
    if not res.check.within_noise(res.null):
        raise typer.Exit(3)
