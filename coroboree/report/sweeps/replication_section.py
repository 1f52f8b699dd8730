"""The report's replication section: each sweep of ours over the study's robots at Γ = 10
against the study's own tables (the verdict table with robot-level intervals, KS distances,
ECDFs, per-robot scatter plots)."""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

from coroboree.method.statistics import analysis
from coroboree.report.render import Renderer
from coroboree.report.sweeps import replication
from coroboree.report.sweeps.verdict import verdict_sweeps, verdict_table
from coroboree.report.template import esc
from coroboree.store.sweep import Sweep


def _ks_table(ours: list[Sweep], study_df: pd.DataFrame) -> str:
    """The table of KS distances: one row per published measure, one column per sweep of ours,
    and a last row of each sweep's median KS distance."""
    ks = {s.rec.key: replication.ks_rows(s.pairs, study_df) for s in ours}
    heads = "".join(f"<th>{esc(s.series)}<br><code>{esc(s.rec.key[:8])}</code></th>" for s in ours)
    rows = []
    for i, label in enumerate(replication.MEASURES.values()):
        cells = [
            esc(label),
            f"{ks[ours[0].rec.key][i]['median_study']:.4g}"
            if ks[ours[0].rec.key][i]["median_study"] is not None
            else "–",
        ]
        for s in ours:
            r = ks[s.rec.key][i]
            cells.append(
                "–" if r["ks"] is None else f"{r['ks']:.2f} (median {r['median_ours']:.4g})"
            )
        rows.append(
            "<tr>"
            + "".join(f"<td{'' if j == 0 else ' class=num'}>{c}</td>" for j, c in enumerate(cells))
            + "</tr>"
        )
    medians = []
    for s in ours:
        v = [r["ks"] for r in ks[s.rec.key] if r["ks"] is not None]
        medians.append(f"{np.median(v):.2f}" if v else "–")
    rows.append(
        "<tr><td><b>median KS</b></td><td class=num></td>"
        + "".join(f"<td class=num><b>{m}</b></td>" for m in medians)
        + "</tr>"
    )
    return (
        f'<table class="stats"><tr><th>measure</th><th>the study\'s median</th>{heads}</tr>'
        f"{''.join(rows)}</table>"
    )


def bodies_sentence(s: Sweep) -> str:
    """Which bodies a sweep of ours ran on, in words (from its done-record)."""
    b = s.bodies
    if not b:
        return "Its bodies were not noted when it was stored."
    steps = ", ".join(f"{m} {1000 * v:g} ms" for m, v in b.get("timestep", {}).items())
    where = b.get("from", "?")
    if where == "default":
        how = "the built-in default bodies, not calibrated"
    else:
        how = (
            f"the bodies of <code>{esc(where)}</code>, which <code>coro calibrate</code> fits to "
            "the study's free-run data only (mean inputs, free periods and heights, "
            "d(x<sub>F</sub>, z<sub>T</sub>)); no learning outcome is read"
        )
    teachers = b.get("teachers_from")
    extra = f"; its teachers ran on <code>{esc(teachers)}</code>" if teachers else ""
    return f"Its bodies: {how} (physics step {esc(steps)}){extra}."


def dragger_sides(ours: pd.DataFrame, study: pd.DataFrame) -> tuple[list[str], list[str]]:
    """The robots on the other side of the study's foot-dragger rule here: (walkers of the
    study absent from our sweep: they drag on our bodies or were not in its robot set;
    draggers of the study that walk here)."""
    study_kept = set(analysis.kept_robots(study))
    study_ids = set(study["teacher"]) | set(study["learner"])
    ours_kept = set(analysis.kept_robots(ours))
    return sorted(study_kept - ours_kept), sorted((ours_kept & study_ids) - study_kept)


def robots_sentence(s: Sweep, study_df: pd.DataFrame) -> str:
    """Which robots of the sweep are on the other side of the study's dragger rule."""
    lost, gained = dragger_sides(s.pairs, study_df)
    parts = []
    if lost:
        parts.append(
            f"walkers in the study that are not kept here ({esc(', '.join(lost))}: they drag on "
            "our bodies, or the sweep's robot set left them out)"
        )
    if gained:
        parts.append(f"foot-draggers in the study that walk here ({esc(', '.join(gained))})")
    if not parts:
        return "Every robot is on the same side of the study's foot-dragger rule as in the study."
    return (
        "The study's rule applied to our free runs decides who takes part: "
        + "; ".join(parts)
        + "."
    )


def _sweep_figures(s: Sweep, study_df: pd.DataFrame, render: Renderer) -> list[str]:
    """One sweep's heading, its bodies and robots, and its two figures against the study:
    ECDFs and per-robot values."""
    base = f"replication-{s.rec.key[:8]}"
    return [
        f"<h3>{esc(s.series)} against the study</h3>",
        f'<p class="foot">{bodies_sentence(s)} {robots_sentence(s, study_df)}</p>',
        render(
            f"{base}-ecdf",
            f"ECDFs of the published measures: {s.series} and the study",
            "Each panel one measure over the kept pairs: the study's (grey) and ours (green); "
            "distances on log axes (values below 10<sup>−5</sup> drawn at it); the KS "
            "distance in the title.",
            lambda p: replication.plot_ecdfs(s.pairs, study_df, p, s.series),
        ),
        render(
            f"{base}-robots",
            f"Per robot: {s.series} against the study",
            "Each point a robot (brown quadrupeds, blue hexapods): its mean input as a "
            "teacher, its median sync stability as a teacher and as a learner, its free "
            "period and (as ranks) its free height; Spearman's ρ per morphology in the title.",
            lambda p: replication.plot_robots(s.pairs, study_df, p, s.series),
        ),
    ]


def replication_section(
    sweeps: list[Sweep], render: Renderer, replicates: dict[str, dict[str, Any]] | None = None
) -> str:
    """The verdict table, ECDFs and KS distances of the published measures, per-robot scatter
    plots and Spearman, for every sweep of ours over the study's robots at Γ = 10 (the first
    replicate of each; ``replicates``: the summaries of those run more than once)."""
    study, ours = verdict_sweeps(sweeps)
    parts = ['<h2 id="replication">Replication: our sweeps over the study\'s robots</h2>']
    if study is None or not ours:
        why = (
            "the study's published data is not in the store"
            if study is None
            else (
                "no sweep of ours over the study's robots at Γ = 10 (coro pairs configs/study.toml)"
            )
        )
        return "".join(parts) + f'<div class="skipped">Not shown: {esc(why)}.</div>'
    study_df = study.pairs
    parts.append(verdict_table(study, ours, replicates))
    parts.append("<h3>The published measures, distribution by distribution</h3>")
    parts.append(
        "<p>Each of our sweeps over the study's robots against the study's own Γ = 10 tables: "
        "per published per-pair measure, the Kolmogorov–Smirnov distance between the two "
        "distributions (0: the same; 1: disjoint), over the pairs each analysis keeps; per robot, "
        "Spearman's ρ of ours against the study's. Heights are in the study's own units, so only "
        "their ranks are compared.</p>"
    )
    parts.append(_ks_table(ours, study_df))
    for s in ours:
        parts += _sweep_figures(s, study_df, render)
    return "".join(parts)
