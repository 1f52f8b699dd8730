"""The report's statistics: per Γ a table of what the paper prints, the study's published data
and ours; the headline table of every sweep over the study's robots; Fig. 6B against Γ."""

from __future__ import annotations

import numpy as np

from coroboree.method.statistics import analysis
from coroboree.report import figures
from coroboree.report.labels import FOOTNOTES, STAT_LABELS, fmt_stat
from coroboree.report.render import Renderer
from coroboree.report.sweeps.replication import robot_ids
from coroboree.report.template import esc, stats_table_html
from coroboree.store.sweep import Sweep, study_minimum
from coroboree.study import paper as study_paper
from coroboree.study.paper import PAPER_GAMMA


def stats_table(gamma: float, sweeps: list[Sweep], paper_column: bool = True) -> str:
    """The statistics at one Γ: what the paper prints (with ``paper_column``), the study's
    published data, ours (one column per sweep, named by config and robot set)."""
    paper = np.isclose(gamma, PAPER_GAMMA)
    heads = ["statistic"]
    if paper_column:
        heads.append("paper prints" + ("" if paper else " (Γ = 10 only)"))
    for s in sweeps:
        who = "study's published data" if s.legacy else esc(s.series)
        heads.append(
            f"{who}<br><small>{esc(s.robots)}</small><br><code>{esc(s.rec.key[:8])}</code>"
        )
    if paper_column and not any(s.legacy for s in sweeps):
        heads.append("study's published data")
    if not any(not s.legacy for s in sweeps):
        heads.append("ours")
    rows = []
    for key in analysis.STAT_KEYS:
        mark = FOOTNOTES.get(key)
        label = esc(STAT_LABELS.get(key, key))
        if mark:
            label += f' <sup><a href="#note-{mark}">{mark}</a></sup>'
        cells = [label]
        if paper_column:
            printed = study_paper.PAPER_PRINTED.get(key) if paper else None
            cells.append(esc(printed[1]) if printed else "–")
        cells += [esc(fmt_stat(key, s.stats)) for s in sweeps]
        cells += ["not in the store"] * (len(heads) - len(cells))
        rows.append(cells)
    return stats_table_html(heads, rows)


TREND_KEYS = (
    "n_robots",
    "feedback_ran",
    "sync_success",
    "learn_success",
    "learn_success_ran",
    "median_stability_sync",
    "median_stability_learned",
    "mannwhitney_p",
)


def gamma_trend_table(sweeps: list[Sweep]) -> str:
    """The headline numbers of every sweep over the study's robots side by side, one column
    per (sweep series, Γ): the study, our bodies, the calibrated ones, … — and the Γ trend."""
    cols = sorted(
        (s for s in sweeps if s.study_robots and s.stats is not None),
        key=lambda s: (not s.legacy, s.series, s.gamma),
    )
    if len({s.series for s in cols}) < 2 and len(cols) < 3:
        return ""
    heads = "".join(f"<th>{esc(s.series)}<br>Γ = {s.gamma:g}</th>" for s in cols)
    rows = []
    for key in TREND_KEYS:
        cells = "".join(f"<td class=num>{esc(fmt_stat(key, s.stats))}</td>" for s in cols)
        rows.append(f"<tr><td>{esc(STAT_LABELS.get(key, key))}</td>{cells}</tr>")
    return (
        "<h3>Headline: every sweep over the study's robots</h3>"
        '<p class="foot">One column per sweep: the study\'s published data, then ours by config '
        "(its bodies and conventions) and Γ.</p>"
        f'<table class="stats"><tr><th>statistic</th>{heads}</tr>{"".join(rows)}</table>'
    )


def statistics_section(sweeps: list[Sweep]) -> str:
    """The statistics at every Γ (the study's robots, then other robots), the headline table
    and the notes on the paper's numbers."""
    gammas = sorted({s.gamma for s in sweeps if np.isfinite(s.gamma)})
    stats_html = ['<h2 id="statistics">Statistics: the study\'s, on every sweep</h2>']
    if not sweeps:
        stats_html.append(
            '<div class="skipped">No pair sweeps in the store: run <code>coro import-legacy '
            "PATH</code> (the study's published data, its <code>legacy</code> folder) or <code>coro pairs</code>.</div>"
        )
    for g in gammas:
        at = [s for s in sweeps if s.gamma == g]
        study_set = [s for s in at if s.study_robots]
        subsets = [s for s in at if s.study_subset]
        others = [s for s in at if not s.study_robots and not s.study_subset]
        if study_set:
            published = any(s.legacy for s in study_set)
            note = (
                ""
                if published
                else (
                    '<p class="foot">The study published its pair tables for Γ = 10 s⁻¹ only.</p>'
                )
            )
            stats_html.append(
                f"<h3>Γ = {g:g} s⁻¹, the study's robots</h3>{note}"
                f"{stats_table(g, study_set, paper_column=published)}"
            )
        if subsets:
            least = study_minimum(max(s.n_study for s in subsets))
            stats_html.append(
                f"<h3>Γ = {g:g} s⁻¹, some of the study's robots</h3>"
                f'<p class="foot">Sweeps over fewer of the study\'s robots than a comparison '
                f"needs (at least {least}, two thirds of its kept robots): what the paper prints "
                "is not beside them, as it is about all of them.</p>"
                f"{stats_table(g, subsets, paper_column=False)}"
            )
        if others:
            stats_html.append(
                f"<h3>Γ = {g:g} s⁻¹, other robots</h3>"
                '<p class="foot">Sweeps over other robots than the study\'s: what the paper prints '
                "is not beside them, as it is about other robots.</p>"
                f"{stats_table(g, others, paper_column=False)}"
            )
    trend = gamma_trend_table(sweeps)
    if trend:
        stats_html.append(trend)
    stats_html.append(
        '<p class="foot">Rates use the correct denominators (n·(n−1) pairs). The paper\'s column '
        "quotes what it prints, for Γ = 10 s⁻¹.</p>"
        f'<p class="foot" id="note-a"><sup>a</sup> {esc(study_paper.DENOMINATOR_NOTE)}</p>'
        f'<p class="foot" id="note-b"><sup>b</sup> {esc(study_paper.WITHIN_LABEL_NOTE)}</p>'
    )
    return "".join(stats_html)


def sweep_bands(s: Sweep) -> dict[str, tuple[float | None, float | None]] | None:
    """A sweep's robot-level intervals by statistic key (the crossed bootstrap's), None when
    its inference has none."""
    inf = s.inference
    if not inf or inf.get("reason") or not inf.get("bootstrap"):
        return None
    return {k: (iv["low"], iv["high"]) for k, iv in inf["bootstrap"]["statistics"].items()}


def gamma_series(sweeps: list[Sweep]) -> tuple[dict[str, list], dict[str, list]]:
    """Fig. 6B's lines: one per kind of sweep (:attr:`Sweep.series`), robot set and bodies, so
    that a change of robots is never drawn as an effect of Γ; each labelled with its robots
    (and told apart by a number where two sets have as many). Returns (series, bands): per
    label its (Γ, statistics) points and each point's robot-level intervals, by Γ."""
    chosen: dict[tuple[object, ...], dict[float, Sweep]] = {}
    for s in sweeps:
        if s.stats is not None:
            robots = frozenset(robot_ids(s.pairs))
            bodies = repr(sorted(s.bodies.items()))
            key = (s.series, robots, bodies)
            chosen.setdefault(key, {}).setdefault(s.gamma, s)  # one per Γ: the first by key
    labels: dict[tuple[object, ...], str] = {}
    for key in chosen:
        series, robots, _ = key
        label = f"{series}, {len(robots)} robots"
        same = sum(1 for v in labels.values() if v.startswith(label))
        labels[key] = label if not same else f"{label} (set {same + 1})"
    series = {labels[k]: [(g, by[g].stats or {}) for g in sorted(by)] for k, by in chosen.items()}
    bands = {labels[k]: [sweep_bands(by[g]) for g in sorted(by)] for k, by in chosen.items()}
    return series, bands


def gamma_section(sweeps: list[Sweep], render: Renderer) -> str:
    """Fig. 6B: one line per kind of sweep, robot set and bodies run at two or more Γ, with
    its 95 % intervals."""
    series, bands = gamma_series(sweeps)
    return '<h2 id="gamma">Dependence on the LIF decay rate Γ</h2>' + render(
        "gamma-fig6b",
        "Fig. 6B — learning success and stability against Γ",
        "<b>A</b>: the learned success rate, of all pairs and of pairs whose feedback ran; "
        "<b>B</b>: the median stability of synchronised gaits (all pairs) and of learned gaits "
        "(pairs with mean feedback &gt; 0). One line per kind of sweep, robot set and bodies "
        "run at two or more Γ (the first sweep by key where a Γ has several; a line's label "
        "says how many robots it has, and each point of A its robots and pairs, r / p). The "
        "95 % intervals from the crossed teacher × learner bootstrap (robots as the unit of "
        "replication), where a sweep's analysis has one: shaded between neighbouring Γ that "
        "both have one, a whisker on a Γ whose neighbours have none.",
        lambda p: figures.plot_gamma(series, p, bands),
    )
