"""The whole pipeline: ``coro run``, ``coro status``, ``coro dag``, ``coro report``."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer
from coroboree.cli.app import ConfigArg, Options, check_output_folder, command
from coroboree.cli.output import echo, free_tables, report_failures, store_label
from coroboree.cli.progress import TqdmProgress


@command("run", runner=True)
def run(
    opts: Options,
    config: ConfigArg,
    resume: Annotated[
        bool,
        typer.Option(
            "--resume", help="Continue interrupted evolution runs and retry failed pairs."
        ),
    ] = False,
    out: Annotated[
        Path | None, typer.Option("--out", help="Report folder (default report/<config name>).")
    ] = None,
) -> None:
    """The whole pipeline: evolve, select, filter-evolve, record-free, pairs, analyze, report."""
    from coroboree import api

    check_output_folder("--out", out)
    cfg, st = opts.config(config)
    result = api.run_pipeline(cfg, st, resume, out, TqdmProgress())
    if result.free is not None:
        free_tables(result.free)
    bad = False
    for rep in result.reports():
        bad |= report_failures(rep, rep.desc)
    for r in result.stats:
        echo(sweep_line(r))
    echo(f"report: {result.report}")
    if bad:
        raise typer.Exit(1)


@command("status", store="reports")
def status(
    opts: Options,
    config: Annotated[
        Path | None, typer.Argument(help="Experiment TOML; without it, what the store holds.")
    ] = None,
    verify: Annotated[
        bool,
        typer.Option(
            "--verify",
            help="Re-hash every table (slow) instead of trusting the state record, which "
            "skips tables whose size and timestamps are unchanged since they were checked.",
        ),
    ] = False,
) -> None:
    """Per stage: how many jobs are done, missing, failed (or corrupt)."""
    from coroboree import api

    if config is None:  # what the store holds: nothing to say about a store that is not there
        st = api.existing_store(opts.open_store())
        store_summary(st.root, st.summary(verify))
        return
    cfg, st = opts.config(config)
    pipeline_status(cfg.name, st.root, api.pipeline_status(cfg, st, verify))


@command("dag", store="reports")
def dag(
    opts: Options,
    config: ConfigArg,
    dot: Annotated[bool, typer.Option("--dot", help="Print Graphviz DOT instead of text.")] = False,
) -> None:
    """The config's pipeline as a graph: stages, their jobs, and where each job's inputs come from."""
    from coroboree import api

    cfg, st = opts.config(config)
    dag_graph(cfg.name, st.root, api.pipeline_dag(cfg, st), dot)


@command("report", store="reads")
def report(
    opts: Options,
    out: Annotated[
        Path, typer.Option("--out", help="Folder for index.html and its figures.")
    ] = Path("report"),
) -> None:
    """Write the HTML report (the study's figures and statistics) for every pair sweep in the store."""
    from coroboree import api

    check_output_folder("--out", out)
    st = opts.open_store()
    index = api.build_report(st, out, TqdmProgress(), must_exist=True)
    echo(f"report: {index} (from store {st.root})")


def sweep_line(r: Any) -> str:
    """One line per sweep for ``coro run``."""
    from coroboree.report.labels import fmt_stat

    s = r.stats
    return (
        f"{r.kind} Γ={s['gamma']:g}: {s['n_robots']} robots, {s['n_pairs']} pairs, sync success "
        f"{fmt_stat('sync_success', s)}, learned success {fmt_stat('learn_success', s)} "
        f"({fmt_stat('learn_success_ran', s)} of pairs that ran)"
    )


def store_summary(root: Any, rows: list[dict[str, Any]]) -> None:
    """``coro status`` without a config: done, corrupt and failed jobs per kind."""
    echo(f"store {root}")
    echo(f"{'kind':16s} {'done':>6s} {'corrupt':>8s} {'failed':>7s}")
    for row in rows:
        echo(f"{row['kind']:16s} {row['done']:6d} {row['corrupt']:8d} {row['failed']:7d}")


#: What each branch of a config is, for the line above its stages.
BRANCHES = {
    "calibration": "not part of 'coro run': the config reads its results from a [bodies] "
    "file; 'coro calibrate' and 'coro fit-pairs' run it",
}


def by_branch(rows: list[dict[str, Any]]) -> list[tuple[str, list[dict[str, Any]]]]:
    """The run's stages first (branch ''), then each branch's, in the order they appear."""
    out: dict[str, list[dict[str, Any]]] = {"": []}
    for row in rows:
        out.setdefault(row.get("branch", ""), []).append(row)
    return [(b, rs) for b, rs in out.items() if rs or not b]


def branch_line(branch: str) -> str:
    return f"branch {branch} ({BRANCHES.get(branch, 'not part of coro run')}):"


def pipeline_status(name: str, root: Any, rows: list[dict[str, Any]]) -> None:
    """``coro status CONFIG``: per stage its jobs, done, missing, failed and corrupt; the
    stages of a branch that ``coro run`` does not run below the run's, under a line of their
    own."""
    echo(f"{name} in store {store_label(root)}")
    w = max([18, *(len(row["stage"]) for row in rows)])
    echo(f"{'stage':{w}s} {'jobs':>5s} {'done':>5s} {'missing':>8s} {'failed':>7s} {'corrupt':>8s}")
    for branch, group in by_branch(rows):
        if branch:
            echo(branch_line(branch))
        for row in group:
            echo(
                f"{row['stage']:{w}s} {row['jobs']:5d} {row['done']:5d} {row['missing']:8d} "
                f"{row['failed']:7d} {row['corrupt']:8d}  {row['note']}".rstrip()
            )


def dag_graph(name: str, root: Any, rows: list[dict[str, Any]], dot: bool) -> None:
    """``coro dag``: the stages, their jobs and input edges (text, or Graphviz with ``dot``),
    with the store whose jobs are counted as done."""
    if dot:
        echo(f"// {name} in store {store_label(root)}")
        echo(f'digraph "{name}" {{')
        echo("  rankdir=LR; node [shape=box];")
        for branch, group in by_branch(rows):
            if branch:  # a branch coro run does not run: a dashed cluster of its own
                echo(f'  subgraph "cluster_{branch}" {{ label="branch {branch}"; style=dashed;')
            for row in group:
                label = f"{row['stage']}\\n{row['done']}/{row['jobs']} done"
                echo(f'  "{row["stage"]}" [label="{label}"];')
            if branch:
                echo("  }")
        for row in rows:
            for src, n in row["inputs"].items():
                edge = "" if n is None else f' [label="{n}"]'
                echo(f'  "{src}" -> "{row["stage"]}"{edge};')
        echo("}")
        return
    echo(f"{name} in store {store_label(root)}")
    echo("stages, jobs (done/all), job kind, inputs (edges from each stage, × jobs' inputs)")
    for branch, group in by_branch(rows):
        if branch:
            echo(branch_line(branch))
        for row in group:
            kinds = ",".join(row["kinds"]) or "-"
            inputs = (
                ", ".join(src if n is None else f"{src} ×{n}" for src, n in row["inputs"].items())
                or "-"
            )
            note = f"  ({row['note']})" if row["note"] else ""
            echo(
                f"  {row['stage']:18s} {row['done']:5d}/{row['jobs']:<5d} {kinds:14s} ← "
                f"{inputs}{note}"
            )
