"""``coro calibrate``: the calibrate jobs of a config run in chain order, the calibrated
bodies written as a config fragment, and ``--check`` (the targets measured on a config's
bodies from the record-free runs of the study's robots)."""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np

from coroboree.config import ExperimentConfig
from coroboree.errors import CoroError
from coroboree.method import calibration as method
from coroboree.pipeline.calibration import jobs as cal
from coroboree.pipeline.jobs import SILENT, Job, Progress, RunReport, must_succeed, run_jobs
from coroboree.pipeline.social.freerun import FreeRuns, load_free
from coroboree.store import schemas
from coroboree.store.store import JobSpec, Store
from coroboree.study.legacy import StudyFreeRuns

#: What ``--write`` defaults to when the config's bodies_from names no file: in the folder
#: ``bodies/`` beside the config (for a config in ``experimental/``, the one beside that
#: folder) when there is one, as in the shipped configs and ``coro init``'s copies, else
#: beside the config.
CALIBRATED_FILE = "calibrated.toml"


@dataclass(frozen=True)
class CalibrationResult:
    """The calibrate jobs run (in order), the best row of each, and the config written."""

    reports: tuple[RunReport, ...]
    best: tuple[tuple[str, dict[str, Any]], ...]  # (job key, best row)
    overrides: dict[str, dict[str, Any]]
    written: Path | None


def calibration_target(cfg: ExperimentConfig, config_path: Path, write: Path | None) -> Path:
    """Where ``coro calibrate CONFIG`` writes the calibrated bodies: ``write`` when given, else
    the file CONFIG's ``bodies_from`` names (relative to CONFIG's file; a built-in config's
    name finds its file), else ``calibrated.toml`` in the ``bodies/`` folder of CONFIG's
    configs (beside CONFIG when there is none)."""
    from coroboree.config.loading import BODIES_FOLDER, EXPERIMENTAL_FOLDER, resolve_config

    if write is not None:
        return write
    try:
        folder = resolve_config(config_path).parent
    except CoroError:  # not a file yet (nor a built-in name): where it would be
        folder = Path(config_path).parent
    if cfg.bodies_from not in ("", "default"):
        return Path(os.path.normpath(folder / cfg.bodies_from))
    up = folder.parent if folder.name == EXPERIMENTAL_FOLDER else folder
    for bodies in dict.fromkeys((folder / BODIES_FOLDER, up / BODIES_FOLDER)):
        if bodies.is_dir():
            return bodies / CALIBRATED_FILE
    return folder / CALIBRATED_FILE


def run_calibrate(
    cfg: ExperimentConfig,
    store: Store,
    morphology: str | None = None,
    resume: bool = False,
    write: Path | None = None,
    progress: Progress = SILENT,
) -> CalibrationResult:
    """Fit the bodies and step sensors to the study's free runs: every calibrate job of the
    chain not done yet, in turn, in this process (their candidates on the config's workers);
    then write the calibrated bodies as a config fragment to ``write`` (when given)."""
    from coroboree.pipeline.jobs import ordered_runner
    from coroboree.pipeline.legacy_import import import_robots

    if morphology is not None and morphology not in cal.MORPHS:
        raise CoroError(f"--morphology must be quad or hex, got {morphology!r}")
    legacy = cfg.robots.legacy_folder()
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
            reports.append(must_succeed(rep))
    best = tuple((s.key, cal.best_of(store, s)) for s in chain)
    overrides = cal.calibrated_overrides(store, chain)
    written = None
    if write is not None:
        # with --morphology the fragment keeps the config's other body, so that writing over
        # the config's own bodies_from loses nothing it held
        kept = {m: b for m, b in cfg.bodies.items() if m not in overrides and b}
        written = write_calibrated(Path(write), cfg.name, chain, overrides, kept)
    return CalibrationResult(tuple(reports), best, overrides, written)


def write_calibrated(
    path: Path,
    config: str,
    chain: list[JobSpec],
    overrides: dict[str, dict[str, Any]],
    kept: dict[str, dict[str, Any]] | None = None,
) -> Path:
    """Write the calibrated config fragment to ``path`` atomically (a temp file beside it,
    then renamed), its header naming ``config`` and the calibrate jobs of ``chain``; ``kept``:
    bodies of morphologies not calibrated here, written as they were in ``config``."""
    kept = kept or {}
    header = [
        f"Calibrated bodies and step sensors: written by 'coro calibrate' from {config}.",
        "Fitted to the study's free-run data only (mean inputs, free periods and heights,",
        "d(x_F, z_T)); its learning outcomes were not read. Jobs (coro why KEY):",
        *(
            f"  {s.params['morphology']} round {s.params['round']}: calibrate {s.key}"
            for s in chain
        ),
        *(f"  {m}: not calibrated here, the body {config} had" for m in sorted(kept)),
    ]
    return write_bodies(path, {**kept, **overrides}, header)


def write_bodies(path: Path, overrides: dict[str, dict[str, Any]], header: list[str]) -> Path:
    """Write a ``[bodies]`` config fragment (``calibrated_toml``) to ``path`` atomically: a temp
    file beside it, then renamed."""
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(calibrated_toml(overrides, header))
    tmp.replace(path)
    return path


def _toml_value(v: Any) -> str:
    """A TOML literal of a value of a body override."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list | tuple):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise TypeError(f"no TOML form for {v!r}")


def calibrated_toml(overrides: dict[str, dict[str, Any]], header: list[str]) -> str:
    """A config fragment with ``[bodies.<m>]`` (and ``[bodies.<m>.sensor]``) tables."""
    lines = [f"# {h}" if h else "#" for h in header]
    for morph in cal.MORPHS:
        if morph not in overrides:
            continue
        o = dict(overrides[morph])
        sensor = o.pop("sensor", None)
        lines += ["", f"[bodies.{morph}]"]
        lines += [f"{k} = {_toml_value(v)}" for k, v in sorted(o.items())]
        if sensor:
            lines += ["", f"[bodies.{morph}.sensor]"]
            lines += [f"{k} = {_toml_value(v)}" for k, v in sorted(sensor.items())]
    return "\n".join(lines) + "\n"


# --- coro calibrate --check ----------------------------------------------------------------


def study_targets(cfg: ExperimentConfig, store: Store) -> StudyFreeRuns:
    """The study's free-run measures (imported from the config's legacy folder if needed)."""
    study_spec = cal.import_study_free_runs(cfg.robots.legacy_folder(), store)
    return cal.load_study_targets(store, study_spec.key)


def check_targets(
    store: Store, study: StudyFreeRuns, free: FreeRuns
) -> dict[str, method.Evaluation]:
    """The calibration targets, per morphology, measured on ``free``: the stored record-free
    runs of the study's 36 robots (one run each, the project's own seeds)."""
    decays = {r.robot_id: r.spec().filter.decay for r in free.robots}
    learner_decays = tuple(decays[r] for r in study.robot_ids)
    runs = {}
    for r in free.robots:
        rec = store.record(schemas.RECORD_FREE.name, free.keys[r.robot_id])
        if rec is None:
            raise CoroError(f"the free run of {r.robot_id} failed: see 'coro status'")
        f = load_free(store, rec)
        runs[r.robot_id] = method.robot_run(
            r.robot_id,
            f.z_raw,
            f.motor,
            f.height,
            f.summary["forward_m"],
            float(np.hypot(f.x[-1] - f.x[0], f.y[-1] - f.y[0])),
            decays[r.robot_id],
            learner_decays,
            f.events,
        )
    out = {}
    for morph in cal.MORPHS:
        own = {k: v for k, v in runs.items() if k.startswith(morph + "_")}
        periods = {k: max(1, v.period) for k, v in own.items()}
        shape = method.d_free_target(own, runs, decays, periods)
        ev = method.evaluate(own, study, shape)
        ev.targets["periods_within_all"] = sum(
            method.period_ok(own[k].period, study.free_period_s[k]) for k in own
        )
        out[morph] = ev
    return out
