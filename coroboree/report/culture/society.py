"""The societies of the culture section: stored ``society-round`` jobs followed back from each
last round to round 0, and the per-round table."""

from __future__ import annotations

from dataclasses import dataclass

import pandas as pd

from coroboree.report.template import esc
from coroboree.store import schemas
from coroboree.store.store import JobRecord, Store, StoreError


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
