"""The study's data and statistics: ``coro import-legacy``, ``coro analyze``."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer
from coroboree.cli.app import JsonOpt, Options, command
from coroboree.cli.output import echo

from coroboree.study.paper import PAPER_GAMMA


@command("import-legacy")
def import_legacy(
    opts: Options,
    path: Annotated[
        Path | None,
        typer.Argument(
            help="The study's data folder (paper2_data/, hexdata/, paper4_data/); default: "
            "legacy/ under $CORO_SHARED, the study's data root.",
            show_default=False,
        ),
    ] = None,
) -> None:
    """Import the study's 36 published robots and its pair sweeps into the store."""
    from coroboree import api
    from coroboree.errors import CoroError
    from coroboree.study.data import legacy_folder, missing_data_hint

    st = opts.open_store()
    if path is None:
        path = legacy_folder()
        if not path.is_dir():
            raise CoroError(missing_data_hint(path))
    result = api.import_legacy(path, st)
    echo(f"robots: {result.n_robots} ({result.robots_key[:12]})")
    for gamma, key in result.sweeps:
        echo(f"pair sweep Γ={gamma:g}: {key[:12]}")
    echo(
        f"{len(result.written)} job(s) written, {len(result.skipped)} already done; store {st.root}"
    )


@command("analyze", store="reads")
def analyze(
    opts: Options,
    json_out: JsonOpt = False,
    against_study: Annotated[
        bool,
        typer.Option(
            "--against-study",
            help="Instead: each sweep of ours over the study's robots against the study's "
            "published sweep of the same Γ, pair by pair and robot by robot (Spearman).",
        ),
    ] = False,
    # Named for the number rule it takes (cli/options.py: "replicates", a whole number ≥ 1):
    # the bootstrap's draws are its replicates.
    replicates: Annotated[
        int,
        typer.Option(
            "--draws",
            help="Draws of the crossed teacher × learner bootstrap behind each interval.",
        ),
    ] = 2000,
    seed: Annotated[int, typer.Option(help="The bootstrap's seed.")] = 0,
    split: Annotated[
        str,
        typer.Option(
            "--split",
            help="With --against-study: all pairs, or only those whose learner is in the "
            "train split (quad_00, quad_02, …, hex_00, …) or the test split (the others).",
        ),
    ] = "all",
) -> None:
    """The study's statistics for every pair sweep in the store (success rates, median stabilities, their Mann–Whitney test), then the finding decomposed and its 95 % intervals with robots as the unit of replication."""
    import json

    from coroboree import api

    st = opts.open_store()
    if against_study:
        found = api.agreements(st, split)
        if json_out:
            echo(json.dumps([a.to_dict() for a in found], indent=1))
            return
        from coroboree.method.statistics.agreement import agreement_lines

        echo(f"store {st.root}")
        for a in found:
            echo(
                f"\nours (job {a.key[:12]}, config {a.config or '?'}) against the study, Γ = {a.gamma:g} s⁻¹"
                + ("" if split == "all" else f", {split} split of the learners")
            )
            for line in agreement_lines(a.result):
                echo("  " + line)
        return
    results = api.analyze(st, draws=replicates, seed=seed)
    if json_out:
        echo(json.dumps([r.to_dict() for r in results], indent=1))
    else:
        echo(f"store {st.root}")
        stats_table(results)


def stats_table(results: list[Any]) -> None:
    """``coro analyze``: every sweep's statistics beside what the paper prints, then its
    inference (the finding decomposed, the intervals, the mixed model)."""
    from coroboree.method.statistics.inference import summary_lines
    from coroboree.method.statistics.replicates import replicate_lines
    from coroboree.report.labels import STAT_LABELS, fmt_stat
    from coroboree.study.paper import DENOMINATOR_NOTE, PAPER_PRINTED, WITHIN_LABEL_NOTE

    marks = {"sync_success": "*", "learn_success": "*"}
    marks |= {"within_learner_std_learned": "**", "within_teacher_std_learned": "**"}
    for r in results:
        s = r.stats
        made = f", config {r.config}" if r.config else ""
        if r.learned_stage != "paper":
            made += f", learned stage {r.learned_stage}"
        if r.replicate:
            made += f", replicate {r.replicate}"
        echo(f"\n{r.kind}  Γ = {s['gamma']:g} s⁻¹  (job {r.key[:12]}{made}; robots: {r.robots})")
        paper_col = "paper prints" if r.study_robots else "(paper: other robots)"
        echo(f"  {'measure':58s} {'value':>18s}   {paper_col}")
        for key, label in STAT_LABELS.items():
            if key == "gamma":
                continue
            printed = PAPER_PRINTED.get(key)
            paper = printed[1] if printed and s["gamma"] == PAPER_GAMMA and r.study_robots else ""
            name = label + (" " + marks[key] if key in marks else "")
            echo(f"  {name:58s} {fmt_stat(key, s):>18s}   {paper}")
        if r.inference is not None:
            echo("")
            for line in summary_lines(r.inference):
                echo("  " + line)
        if r.replicates is not None:
            echo("")
            for line in replicate_lines(r.replicates):
                echo("  " + line)
    echo(f"\n * {DENOMINATOR_NOTE}\n ** {WITHIN_LABEL_NOTE}")
