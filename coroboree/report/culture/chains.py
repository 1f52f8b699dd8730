"""The chains of the culture section: stored ``chain`` jobs grouped by (config, Γ, length,
sound), their per-generation statistics (periods in s, Γ in 1/s) and table."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from coroboree.method.keeping import spearman
from coroboree.store import schemas
from coroboree.store.store import Store, StoreError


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
        ratio = period_ratio(ran["learn_period_s"], ran["origin_period_s"])
        own = period_ratio(at["learner_free_period_s"], at["origin_period_s"])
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
    """:func:`coroboree.method.keeping.spearman` of two period columns, NaN where undefined."""
    rho = spearman(a, b)
    return np.nan if rho is None else rho


def period_ratio(num: pd.Series, den: pd.Series) -> pd.Series:
    """num / den where both are positive periods (a period of 0: none found), else NaN."""
    ok = (num > 0) & (den > 0)
    return (num / den).where(ok)


def _iqr(v: pd.Series) -> float:
    v = pd.Series(v).dropna()
    return float(v.quantile(0.75) - v.quantile(0.25)) if len(v) else np.nan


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
