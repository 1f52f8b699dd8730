"""The ``coro`` Typer app and what every command shares: its options, checks and error handling.

Options every command shares (``--store``, ``--debug``) and those of commands that run jobs
(``--workers``, ``--backend``, ``--scheduler``) are declared once below and added to each
command by :func:`command`, so that they keep their place after the command
(``coro pairs CONFIG --store S``). :func:`command` also checks the numeric options before any
work starts and turns errors into one line on stderr and exit code 1 (a traceback only with
``--debug``). Typer's own usage errors exit 2.
"""

from __future__ import annotations

import copy
import dataclasses
import functools
import inspect
import os
import sys
import traceback
import typing
from collections.abc import Callable
from pathlib import Path
from typing import Annotated, Any

import typer
from coroboree.cli.options import number_parser
from rich.markup import escape
from typer.core import TyperGroup, TyperOption
from typer.models import ParameterInfo

# The order of ``coro --help``'s command list; main.py sets it (commands it does not name
# follow, in the order they were registered).
LISTING: list[str] = []


def _flag_type(self: TyperOption, ctx: Any) -> str | None:
    """A flag takes no value, so its help shows none (Typer would print ``<bool>``, and a
    reader would then write ``--delete true``); every other option as Typer shows it."""
    if self.is_flag and self.metavar is None:
        return None
    return _TYPED(self, ctx)


_TYPED = TyperOption.display_type_rich
TyperOption.display_type_rich = _flag_type  # type: ignore[method-assign]


# Click's base of every usage error (Typer may vendor Click, so it is found from a class that
# Typer exports rather than imported by name).
ClickException = next(c for c in typer.BadParameter.__mro__ if c.__name__ == "ClickException")
UsageError = next(c for c in typer.BadParameter.__mro__ if c.__name__ == "UsageError")


def usage_error(exc: Any) -> typer.Exit:
    """Print a Click usage error as one line on stderr; the Exit (code 2) to raise."""
    ctx = getattr(exc, "ctx", None)
    where = ctx.command_path if ctx is not None else "coro"
    typer.echo(f"coro: usage error: {exc.format_message()} (see '{where} --help')", err=True)
    return typer.Exit(exc.exit_code)


class ListedGroup(TyperGroup):
    """The top-level group: its commands in :data:`LISTING`'s order, sub-apps included (Typer
    would put them after the plain commands); usage errors (an unknown option, a bad value, a
    missing argument) as one line, exit 2."""

    def __init__(self, **kw: Any) -> None:
        super().__init__(**kw)
        rank = {name: i for i, name in enumerate(LISTING)}
        names = sorted(self.commands, key=lambda n: rank.get(n, len(rank)))
        self.commands = {n: self.commands[n] for n in names}

    def parse_args(self, ctx: Any, args: list[str]) -> list[str]:
        try:
            return super().parse_args(ctx, args)
        except ClickException as exc:
            if type(exc).__name__ == "NoArgsIsHelpError":  # Typer prints the help
                raise
            raise usage_error(exc) from None

    def invoke(self, ctx: Any) -> Any:
        try:
            return super().invoke(ctx)
        except ClickException as exc:
            if type(exc).__name__ == "NoArgsIsHelpError":
                raise
            raise usage_error(exc) from None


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
    store_use: str = "writes"

    def open_store(self, cfg: Any = None):
        """--store, else $CORO_STORE, else the config's store, else ./store; checked once here
        for every command: a store that is a file is an error (``Store`` checks), and so is a
        missing store for a command that only reads results (``store_use`` "reads")."""
        from coroboree.api.store import existing_store
        from coroboree.store.store import STORE_ENV, Store

        if self.store is not None:
            st = Store(self.store)
        elif os.environ.get(STORE_ENV) or cfg is None:
            st = Store()
        else:
            st = Store(cfg.store or None)
        return existing_store(st) if self.store_use == "reads" else st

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
                "--backend",
                help="loky | dask | slurm | ray | sequential (default: the config's).",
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
    except (typer.Exit, typer.Abort, ClickException):  # Typer's own: a usage error exits 2
        raise
    except (CoroError, GenotypeError, StoreError) as exc:
        if debug:
            traceback.print_exc()
        fail(str(exc))
    except BrokenPipeError:  # the reader went away (| head): stop quietly
        sys.stderr.close()
        raise typer.Exit(0) from None
    except KeyboardInterrupt as exc:
        kept = getattr(exc, "summary", "") or (
            "every job that finished is kept in the store; run the same command again to continue"
        )
        typer.echo(f"coro: interrupted: {kept}", err=True)
        raise typer.Exit(130) from None
    except Exception as exc:  # an unexpected failure still gets one line
        if debug:
            traceback.print_exc()
        fail(f"{type(exc).__name__}: {exc} (rerun with --debug for the traceback)")


# --- registration ----------------------------------------------------------------------------


# How a command uses its store: "writes" (it may create it), "reads" (it reports on results
# and a missing store is an error), "reports" (it describes a plan against the store and says
# so when the store does not exist yet).
STORE_USES = ("writes", "reads", "reports")


def with_shared_options(
    fn: Callable[..., Any], runner: bool = False, store: str = "writes"
) -> Callable[..., Any]:
    """``fn(opts, ...)`` as a Typer callable: the shared options (and with ``runner`` the
    runner's) added to its own, gathered into ``opts``; numbers parsed, errors guarded."""
    assert store in STORE_USES, store
    sig = inspect.signature(fn, eval_str=True)
    own = [p for n, p in sig.parameters.items() if n != "opts"]
    extra = (RUNNER if runner else []) + SHARED
    names = [p.name for p in extra]

    @functools.wraps(fn)
    def wrapper(**kwargs: Any) -> Any:
        opts = Options(**{n: kwargs.pop(n) for n in names}, store_use=store)

        return _guarded(opts.debug, lambda: fn(opts, **kwargs))

    params = [_as_written(p) for p in own + extra]
    wrapper.__signature__ = sig.replace(parameters=params)  # type: ignore[attr-defined]
    wrapper.__annotations__ = {p.name: p.annotation for p in params}
    wrapper.__doc__ = escape(_unwrapped(inspect.getdoc(fn) or ""))
    return wrapper


def _unwrapped(doc: str) -> str:
    """A docstring with each paragraph on one line (Rich keeps the code's line breaks)."""
    blocks = [" ".join(line.strip() for line in b.splitlines()) for b in doc.split("\n\n")]
    return "\n\n".join(blocks)


def _as_written(p: inspect.Parameter) -> inspect.Parameter:
    """``p`` with its help text shown as written (Rich markup escaped: "[bodies]" stays) and,
    for an int or float option, the one number parser of ``cli/options.py``."""
    if typing.get_origin(p.annotation) is not Annotated:
        return p
    base, *meta = typing.get_args(p.annotation)
    infos = [m for m in meta if isinstance(m, ParameterInfo)]
    if not infos:
        return p
    info = copy.copy(infos[0])
    if info.help:
        info.help = escape(info.help)
    number = _number_type(base)
    if number is not None and info.parser is None and getattr(info, "click_type", None) is None:
        info.parser = number_parser(p.name, whole=number is int)
    rest = [info if m is infos[0] else m for m in meta]
    return p.replace(annotation=Annotated[(base, *rest)])


def _number_type(tp: Any) -> type | None:
    """int or float when ``tp`` is one of them (or it | None), else None."""
    args = [a for a in typing.get_args(tp) if a is not type(None)] if typing.get_args(tp) else [tp]
    return args[0] if len(args) == 1 and args[0] in (int, float) else None


def command(
    name: str,
    *,
    runner: bool = False,
    store: str = "writes",
    on: typer.Typer | None = None,
    hidden: bool = False,
) -> Callable[[Callable[..., Any]], Any]:
    """Register ``fn(opts, ...)`` as the command ``name`` (of ``on``, default the app) with
    the shared options added; ``store``: how it uses its store (:data:`STORE_USES`)."""

    def deco(fn: Callable[..., Any]) -> Any:
        target = app if on is None else on
        return target.command(name, hidden=hidden)(with_shared_options(fn, runner, store))

    return deco


# --- output paths, checked before any work -----------------------------------------------------


def _existing_ancestor(path: Path) -> Path:
    """The nearest folder above ``path`` (or ``path`` itself) that exists."""
    here = path.absolute()
    while not here.exists() and here != here.parent:
        here = here.parent
    return here


def check_output_file(option: str, path: Path | None) -> None:
    """A file a command will write: its folder must exist and be writable, and the path must
    not be a folder; else one line naming the option and the path (before any work is done)."""
    from coroboree.errors import CoroError

    if path is None:
        return
    path = Path(path)
    folder = path.absolute().parent
    if path.is_dir():
        raise CoroError(f"{option} {path}: is a folder; give a file name")
    if not folder.is_dir():
        what = "is a file" if folder.exists() else "does not exist"
        raise CoroError(f"{option} {path}: the folder {folder} {what}")
    if not os.access(folder, os.W_OK):
        raise CoroError(f"{option} {path}: the folder {folder} is not writable")


def check_output_folder(option: str, path: Path | None) -> None:
    """A folder a command will write into (created if needed): it must not be a file, and the
    nearest folder above it that exists must be a writable folder."""
    from coroboree.errors import CoroError

    if path is None:
        return
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise CoroError(f"{option} {path}: is a file, not a folder")
    base = _existing_ancestor(path)
    if not base.is_dir():
        raise CoroError(f"{option} {path}: {base} is a file, not a folder")
    if not os.access(base, os.W_OK):
        raise CoroError(f"{option} {path}: {base} is not writable")
