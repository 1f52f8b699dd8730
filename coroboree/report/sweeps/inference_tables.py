"""A sweep's inference in the report (issue 22): the finding decomposed (the paper's test, the
selection effect, the paired comparison), the crossed bootstrap's intervals and the crossed
random-effects model, as HTML; and the paired figure beside them.

The inference is handed in (``Sweep.inference``: ``method.inference.inference_summary``'s
shape, read from the analysis job); the report computes none of it. Stabilities are the
study's autocorrelation stability (0–1), differences learned − sync in the same units, rates
and shares fractions of pairs (printed in percent), spreads standard deviations of d(·, ·).
"""

from __future__ import annotations

from typing import Any

from coroboree.method.statistics.crossed_bootstrap import BOOTSTRAP_STATISTICS
from coroboree.report.figures import paired as figures_paired
from coroboree.report.render import Renderer
from coroboree.report.template import esc, stats_table_html
from coroboree.store.sweep import Sweep

#: The crossed random-effects model's rows of the verdict: key, label, kind (its fixed effect
#: has an interval, its variance shares have none).
MIXED_ROWS = (
    ("mixed_fixed_effect", "crossed random effects: learned − sync, μ (REML)", "difference"),
    ("mixed_share_teacher", "crossed random effects: teacher's variance share", "rate"),
    ("mixed_share_learner", "crossed random effects: learner's variance share", "rate"),
)
#: Each statistic's kind ("rate", "difference", "value"), by key: the bootstrap's and the
#: mixed model's.
KINDS = {key: kind for key, _, kind in BOOTSTRAP_STATISTICS + MIXED_ROWS}


def fmt(key: str, v: float | None) -> str:
    """A statistic's value as the tables print it: rates in percent, differences signed,
    spreads with four digits, stabilities with three."""
    if v is None:
        return "–"
    kind = KINDS.get(key, "value")
    if kind == "rate":
        return f"{100 * v:.1f} %"
    if kind == "difference":
        return f"{v:+.3f}".replace("-", "−")
    return f"{v:.4f}" if key.startswith("within") else f"{v:.3f}"


def fmt_interval(key: str, low: float | None, high: float | None) -> str:
    """``[low, high]`` in the statistic's format, "–" where there is none."""
    if low is None or high is None:
        return "–"
    return f"[{fmt(key, low)}, {fmt(key, high)}]"


def _p(v: float | None) -> str:
    return "–" if v is None else f"{v:.2g}" if v < 0.001 else f"{v:.4f}"


def _signed(v: float | None) -> str:
    return "–" if v is None else f"{v:+.3f}".replace("-", "−")


def _num(v: float | None) -> str:
    return "–" if v is None else f"{v:.3f}"


def _why(reason: str | None) -> str:
    return f' <span class="why">({esc(reason)})</span>' if reason else ""


def inference_problem(inf: dict[str, Any] | None) -> str | None:
    """Why a sweep has no inference to show (None when it has one)."""
    if inf is None:
        return "the inference was not handed to the report"
    if inf.get("reason"):
        return str(inf["reason"])
    return None


def decomposition_table(inf: dict[str, Any]) -> str:
    """The paper's test (labelled as the paper's), the selection effect with counts and the
    paired comparison, one table with a header row per part."""
    dec = inf["decomposition"]
    paper, sel, paired = dec["paper_test"], dec["selection"], dec["paired"]

    def head(text: str) -> str:
        return f"<tr><th colspan=2>{text}</th></tr>"

    def row(label: str, value: str) -> str:
        return f"<tr><td>{label}</td><td class=num>{value}</td></tr>"

    rows = [
        head(f"The paper's test, as published: {esc(paper['test'])}" + _why(paper["reason"])),
        row(
            f"median sync stability, all kept pairs (n = {paper['n_sync']})",
            _num(paper["median_sync"]),
        ),
        row(
            f"median learned stability, pairs with feedback (n = {paper['n_learned']})",
            _num(paper["median_learned"]),
        ),
        row("difference of medians, learned − sync", _signed(paper["median_difference"])),
        row("the paper's p (Mann–Whitney U)", _p(paper["p"])),
        head(
            "Selection: the learned sample holds only pairs whose feedback stage ran"
            + _why(sel["reason"])
        ),
        row(
            f"median sync stability, feedback ran (n = {sel['n_ran']})",
            _num(sel["median_sync_ran"]),
        ),
        row(
            f"median sync stability, feedback never ran (n = {sel['n_never_ran']})",
            _num(sel["median_sync_never_ran"]),
        ),
        row("difference, ran − never ran", _signed(sel["difference"])),
        row(
            f"ran with zero mean feedback (n = {sel['n_ran_without_feedback']}): median sync",
            _num(sel["median_sync_ran_without_feedback"]),
        ),
        head(f"Paired: the same pairs with feedback (n = {paired['n']})" + _why(paired["reason"])),
        row("median sync stability", _num(paired["median_sync"])),
        row("median learned stability", _num(paired["median_learned"])),
        row("learned − sync, median of the differences", _signed(paired["median_difference"])),
        row("learned − sync, mean of the differences", _signed(paired["mean_difference"])),
        row(
            "pairs with learned &gt; sync",
            "–"
            if paired["share_improving"] is None
            else f"{100 * paired['share_improving']:.1f} % ({paired['n_improving']}/{paired['n']})",
        ),
        row("Wilcoxon signed-rank p (two-sided)", _p(paired["wilcoxon_p"])),
    ]
    return f'<table class="stats decomposition">{"".join(rows)}</table>'


def intervals_table(inf: dict[str, Any]) -> str:
    """The crossed bootstrap's statistics: value, interval, replicates where defined; a note
    instead of intervals where the bootstrap drew none (too few robots)."""
    boot = inf["bootstrap"]
    pct = int(round(100 * boot["level"]))
    intro = (
        f'<p class="foot">Crossed teacher × learner bootstrap: the {boot["n_teachers"]} kept '
        f"teachers and, independently, the {boot['n_learners']} kept learners resampled with "
        f"replacement, every pair of the drawn robots taken; {boot['draws']} draws, seed "
        f"{boot['seed']}; {pct} % percentile intervals.</p>"
    )
    if boot["reason"]:
        intro += f'<div class="skipped">No intervals: {esc(boot["reason"])}.</div>'
    rows = []
    for key, label, _ in BOOTSTRAP_STATISTICS:
        iv = boot["statistics"].get(key)
        if iv is None:
            continue
        note = ""
        if iv["low"] is not None and iv["valid"] < boot["draws"]:
            note = f"{iv['valid']} of {boot['draws']}"
        elif iv["reason"] and not boot["reason"]:
            note = esc(iv["reason"])
        elif iv["low"] is not None:
            note = "all"
        rows.append(
            [esc(label), fmt(key, iv["estimate"]), fmt_interval(key, iv["low"], iv["high"]), note]
        )
    heads = ["statistic", "value", f"{pct} % interval", "draws defined"]
    return intro + stats_table_html(heads, rows)


def mixed_model_html(inf: dict[str, Any]) -> str:
    """The crossed random-effects model in one line: the fixed effect with its interval and
    the variance shares of teacher, learner and residual."""
    m = inf["mixed_model"]
    if m["fixed_effect"] is None:
        return (
            '<p class="mixed"><b>Crossed random effects</b> (learned − sync, teacher and learner '
            f"as crossed random intercepts): not fitted — {esc(m['reason'] or 'no fit')}.</p>"
        )
    pct = int(round(100 * m["level"]))

    def share(v: float | None) -> str:
        return "–" if v is None else f"{100 * v:.0f} %"

    extra = "" if m["converged"] else " The fit did not converge."
    if m.get("warnings"):
        extra += " Warnings: " + esc("; ".join(m["warnings"])) + "."
    return (
        '<p class="mixed"><b>Crossed random effects</b> (REML; learned − sync = μ + '
        "a<sub>teacher</sub> + b<sub>learner</sub> + ε): μ = "
        f"<b>{_signed(m['fixed_effect'])}</b> [{_signed(m['low'])}, {_signed(m['high'])}] "
        f"({pct} % Wald interval; n = {m['n']} pairs, {m['n_teachers']} teachers, "
        f"{m['n_learners']} learners). Variance shares: teacher <b>{share(m['share_teacher'])}</b>, "
        f"learner <b>{share(m['share_learner'])}</b>, residual {share(m['share_residual'])}."
        f"{extra}</p>"
    )


def share_interval(inf: dict[str, Any] | None) -> tuple[float | None, float | None] | None:
    """The share improving's interval (fractions), None where there is none."""
    if inference_problem(inf) is not None:
        return None
    iv = inf["bootstrap"]["statistics"].get("share_improving")  # type: ignore[index]
    return None if iv is None else (iv["low"], iv["high"])


PAIRED_CAPTION = (
    "Each point a pair whose feedback was applied (mean feedback &gt; 0) and that has both "
    "stabilities: its synchronised stability (x) against its learned stability (y), the "
    "height of the autocorrelation peak of the joint outputs (0–1). Colour: the teacher's and "
    "the learner's morphology. Above the dashed diagonal the learned gait is the more stable; "
    "the share above it is in the title, with its robot-level 95 % interval (crossed "
    "bootstrap) where there is one, and per morphology pair in the legend. Cross: the two "
    "medians. Fig. 4B compares sync over all pairs with learned over these pairs; here both are "
    "on the same pairs."
)


def inference_block(sweep: Sweep, render: Renderer) -> str:
    """The HTML of a sweep's inference: the paired figure beside the decomposition table, the
    intervals table and the mixed model; the reason instead where there is no inference."""
    problem = inference_problem(sweep.inference)
    inf = sweep.inference or {}
    figure = render(
        f"{sweep.anchor}-paired",
        "Paired — sync against learned stability on the same pairs",
        PAIRED_CAPTION,
        lambda p: figures_paired.plot_paired(sweep.pairs, p, share_interval(sweep.inference)),
    )
    parts = [
        f'<h3 id="{esc(sweep.anchor)}-inference">The finding decomposed, with robots as the '
        "unit of replication</h3>"
    ]
    if problem is not None:
        parts.append(f'<div class="skipped">Inference not computed: {esc(problem)}.</div>')
        parts.append(figure)
        return "".join(parts)
    parts.append(
        '<p class="foot">The paper compares the stability of synchronised gaits over all pairs '
        "with that of learned gaits over the pairs whose feedback was applied, i.e. different "
        "pairs. Below: the paper's test as it is, the selection behind it, and the comparison "
        "on the same pairs.</p>"
    )
    parts.append(f'<div class="beside">{figure}{decomposition_table(inf)}</div>')
    parts.append(intervals_table(inf))
    parts.append(mixed_model_html(inf))
    return "".join(parts)
