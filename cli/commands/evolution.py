"""Evolution and configs: ``coro evolve``, ``coro select``, ``coro filter-evolve``, ``coro init``."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer
from coroboree.cli.app import ConfigArg, Options, ResumeEvoOpt, check_output_folder, command
from coroboree.cli.output import echo, stage_line
from coroboree.cli.progress import TqdmProgress


@command("evolve", runner=True)
def evolve(opts: Options, config: ConfigArg, resume: ResumeEvoOpt = False) -> None:
    """NSGA-III locomotion runs (per morphology and run) and their final re-evaluation."""
    from coroboree import api

    cfg, st = opts.config(config)
    for r in api.run_evolve(cfg, st, resume, TqdmProgress()):
        echo(stage_line(r))


@command("select", runner=True)
def select(opts: Options, config: ConfigArg) -> None:
    """Eq. 5: one controller per objective from every re-evaluated run (3 or 4 per run)."""
    from coroboree import api

    cfg, st = opts.config(config)
    res, rows = api.run_select(cfg, st)
    echo(stage_line(res))
    selected_table(rows)


@command("filter-evolve", runner=True)
def filter_evolve(opts: Options, config: ConfigArg, resume: ResumeEvoOpt = False) -> None:
    """Filter evolution for entrainment for every selected robot, then the evolved robot set."""
    from coroboree import api

    cfg, st = opts.config(config)
    res, p = api.run_filter_evolve(cfg, st, resume, TqdmProgress())
    echo(stage_line(res))
    if p.excluded:
        echo("no free gait, left out: " + ", ".join(p.excluded))
    echo(f"evolved robots: {len(p.filters)} (job {p.robots.key[:12]})")


@command("init")
def init(
    opts: Options,
    folder: Annotated[Path, typer.Argument(help="Where to write the copies (created if needed).")],
    force: Annotated[bool, typer.Option("--force", help="Overwrite files already there.")] = False,
) -> None:
    """Write editable copies of the built-in configs (quick, study, paper, ...) into FOLDER."""
    from coroboree import api
    from coroboree.study.data import DATA_ENV, legacy_folder

    check_output_folder("FOLDER", folder)
    for path in api.init_configs(folder, force):
        echo(str(path))
    legacy = legacy_folder()
    found = (
        "found" if legacy.is_dir() else f"not found; set ${DATA_ENV} to the folder holding legacy/"
    )
    echo(f"the study's data (study, paper, … configs): {legacy} ({found})")
    echo(f"then: coro run {folder / 'quick.toml'}")


def selected_table(rows: list[dict[str, Any]]) -> None:
    """``coro select``: each selected controller, its free period (s) and objectives F1..F4."""
    echo(
        f"{'robot':14s} {'body':5s} {'run':>3s} {'obj':>3s} {'z':>3s} {'free period s':>14s}  F1..F4"
    )
    for r in rows:
        fs = " ".join(f"{v:7.3f}" for v in r["objectives"])
        note = "" if r["free_period_s"] > 0 else "  (no gait: no filter evolved)"
        echo(
            f"{r['robot_id']:14s} {r['morphology']:5s} {r['run']:3d} {r['objective']:3d} {r['z']:3d} {r['free_period_s']:14.3f}  {fs}{note}"
        )
