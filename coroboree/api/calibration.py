"""Calibrating the bodies to the study's free-run data (coro calibrate): ``api.run_calibrate``
and ``api.calibration_target`` are ``pipeline.calibration.run``'s own (the loop and the
calibrated config it writes). The declared second stage on the study's training split of
pairs (coro fit-pairs) is ``pipeline.calibration.pair_fit``."""

from __future__ import annotations

from pathlib import Path

from coroboree.api.pairs import record_free
from coroboree.config import ExperimentConfig
from coroboree.method.calibration import Evaluation
from coroboree.pipeline.calibration import run as calibration_run
from coroboree.pipeline.calibration.pair_fit import PairFitResult
from coroboree.pipeline.calibration.run import CalibrationResult
from coroboree.pipeline.jobs import SILENT, Progress
from coroboree.store.store import Store

__all__ = [
    "CalibrationResult",
    "PairFitResult",
    "check_calibration",
    "run_pair_fit",
]


def check_calibration(
    cfg: ExperimentConfig, store: Store, progress: Progress = SILENT
) -> dict[str, Evaluation]:
    """The calibration targets on the config's bodies, measured on the record-free runs of the
    study's 36 robots (the project's own seeds, one run each), per morphology."""
    study = calibration_run.study_targets(cfg, store)
    res = record_free(cfg, store, "legacy", progress)
    return calibration_run.check_targets(store, study, res.free)


def run_pair_fit(
    cfg: ExperimentConfig,
    store: Store,
    config_path: Path,
    write: Path | None = None,
    progress: Progress = SILENT,
) -> tuple[PairFitResult, Path]:
    """``coro fit-pairs``: fit ``[pair_fit]``'s parameters on the study's training split of
    Γ = 10 pairs (``pipeline.pair_fit``), then write the best bodies to ``write`` (default:
    the file CONFIG's ``bodies_from`` names, relative to CONFIG), never over ``pair_fit.start``."""
    from coroboree.errors import CoroError
    from coroboree.pipeline.calibration import pair_fit

    if not cfg.pair_fit.start:
        raise CoroError(f"{config_path}: [pair_fit] start names no first-stage bodies file")
    target = calibration_run.calibration_target(cfg, config_path, write)
    if Path(target).resolve() == Path(cfg.pair_fit.start).resolve():
        raise CoroError(f"{target}: is pair_fit.start; the fit writes its bodies elsewhere")
    result = pair_fit.run_pair_fit(cfg, store, progress)
    return result, pair_fit.write_fitted(Path(target), cfg.name, result.key, result.best)
