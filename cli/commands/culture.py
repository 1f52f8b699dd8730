"""Culture: transmission chains and robot societies (``coro chain``, ``coro society``)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer
from coroboree.cli.app import ConfigArg, Options, RobotsOpt, command
from coroboree.cli.output import echo, report_failures
from coroboree.cli.progress import TqdmProgress


@command("chain", runner=True)
def chain(
    opts: Options,
    config: ConfigArg,
    chains: Annotated[
        int | None, typer.Option("--chains", help="How many chains (default: the config's).")
    ] = None,
    length: Annotated[
        int | None, typer.Option("--length", help="Links per chain (default: the config's).")
    ] = None,
    seed_teacher: Annotated[
        str | None,
        typer.Option(
            "--seed-teacher", help="The robot whose free gait starts every chain (default: drawn)."
        ),
    ] = None,
    resume: Annotated[
        bool, typer.Option("--resume", help="Also retry links that failed before.")
    ] = False,
    robots: RobotsOpt = None,
    seed_wav: Annotated[
        Path | None,
        typer.Option("--seed-wav", help="Start every chain from this sound (a WAV) instead."),
    ] = None,
) -> None:
    """Transmission chains: each learner's learned gait teaches the next; one job per link."""
    from coroboree import api

    cfg, st = opts.config(config)
    res = api.run_chains(
        cfg, st, chains, length, seed_teacher, resume, TqdmProgress(), robots, seed_wav
    )
    bad = False
    for rep in res.reports:
        bad |= report_failures(rep, "chain")
    done = sum(k is not None for k in res.keys)
    echo(
        f"{len(res.chains)} chains of {cfg.chain.length if length is None else length} links: "
        f"{done} stored, {res.broken} broken before their end (feedback did not run)"
    )
    for r in res.reports:
        echo(f"  {r.desc}: {r.total} jobs, {r.ran} run, {r.already_done} already done")
    if bad:
        raise typer.Exit(1)


@command("society", runner=True)
def society(
    opts: Options,
    config: ConfigArg,
    size: Annotated[
        int | None, typer.Option("--size", help="Robots (default: the config's; 0: all).")
    ] = None,
    rounds: Annotated[
        int | None, typer.Option("--rounds", help="Rounds (default: the config's).")
    ] = None,
    topology: Annotated[
        str | None, typer.Option("--topology", help="ring | random | full (default: the config's).")
    ] = None,
    resume: Annotated[
        bool, typer.Option("--resume", help="Also retry learnings that failed before.")
    ] = False,
    robots: RobotsOpt = None,
) -> None:
    """A robot society: every round each robot learns a neighbour's current gait and adopts it on success."""
    from coroboree import api

    cfg, st = opts.config(config)
    res = api.run_society(cfg, st, size, rounds, topology, resume, TqdmProgress(), robots)
    society_rounds(st, res)


def society_rounds(store: Any, res: Any) -> None:
    """Per round of a society: adoptions, diversity and the largest lineage."""
    from coroboree import api

    echo(f"society of {len(res.members)} robots, {len(res.rounds) - 1} rounds")
    echo("round  learned  adopted  period clusters  mean d    largest lineage")
    for row in api.society_summaries(store, res):
        echo(
            f"{row['round']:>5}  {row['successes']:>7}  {row['adopted']:>7}  "
            f"{row['period_clusters']:>15}  {row['mean_pairwise_d']:.4f}  "
            f"{row['largest_origin']} ({row['largest_size']})"
        )
    echo(f"last round: job {res.rounds[-1][:12]}")
