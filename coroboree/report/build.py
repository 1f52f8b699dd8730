"""`coro report`: one HTML page for every pair sweep in the store, figures beside it.

The study's published sweeps (``legacy-pairs``) and ours (``pair-sweep``) go
through one code path: each gets a section with the paper's Figs. 2, 4 and 5
(and 3 and 6A where a stored trace of one of its pairs exists); then the
Γ dependence (Fig. 6B) and, per Γ, the statistics beside what the paper prints.
"""

from __future__ import annotations

import datetime as _dt
import os
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from coroboree.method import analysis
from coroboree.pipeline import analysis as analysis_jobs
from coroboree.pipeline.pairs import sweep_pair_keys
from coroboree.report import figures, replication
from coroboree.report.culture import culture_section
from coroboree.report.labels import FOOTNOTES, KIND_LABELS, STAT_LABELS, fmt_stat
from coroboree.report.pairplot import plot_pair
from coroboree.report.sound import sound_section
from coroboree.report.template import esc, figure_html, page, skipped_html, stats_table_html
from coroboree.store import schemas
from coroboree.store.store import JobRecord, Store, StoreError
from coroboree.study import paper as study_paper

SWEEP_KINDS = tuple(k.name for k in schemas.SWEEP_KINDS)
PAPER_GAMMA = 10.0  # the paper's printed numbers are for Γ = 10 s⁻¹


@dataclass
class Sweep:
    """One pair sweep as the report sees it."""

    rec: JobRecord
    pairs: pd.DataFrame
    gamma: float
    stats: dict[str, Any] | None
    notes: list[str] = field(default_factory=list)
    robots: str = ""  # which robots, in words
    study_robots: bool = False  # over the study's own robots

    @property
    def legacy(self) -> bool:
        return self.rec.kind == schemas.LEGACY_PAIRS.name

    @property
    def config(self) -> str:
        """The config that made an our sweep (from its done-record), or ''."""
        return str(self.rec.done.get("info", {}).get("config", ""))

    @property
    def series(self) -> str:
        """What the sweep is, across Γ: the study's data, or ours by config."""
        if self.legacy:
            return KIND_LABELS[self.rec.kind]
        return f"ours: {self.config}" if self.config else KIND_LABELS.get(self.rec.kind, "ours")

    @property
    def label(self) -> str:
        return f"{self.series}, Γ = {self.gamma:g} s⁻¹"

    @property
    def anchor(self) -> str:
        return f"{self.rec.kind}-g{self.gamma:g}-{self.rec.key[:8]}"


def store_sweeps(store: Store) -> tuple[list[Sweep], list[str]]:
    """Every readable pair sweep (study's first, then ours, each by Γ), and notes on unreadable ones.

    One corrupt table costs only its section.
    """
    sweeps, notes = [], []
    for kind in SWEEP_KINDS:
        for rec in store.iter_records(kind):
            try:
                df = store.read_table(rec, "pairs").to_pandas()
            except StoreError as exc:
                notes.append(f"{kind} {rec.key[:12]} left out: {exc}")
                continue
            gammas = df["gamma"].dropna().unique() if len(df) else []
            gamma = float(gammas[0]) if len(gammas) else float(rec.params.get("gamma", np.nan))
            sweeps.append(Sweep(rec, df, gamma, None))
    analysis_jobs.run_analyses(store, [s.rec for s in sweeps])
    for sweep in sweeps:  # a sweep whose statistics cannot be computed still gets figures
        sweep.stats = analysis_jobs.statistics(store, sweep.rec)
        if sweep.stats is None:
            why = analysis_jobs.failure(store, sweep.rec) or "the analysis job is unreadable"
            sweep.notes.append(f"statistics not computed: {why}")
    order = {k: i for i, k in enumerate(SWEEP_KINDS)}
    sweeps.sort(key=lambda s: (order.get(s.rec.kind, 99), s.config, s.gamma, s.rec.key))
    legacy = [s for s in sweeps if s.legacy and np.isclose(s.gamma, PAPER_GAMMA)]
    study_ids = analysis.kept_robots(legacy[0].pairs) if legacy else None
    for sw in sweeps:
        sw.robots = replication.robot_set_label(sw.pairs, study_ids)
        sw.study_robots = sw.legacy or replication.over_study_robots(sw.pairs, study_ids)
    return sweeps, notes


def load_trace(store: Store, rec: JobRecord) -> dict[str, np.ndarray]:
    """A pair-trace job's columns as arrays (missing values NaN; all-missing columns left out)."""
    table = store.read_table(rec, "trace").to_pandas()
    out: dict[str, np.ndarray] = {}
    for name in table.columns:
        if name == "frame" or table[name].isna().all():
            continue
        if name == "weights":
            width = max(len(v) for v in table[name] if v is not None)
            rows = [
                np.full(width, np.nan) if v is None else np.asarray(v, float) for v in table[name]
            ]
            out[name] = np.vstack(rows)
        else:
            out[name] = pd.to_numeric(table[name], errors="coerce").to_numpy(dtype=float)
    return out


@dataclass(frozen=True)
class TracedPair:
    """A pair of a sweep with a stored trace: why it is shown, its row and its time series."""

    reason: str
    row: dict[str, Any]
    trace: dict[str, np.ndarray]

    @property
    def name(self) -> str:
        return f"{self.row['teacher']} → {self.row['learner']}"


def traced_pairs(store: Store, sweep: Sweep, traces: Mapping[str, JobRecord]) -> list[TracedPair]:
    """The sweep's pairs with a stored trace: its telling pairs (``analysis.TELLING_RULE``) in
    the rule's order, then any other traced pair (e.g. stored by ``coro learn``)."""
    keys = sweep_pair_keys(store, sweep.rec)
    df = sweep.pairs
    chosen = [
        (pick.reason, pick.teacher, pick.learner)
        for pick in analysis.telling_pairs(df).itertuples()
    ]
    picked = {(t, learner) for _, t, learner in chosen}
    chosen += [("stored by coro learn", t, lr) for (t, lr) in sorted(keys) if (t, lr) not in picked]
    out = []
    for reason, t, learner in chosen:
        trace_rec = traces.get(keys.get((t, learner), ""))
        if trace_rec is None:
            continue
        match = df[(df["teacher"] == t) & (df["learner"] == learner)]
        if match.empty:
            sweep.notes.append(f"the trace {trace_rec.key[:12]} matches no row of the sweep")
            continue
        row = {k: (None if _missing(v) else v) for k, v in match.iloc[0].to_dict().items()}
        try:
            out.append(TracedPair(reason, row, load_trace(store, trace_rec)))
        except StoreError as exc:
            sweep.notes.append(f"the trace of {t} → {learner} is unreadable: {exc}")
    return out


def first_of_each_reason(traced: list[TracedPair]) -> set[int]:
    """Positions of the first traced pair of each reason (those get a detail figure)."""
    first: dict[str, int] = {}
    for i, tp in enumerate(traced):
        first.setdefault(tp.reason, i)
    return set(first.values())


def telling_table(traced: list[TracedPair], drawn: set[int], anchor: str) -> str:
    """The traced pairs of a sweep as a table: why each was chosen and its successes; the pairs
    in ``drawn`` link to their detail figure."""

    def name(i: int, tp: TracedPair) -> str:
        if i in drawn:
            return f'<a href="{esc(anchor)}{i}.png">{esc(tp.name)}</a>'
        return esc(tp.name)

    def mark(row: dict[str, Any], stage: str) -> str:
        ok = analysis.row_success(row, stage)
        return "—" if ok is None else ("yes" if ok else "no")

    rows = "".join(
        f"<tr><td>{name(i, tp)}</td><td>{esc(tp.reason)}</td>"
        f"<td>{esc(tp.row['teacher_morphology'])} → {esc(tp.row['learner_morphology'])}</td>"
        f"<td>{mark(tp.row, 'sync')}</td><td>{mark(tp.row, 'learn')}</td></tr>"
        for i, tp in enumerate(traced)
    )
    return (
        "<h3>The pairs whose time series are stored</h3>"
        f'<p class="foot">Chosen by this rule: {esc(analysis.TELLING_RULE)}</p>'
        "<table><tr><th>pair</th><th>why</th><th>morphologies</th><th>sync success</th>"
        f"<th>learned success</th></tr>{rows}</table>"
        '<p class="foot">Linked: the first pair of each kind, drawn in detail below; every '
        "listed pair's time series is in the store (<code>coro sql</code>, view "
        "<code>pair_traces</code>), and <code>coro learn TEACHER LEARNER --plot</code> draws any.</p>"
    )


def _missing(v: Any) -> bool:
    return v is None or (isinstance(v, float) and not np.isfinite(v))


class Renderer:
    """Draws figures into ``out_dir``; a figure that fails becomes a note, not a crash."""

    def __init__(self, out_dir: Path) -> None:
        self.out_dir = out_dir
        self.failures: list[str] = []

    def __call__(self, name: str, title: str, caption: str, draw: Callable[[Path], None]) -> str:
        """Draw ``draw(path)`` into ``name``.png; the figure's HTML, or a note why it is missing."""
        path = self.out_dir / f"{name}.png"
        try:
            draw(path)
        except figures.Skipped as exc:
            plt.close("all")
            path.unlink(missing_ok=True)
            return skipped_html(title, str(exc))
        except Exception as exc:  # robust by design: one bad figure must not stop the report
            plt.close("all")
            path.unlink(missing_ok=True)
            self.failures.append(f"{name}: {type(exc).__name__}: {exc}")
            return skipped_html(title, f"drawing failed ({type(exc).__name__}: {exc})")
        return figure_html(path.name, title, caption)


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
            "left out (foot-draggers: mean input as teacher ≤ 0.5)",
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


def sweep_section(
    store: Store, sweep: Sweep, traces: Mapping[str, JobRecord], render: Renderer
) -> str:
    """The HTML of one sweep's section; draws its figures."""
    df = sweep.pairs
    kept = analysis.kept_pairs(df) if len(df) and "mean_input" in df else df.iloc[:0]
    if kept.empty and len(df):
        kept = df[df["teacher"] != df["learner"]]
        sweep.notes.append(
            "no robot passes the foot-dragger rule (mean input as teacher > 0.5): "
            "the figures show every pair of the table"
        )
    if len(kept) and not figures.column(kept, "d_learn_free").notna().any():
        sweep.notes.append(
            "the feedback stage never ran in this sweep (no delays found for any pair): "
            "the learned panels are empty"
        )
    base = sweep.anchor
    stats = sweep.stats or {}
    parts = [f'<h2 id="{esc(base)}">{esc(sweep.label[0].upper() + sweep.label[1:])}</h2>']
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
    parts += [_summary(sweep, kept), fig2, fig4, fig5]
    traced = traced_pairs(store, sweep, traces) if not sweep.legacy else []
    supp = []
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


def replication_section(sweeps: list[Sweep], render: Renderer) -> str:
    """ECDFs and KS distances of the published measures, per-robot scatter plots and Spearman,
    for every sweep of ours over the study's robots at Γ = 10."""
    legacy = [s for s in sweeps if s.legacy and np.isclose(s.gamma, PAPER_GAMMA)]
    ours = [
        s for s in sweeps if not s.legacy and s.study_robots and np.isclose(s.gamma, PAPER_GAMMA)
    ]
    parts = ['<h2 id="replication">Replication: our sweeps over the study\'s robots</h2>']
    if not legacy or not ours:
        why = (
            "the study's published data is not in the store"
            if not legacy
            else (
                "no sweep of ours over the study's robots at Γ = 10 (coro pairs configs/study.toml)"
            )
        )
        return "".join(parts) + f'<div class="skipped">Not shown: {esc(why)}.</div>'
    study_df = legacy[0].pairs
    parts.append(
        "<p>Each of our sweeps over the study's robots against the study's own Γ = 10 tables: "
        "per published per-pair measure, the Kolmogorov–Smirnov distance between the two "
        "distributions (0: the same; 1: disjoint), over the pairs each analysis keeps; per robot, "
        "Spearman's ρ of ours against the study's. Heights are in the study's own units, so only "
        "their ranks are compared.</p>"
    )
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
    parts.append(
        f'<table class="stats"><tr><th>measure</th><th>the study\'s median</th>{heads}</tr>{"".join(rows)}</table>'
    )
    for s in ours:
        base = f"replication-{s.rec.key[:8]}"
        parts.append(f"<h3>{esc(s.series)} against the study</h3>")
        parts.append(
            render(
                f"{base}-ecdf",
                f"ECDFs of the published measures: {s.series} and the study",
                "Each panel one measure over the kept pairs: the study's (grey) and ours (green); "
                "distances on log axes (values below 10<sup>−5</sup> drawn at it); the KS "
                "distance in the title.",
                lambda p, s=s: replication.plot_ecdfs(s.pairs, study_df, p, s.series),
            )
        )
        parts.append(
            render(
                f"{base}-robots",
                f"Per robot: {s.series} against the study",
                "Each point a robot (brown quadrupeds, blue hexapods): its mean input as a "
                "teacher, its median sync stability as a teacher and as a learner, its free "
                "period and (as ranks) its free height; Spearman's ρ per morphology in the title.",
                lambda p, s=s: replication.plot_robots(s.pairs, study_df, p, s.series),
            )
        )
    return "".join(parts)


def build_report(store: Store, out_dir: Path) -> Path:
    """Write index.html and its PNG figures into ``out_dir``; returns the path of index.html."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    sweeps, load_notes = store_sweeps(store)
    traces = {
        str(rec.ingredients.get("inputs", {}).get("pair", "")): rec
        for rec in store.iter_records(schemas.PAIR_TRACE_KIND.name)
    }
    render = Renderer(out_dir)
    toc: list[tuple[str, str]] = [("statistics", "Statistics: the paper, the study's data, ours")]
    body: list[str] = []

    gammas = sorted({s.gamma for s in sweeps if np.isfinite(s.gamma)})
    stats_html = ['<h2 id="statistics">Statistics (METHOD §7)</h2>']
    if not sweeps:
        stats_html.append(
            '<div class="skipped">No pair sweeps in the store: run <code>coro import-legacy '
            "../shared/legacy</code> (the study's published data) or <code>coro pairs</code>.</div>"
        )
    for g in gammas:
        at = [s for s in sweeps if s.gamma == g]
        study_set = [s for s in at if s.study_robots]
        others = [s for s in at if not s.study_robots]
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
    body += stats_html
    if any(s.study_robots and not s.legacy for s in sweeps):
        toc.append(("replication", "Replication: our sweeps over the study's robots"))
        body.append(replication_section(sweeps, render))

    toc.append(("gamma", "Fig. 6B: dependence on Γ"))
    series: dict[str, list[tuple[float, dict[str, Any]]]] = {}
    for s in sweeps:
        if s.stats is not None:
            series.setdefault(s.series, []).append((s.gamma, s.stats))
    for label, points in series.items():
        seen: dict[float, dict[str, Any]] = {}
        for g, st in points:
            seen.setdefault(g, st)  # one sweep per Γ: the first by key
        series[label] = sorted(seen.items())
    body.append('<h2 id="gamma">Dependence on the LIF decay rate Γ</h2>')
    body.append(
        render(
            "gamma-fig6b",
            "Fig. 6B — learning success and stability against Γ",
            "<b>A</b>: the learned success rate, of all pairs and of pairs whose feedback ran; "
            "<b>B</b>: the median stability of learned gaits (pairs with mean feedback &gt; 0). "
            "One line per kind of sweep run at two or more Γ (the first sweep by key where a "
            "Γ has several).",
            lambda p: figures.plot_gamma(series, p),
        )
    )
    for s in sweeps:
        toc.append((s.anchor, s.label[0].upper() + s.label[1:]))
        body.append(sweep_section(store, s, traces, render))
    culture_html = culture_section(store, render, load_notes)
    if culture_html:
        toc.append(("culture", "Beyond the paper: chains and societies"))
        body.append(culture_html)
    sound_html = sound_section(store, render, load_notes)
    if sound_html:
        toc.append(("sound", "Beyond the paper: learning from sound"))
        body.append(sound_html)

    notes = load_notes + [f"figure failed: {f}" for f in render.failures]
    meta = (
        f"Store <code>{esc(store.root)}</code> · {len(sweeps)} pair sweep(s) · generated "
        f"{esc(_dt.datetime.now().isoformat(timespec='seconds'))} · reproduces Szorkovszky, "
        "Veenstra &amp; Glette (2023), §3.7 and §4"
    )
    if notes:
        meta += "".join(f'<div class="skipped">{esc(n)}</div>' for n in notes)
    html = page("Social learning of robot gaits: pair-sweep report", meta, toc, "".join(body))
    index = out_dir / "index.html"
    tmp = out_dir / f".index.html.{os.getpid()}"
    tmp.write_text(html, encoding="utf-8")
    os.replace(tmp, index)
    return index
