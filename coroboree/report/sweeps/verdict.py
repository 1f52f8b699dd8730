"""The replication verdict (issue 22): per headline statistic, the study's value and ours with
their robot-level intervals, whether each lies within the other's interval, and what the paper
prints; and the report's headline, one sentence per sweep on what its data support.

Everything is generated from the inference handed in (``Sweep.inference``); nothing here is
fixed text about the findings. Intervals are the crossed bootstrap's percentile intervals and,
for the crossed random-effects model's fixed effect, its Wald interval (both 95 %).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from coroboree.method.statistics.crossed_bootstrap import BOOTSTRAP_STATISTICS
from coroboree.report.labels import FOOTNOTES
from coroboree.report.sweeps.inference_tables import (
    MIXED_ROWS,
    fmt,
    fmt_interval,
    inference_problem,
)
from coroboree.report.sweeps.replication import robot_ids
from coroboree.report.template import esc
from coroboree.store.sweep import Sweep, study_minimum
from coroboree.study.paper import PAPER_GAMMA, PAPER_PRINTED


def verdict_sweeps(sweeps: list[Sweep]) -> tuple[Sweep | None, list[Sweep]]:
    """The study's published sweep at Γ = 10 (the first) and our sweeps over its robots at the
    same Γ with the paper's learned stage: the sweeps the replication section compares."""
    study = [s for s in sweeps if s.legacy and np.isclose(s.gamma, PAPER_GAMMA)]
    ours = [
        s
        for s in sweeps
        if not s.legacy
        and s.study_robots
        and s.learned_stage == "paper"
        and np.isclose(s.gamma, PAPER_GAMMA)
    ]
    return (study[0] if study else None), ours


def estimate(inf: dict[str, Any] | None, key: str) -> dict[str, Any]:
    """One statistic of a sweep's inference: ``estimate``, ``low``, ``high`` (None where
    missing) and ``reason``. ``key``: a bootstrap statistic or one of :data:`MIXED_ROWS`."""
    empty = {"estimate": None, "low": None, "high": None}
    problem = inference_problem(inf)
    if problem is not None:
        return {**empty, "reason": problem}
    assert inf is not None
    if key.startswith("mixed_"):
        m = inf["mixed_model"]
        name = key.removeprefix("mixed_")
        if name == "fixed_effect":
            return {
                "estimate": m["fixed_effect"],
                "low": m["low"],
                "high": m["high"],
                "reason": m["reason"],
            }
        return {**empty, "estimate": m[name], "reason": m["reason"]}
    iv = inf["bootstrap"]["statistics"].get(key)
    if iv is None:
        return {**empty, "reason": "not in the stored inference"}
    return {
        "estimate": iv["estimate"],
        "low": iv["low"],
        "high": iv["high"],
        "reason": iv["reason"],
    }


def within(value: float | None, low: float | None, high: float | None) -> bool | None:
    """Whether ``value`` lies in [low, high]; None when any is missing."""
    if value is None or low is None or high is None:
        return None
    return bool(low <= value <= high)


def replicated(o: dict[str, Any], summary: dict[str, Any] | None, key: str) -> dict[str, Any]:
    """One statistic of a sweep of ours, read over its replicates where it has them
    (``replicates.replicate_summary``): the mean over replicates with the interval for both
    the robots and the seeds, and how many replicates (``replicates``); else as it is."""
    row = None if summary is None else summary["statistics"].get(key)
    if row is None or row["mean"] is None or row["combined_low"] is None:
        return o
    return {
        **o,
        "estimate": row["mean"],
        "low": row["combined_low"],
        "high": row["combined_high"],
        "replicates": summary["replicates"] if summary else 1,
    }


def verdict_rows(
    study: dict[str, Any] | None,
    ours: list[dict[str, Any] | None],
    replicates: list[dict[str, Any] | None] | None = None,
) -> list[dict[str, Any]]:
    """One row per statistic (the bootstrap's, then the mixed model's): ``key``, ``label``,
    ``paper`` (what the paper prints, '' where nothing), ``footnote`` (its mark, '' where
    none), ``study`` (:func:`estimate`) and ``ours`` (one :func:`estimate` per sweep of ours,
    read over its replicates where ``replicates`` has their summary, each with
    ``study_in_ours`` and ``ours_in_study``)."""
    keys = [(key, label) for key, label, _ in BOOTSTRAP_STATISTICS + MIXED_ROWS]
    summaries = replicates or [None] * len(ours)
    rows = []
    for key, label in keys:
        s = estimate(study, key)
        sides = []
        for inf, summary in zip(ours, summaries, strict=True):
            o = replicated(estimate(inf, key), summary, key)
            o["study_in_ours"] = within(s["estimate"], o["low"], o["high"])
            o["ours_in_study"] = within(o["estimate"], s["low"], s["high"])
            sides.append(o)
        printed = PAPER_PRINTED.get(key)
        rows.append(
            {
                "key": key,
                "label": label,
                "paper": printed[1] if printed else "",
                "footnote": FOOTNOTES.get(key, ""),
                "study": s,
                "ours": sides,
            }
        )
    return rows


def _cell(key: str, side: dict[str, Any]) -> str:
    if side["estimate"] is None:
        return "–"
    band = fmt_interval(key, side["low"], side["high"])
    return fmt(key, side["estimate"]) + ("" if band == "–" else f"<br><small>{band}</small>")


def _yes_no(v: bool | None) -> str:
    return (
        "–" if v is None else '<span class="yes">yes</span>' if v else '<span class="no">no</span>'
    )


def verdict_table(
    study: Sweep, ours: list[Sweep], replicates: dict[str, dict[str, Any]] | None = None
) -> str:
    """The verdict as HTML: per statistic what the paper prints (footnote marks link to the
    statistics section's notes), the study's value with its interval, and per sweep of ours
    its value with its interval and the two containment checks; a sweep with replicates
    (``replicates``: their summaries by the key of replicate 0) by its mean over them and the
    interval for both robots and seeds."""
    found = replicates or {}
    summaries = [found.get(s.rec.key) for s in ours]
    rows = verdict_rows(study.inference, [s.inference for s in ours], summaries)
    heads = ["statistic", "paper prints", "the study's data<br><small>value [95 %]</small>"]
    for s, summary in zip(ours, summaries, strict=True):
        who = f"{esc(s.series)} <code>{esc(s.rec.key[:8])}</code>"
        what = (
            "value [95 %]"
            if summary is None
            else f"mean of {summary['replicates']} replicates [95 %, robots and seeds]"
        )
        heads += [
            f"{who}<br><small>{what}</small>",
            "study's value in our interval",
            "our value in the study's interval",
        ]
    body = []
    for r in rows:
        label = esc(r["label"])
        if r["footnote"]:
            label += f' <sup><a href="#note-{r["footnote"]}">{r["footnote"]}</a></sup>'
        cells = [label, esc(r["paper"]) or "–", _cell(r["key"], r["study"])]
        for o in r["ours"]:
            cells += [_cell(r["key"], o), _yes_no(o["study_in_ours"]), _yes_no(o["ours_in_study"])]
        body.append(
            "<tr>"
            + "".join(f"<td{'' if i == 0 else ' class=num'}>{c}</td>" for i, c in enumerate(cells))
            + "</tr>"
        )
    problems = [
        f"{who}: {p}"
        for who, p in [("the study's data", inference_problem(study.inference))]
        + [(f"{s.series} {s.rec.key[:8]}", inference_problem(s.inference)) for s in ours]
        if p
    ]
    notes = "".join(f'<div class="skipped">No inference for {esc(p)}.</div>' for p in problems)
    head = "".join(f"<th>{h}</th>" for h in heads)
    replicated_words = (
        " for a sweep run in replicates, the bootstrap's statistics are the mean over its "
        "replicates with the interval for both robots and seeds (section "
        '<a href="#replicates">Replicates</a>);'
    )
    return (
        '<h3 id="verdict">The replication verdict: robots as the unit of replication</h3>'
        '<p class="foot">Each statistic of the study\'s published Γ = 10 s⁻¹ sweep and of each '
        "sweep of ours over its robots at the same Γ, with its 95 % interval from the crossed "
        "teacher × learner bootstrap (the mixed model's μ: its Wald interval; its variance "
        f"shares have none);{replicated_words if any(summaries) else ''} whether each value "
        "lies within the other's interval; and what the paper prints, with the notes on it.</p>"
        f'{notes}<table class="stats verdict"><tr>{head}</tr>{"".join(body)}</table>'
    )


# --- the headline -------------------------------------------------------------------------


def _signed(v: float) -> str:
    return f"{v:+.3f}".replace("-", "−")


def _band(iv: dict[str, Any], kind: str = "difference") -> str:
    if iv["low"] is None or iv["high"] is None:
        return ""
    if kind == "rate":
        return f" [{100 * iv['low']:.1f}, {100 * iv['high']:.1f}]"
    return f" [{_signed(iv['low'])}, {_signed(iv['high'])}]"


def _zero(iv: dict[str, Any]) -> str:
    """'includes zero' / 'excludes zero (…)' for an interval of a learned − sync difference."""
    if iv["low"] is None or iv["high"] is None:
        return "has no interval"
    if iv["high"] < 0:
        return "excludes zero (learned below sync)"
    if iv["low"] > 0:
        return "excludes zero (learned above sync)"
    return "includes zero"


def support_sentence(who: str, inf: dict[str, Any] | None) -> str:
    """One sentence on what a sweep's data support, from its inference: the paired mean
    difference's interval (its sign, or that it includes zero), the share improving, the
    paper's unpaired difference of medians and the crossed model's μ, each with its interval."""
    problem = inference_problem(inf)
    if problem is not None:
        return f"{who}: no robot-level inference ({problem})."
    assert inf is not None
    boot = inf["bootstrap"]
    pm = estimate(inf, "paired_mean_difference")
    share = estimate(inf, "share_improving")
    paper = estimate(inf, "median_difference")
    mu = estimate(inf, "mixed_fixed_effect")
    robots = f"{boot['n_teachers']} teachers × {boot['n_learners']} learners"
    if pm["estimate"] is None:
        return f"{who} ({robots}): no paired comparison ({pm['reason'] or 'no paired pairs'})."
    if pm["low"] is None or pm["high"] is None:
        claim = (
            f"on the same pairs learned − sync stability averages {_signed(pm['estimate'])}, "
            f"with no robot-level interval ({pm['reason'] or boot['reason'] or 'none drawn'})"
        )
    else:
        if pm["high"] < 0:
            claim = "learned gaits are less stable than the synchronised gaits of the same pairs"
        elif pm["low"] > 0:
            claim = "learned gaits are more stable than the synchronised gaits of the same pairs"
        else:
            claim = (
                "learned and synchronised gaits of the same pairs are not distinguishable in "
                "stability"
            )
        claim = "with robots as the unit of replication, " + claim
    detail = f"paired mean difference {_signed(pm['estimate'])}{_band(pm)}"
    if share["estimate"] is not None:
        detail += f"; {100 * share['estimate']:.1f} %{_band(share, 'rate')} of pairs improve"
    tail = ""
    if paper["estimate"] is not None:
        tail += (
            f"; the paper's unpaired difference of medians, {_signed(paper['estimate'])}"
            f"{_band(paper)}, {_zero(paper)}"
        )
    if mu["estimate"] is not None:
        tail += (
            f"{',' if tail else ';'} and the crossed random-effects model's μ = "
            f"{_signed(mu['estimate'])}{_band(mu)} {_zero(mu)}"
        )
    return f"{who} ({robots}): {claim} ({detail}){tail}."


def subset_minimum(subsets: list[Sweep]) -> str:
    """ "two thirds of its kept robots", with the number where the study's robots are known."""
    n = max((s.n_study for s in subsets), default=0)
    return f"{study_minimum(n)} of its {n}" if n else "two thirds of its kept robots"


def subset_sentence(s: Sweep) -> str:
    """What the headline says of a sweep of ours over too few of the study's robots."""
    what = f"config {s.config}" if s.config else "our sweep"
    n = len(robot_ids(s.pairs))
    return (
        f"Ours ({what}, job {s.rec.key[:8]}), Γ = {s.gamma:g} s⁻¹: a sweep of {n} of the "
        f"study's {s.n_study} robots. No verdict is drawn from it: a comparison with the study "
        f"needs at least {study_minimum(s.n_study)} of them (two thirds), so that the two "
        "sweeps are about the same robots."
    )


def headline(sweeps: list[Sweep]) -> str:
    """The report's headline as HTML: one sentence on the study's published Γ = 10 sweep and
    one per sweep of ours over its robots at that Γ; '' when the store has no pair sweep."""
    if not sweeps:
        return ""
    study, ours = verdict_sweeps(sweeps)
    lines = []
    if study is None:
        lines.append(
            "The study's published data are not in the store (<code>coro import-legacy</code>)."
        )
    else:
        lines.append(
            esc(support_sentence(f"The study's data, Γ = {PAPER_GAMMA:g} s⁻¹", study.inference))
        )
    subsets = [
        s
        for s in sweeps
        if s.study_subset and s.learned_stage == "paper" and np.isclose(s.gamma, PAPER_GAMMA)
    ]
    if not ours:
        lines.append(
            f"No sweep of ours over the study's robots (at least "
            f"{subset_minimum(subsets)}) at Γ = {PAPER_GAMMA:g} s⁻¹ is in the store "
            "(<code>coro pairs configs/study.toml</code>)."
        )
    for s in subsets:
        lines.append(esc(subset_sentence(s)))
    for s in ours:
        what = f"config {s.config}" if s.config else "our sweep"
        who = f"Ours ({what}, job {s.rec.key[:8]}), Γ = {s.gamma:g} s⁻¹"
        lines.append(esc(support_sentence(who, s.inference)))
    link = ' <a href="#verdict">The verdict table.</a>' if study is not None and ours else ""
    items = "".join(f"<li>{line}</li>" for line in lines)
    return (
        f'<div class="headline"><b>What the data support</b> (95 % intervals, robots as the '
        f"unit of replication):<ul>{items}</ul>{link}</div>"
    )
