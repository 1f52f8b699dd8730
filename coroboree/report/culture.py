"""The report's culture section: transmission chains (``chain`` jobs) and societies
(``society-round`` jobs), their per-generation and per-round summaries and figures."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from coroboree.report.style import COLORS, MORPH_COLORS, figure, note, panel_label, save
from coroboree.report.template import esc
from coroboree.store import schemas
from coroboree.store.store import JobRecord, Store, StoreError

# --- chains -----------------------------------------------------------------------------------


@dataclass(frozen=True)
class ChainSet:
    """The chains of one config at one Γ and length: every link of every chain."""

    config: str
    gamma: float
    length: int
    links: pd.DataFrame
    chains: int
    sound: str = ""  # the sound every chain starts from ('' : robots' free gaits)


def chain_sets(store: Store, notes: list[str]) -> list[ChainSet]:
    """Every stored chain, grouped by (config, Γ, length)."""
    groups: dict[tuple[str, float, int, str], list[pd.DataFrame]] = {}
    for rec in store.iter_records(schemas.CHAIN.name):
        try:
            links = store.read_table(rec, "links").to_pandas()
        except StoreError as exc:
            notes.append(f"chain {rec.key[:12]} left out: {exc}")
            continue
        key = (
            str(rec.done.get("info", {}).get("config", "")),
            float(rec.params["protocol"]["gamma"]),
            int(rec.params["length"]),
            str(rec.params["teacher"]) if rec.params.get("origin_source") == "sound" else "",
        )
        groups.setdefault(key, []).append(links)
    return [
        ChainSet(c, g, n, pd.concat(frames, ignore_index=True), len(frames), sound)
        for (c, g, n, sound), frames in sorted(groups.items())
    ]


def per_generation(cs: ChainSet) -> pd.DataFrame:
    """Per link k: chains reaching it, still unbroken after it, learned successes, the share
    in which the original rhythm survives (d(x_L,k, z_T,0) < d(x_F,k, z_T,0): the learned gait
    is closer to the original than the learner's own free gait is), and medians."""
    rows = []
    links = cs.links
    for k in range(1, cs.length + 1):
        at = links[links["link"] == k]
        ran = at[at["status"] == "learned"]
        survives = ran["d_origin"] < ran["d_free_origin"]
        ratio = _ratio(ran["learn_period_s"], ran["origin_period_s"])
        own = _ratio(at["learner_free_period_s"], at["origin_period_s"])
        rows.append(
            {
                "link": k,
                "reached": len(at),
                "unbroken": len(ran),
                "unbroken_share": len(ran) / cs.chains,
                "success_share": float(ran["success"].mean()) if len(ran) else np.nan,
                "survives_share": float(survives.mean()) if len(ran) else np.nan,
                "survives_of_all": float(survives.sum()) / cs.chains,
                "median_d_origin": float(ran["d_origin"].median()) if len(ran) else np.nan,
                "median_d_null": float(at["d_free_origin"].median()) if len(at) else np.nan,
                "median_period_ratio": float(ratio.median()) if len(ran) else np.nan,
                "iqr_log2_ratio": _iqr(np.log2(ratio.dropna())),
                "median_own_ratio": float(own.median()) if len(at) else np.nan,
                "rho_own": _spearman(ran["learn_period_s"], ran["learner_free_period_s"]),
                "rho_origin": _spearman(ran["learn_period_s"], ran["origin_period_s"]),
            }
        )
    return pd.DataFrame(rows)


def _spearman(a: pd.Series, b: pd.Series) -> float:
    """Spearman's ρ of two period columns over the rows where both are positive (NaN: < 4)."""
    ok = (a > 0) & (b > 0)
    if ok.sum() < 4 or a[ok].nunique() < 2 or b[ok].nunique() < 2:
        return np.nan
    return float(a[ok].corr(b[ok], method="spearman"))


def _ratio(num: pd.Series, den: pd.Series) -> pd.Series:
    """num / den where both are positive periods (a period of 0: none found), else NaN."""
    ok = (num > 0) & (den > 0)
    return (num / den).where(ok)


def _iqr(v: pd.Series) -> float:
    v = pd.Series(v).dropna()
    return float(v.quantile(0.75) - v.quantile(0.25)) if len(v) else np.nan


def _band(ax: Any, x: np.ndarray, groups: list[np.ndarray], color: str, label: str, ls="-"):
    med = [np.median(g) if len(g) else np.nan for g in groups]
    lo = [np.quantile(g, 0.25) if len(g) else np.nan for g in groups]
    hi = [np.quantile(g, 0.75) if len(g) else np.nan for g in groups]
    ax.plot(x, med, ls=ls, marker="o", color=color, label=label)
    ax.fill_between(x, lo, hi, color=color, alpha=0.18, lw=0)


def plot_chains(cs: ChainSet, path: Path) -> None:
    """A: fidelity to the original rhythm over generations, against the null; B: the learned
    period over the original's, against the learners' own; C: shares of chains per link."""
    links = cs.links
    ks = np.arange(1, cs.length + 1)
    ran = links[links["status"] == "learned"]
    fig, axes = figure(1, 3, figsize=(14, 4.2))
    ax = axes[0]
    _band(
        ax,
        ks,
        [ran.loc[ran["link"] == k, "d_origin"].dropna().to_numpy() for k in ks],
        COLORS["learned"],
        "learned gait x_L,k vs the original z_T,0",
    )
    _band(
        ax,
        ks,
        [links.loc[links["link"] == k, "d_free_origin"].to_numpy() for k in ks],
        COLORS["free"],
        "null: the learner's free gait x_F,k vs z_T,0",
        ls="--",
    )
    _band(
        ax,
        ks,
        [ran.loc[ran["link"] == k, "d_teacher"].dropna().to_numpy() for k in ks],
        COLORS["teacher"],
        "x_L,k vs its own teacher z_T,k",
        ls=":",
    )
    ax.set_yscale("log")
    ax.set_xlabel("generation (link k)")
    ax.set_ylabel("d (median, band: quartiles)")
    ax.set_title("fidelity to the original rhythm")
    ax.legend(fontsize=7, loc="best")
    panel_label(ax, "A")
    ax = axes[1]
    ratio = _ratio(ran["learn_period_s"], ran["origin_period_s"])
    own = _ratio(links["learner_free_period_s"], links["origin_period_s"])
    _band(
        ax,
        ks,
        [np.log2(ratio[ran["link"] == k].dropna().to_numpy()) for k in ks],
        COLORS["learned"],
        "learned period / original period",
    )
    _band(
        ax,
        ks,
        [np.log2(own[links["link"] == k].dropna().to_numpy()) for k in ks],
        COLORS["free"],
        "the learners' own free period / original",
        ls="--",
    )
    ax.axhline(0, color="#888888", lw=0.8)
    ax.set_xlabel("generation (link k)")
    ax.set_ylabel("log2 period ratio (median, quartiles)")
    ax.set_title("period over generations")
    ax.legend(fontsize=7, loc="best")
    panel_label(ax, "B")
    ax = axes[2]
    gen = per_generation(cs)
    ax.plot(ks, 100 * gen["unbroken_share"], marker="o", color="#444444", label="unbroken")
    ax.plot(
        ks,
        100 * gen["survives_of_all"],
        marker="s",
        color=COLORS["learned"],
        label="original rhythm survives (of all chains)",
    )
    ax.plot(
        ks,
        100 * gen["success_share"],
        marker="^",
        color=COLORS["feedback"],
        label="learned success (of unbroken)",
    )
    ax.set_ylim(0, 100)
    ax.set_xlabel("generation (link k)")
    ax.set_ylabel("% of chains")
    ax.set_title(f"{cs.chains} chains")
    ax.legend(fontsize=7, loc="best")
    panel_label(ax, "C")
    for ax in axes:
        ax.set_xticks(ks)
    save(fig, path)


def chain_table(gen: pd.DataFrame) -> str:
    """Per generation, the numbers of Fig. C and the medians of A and B, as HTML."""
    heads = [
        "link",
        "unbroken",
        "learned success",
        "original survives",
        "median d(x_L,k, z_T,0)",
        "median d(x_F,k, z_T,0)",
        "median period ratio",
        "IQR log2 ratio",
        "ρ(learned period, learner's own)",
        "ρ(learned period, original)",
    ]
    rows = "".join(
        "<tr>"
        f"<td>{int(r.link)}</td><td>{int(r.unbroken)} ({100 * r.unbroken_share:.0f} %)</td>"
        f"<td>{_pct(r.success_share)}</td><td>{_pct(r.survives_of_all)}</td>"
        f"<td>{r.median_d_origin:.3g}</td><td>{r.median_d_null:.3g}</td>"
        f"<td>{r.median_period_ratio:.3g}</td><td>{r.iqr_log2_ratio:.3g}</td>"
        f"<td>{r.rho_own:.2f}</td><td>{r.rho_origin:.2f}</td></tr>"
        for r in gen.itertuples()
    )
    return "<table><tr>" + "".join(f"<th>{h}</th>" for h in heads) + f"</tr>{rows}</table>"


def _pct(v: float) -> str:
    return "–" if not np.isfinite(v) else f"{100 * v:.1f} %"


# --- societies ----------------------------------------------------------------------------------


@dataclass(frozen=True)
class Society:
    """One society's rounds: the state and summary of each round (round 0 first)."""

    config: str
    last_key: str
    states: pd.DataFrame
    summary: pd.DataFrame
    topology: str


def societies(store: Store, notes: list[str]) -> list[Society]:
    """Every stored society, by its last stored round (a round that no later round names)."""
    recs = {r.key: r for r in store.iter_records(schemas.SOCIETY_ROUND.name)}
    named = {r.ingredients["inputs"].get("previous") for r in recs.values()}
    out = []
    for key in sorted(k for k in recs if k not in named):
        chain: list[JobRecord] = []
        rec: JobRecord | None = recs[key]
        while rec is not None:
            chain.append(rec)
            rec = recs.get(rec.ingredients["inputs"].get("previous", ""))
        chain.reverse()
        if int(chain[0].params["round"]) != 0 or len(chain) < 2:
            continue
        try:
            states = pd.concat([store.read_table(r, "state").to_pandas() for r in chain])
            summary = pd.concat([store.read_table(r, "summary").to_pandas() for r in chain])
        except StoreError as exc:
            notes.append(f"society {key[:12]} left out: {exc}")
            continue
        config = str(chain[-1].done.get("info", {}).get("config", ""))
        out.append(Society(config, key, states, summary, str(chain[-1].params["topology"])))
    return out


def plot_society(soc: Society, path: Path) -> None:
    """A: diversity over rounds; B: adopted gaits and successes; C: the lineage of the most
    widespread gait of the last round."""
    s = soc.summary.sort_values("round")
    n = int(s["robots"].iloc[0])
    fig, axes = figure(1, 3, figsize=(14, 4.4))
    ax = axes[0]
    ax.plot(
        s["round"], s["period_clusters"], marker="o", color=COLORS["sync"], label="period clusters"
    )
    ax.set_xlabel("round")
    ax.set_ylabel("distinct period clusters", color=COLORS["sync"])
    ax.set_ylim(0, n + 1)
    ax2 = ax.twinx()
    ax2.plot(
        s["round"],
        s["mean_pairwise_d"],
        marker="s",
        color=COLORS["feedback"],
        label="mean pairwise d",
    )
    ax2.set_ylabel("mean d between current gaits", color=COLORS["feedback"])
    ax.set_title("diversity")
    panel_label(ax, "A")
    ax = axes[1]
    ax.plot(
        s["round"],
        100 * s["adopted"] / n,
        marker="o",
        color=COLORS["learned"],
        label="robots with an adopted gait",
    )
    ax.plot(
        s["round"][1:],
        100 * s["successes"][1:] / n,
        marker="^",
        color="#444444",
        label="learnings that succeeded this round",
    )
    ax.plot(
        s["round"],
        100 * s["largest_size"] / n,
        marker="s",
        color=COLORS["teacher"],
        ls="--",
        label="largest lineage",
    )
    ax.set_ylim(0, 100)
    ax.set_xlabel("round")
    ax.set_ylabel(f"% of the {n} robots")
    ax.set_title("adoption")
    ax.legend(fontsize=7, loc="best")
    panel_label(ax, "B")
    ax = axes[2]
    states = soc.states
    last = states[states["round"] == states["round"].max()]
    top = last["origin"].value_counts().sort_index().sort_values(ascending=False, kind="stable")
    origin = str(top.index[0])
    robots = list(dict.fromkeys(states.sort_values("round")["robot"]))
    y = {r: i for i, r in enumerate(robots)}
    morph = dict(zip(states["robot"], states["morphology"], strict=False))
    mine = states[states["origin"] == origin]
    ax.scatter(
        mine["round"],
        [y[r] for r in mine["robot"]],
        s=14,
        color=COLORS["learned"],
        zorder=3,
        label=f"holds a gait descended from {origin}'s",
    )
    adopt = mine[(mine["since"] == mine["round"]) & (mine["source"] == "learned")]
    for row in adopt.itertuples():
        ax.annotate(
            "",
            xy=(row.round, y[row.robot]),
            xytext=(row.round - 1, y[row.teacher]),
            arrowprops={"arrowstyle": "->", "color": "#555555", "lw": 0.7},
        )
    ax.set_yticks(range(len(robots)))
    ax.set_yticklabels(robots, fontsize=5)
    for label in ax.get_yticklabels():
        label.set_color(MORPH_COLORS.get(morph.get(label.get_text(), ""), "#000000"))
    ax.set_xlabel("round")
    ax.set_title(
        f"the most widespread lineage: {origin}'s gait\n({int(top.iloc[0])} robots at the end)"
    )
    ax.legend(fontsize=7, loc="lower right")
    if adopt.empty:
        note(ax, "no robot adopted a gait of this lineage")
    panel_label(ax, "C")
    save(fig, path)


def society_table(soc: Society) -> str:
    s = soc.summary.sort_values("round")
    rows = "".join(
        f"<tr><td>{int(r.round)}</td><td>{int(r.successes)}</td><td>{int(r.adopted)}</td>"
        f"<td>{int(r.period_clusters)}</td><td>{r.mean_pairwise_d:.4f}</td>"
        f"<td>{esc(r.largest_origin)} ({int(r.largest_size)})</td></tr>"
        for r in s.itertuples()
    )
    return (
        "<table><tr><th>round</th><th>learnings that succeeded</th><th>adopted gaits</th>"
        "<th>period clusters</th><th>mean pairwise d</th><th>largest lineage</th></tr>"
        f"{rows}</table>"
    )


# --- the section --------------------------------------------------------------------------------


def culture_section(
    store: Store, render: Callable[[str, str, str, Callable[[Path], None]], str], notes: list[str]
) -> str:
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
