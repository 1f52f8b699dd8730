"""Evolution: locomotion runs, selection, filter evolution, the evolved robots (coro evolve, select, filter-evolve, init)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from coroboree.config import ExperimentConfig
from coroboree.errors import CoroError
from coroboree.pipeline import plan
from coroboree.pipeline.evolution import run as evolution_run
from coroboree.pipeline.jobs import SILENT, Progress, RunReport
from coroboree.pipeline.jobs import must_succeed as _must_succeed  # noqa: F401  (the old name)
from coroboree.robot.robot import Robot
from coroboree.store.store import Store


def run_evolve(
    cfg: ExperimentConfig, store: Store, resume: bool = False, progress: Progress = SILENT
) -> list[RunReport]:
    """Every evolve job of the config, then the final re-evaluation of each."""
    return evolution_run.run_evolve(cfg, store, resume, progress)


def run_select(cfg: ExperimentConfig, store: Store) -> tuple[RunReport, list[dict[str, Any]]]:
    """Eq. 5 on every re-evaluated run; returns the selected robots."""
    return evolution_run.run_select(cfg, store)


def run_filter_evolve(
    cfg: ExperimentConfig, store: Store, resume: bool = False, progress: Progress = SILENT
) -> tuple[RunReport, plan.EvolutionPlan]:
    """Filter evolution for every selected robot with a gait, then the evolved robot set."""
    return evolution_run.run_filter_evolve(cfg, store, resume, progress)


def evolved_robots(cfg: ExperimentConfig, store: Store) -> list[Robot]:
    """This config's evolved robot set (the robots job of its plan)."""
    robots = plan.evolved_robots(cfg, store)
    if robots is None:
        raise CoroError(
            f"this config's evolved robots are not in the store {store.root} "
            "(run 'coro evolve', 'coro select' and 'coro filter-evolve', or 'coro run')"
        )
    return robots


def init_configs(folder: Path, force: bool = False) -> list[Path]:
    """Copy the built-in configs into ``folder``, in the same subfolders (``bodies/``,
    ``experimental/``) so that their relative paths still hold; refuses to overwrite a file
    unless ``force``."""
    from coroboree.config.loading import packaged_config_files

    sources = packaged_config_files()
    if not sources:
        raise CoroError("no built-in configs are installed with this package")
    folder = Path(folder)
    targets = {folder / rel: path for rel, path in sources.items()}
    clash = sorted(str(t) for t in targets if t.exists())
    if clash and not force:
        raise CoroError(f"{clash[0]} exists (use --force to overwrite); nothing written")
    for target, source in sorted(targets.items()):
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_bytes(source.read_bytes())
    return sorted(targets)
