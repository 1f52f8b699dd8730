"""The report's section "Beyond the paper: keeping what was learned" (issue 24): the learned
stage's variants side by side, per Γ over the same pairs, against the issue's goal; and the
transmission chains of each config at link 3 against the null.

Sweeps are compared when they share their pairs and their synchronised stage (the same
teachers, learners, bodies and seeds give the same sync stabilities, whatever the variant).
Stabilities 0–1, shares in percent of pairs, Γ in 1/s.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from coroboree.method import keeping as kp
from coroboree.method.statistics.decomposition import InferenceError
from coroboree.report.culture.chains import ChainSet
from coroboree.report.style import figure, panel_label, save
from coroboree.report.sweeps.verdict import estimate
from coroboree.report.template import esc
from coroboree.robot.control.learned_stage import LEARNED_STAGES
from coroboree.store.sweep import Sweep

Render = Callable[[str, str, str, Callable[[Path], None]], str]

VARIANT_LINES = {
    "paper": "the study's rule (Eq. 11 homeostasis, weights fixed)",
    "floor": "the threshold cannot fall below 0.5 (half of b(0))",
    "slow": "homeostasis ten times slower (η/10)",
    "rehearse": "weights keep learning in self-sync against a remembered period of z_T",
    "afo": "an adaptive-frequency oscillator in the LIF path, frequency learned from z_T",
    "replay": "a reference, not a learning rule: the filter hears the remembered period of "
    "z_T, open loop",
}
VARIANT_COLORS = {
    "paper": "#444444",
    "floor": "#1f77b4",
    "slow": "#9467bd",
    "rehearse": "#ff7f0e",
    "afo": "#2ca02c",
    "replay": "#8c564b",
}


def comparable_groups(sweeps: list[Sweep]) -> list[list[Sweep]]:
    """Our sweeps over the study's robots grouped by Γ and synchronised stage, each group in
    the variants' order; only groups holding a variant other than the paper's."""
    groups: dict[tuple[float, bytes], list[Sweep]] = {}
    for s in sweeps:
        if s.legacy or not s.study_robots or "sync_stability" not in s.pairs:
            continue
        rows = s.pairs.sort_values(["teacher", "learner"])
        sync = np.round(rows["sync_stability"].to_numpy(dtype=float), 9)
        ids = "|".join(rows["teacher"].astype(str) + ">" + rows["learner"].astype(str))
        groups.setdefault((s.gamma, ids.encode() + sync.tobytes()), []).append(s)
    out = []
    for (_gamma, _), group in sorted(groups.items(), key=lambda kv: kv[0][0]):
        variants = {s.learned_stage for s in group}
        if variants - {"paper"}:
            out.append(sorted(group, key=lambda s: LEARNED_STAGES.index(s.learned_stage)))
    return out


def _interval(e: dict[str, Any], pct: bool = True) -> str:
    if e["estimate"] is None:
        return "–"
    f = (lambda v: f"{100 * v:.1f}") if pct else (lambda v: f"{v:+.3f}")
    text = f(e["estimate"]) + (" %" if pct else "")
    if e["low"] is not None and e["high"] is not None:
        text += f" [{f(e['low'])}, {f(e['high'])}]"
    return text


def _num(v: float | None, digits: int = 3) -> str:
    return "–" if v is None else f"{v:.{digits}g}"


def _share(k: kp.Keeping) -> str:
    if k.not_worse is None:
        return "–"
    text = f"{100 * k.not_worse:.1f} %"
    if k.not_worse_low is not None:
        text += f" [{100 * k.not_worse_low:.1f}, {100 * k.not_worse_high:.1f}]"
    return text


def goal_met(s: Sweep, k: kp.Keeping) -> tuple[bool | None, bool | None]:
    """Whether a sweep meets the paired goal (share ≥ 0.6, lower bound > 0.5) and the learned
    success goal (≥ 35.6 % of the pairs that ran); None where undefined."""
    paired = None
    if k.not_worse is not None and k.not_worse_low is not None:
        paired = k.not_worse >= kp.GOAL_SHARE and k.not_worse_low > kp.GOAL_SHARE_LOW
    ran = estimate(s.inference, "learn_success_ran")["estimate"]
    return paired, (None if ran is None else ran >= kp.GOAL_LEARNED_SUCCESS_RAN)


def _yes(v: bool | None) -> str:
    return "–" if v is None else ("yes" if v else "no")


def variant_table(group: list[Sweep], found: dict[str, kp.Keeping]) -> str:
    """One row per variant of a group: the issue's statistics with robot-level intervals."""
    heads = (
        "learned stage",
        "config",
        "pairs ran / paired",
        "sync success [95 %]",
        "learned success, of ran [95 %]",
        "paired learned − sync, mean [95 %]",
        "learned > sync [95 %]",
        "learned ≥ sync [95 %]",
        "median d(x_L, z_T)",
        "median d(x_L, x_F)",
        "ρ(learned period, teacher's)",
        "ρ(learned period, learner's own)",
        "threshold ≤ 0.05",
        "goal: paired / learned",
    )
    rows = []
    for s in group:
        k = found[s.rec.key]
        ran = int(s.stats["feedback_ran"]) if s.stats else None
        paired, learned = goal_met(s, k)
        cells = [
            f"<b>{esc(s.learned_stage)}</b>",
            esc(s.config or "–"),
            f"{'–' if ran is None else ran} / {k.paired}",
            _interval(estimate(s.inference, "sync_success")),
            _interval(estimate(s.inference, "learn_success_ran")),
            _interval(estimate(s.inference, "paired_mean_difference"), pct=False),
            _interval(estimate(s.inference, "share_improving")),
            _share(k),
            _num(k.median_d_learn_target),
            _num(k.median_d_learn_free),
            _num(k.rho_teacher, 2),
            _num(k.rho_own, 2),
            "–" if k.collapsed is None else f"{100 * k.collapsed:.1f} %",
            f"{_yes(paired)} / {_yes(learned)}",
        ]
        rows.append("<tr>" + "".join(f"<td>{c}</td>" for c in cells) + "</tr>")
    head = "".join(f"<th>{h}</th>" for h in heads)
    return f'<table class="stats"><tr>{head}</tr>{"".join(rows)}</table>'


def plot_variants(groups: list[list[Sweep]], found: dict[str, kp.Keeping], path: Path) -> None:
    """Per variant against Γ: (A) the share of paired pairs with learned ≥ sync stability,
    (B) learned success of the pairs that ran, (C) the paired mean learned − sync; 95 %
    robot-level intervals as bars; the goals dashed."""
    fig, axes = figure(1, 3, figsize=(13.5, 3.8))
    series: dict[str, list[tuple[float, Any, Any]]] = {}
    for group in groups:
        for s in group:
            series.setdefault(s.learned_stage, []).append((s.gamma, s, found[s.rec.key]))
    middle = (len(LEARNED_STAGES) - 1) / 2
    offsets = {v: (i - middle) * 0.2 for i, v in enumerate(LEARNED_STAGES)}
    for variant, points in series.items():
        points.sort(key=lambda p: p[0])
        color = VARIANT_COLORS.get(variant, "#000000")
        for ax, value in zip(
            axes,
            (
                lambda s, k: (k.not_worse, k.not_worse_low, k.not_worse_high),
                lambda s, k: tuple(
                    estimate(s.inference, "learn_success_ran")[f]
                    for f in ("estimate", "low", "high")
                ),
                lambda s, k: tuple(
                    estimate(s.inference, "paired_mean_difference")[f]
                    for f in ("estimate", "low", "high")
                ),
            ),
            strict=True,
        ):
            xs, ys, lo, hi = [], [], [], []
            for gamma, s, k in points:
                est, low, high = value(s, k)
                if est is None:
                    continue
                xs.append(gamma + offsets[variant])
                ys.append(est)
                lo.append(est - low if low is not None else 0.0)
                hi.append(high - est if high is not None else 0.0)
            if xs:
                ax.errorbar(
                    xs, ys, yerr=[lo, hi], marker="o", ms=4, capsize=2, color=color, label=variant
                )
    axes[0].axhline(kp.GOAL_SHARE, ls="--", color="0.5", lw=0.8)
    axes[0].set_ylabel("share of paired pairs, learned ≥ sync")
    axes[1].axhline(kp.GOAL_LEARNED_SUCCESS_RAN, ls="--", color="0.5", lw=0.8)
    axes[1].set_ylabel("learned success, of pairs that ran")
    axes[2].axhline(0.0, ls=":", color="0.5", lw=0.8)
    axes[2].set_ylabel("paired learned − sync stability, mean")
    gammas = sorted({g[0].gamma for g in groups})
    for ax, letter in zip(axes, "ABC", strict=True):
        ax.set_xticks(gammas)
        ax.set_xlabel("Γ (s⁻¹)")
        panel_label(ax, letter)
    axes[2].legend(loc="center left", bbox_to_anchor=(1.02, 0.5), title="learned stage")
    save(fig, path)


def chain_rows(chain_sets: list[ChainSet], link: int = 3) -> str:
    """Per chain set, at ``link``: the medians of d to the original and of the null, and the
    gap with its interval over the chains' original robots."""
    rows = []
    for cs in chain_sets:
        g = kp.chain_gap(cs.links, link)
        interval = (
            "–"
            if g.low is None
            else f"{g.gap:+.3f} [{g.low:+.3f}, {g.high:+.3f}]"
            if g.gap is not None
            else "–"
        )
        survives = "–" if g.high is None else ("yes" if g.high < 0 else "no")
        rows.append(
            f"<tr><td>{esc(cs.config or 'ours')}</td><td>{cs.chains}</td><td>{cs.gamma:g}</td>"
            f"<td>{_num(g.median_d_origin)}</td><td>{_num(g.median_d_null)}</td>"
            f"<td>{interval}</td><td>{survives}</td></tr>"
        )
    heads = (
        "chains (config)",
        "chains",
        "Γ",
        f"median d(x_L,{link}, z_T,0)",
        f"null: median d(x_F,{link}, z_T,0)",
        "gap [95 %, over original robots]",
        "original survives beyond the null",
    )
    return (
        '<table class="stats"><tr>'
        + "".join(f"<th>{h}</th>" for h in heads)
        + f"</tr>{''.join(rows)}</table>"
    )


def keeping_section(sweeps: list[Sweep], chain_sets: list[ChainSet], render: Render) -> str:
    """The section's HTML ('' when no sweep of a variant other than the paper's is stored)."""
    groups = comparable_groups(sweeps)
    if not groups:
        return ""
    found: dict[str, kp.Keeping] = {}
    notes = []
    for group in groups:
        for s in group:
            try:
                found[s.rec.key] = kp.keeping(s.pairs)
            except InferenceError as exc:
                notes.append(f"{s.label}: {exc}")
    groups = [[s for s in g if s.rec.key in found] for g in groups]
    variants = "".join(f"<li><b>{esc(v)}</b>: {esc(VARIANT_LINES[v])}</li>" for v in LEARNED_STAGES)
    parts = [
        '<h2 id="keeping">Beyond the paper: keeping what was learned</h2>',
        "<p>The learned (self-synchronised) stage in variants that use only what the learner "
        "knows online (docs: <code>keeping.md</code>); every other stage is the paper's, on "
        f"the same pairs and seeds:</p><ul>{variants}</ul>",
        '<p class="foot">Goal (at every Γ): of the paired pairs (feedback ran, mean '
        f"feedback &gt; 0), at least {100 * kp.GOAL_SHARE:.0f} % with a learned gait at least "
        "as stable as the synchronised one and the interval's lower bound above "
        f"{100 * kp.GOAL_SHARE_LOW:.0f} %; learned success at least "
        f"{100 * kp.GOAL_LEARNED_SUCCESS_RAN:.1f} % of the pairs that ran with sync success "
        "unchanged. Intervals: 95 %, crossed teacher × learner bootstrap (robots as the unit). "
        "ρ: Spearman's rank correlation of the learned period with the teacher's free period "
        "and with the learner's own.</p>",
    ]
    parts += [f'<div class="skipped">{esc(n)}</div>' for n in notes]
    parts.append(
        render(
            "keeping-variants",
            "Learned-stage variants against Γ",
            "<b>A</b>: share of the paired pairs whose learned gait is at least as stable as "
            "its synchronised one (dashed: the goal); <b>B</b>: learned success of the pairs "
            "whose feedback ran (dashed: 1.5 × the study's 23.7 %); <b>C</b>: the paired mean "
            "learned − sync stability. Bars: 95 % robot-level intervals; variants side by "
            "side at each Γ.",
            lambda p: plot_variants(groups, found, p),
        )
    )
    for group in groups:
        parts.append(f"<h3>Γ = {group[0].gamma:g} s⁻¹, {esc(group[0].robots)}</h3>")
        parts.append(variant_table(group, found))
    if chain_sets:
        parts.append("<h3>Transmission chains at link 3, per config</h3>")
        parts.append(chain_rows(chain_sets))
        parts.append(
            '<p class="foot">Gap: the median d(x<sub>L,3</sub>, z<sub>T,0</sub>) of the links '
            "whose feedback ran minus the null's median d(x<sub>F,3</sub>, z<sub>T,0</sub>) "
            "(the learner's own free gait against the original); below 0 with the interval "
            "below 0: the original rhythm survives beyond chance. The interval resamples the "
            "chains' original robots.</p>"
        )
    return "".join(parts)
