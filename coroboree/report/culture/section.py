"""The report's culture section: transmission chains (``chain`` jobs) and societies
(``society-round`` jobs), their per-generation and per-round summaries and figures.

The culture family's report room: ``culture_chains`` and ``culture_society`` read the store
(tables and statistics), ``culture_plots`` draws; this module writes the section's HTML and
re-exports their names. It reads the store only: the jobs are run by ``coro chain`` and
``coro society`` (``coroboree.pipeline.culture.jobs``).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from coroboree.report.culture.chains import (
    ChainSet,
    chain_sets,
    chain_table,
    per_generation,
    period_ratio,
)
from coroboree.report.culture.plots import plot_chains, plot_society
from coroboree.report.culture.society import Society, societies, society_table
from coroboree.report.template import esc
from coroboree.store.store import Store

__all__ = [
    "ChainSet",
    "Society",
    "chain_sets",
    "chain_table",
    "culture_section",
    "per_generation",
    "period_ratio",
    "plot_chains",
    "plot_society",
    "societies",
    "society_table",
]

Render = Callable[[str, str, str, Callable[[Path], None]], str]


def culture_section(store: Store, render: Render, notes: list[str]) -> str:
    """The HTML of the culture section ('' when the store holds no chain and no society)."""
    sets, socs = chain_sets(store, notes), societies(store, notes)
    if not sets and not socs:
        return ""
    parts = ['<h2 id="culture">Beyond the paper: transmission chains and societies</h2>']
    for i, cs in enumerate(sets):
        start = f", from the sound {cs.sound}" if cs.sound else ""
        title = (
            f"Chains: {cs.config or 'ours'}, {cs.chains} chains of {cs.length}{start}, "
            f"Γ = {cs.gamma:g} s⁻¹"
        )
        parts.append(f"<h3>{esc(title)}</h3>")
        parts.append(
            render(
                f"chains-{i}",
                "Transmission chains",
                "Link 1 learns a robot's free gait z<sub>T,0</sub>; link k the learned gait of "
                "link k−1. <b>A</b>: d(x<sub>L,k</sub>, z<sub>T,0</sub>), the learned gait "
                "against the chain's original rhythm (as the learner hears it), over the chains "
                "unbroken at k; dashed: the null, d(x<sub>F,k</sub>, z<sub>T,0</sub>), the "
                "learner's own free gait against the original; dotted: against its immediate "
                "teacher. <b>B</b>: learned period over the original's (log<sub>2</sub>), and "
                "the learners' own free periods over it (dashed): a drift toward the dashed "
                "line is a drift toward the learners' preferred rhythms. <b>C</b>: chains still "
                "unbroken after k links (a link whose feedback stage did not run ends its "
                "chain), chains whose link k is closer to the original than the learner's "
                "free gait is, and the learned success rate d(x<sub>L</sub>, x<sub>F</sub>) "
                "&gt; d(x<sub>L</sub>, z<sub>T</sub>) of the unbroken links.",
                lambda p, cs=cs: plot_chains(cs, p),
            )
        )
        parts.append(chain_table(per_generation(cs)))
        parts.append(
            '<p class="foot">Per link k over the chains that reach it. Learned success and '
            "the medians of d(x<sub>L,k</sub>, ·) and of the period ratio: over the links "
            "whose feedback ran; original survives: of all chains, those whose link k is "
            "closer to z<sub>T,0</sub> than its learner's free gait is; ρ: Spearman's rank "
            "correlation of the learned period with the learner's own free period and with "
            "the original's (a rhythm that drifts to the learners' own has ρ(own) &gt; "
            "ρ(original)).</p>"
        )
    for i, soc in enumerate(socs):
        n = int(soc.summary["robots"].iloc[0])
        title = (
            f"Society: {soc.config or 'ours'}, {n} robots, {len(soc.summary) - 1} rounds, "
            f"{soc.topology} graph"
        )
        parts.append(f"<h3>{esc(title)}</h3>")
        parts.append(
            render(
                f"society-{i}",
                "A robot society",
                "Every round each robot learns one neighbour's current gait (its free gait or "
                "the one it adopted) and adopts the learned gait when it succeeds. <b>A</b>: "
                "distinct period clusters of the current gaits (a gap of more than the "
                "config's tolerance separates two) and the mean d between current gaits. "
                "<b>B</b>: robots holding an adopted gait, learnings that succeeded, and the "
                "largest lineage (robots whose gait descends from one robot's free gait). "
                "<b>C</b>: that lineage at the last round: who held it when, arrows from "
                "teacher to learner at each adoption (tick labels coloured by morphology).",
                lambda p, soc=soc: plot_society(soc, p),
            )
        )
        parts.append(society_table(soc))
    return "".join(parts)
