"""The teachers' signals of a sweep of ours, as the teacher analysis reads them
(``method.statistics.teaching``): per teacher the properties of the step events of its free
run, read from its record-free job's trace."""

from __future__ import annotations

import pandas as pd

from coroboree.method.statistics.teaching import event_properties
from coroboree.robot.control.params import FRAME_SECONDS
from coroboree.store import schemas
from coroboree.store.store import Store, StoreError
from coroboree.store.sweep import Sweep


def teacher_free_keys(store: Store, pair_keys: dict[tuple[str, str], str]) -> dict[str, str]:
    """Per teacher of a sweep (its pair-job keys), the key of the free run it taught from."""
    out: dict[str, str] = {}
    for (teacher, _), key in sorted(pair_keys.items()):
        if teacher in out:
            continue
        rec = store.record(schemas.PAIR.name, key)
        if rec is not None and rec.params.get("teacher_source", "free") == "free":
            out[teacher] = str(rec.ingredients["inputs"]["teacher"])
    return out


def teacher_signals(store: Store, sweep: Sweep) -> pd.DataFrame:
    """Per teacher (index) of a sweep of ours the event properties of its free run
    (``teaching.EVENT_PROPERTIES``); a free run that cannot be read is left out."""
    rows = {}
    for teacher, key in teacher_free_keys(store, sweep.pair_keys).items():
        rec = store.record(schemas.RECORD_FREE.name, key)
        if rec is None:
            continue
        try:
            summary = store.read_table(rec, "summary").to_pylist()[0]
            events = store.read_table(rec, "trace").column("events").to_pylist()
        except StoreError:
            continue
        period = summary.get("period_s")
        frames = period / FRAME_SECONDS if period else float("nan")
        rows[teacher] = event_properties(events, frames)
    return pd.DataFrame.from_dict(rows, orient="index")
