"""Calibrating the bodies to the study's free-run data (coro calibrate); the loop and the
calibrated config it writes are in ``pipeline.calibration_run``."""

from __future__ import annotations

from pathlib import Path

from coroboree.api.pairs import record_free
from coroboree.config import ExperimentConfig
from coroboree.method.calibration import Evaluation
from coroboree.pipeline import calibration_run
from coroboree.pipeline.calibration_run import CalibrationResult
from coroboree.pipeline.jobs import SILENT, Progress
from coroboree.store.store import Store

__all__ = ["CalibrationResult", "calibration_target", "check_calibration", "run_calibrate"]


def calibration_target(cfg: ExperimentConfig, config_path: Path, write: Path | None) -> Path:
    """Where ``coro calibrate CONFIG [--write W]`` writes the calibrated bodies: ``write``, else
    the file CONFIG's ``bodies_from`` names (else ``calibrated.toml``), beside CONFIG."""
    return calibration_run.calibration_target(cfg, config_path, write)


def run_calibrate(
    cfg: ExperimentConfig,
    store: Store,
    morphology: str | None = None,
    resume: bool = False,
    write: Path | None = None,
    progress: Progress = SILENT,
) -> CalibrationResult:
    """Fit the bodies and step sensors to the study's free runs (``pipeline.calibration``),
    then write the calibrated bodies as a config fragment to ``write`` (when given)."""
    return calibration_run.run_calibrate(cfg, store, morphology, resume, write, progress)


def check_calibration(
    cfg: ExperimentConfig, store: Store, progress: Progress = SILENT
) -> dict[str, Evaluation]:
    """The calibration targets on the config's bodies, measured on the record-free runs of the
    study's 36 robots (the project's own seeds, one run each), per morphology."""
    study = calibration_run.study_targets(cfg, store)
    res = record_free(cfg, store, "legacy", progress)
    return calibration_run.check_targets(store, study, res.free)
