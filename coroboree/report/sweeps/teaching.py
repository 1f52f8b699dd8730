"""The report's teacher section: which properties of a teacher's free-run signal go with
teaching well, in the study's published Γ = 10 sweep and in each sweep of ours over its robots
at that Γ, side by side (``method.statistics.teaching``: Spearman over teachers, intervals
from resampling teachers)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from coroboree.method.statistics import teaching
from coroboree.report.figures.table import Skipped
from coroboree.report.render import Renderer
from coroboree.report.style import figure, save
from coroboree.report.sweeps.verdict import verdict_sweeps
from coroboree.report.template import esc
from coroboree.store.sweep import Sweep

PROPERTIES = (*teaching.PAIR_PROPERTIES, *teaching.EVENT_PROPERTIES)


def side_table(
    pairs: pd.DataFrame, signals: pd.DataFrame | None
) -> dict[str, dict[str, dict[str, Any]]]:
    """One sweep's correlations: every property it has with every outcome."""
    props = teaching.pair_properties(pairs)
    if signals is not None and len(signals):
        props = props.join(signals, how="left")
    return teaching.property_table(teaching.teacher_outcomes(pairs), props, PROPERTIES)


def _cell(c: dict[str, Any]) -> str:
    if c["rho"] is None:
        return "–"
    text = f"{c['rho']:+.2f}".replace("-", "−")
    if c["low"] is not None and c["high"] is not None:
        band = f"[{c['low']:+.2f}, {c['high']:+.2f}]".replace("-", "−")
        clear = c["low"] > 0 or c["high"] < 0
        text = f"<b>{text}</b>" if clear else text
        text += f"<br><small>{band}</small>"
    return text


def teacher_table(sides: list[tuple[str, dict[str, dict[str, Any]]]]) -> str:
    """Rows: the properties; per outcome one column per side (ρ and its 95 % interval, bold
    where the interval excludes zero)."""
    heads = ["property of the teacher's free run"]
    for _, label, better in teaching.OUTCOMES:
        arrow = "higher: better" if better else "lower: closer to the teacher"
        for who, _ in sides:
            heads.append(f"{esc(label)} <small>({arrow})</small><br>{esc(who)}")
    rows = []
    for column, label in PROPERTIES:
        cells = [esc(label)]
        for key, _, _ in teaching.OUTCOMES:
            cells += [_cell(table[column][key]) for _, table in sides]
        rows.append(
            "<tr>"
            + "".join(f"<td{'' if j == 0 else ' class=num'}>{c}</td>" for j, c in enumerate(cells))
            + "</tr>"
        )
    head = "".join(f"<th>{h}</th>" for h in heads)
    return f'<table class="stats"><tr>{head}</tr>{"".join(rows)}</table>'


def plot_correlations(sides: list[tuple[str, dict[str, dict[str, Any]]]], path: Path) -> None:
    """One panel per side: Spearman's ρ of each property (rows) with each outcome (columns),
    written in its cell; grey where the side has no such property."""
    if not sides:
        raise Skipped("no sweep to draw")
    n = len(sides)
    fig, axes = figure(
        1,
        n + 1,
        figsize=(4.2 * n + 2.6, 4.6),
        squeeze=False,
        gridspec_kw={"width_ratios": [1.0] * n + [0.06]},  # the last column: the colour bar
    )
    image = None
    for ax, (who, table) in zip(axes[0][:n], sides, strict=True):
        values = np.array(
            [
                [
                    np.nan if table[c][k]["rho"] is None else table[c][k]["rho"]
                    for k, _, _ in teaching.OUTCOMES
                ]
                for c, _ in PROPERTIES
            ]
        )
        ax.set_facecolor("#dddddd")
        image = ax.imshow(values, cmap="RdBu_r", vmin=-1, vmax=1, aspect="auto")
        for (i, j), v in np.ndenumerate(values):
            if np.isfinite(v):
                ax.text(j, i, f"{v:+.2f}", ha="center", va="center", fontsize=7)
        ax.set_xticks(range(len(teaching.OUTCOMES)))
        ax.set_xticklabels([label for _, label, _ in teaching.OUTCOMES], rotation=30, ha="right")
        ax.set_yticks(range(len(PROPERTIES)))
        ax.set_yticklabels([label for _, label in PROPERTIES] if ax is axes[0][0] else [])
        ax.set_title(who)
    if image is not None:
        fig.colorbar(image, cax=axes[0][n], label="Spearman's ρ over teachers")
    save(fig, path)


def teaching_section(
    sweeps: list[Sweep], signals: dict[str, pd.DataFrame], render: Renderer
) -> str:
    """The section: the correlations of the study's Γ = 10 sweep and of our sweeps over its
    robots at that Γ (their first replicate), a table and a figure; '' without the study's."""
    study, ours = verdict_sweeps(sweeps)
    if study is None:
        return ""
    sides = [("the study's data", side_table(study.pairs, None))]
    sides += [
        (f"{s.series} {s.rec.key[:8]}", side_table(s.pairs, signals.get(s.rec.key))) for s in ours
    ]
    n_teachers = len(teaching.teacher_outcomes(study.pairs))
    parts = [
        '<h2 id="teachers">What makes a good teacher</h2>',
        '<p class="foot">Per teacher, its outcome over its learners (kept pairs): sync success, '
        "learned success of the pairs whose feedback ran, median learned stability of those "
        "pairs, and median d(x<sub>S</sub>, z<sub>T</sub>), how far the learner's sync gait is "
        "from the teacher's signal. Per teacher, properties that its free run alone gives: its "
        "mean input, free period, free-gait stability and free height (the study published "
        "these), and, from the step events of our free runs (the study published none), the "
        "variation of the intervals between steps, how many feet step, how tightly the steps "
        "cluster at one phase of the period (vector strength) and how many step events fall in "
        f"a period. Each cell: Spearman's ρ over the teachers ({n_teachers} in the study), its "
        "95 % interval from 2,000 resamples of the teachers (bold: the interval excludes zero). "
        "An analysis of the data: nothing is fitted to these outcomes.</p>",
        teacher_table(sides),
        render(
            "teachers-correlations",
            "What goes with teaching well: the study and ours",
            "Spearman's ρ over teachers of each property of a teacher's free run (rows) with "
            "each outcome of its pairs (columns), per sweep; grey: a property the sweep has "
            "not (the study published no step events).",
            lambda p: plot_correlations(sides, p),
        ),
    ]
    return "".join(parts)
