"""Calibrating the bodies to the study's free-run data (coro calibrate)."""

from __future__ import annotations

from dataclasses import dataclass
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np

from coroboree.api.evolution import _must_succeed
from coroboree.api.pairs import record_free
from coroboree.config import ExperimentConfig
from coroboree.errors import CoroError
from coroboree.pipeline.jobs import SILENT, Job, Progress, RunReport, run_jobs
from coroboree.store import schemas
from coroboree.store.store import Store


@dataclass(frozen=True)
class CalibrationResult:
    """The calibrate jobs run (in order), the best row of each, and the config written."""

    reports: tuple[RunReport, ...]
    best: tuple[tuple[str, dict[str, Any]], ...]  # (job key, best row)
    overrides: dict[str, dict[str, Any]]
    written: Path | None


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
    from coroboree.pipeline import calibration as cal
    from coroboree.pipeline.jobs import ordered_runner

    if morphology is not None and morphology not in cal.MORPHS:
        raise CoroError(f"--morphology must be quad or hex, got {morphology!r}")
    from coroboree.pipeline.legacy_import import import_robots

    legacy = Path(cfg.robots.legacy_path)
    robots_key = import_robots(legacy, store)  # genotypes only: no pair table is read
    study = cal.import_study_free_runs(legacy, store)
    reports = []
    with ordered_runner(cfg.runner) as runner:
        compute = partial(cal.compute_calibrate, runner=runner, resume=resume, progress=progress)
        while True:
            chain = cal.calibration_chain(cfg, store, robots_key, study.key, morphology)
            todo = [s for s in chain if store.status(s) != "done"]
            if not todo:
                break
            spec = todo[0]
            label = f"calibrate {spec.params['morphology']} round {spec.params['round']}"
            rep = run_jobs(store, [Job(spec, compute, label)], cfg.runner, label, here=True)
            reports.append(_must_succeed(rep))
    best = tuple((s.key, cal.best_of(store, s)) for s in chain)
    overrides = cal.calibrated_overrides(store, chain)
    written = None
    if write is not None:
        header = [
            f"Calibrated bodies and step sensors: written by 'coro calibrate' from {cfg.name}.",
            "Fitted to the study's free-run data only (mean inputs, free periods and heights,",
            "d(x_F, z_T)); its learning outcomes were not read. Jobs (coro why KEY):",
            *(
                f"  {s.params['morphology']} round {s.params['round']}: calibrate {s.key}"
                for s in chain
            ),
        ]
        write = Path(write)
        tmp = write.with_name(f".{write.name}.tmp")
        tmp.write_text(cal.calibrated_toml(overrides, header))
        tmp.replace(write)
        written = write
    return CalibrationResult(tuple(reports), best, overrides, written)


def check_calibration(
    cfg: ExperimentConfig, store: Store, progress: Progress = SILENT
) -> dict[str, Any]:
    """The calibration targets on the config's bodies, measured on the record-free runs of the
    study's 36 robots (the project's own seeds, one run each), per morphology."""
    from coroboree.method import calibration as cal
    from coroboree.pipeline import calibration as pcal
    from coroboree.pipeline.freerun import load_free

    legacy = Path(cfg.robots.legacy_path)
    study_spec = pcal.import_study_free_runs(legacy, store)
    study = pcal.load_study_targets(store, study_spec.key)
    res = record_free(cfg, store, "legacy", progress)
    decays = {r.robot_id: r.spec().filter.decay for r in res.free.robots}
    learner_decays = tuple(decays[r] for r in study.robot_ids)
    runs = {}
    for r in res.free.robots:
        rec = store.record(schemas.RECORD_FREE.name, res.free.keys[r.robot_id])
        if rec is None:
            raise CoroError(f"the free run of {r.robot_id} failed: see 'coro status'")
        f = load_free(store, rec)
        s = f.summary
        runs[r.robot_id] = cal.robot_run(
            r.robot_id,
            f.z_raw,
            f.motor,
            f.height,
            s["forward_m"],
            float(np.hypot(f.x[-1] - f.x[0], f.y[-1] - f.y[0])),
            decays[r.robot_id],
            learner_decays,
            f.events,
        )
    out = {}
    for morph in pcal.MORPHS:
        own = {k: v for k, v in runs.items() if k.startswith(morph + "_")}
        periods = {k: max(1, v.period) for k, v in own.items()}
        shape = cal.d_free_target(own, runs, decays, periods)
        ev = cal.evaluate(own, study, shape)
        ev.targets["periods_within_all"] = sum(
            cal.period_ok(own[k].period, study.free_period_s[k]) for k in own
        )
        out[morph] = ev
    return out
