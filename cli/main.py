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


def main() -> None:
    """Entry point of the ``coro`` script."""
    try:
        app()
    except SystemExit as exc:
        sys.exit(exc.code)
