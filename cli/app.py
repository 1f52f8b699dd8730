"""The ``coro`` Typer app and what every command shares: its options, checks and error handling.

Options every command shares (``--store``, ``--debug``) and those of commands that run jobs
(``--workers``, ``--backend``, ``--scheduler``) are declared once below and added to each
command by :func:`command`, so that they keep their place after the command
(``coro pairs CONFIG --store S``). :func:`command` also checks the numeric options before any
work starts and turns errors into one line on stderr and exit code 1 (a traceback only with
``--debug``). Typer's own usage errors exit 2.
"""

from __future__ import annotations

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
from typer.core import TyperGroup

# The order of ``coro --help``'s command list; main.py sets it (commands it does not name
# follow, in the order they were registered).
LISTING: list[str] = []


class ListedGroup(TyperGroup):
    """The top-level group: its commands in :data:`LISTING`'s order, sub-apps included (Typer
    would put them after the plain commands)."""

    def __init__(self, **kw: Any) -> None:
        super().__init__(**kw)
        rank = {name: i for i, name in enumerate(LISTING)}
        names = sorted(self.commands, key=lambda n: rank.get(n, len(rank)))
        self.commands = {n: self.commands[n] for n in names}


app = typer.Typer(
    name="coro",
    cls=ListedGroup,
    help="Experiment orchestrator for social learning of gaits in robot ecosystems.",
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
)


# --- shared options --------------------------------------------------------------------------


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

# Arguments and options that several commands declare alike.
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


# --- checks and errors -----------------------------------------------------------------------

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


# --- registration ----------------------------------------------------------------------------


def with_shared_options(fn: Callable[..., Any], runner: bool = False) -> Callable[..., Any]:
    """``fn(opts, ...)`` as a Typer callable: the shared options (and with ``runner`` the
    runner's) added to its own, gathered into ``opts``; numbers checked, errors guarded."""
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
    return wrapper


def command(
    name: str, *, runner: bool = False, on: typer.Typer | None = None, hidden: bool = False
) -> Callable[[Callable[..., Any]], Any]:
    """Register ``fn(opts, ...)`` as the command ``name`` (of ``on``, default the app) with
    the shared options added."""

    def deco(fn: Callable[..., Any]) -> Any:
        target = app if on is None else on
        return target.command(name, hidden=hidden)(with_shared_options(fn, runner))

    return deco
