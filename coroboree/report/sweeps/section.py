"""One pair sweep's section of the report: its summary, the paper's Figs. 2, 4 and 5 (after
Fig. 4 the finding decomposed, with the paired figure and the robot-level intervals), and
Figs. 3 and 6A with the detail figures of its traced pairs."""

from __future__ import annotations

from collections.abc import Mapping

import pandas as pd

from coroboree.method.statistics import analysis
from coroboree.report import figures
from coroboree.report.figures.pairplot import plot_pair
from coroboree.report.render import Renderer
from coroboree.report.sweeps.inference_tables import inference_block
from coroboree.report.sweeps.traces import (
    TracedPair,
    first_of_each_reason,
    telling_table,
    traced_pairs,
)
from coroboree.report.template import esc
from coroboree.store.store import JobRecord, Store
from coroboree.store.sweep import Sweep
from coroboree.study.paper import FOOT_DRAGGER_INPUT


def _pct(k: int | None, n: int | None) -> str:
    return "–" if not n or k is None else f"{100 * k / n:.1f} % ({k}/{n})"


def _summary(sweep: Sweep, kept: pd.DataFrame) -> str:
    df = sweep.pairs
    robots = sorted(set(df["teacher"].astype(str)) | set(df["learner"].astype(str)))
    kept_robots = set(analysis.kept_robots(df)) if "mean_input" in df else set()
    dropped = [r for r in robots if r not in kept_robots]
    params = {k: v for k, v in sweep.rec.params.items() if k not in ("files", "protocol")}
    proto = sweep.rec.params.get("protocol") or {}
    settings = ", ".join(f"{k} = {v}" for k, v in sorted(params.items()))
    if proto:
        settings += "; protocol: " + ", ".join(
            f"{k} = {proto[k]}" for k in ("n_frames", "homeostasis", "drive") if k in proto
        )
    items = [
        ("job", f"<code>{esc(sweep.rec.kind)}</code> <code>{esc(sweep.rec.key[:16])}</code>"),
        ("config", esc(sweep.config or ("the study's published data" if sweep.legacy else "–"))),
        ("robots", esc(sweep.robots)),
        ("settings", esc(settings or "–")),
        ("robots in the table", f"{len(robots)}"),
        (
            f"left out (foot-draggers: mean input as teacher ≤ {FOOT_DRAGGER_INPUT:g})",
            esc(", ".join(dropped) or "none"),
        ),
        ("pairs shown", f"{len(kept)} of {len(df)} rows"),
    ]
    s = sweep.stats
    if s:
        items += [
            ("feedback stage ran", _pct(s["feedback_ran"], s["n_pairs"])),
            ("sync success", _pct(s["sync_success_count"], s["n_pairs"])),
            (
                "learned success",
                _pct(s["learn_success_count"], s["n_pairs"])
                + f"; of pairs that ran {_pct(s['learn_success_count'], s['feedback_ran'])}",
            ),
        ]
    body = "".join(f"<dt>{k}</dt><dd>{v}</dd>" for k, v in items)
    notes = "".join(f'<div class="skipped">{esc(n)}</div>' for n in sweep.notes)
    return f'<dl class="summary">{body}</dl>{notes}'


MATRIX_CAPTION = (
    "Rows are <b>teachers</b> (whose free step train is the input z<sub>T</sub>), "
    "columns <b>learners</b> (the paper's caption does not say which axis is which; the "
    "study's published tables are teacher × learner, and in this orientation its "
    "within-teacher spread is the spread along a row). Colour: d on a log scale from "
    "10<sup>−3</sup> to 1 (lower = closer to the learner's free gait); values outside "
    "are drawn in the end colours. Grey: no value (in B, the feedback stage did not run "
    "because no delays were found); white diagonal: robots were not paired with themselves."
)


def kept_for_figures(sweep: Sweep) -> pd.DataFrame:
    """The pairs a sweep's figures show: those the analysis keeps, else every pair (with a
    note); a note too when the feedback stage never ran."""
    df = sweep.pairs
    kept = analysis.kept_pairs(df) if len(df) and "mean_input" in df else df.iloc[:0]
    if kept.empty and len(df):
        kept = df[df["teacher"] != df["learner"]]
        sweep.notes.append(
            f"no robot passes the foot-dragger rule (mean input as teacher > {FOOT_DRAGGER_INPUT:g}): "
            "the figures show every pair of the table"
        )
    if len(kept) and not figures.column(kept, "d_learn_free").notna().any():
        sweep.notes.append(
            "the feedback stage never ran in this sweep (no delays found for any pair): "
            "the learned panels are empty"
        )
    return kept


def paper_figures(sweep: Sweep, kept: pd.DataFrame, render: Renderer) -> list[str]:
    """Figs. 2, 4 and 5 of one sweep, drawn."""
    base = sweep.anchor
    stats = sweep.stats or {}
    fig2 = render(
        f"{base}-fig2",
        "Fig. 2 — diversification of the gait",
        "<b>A</b>: d(x<sub>S</sub>, x<sub>F</sub>), synchronised against free; "
        "<b>B</b>: d(x<sub>L</sub>, x<sub>F</sub>), learned against free. Robots grouped "
        "by morphology (quadrupeds, then hexapods, separated by black lines; tick labels "
        "coloured by morphology) and, within each, ordered by their mean "
        "d(x<sub>S</sub>, x<sub>F</sub>) as a learner (over all their teachers), B in the "
        "order of A. " + MATRIX_CAPTION,
        lambda p: figures.plot_matrices(kept, p),
    )
    fig4 = render(
        f"{base}-fig4",
        "Fig. 4 — periods and stability",
        "<b>A</b>: the output-to-input period ratio per pair: the learner's period in the "
        "stage over the teacher's free period (the teacher's own <code>free_period</code>, "
        "read from the rows where it is the learner); log<sub>2</sub> axis, dotted lines at "
        "1/3, 1/2, 1, 2 and 3; each stage's histogram sums to 100 %. <b>B</b>: stability "
        "(height of the autocorrelation peak of the joint outputs) over all pairs; the "
        "learned distribution only holds pairs whose feedback was applied (mean feedback "
        "&gt; 0). Bars: quartiles; dot: median.",
        lambda p: figures.plot_periods_and_stability(kept, p, stats.get("mannwhitney_p")),
    )
    fig5 = render(
        f"{base}-fig5",
        "Fig. 5 — cultural transmission",
        "Each point is a pair: its distance from the learner's own free gait (x) against its "
        "distance from the teacher's input (y), log axes; colour: the stage's stability "
        "(<b>A</b> sync, <b>B</b> learned). Below the dashed diagonal the learner is closer "
        "to the teacher than to its own free gait: the paper's \u201csuccess\u201d, "
        "d(x, x<sub>F</sub>) &gt; d(x, z<sub>T</sub>), whose share is printed at the lower "
        f"right. Distances below {figures.SCATTER_FLOOR:g} (exact zeros included: the output did "
        "not change) are drawn on the grey edge of the axes.",
        lambda p: figures.plot_transmission(kept, p),
    )
    return [fig2, fig4, fig5]


def traced_figures(
    sweep: Sweep, kept: pd.DataFrame, traced: list[TracedPair], render: Renderer
) -> tuple[list[str], list[str]]:
    """Figs. 3 and 6A of a sweep's first traced pair, the table of its traced pairs and their
    detail figures (the supplementary ones); a note when no pair is traced."""
    base = sweep.anchor
    parts: list[str] = []
    supp: list[str] = []
    if not traced:
        why = (
            "the study's published data hold no time series"
            if sweep.legacy
            else "no pair-trace job of this sweep's pairs is in the store "
            "(<code>coro pairs</code> stores those of its telling pairs; "
            "<code>coro learn TEACHER LEARNER</code> one)"
        )
        parts.append(f'<div class="skipped"><b>Fig. 3 and Fig. 6A</b>: not drawn — {why}.</div>')
    else:
        head = traced[0]
        row, trace = head.row, head.trace
        pair = esc(head.name)
        parts.append(f"<h3>One pair: {pair} ({esc(head.reason)})</h3>")
        parts.append(
            render(
                f"{base}-fig6a",
                "Fig. 6A — autocorrelations of one pair",
                f"Teacher input z<sub>T</sub> and the learner's output x in the free (x<sub>F</sub>), "
                f"synchronised (x<sub>S</sub>) and learned (x<sub>L</sub>) stages, and the learned "
                f"feedback z<sub>L</sub>, for {pair}; each curve offset by 1 from the previous.",
                lambda p: figures.plot_autocorr_example(row, trace, p),
            )
        )
        parts.append(
            render(
                f"{base}-fig3",
                "Fig. 3 — the learner's movement, free against learned",
                f"<b>A</b>: mean speed against mean turning rate of {esc(row['learner'])} in its "
                "free run and after learning from each teacher of the sweep (this pair's teacher "
                "marked). The paper's Fig. 3A also draws the free movement as a function of the "
                "brain-stem drive; that needs free runs at several drives, which the store does "
                "not hold, so that curve is not shown. <b>B</b>, <b>C</b>: this pair's speed and "
                "turning rate over time in the free stage and in the learned stage (separate "
                "runs from the same start, both at drive 0.5; the paper's Fig. 3B switches "
                "feedback on in one run after 30 s).",
                lambda p: figures.plot_switching(kept, row, trace, p),
            )
        )
        drawn = first_of_each_reason(traced)
        parts.append(telling_table(traced, drawn, f"{base}-pair"))
        for i, tp in enumerate(traced):
            if i not in drawn:
                continue
            supp.append(
                render(
                    f"{base}-pair{i}",
                    f"Supplementary — {tp.name} in detail ({tp.reason})",
                    "Autocorrelations, the learned feedback against the teacher's input (last "
                    "5 s), the feedback weights during weight learning (Eq. 10) and the "
                    "homeostatic threshold in the self-synchronised stage (Eq. 11).",
                    lambda p, tp=tp: plot_pair(tp.row, tp.trace, p),
                )
            )
    return parts, supp


def sweep_section(
    store: Store, sweep: Sweep, traces: Mapping[str, JobRecord], render: Renderer
) -> str:
    """The HTML of one sweep's section; draws its figures."""
    kept = kept_for_figures(sweep)
    base = sweep.anchor
    parts = [f'<h2 id="{esc(base)}">{esc(sweep.label[0].upper() + sweep.label[1:])}</h2>']
    fig2, fig4, fig5 = paper_figures(sweep, kept, render)
    decomposed = inference_block(sweep, render)  # the paired figure, beside Fig. 4B
    parts += [_summary(sweep, kept), fig2, fig4, decomposed, fig5]
    traced = traced_pairs(store, sweep, traces) if not sweep.legacy else []
    more, supp = traced_figures(sweep, kept, traced, render)
    parts += more
    supp.insert(
        0,
        render(
            f"{base}-fig2-unsorted",
            "Supplementary — Fig. 2 unsorted",
            "As Fig. 2, robots in the order of the table (tick labels coloured by "
            "morphology). " + MATRIX_CAPTION,
            lambda p: figures.plot_matrices(kept, p, grouped=False),
        ),
    )
    parts.append("<h3>Supplementary figures</h3>")
    parts += supp
    return "".join(parts)
