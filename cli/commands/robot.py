"""One robot, one pair: ``coro sim``, ``coro learn``."""

from __future__ import annotations

import os
import sys
from pathlib import Path
from typing import Annotated, Any

import typer
from coroboree.cli.app import (
    ConfigOpt,
    ImpulseOpt,
    Options,
    UsageError,
    check_output_file,
    command,
)
from coroboree.cli.output import echo

from coroboree.study.paper import FOOT_DRAGGER_INPUT, PAPER_GAMMA


@command("sim")
def sim(
    opts: Options,
    robot: Annotated[
        str, typer.Argument(help="A robot id in the store (e.g. hex_03) or a genotype JSON file.")
    ],
    seconds: Annotated[float, typer.Option(help="Duration, s.")] = 60.0,
    drive: Annotated[float, typer.Option(help="Brain-stem drive.")] = 0.5,
    direction: Annotated[
        float | None,
        typer.Option(
            help="Quadruped upper-leg offset (rad) or hexapod coxa coefficient; default: the morphology's forward value."
        ),
    ] = None,
    seed: Annotated[int, typer.Option(help="CPG seed (the filter uses seed + 1).")] = 1,
    plot: Annotated[
        Path | None, typer.Option(help="Write joint targets, contacts and tilt to this PNG.")
    ] = None,
    video: Annotated[
        Path | None, typer.Option(help="Write an MP4 rendered offscreen (needs MUJOCO_GL).")
    ] = None,
    config: ConfigOpt = None,
) -> None:
    """Run one robot freely on its MuJoCo body and print what it did."""
    from coroboree import api

    check_output_file("--plot", plot)
    check_output_file("--video", video)
    if video is not None:
        os.environ.setdefault("MUJOCO_GL", "egl")
    cfg, st = opts.config(config)
    res = api.simulate(cfg, st, robot, seconds, drive, direction, seed)
    sim_summary(res, drive, cfg.protocol.period)
    if plot is not None:
        from coroboree.report.figures.runplot import plot_run

        plot_run(res.robot, res.trajectory, plot)
        echo(f"plot: {plot}")
    if video is not None:
        from tqdm import tqdm

        from coroboree.robot.sim.video import render_video

        total = (res.trajectory.n_frames + 1) // 2  # render_video's default: every 2nd frame
        with tqdm(total=total, desc="video", unit="frame", disable=not sys.stderr.isatty()) as bar:
            frames = render_video(res.robot, res.trajectory, video, res.body, on_frame=bar.update)
        echo(f"video: {video} ({frames} frames)")


@command("learn")
def learn(
    opts: Options,
    teacher: Annotated[
        str,
        typer.Argument(
            help="Teacher robot id (or genotype file); with --teacher-wav, the learner."
        ),
    ],
    learner: Annotated[
        str | None,
        typer.Argument(help="Learner robot id (or genotype file)."),
    ] = None,
    config: ConfigOpt = None,
    gamma: Annotated[float, typer.Option("--gamma", help="LIF decay Γ, 1/s.")] = PAPER_GAMMA,
    plot: Annotated[
        Path | None, typer.Option("--plot", help="Write the pair's figure to this PNG.")
    ] = None,
    teacher_wav: Annotated[
        Path | None,
        typer.Option(
            "--teacher-wav",
            help="A WAV as the teacher (its onsets, coro listen); then give only LEARNER.",
        ),
    ] = None,
    impulse: ImpulseOpt = None,
) -> None:
    """One teacher-learner pair through the protocol, with its autocorrelations, feedback, weights and threshold."""
    from coroboree import api
    from coroboree.errors import CoroError

    check_output_file("--plot", plot)
    cfg, st = opts.config(config)
    if teacher_wav is not None:
        if learner is not None:
            raise UsageError("with --teacher-wav give only the LEARNER")
        out = api.learn_from_sound(cfg, st, teacher_wav, teacher, gamma, impulse)
    elif learner is None:
        raise UsageError("Missing argument 'LEARNER' (or --teacher-wav FILE LEARNER).")
    elif impulse is not None:
        raise CoroError("--impulse is for a sound teacher (--teacher-wav)")
    else:
        out = api.learn_pair(cfg, st, teacher, learner, gamma)
    learn_row(out.row, gamma, cfg.protocol.period)
    echo(f"pair job {out.pair_key[:12]} (hear it: coro sonify {out.pair_key[:12]} --out F)")
    if plot is not None:
        from coroboree.report.figures.pairplot import plot_pair

        plot_pair(out.row, out.traces, plot)
        echo(f"plot: {plot}")


def sim_summary(res: Any, drive: float, convention: str = "ours") -> None:
    """``coro sim``: distance (m), speed (m/s), height, period (s), input and steps of one run;
    under a config whose pairs report periods by the authors' convention, that period too."""
    from coroboree.method.gaits import period_by

    s, r = res.summary, res.robot
    echo(f"{s.robot_id} ({r.morphology}), {s.seconds:g} s, drive {drive:g}")
    echo(f"  distance     {s.forward_m:+.3f} m forward, {s.sideways_m:+.3f} m sideways")
    echo(f"  speed        {s.speed_m_s:.3f} m/s")
    echo(f"  mean height  {s.mean_height:.3f} (of standing height)")
    echo(
        f"  period       {s.period_s:.3f} s, the true lag (fundamental {s.fundamental_s:.3f} s), stability {s.stability:.3f}"
    )
    if convention == "authors":
        echo(
            f"               {period_by(res.trajectory, 'authors'):.3f} s by the authors' convention "
            "(one frame short; this config's pairs report their periods so)"
        )
    echo(
        f"  mean input   {s.mean_input:.3f}"
        + (
            f"  (foot-dragger: <= {FOOT_DRAGGER_INPUT:g})"
            if s.mean_input <= FOOT_DRAGGER_INPUT
            else ""
        )
    )
    echo(
        "  steps/period "
        + " ".join(f"{v:.2f}" for v in s.steps_per_period)
        + "  (per foot, body order)"
    )


LEARN_MEASURES = (
    "mean_input",
    "free_period",
    "sync_period",
    "learn_period",
    "sync_stability",
    "learn_stability",
    "d_sync_free",
    "d_sync_target",
    "d_learn_free",
    "d_learn_target",
    "d_feedback_target",
    "mean_feedback",
)


PROTOCOL_ENDS = {
    "learned": "every stage ran (sync, feedback learning, self-synchronised walk)",
    "no_delays": "stopped after sync (no feedback delay was learned)",
}
VERDICT_STAGES = (("sync", "sync success", "x_S"), ("learn", "learned success", "x_L"))


def verdict_lines(row: dict[str, Any]) -> list[str]:
    """The study's two verdicts for one pair, by the analysis rule (``row_success``): a stage
    succeeds when its gait is closer to the teacher's input than to the learner's free gait,
    d(x, x_F) > d(x, z_T)."""
    from coroboree.method.statistics.analysis import row_success

    lines = []
    for stage, name, x in VERDICT_STAGES:
        ok = row_success(row, stage)
        free, target = row.get(f"d_{stage}_free"), row.get(f"d_{stage}_target")
        if ok is None:
            lines.append(f"  {name:16s} no   (the stage did not run)")
            continue
        sign = ">" if ok else "≤"
        lines.append(
            f"  {name:16s} {'yes' if ok else 'no ':4s} d({x}, x_F) {free:.4f} {sign} d({x}, z_T) {target:.4f}"
        )
    return lines


#: What a pair's periods are, by the config's period convention (``protocol.period``).
PERIOD_NAMES = {
    "ours": "s, the true lag",
    "authors": "s, by the authors' convention (one frame short of the true lag)",
}


def learn_row(row: dict[str, Any], gamma: float, convention: str = "ours") -> None:
    """``coro learn``: a pair's outcome (the protocol's end and the study's two verdicts), its
    measures (periods in s, named by the config's period convention), weights and thresholds."""
    end = PROTOCOL_ENDS.get(row["status"], row["status"])
    echo(f"{row['teacher']} -> {row['learner']}  Γ={gamma:g}  protocol: {end}")
    for line in verdict_lines(row):
        echo(line)
    for k in LEARN_MEASURES:
        v = row.get(k)
        unit = f"  ({PERIOD_NAMES[convention]})" if k.endswith("_period") and v is not None else ""
        echo(f"  {k:18s} {'–' if v is None else f'{v:.4f}'}{unit}")
    if row.get("weights") is not None:
        echo("  weights            " + " ".join(f"{w:.3f}" for w in row["weights"]))
        echo("  thresholds         " + " ".join(str(t) for t in row["thresholds"]))
