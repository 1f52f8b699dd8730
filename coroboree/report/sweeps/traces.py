"""The stored time series of a sweep's pairs: which pairs have one, read back, and listed."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from coroboree.method.statistics import analysis
from coroboree.report.template import esc
from coroboree.store.store import JobRecord, Store, StoreError
from coroboree.store.sweep import Sweep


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
    keys = sweep.pair_keys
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
