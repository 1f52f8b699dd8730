"""What several commands print alike: lines, free-run tables, job failures, stage lines.

Each family's own tables live beside its commands (``cli/commands/``).
"""

from __future__ import annotations

from typing import Any

import typer

from coroboree.study.paper import FOOT_DRAGGER_INPUT


def echo(line: str = "") -> None:
    """One line to stdout."""
    typer.echo(line)


def free_tables(res: Any) -> None:
    """The free runs of an ``api.FreeRunsResult``: the teachers', and the learners' when they
    run on other bodies."""
    if res.teachers is not res.free:
        echo("teachers (their free runs give the teacher signals):")
        free_table(res.teachers)
        echo("learners (on their own bodies):")
    free_table(res.free)


def free_table(free: Any) -> None:
    """The free runs of a robot set (a ``pipeline.freerun.FreeRuns``): input, period (s),
    stability, forward travel (m) and steps per period of each foot."""
    echo(
        f"{'robot':10s} {'body':5s} {'input':>7s} {'period s':>9s} {'stab':>6s} {'forward m':>10s}  steps/period per foot"
    )
    for r in free.robots:
        s = free.summaries.get(r.robot_id)
        if s is None:
            echo(f"{r.robot_id:10s} {r.morphology:5s}  (failed)")
            continue
        flag = "  foot-dragger" if s["dragger"] else ""
        steps = " ".join(f"{v:.2f}" for v in s["steps_per_period"])
        echo(
            f"{r.robot_id:10s} {r.morphology:5s} {s['mean_input']:7.2f} {s['period_s']:9.3f} "
            f"{s['stability']:6.3f} {s['forward_m']:10.2f}  {steps}{flag}"
        )
    echo(
        f"{len(free.stepping)} of {len(free.robots)} robots step (mean input > {FOOT_DRAGGER_INPUT:g}); {len(free.draggers)} foot-dragger(s) left out"
    )


def report_failures(report: Any, what: str) -> bool:
    """Print a run report's corrupt, failed and skipped jobs to stderr; True if any failed."""
    for path in report.corrupt:
        typer.echo(
            f"coro: {what} job {path} was corrupt (checksum or done-record); moved to quarantine and redone",
            err=True,
        )
    for label, key, err in report.failed:
        typer.echo(f"coro: {what} {label} ({key[:12]}) failed: {err}", err=True)
    for label, key, err in report.skipped_failed:
        typer.echo(
            f"coro: {what} {label} ({key[:12]}) failed earlier and was not retried (use --resume): {err}",
            err=True,
        )
    return not report.ok


def pairs_outcome(result: Any, sweep_lines: bool = True) -> bool:
    """The free runs and the pair sweeps of an ``api.PairsResult`` (``coro pairs``, ``coro
    run``): the free-run tables, every failure on stderr and, with ``sweep_lines``, a line per
    sweep and per trace batch. True if any job failed."""
    free_tables(result.free)
    bad = report_failures(result.free.report, "free run")
    variants = {getattr(s, "learned_stage", "paper") for s in result.sweeps}
    for s in result.sweeps:
        rep = s.report
        bad |= report_failures(rep, "pair")
        variant = getattr(s, "learned_stage", "paper")
        at = f"Γ={s.gamma:g}" + ("" if variants == {"paper"} else f" {variant}")
        replicate = getattr(s, "replicate", 0)
        at += f" replicate {replicate}" if replicate else ""
        if sweep_lines:
            state = f"sweep {s.sweep_key[:12]}" if s.sweep_key else "sweep incomplete"
            echo(
                f"{at}: {rep.total} pairs, {rep.already_done} already done, {rep.ran} run, {len(rep.failed)} failed; {state}"
            )
        if s.traces is not None:
            bad |= report_failures(s.traces, "trace")
            if sweep_lines:
                echo(f"{at}: traces of {s.traces.total} telling pairs, {s.traces.ran} run")
    return bad


def stage_line(r: Any) -> str:
    """One line per stage of jobs (a ``pipeline.jobs`` run report)."""
    return f"{r.desc}: {r.total} job(s), {r.already_done} already done, {r.ran} run"


def store_label(root: Any) -> str:
    """A store root as a report names it: its path, and a word when it does not exist yet."""
    from pathlib import Path

    return str(root) if Path(root).is_dir() else f"{root} (does not exist yet: nothing is done)"
