"""The report's replicates section: for every sweep of ours run more than once
(``[protocol] replicates``), each headline statistic's value per replicate with its seed
spread beside its robot-level interval, the interval for both, and the pair-level test–retest
table, read beside the agreement with the study's pairs where the study has that Γ."""

from __future__ import annotations

from typing import Any

import numpy as np

from coroboree.method.statistics.crossed_bootstrap import BOOTSTRAP_STATISTICS
from coroboree.method.statistics.replicates import (
    LEVELS,
    agreement_with,
    replicate_summary,
)
from coroboree.report.sweeps.inference_tables import fmt, fmt_interval
from coroboree.report.template import esc
from coroboree.store.sweep import Sweep, replicate_sets

HOW = (
    "A replicate runs the same pairs of the same free runs under the same protocol with other "
    "stage seeds (the sync, weight-learning and self-sync stages; replicate 0 keeps the "
    "config's, replicate k adds k · 100,000 to the authors' per-pair seeds, or derives its own "
    "for robots outside the study). Two sources of variation are then measured apart: the "
    "robots (the crossed teacher × learner bootstrap of replicate 0: which robots happened to "
    "be in the study) and the seeds (the standard deviation over replicates: what a rerun "
    "would give). The interval for both is centred on the mean over the n replicates; each of "
    "its sides is the robot-level side (its distance from replicate 0's value) added in "
    "quadrature to 1.96 · SD / √n. The replication verdict reads this interval for a "
    "replicated sweep."
)


def _rho(cell: dict[str, Any]) -> str:
    if cell["rho"] is None:
        return "–"
    low = "" if cell["couples"] < 2 else f" <small>(≥ {cell['low']:+.2f})</small>"
    return f"{cell['rho']:+.2f}{low}".replace("-", "−")


def spread_table(group: list[Sweep], summary: dict[str, Any]) -> str:
    """Per headline statistic: each replicate's value, their mean and SD, replicate 0's
    robot-level interval and the interval for both sources."""
    heads = ["statistic"] + [f"replicate {s.replicate}" for s in group]
    heads += ["mean", "seed SD", "robots' 95 %<br><small>(replicate 0)</small>"]
    heads += ["robots and seeds' 95 %"]
    rows = []
    for key, _, kind in BOOTSTRAP_STATISTICS:
        row = summary["statistics"][key]
        sd = row["sd"]
        digits = 4 if key.startswith("within") else 3
        sd_text = (
            "–" if sd is None else f"{100 * sd:.1f} pts" if kind == "rate" else f"{sd:.{digits}f}"
        )
        cells = [esc(row["label"])] + [fmt(key, v) for v in row["values"]]
        cells += [fmt(key, row["mean"]), sd_text]
        cells += [fmt_interval(key, row["robot_low"], row["robot_high"])]
        cells += [fmt_interval(key, row["combined_low"], row["combined_high"])]
        rows.append(cells)
    return _table(heads, rows)


def retest_table(summary: dict[str, Any], study: list[dict[str, Any]] | None) -> str:
    """The test–retest ρ per measure and level, and (with the study's sweep) the agreement
    of ours with the study's at the same levels."""
    heads = ["measure"] + [f"test–retest, per {lv}" for lv in LEVELS]
    if study is not None:
        heads += [f"with the study, per {lv}" for lv in LEVELS]
    rows = []
    for i, row in enumerate(summary["test_retest"]):
        cells = [esc(row["label"])] + [_rho(row[lv]) for lv in LEVELS]
        if study is not None:
            cells += [_rho(study[i][lv]) for lv in LEVELS]
        rows.append(cells)
    return _table(heads, rows)


def _table(heads: list[str], rows: list[list[str]]) -> str:
    head = "".join(f"<th>{h}</th>" for h in heads)
    body = "".join(
        "<tr>"
        + "".join(f"<td{'' if j == 0 else ' class=num'}>{c}</td>" for j, c in enumerate(r))
        + "</tr>"
        for r in rows
    )
    return f'<table class="stats"><tr>{head}</tr>{body}</table>'


def study_at(sweeps: list[Sweep], gamma: float) -> Sweep | None:
    """The study's published sweep at Γ (the first), or None."""
    found = [s for s in sweeps if s.legacy and np.isclose(s.gamma, gamma)]
    return found[0] if found else None


def summaries(sweeps: list[Sweep]) -> dict[str, dict[str, Any]]:
    """Per set of replicates, by the key of its replicate 0: its ``replicate_summary``."""
    return {
        g[0].rec.key: replicate_summary([s.inference for s in g], [s.pairs for s in g])
        for g in replicate_sets(sweeps)
    }


def replicates_section(sweeps: list[Sweep], found: dict[str, dict[str, Any]]) -> str:
    """Every set of replicates in ``sweeps`` (``found``: their :func:`summaries`): its seed
    spread and its test–retest table; '' when no sweep was run more than once."""
    groups = replicate_sets(sweeps)
    if not groups:
        return ""
    parts = [
        '<h2 id="replicates">Replicates: the seeds\' share of the variation</h2>',
        f'<p class="foot">{esc(HOW)}</p>',
    ]
    for group in groups:
        first = group[0]
        summary = found[first.rec.key]
        study = study_at(sweeps, first.gamma) if first.study_robots else None
        agree = None if study is None else agreement_with([s.pairs for s in group], study.pairs)
        keys = ", ".join(f"<code>{esc(s.rec.key[:8])}</code>" for s in group)
        parts.append(
            f"<h3>{esc(first.series)}, Γ = {first.gamma:g} s⁻¹: {len(group)} replicates</h3>"
            f'<p class="foot">{esc(first.robots)}; sweeps {keys}.</p>'
        )
        parts.append(spread_table(group, summary))
        parts.append(
            '<p class="foot">Spearman\'s ρ between replicates over the kept pairs they share '
            "(per pair), and over the robots' medians (per learner, per teacher): the mean over "
            "every two replicates, the smallest in brackets. No agreement with another sweep "
            "can be expected above it"
            + (
                "; beside it, the same ρ between each replicate and the study's published pairs "
                "at this Γ (mean over replicates)."
                if agree is not None
                else "."
            )
            + "</p>"
        )
        parts.append(retest_table(summary, agree))
    return "".join(parts)
