"""Free runs and pair sweeps: ``coro record-free``, ``coro pairs``."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from coroboree.cli.app import ConfigArg, ImpulseOpt, Options, RobotsOpt, command
from coroboree.cli.options import numbers_parser
from coroboree.cli.output import free_tables, pairs_outcome, report_failures
from coroboree.cli.progress import TqdmProgress

from coroboree.errors import CoroError


@command("record-free", runner=True)
def record_free(opts: Options, config: ConfigArg, robots: RobotsOpt = None) -> None:
    """Each robot's free run: its teacher signal, period, stability and mean input (foot-draggers flagged)."""
    from coroboree import api

    cfg, st = opts.config(config)
    res = api.record_free(cfg, st, robots, TqdmProgress())
    free_tables(res)
    if report_failures(res.report, "free run"):
        raise typer.Exit(1)


@command("pairs", runner=True)
def pairs(
    opts: Options,
    config: ConfigArg,
    gamma: Annotated[
        str | None,
        typer.Option(
            "--gamma",
            help="Γ values in 1/s, comma-separated (default: the config's).",
            parser=numbers_parser("gamma"),
            metavar="G,...",
        ),
    ] = None,
    robots: RobotsOpt = None,
    resume: Annotated[
        bool, typer.Option("--resume", help="Also retry pairs that failed before.")
    ] = False,
    teachers_wav: Annotated[
        Path | None,
        typer.Option(
            "--teachers-wav",
            help="Instead of the robots as teachers: every WAV in this folder teaches every learner of the robot set (one sound sweep per Γ).",
        ),
    ] = None,
    impulse: ImpulseOpt = None,
    learned_stage: Annotated[
        str | None,
        typer.Option(
            "--learned-stage",
            help="Learned-stage variants, comma-separated: paper, floor, slow, rehearse, afo, replay (default: the config's); one sweep per variant and Γ.",
            metavar="V,...",
        ),
    ] = None,
    replicates: Annotated[
        int | None,
        typer.Option(
            "--replicates",
            help="Run each sweep N times, replicate k > 0 with stage seeds of its own (default: the config's protocol.replicates, 1 unless it sets more).",
            metavar="N",
            min=1,
        ),
    ] = None,
) -> None:
    """Every teacher x learner pair through the learning protocol, one job per pair; done pairs are skipped."""
    from coroboree import api

    cfg, st = opts.config(config)
    if learned_stage:
        from coroboree.robot.control.learned_stage import LEARNED_STAGES

        names = [n.strip() for n in learned_stage.split(",")]
        unknown = [n for n in names if n not in LEARNED_STAGES]
        if unknown:
            raise CoroError(
                f"--learned-stage: expected each of {', '.join(LEARNED_STAGES)}, "
                f"got {', '.join(repr(n) for n in unknown)}"
            )
        cfg = api.with_learned_stages(cfg, names)
    gammas: tuple[float, ...] | None = gamma  # type: ignore[assignment]  (parsed: numbers_parser)
    if teachers_wav is not None:
        from coroboree.cli.commands.sound import sound_pairs

        if replicates is not None:
            raise CoroError("--replicates: sound teachers run one replicate (drop --replicates)")
        res = api.run_sound_pairs(
            cfg, st, teachers_wav, gammas, robots, resume, impulse, TqdmProgress()
        )
        if not sound_pairs(st, res):
            raise typer.Exit(1)
        return
    result = api.run_pairs(cfg, st, gammas, robots, resume, TqdmProgress(), replicates)
    if pairs_outcome(result):
        raise typer.Exit(1)
