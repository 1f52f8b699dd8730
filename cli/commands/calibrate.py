"""Calibration of the bodies to the study's free runs: ``coro calibrate``."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated, Any

import typer
from coroboree.cli.app import ConfigArg, Options, ResumeEvoOpt, check_output_file, command
from coroboree.cli.output import echo
from coroboree.cli.progress import TqdmProgress


@command("calibrate", runner=True)
def calibrate(
    opts: Options,
    config: ConfigArg,
    morphology: Annotated[
        str | None,
        typer.Option(
            "--morphology",
            help="quad or hex only (the other keeps its default body in the fit; the file written keeps CONFIG's other body).",
        ),
    ] = None,
    resume: ResumeEvoOpt = False,
    write: Annotated[
        Path | None,
        typer.Option(
            "--write",
            help="Where to write the calibrated bodies (default: the file CONFIG's bodies_from names, relative to CONFIG; else calibrated.toml in the bodies/ folder of CONFIG's configs, or beside CONFIG).",
            show_default=False,
        ),
    ] = None,
    check: Annotated[
        bool,
        typer.Option(
            "--check",
            help="Do not calibrate: measure the targets on CONFIG's bodies from the record-free runs of the study's 36 robots.",
        ),
    ] = False,
) -> None:
    """Fit each morphology's body and step sensor to the study's free-run data (CMA-ES)."""
    from coroboree import api

    if check:
        cfg, st = opts.config(config)
        calibration_check(cfg.name, api.check_calibration(cfg, st, TqdmProgress()))
        return
    cfg, st = opts.config(config, bodies_optional=True)
    target = api.calibration_target(cfg, config, write)
    check_output_file("--write" if write is not None else "the calibrated bodies", target)
    res = api.run_calibrate(cfg, st, morphology, resume, target, TqdmProgress())
    calibration(res)


def calibration_targets(t: dict[str, Any]) -> None:
    """The target measures of one morphology's calibration (``calibration.evaluate``)."""
    echo(
        f"  mean input: Spearman {t['input_spearman']:+.2f}, median {t['input_median_ours']:.2f} "
        f"vs the study's {t['input_median_study']:.2f} (ratio {t['input_median_ratio']:.2f})"
    )
    periods = f"{t['periods_within']} of {t['walkers']}"
    if "periods_within_all" in t:
        periods += f" (of all 18: {t['periods_within_all']})"
    echo(
        f"  draggers: {t['draggers_found']} of the study's {t['draggers_study']}, {t['draggers_extra']} extra; "
        f"free periods within 2 frames: {periods}; walking: {t['walking']} of {t['walkers']}"
    )
    if "forward_median" in t:
        echo(
            f"  forward travel in the free run: median {t['forward_median']:.2f} m, "
            f"{t['forward_positive']} of {t['walkers']} forward"
        )
    if "shape_spearman" in t:
        echo(
            f"  d(x_F, z_T) per teacher: Spearman {t['shape_spearman']:+.2f}, median "
            f"{t['shape_median_ours']:.3f} vs {t['shape_median_study']:.3f}; heights: Spearman {t['height_spearman']:+.2f}"
        )


def calibration(res: Any) -> None:
    """``coro calibrate``: per job the loss, the target measures and the body it found."""
    for key, best in res.best:
        if best is None:
            continue
        echo(
            f"{best['morphology']}: loss {best['loss']:.3f} after {best['evaluations']} evaluations (calibrate {key[:12]})"
        )
        calibration_targets(json.loads(best["targets"]))
        echo("  terms: " + ", ".join(f"{k} {v:.3f}" for k, v in json.loads(best["terms"]).items()))
    if res.written is not None:
        echo(f"calibrated bodies: {res.written}")


def calibration_check(name: str, evaluations: dict[str, Any]) -> None:
    """``coro calibrate --check``: the targets on the config's bodies, from its free runs."""
    echo(f"{name}: the calibration's targets on the record-free runs of the study's 36 robots")
    for morph, ev in evaluations.items():
        echo(f"{morph}: loss {ev.loss:.3f}")
        calibration_targets(ev.targets)


@command("fit-pairs", runner=True)
def fit_pairs(
    opts: Options,
    config: ConfigArg,
    write: Annotated[
        Path | None,
        typer.Option(
            "--write",
            help="Where to write the fitted bodies (default: the file CONFIG's bodies_from names, relative to CONFIG).",
            show_default=False,
        ),
    ] = None,
) -> None:
    """The declared second stage: fit [pair_fit]'s body parameters on the study's training split of Γ = 10 pairs (learners quad_00, quad_02, …, hex_00, hex_02, …); an interrupted fit resumes."""
    from coroboree import api

    check_output_file("--write", write)
    cfg, st = opts.config(config, bodies_optional=True)
    res, written = api.run_pair_fit(cfg, st, config, write, TqdmProgress())
    c = res.candidates
    best = c.iloc[int(c["loss"].to_numpy().argmin())]
    start = c.iloc[0]
    echo(
        f"pair fit {res.key[:12]}: {len(c)} candidates; loss {start['loss']:.3f} at the start, {best['loss']:.3f} best (generation {best['generation']})"
    )
    for label, row in (("start", start), ("best", best)):
        t = json.loads(row["targets"])
        ours, study = t["ours"], t["study"]
        parts = [
            f"sync {_pct(ours.get('sync_success'))} vs {_pct(study.get('sync_success'))}",
            f"learned of ran {_pct(ours.get('learn_success_ran'))} vs {_pct(study.get('learn_success_ran'))}",
            f"stability sync {_num(ours.get('median_stability_sync'))} vs {_num(study.get('median_stability_sync'))}",
            f"learned {_num(ours.get('median_stability_learned'))} vs {_num(study.get('median_stability_learned'))}",
            f"paired {_num(ours.get('paired_learned_minus_sync'))} vs {_num(study.get('paired_learned_minus_sync'))}",
        ]
        echo(
            f"  {label} (train split): "
            + "; ".join(parts)
            + f"; draggers {','.join(t['draggers']) or '–'}"
        )
    echo(f"fitted bodies: {written}")


def _pct(v: Any) -> str:
    return "–" if v is None else f"{100 * v:.1f} %"


def _num(v: Any) -> str:
    return "–" if v is None else f"{v:+.3f}" if v < 0 else f"{v:.3f}"
