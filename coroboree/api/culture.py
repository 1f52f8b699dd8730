"""Transmission chains and robot societies (``coro chain``, ``coro society``).

The culture family's api room. ``api.run_chains`` and ``api.run_society`` are the pipeline's own
(``coroboree.pipeline.culture.run``: the command's overrides applied, the robots that step
found, the jobs run); this module reads what a society run stored.
"""

from __future__ import annotations

from typing import Any

from coroboree.pipeline.culture.jobs import ChainRun, SocietyRun
from coroboree.store.store import Store

__all__ = ["ChainRun", "SocietyRun", "society_summaries"]


def society_summaries(store: Store, run: SocietyRun) -> list[dict[str, Any]]:
    """Per round of ``run`` (round 0 first) its summary row: learned, adopted, period clusters,
    mean pairwise d and the largest lineage (the ``summary`` table of its round job)."""
    from coroboree.store import schemas

    return [
        store.read_table(store.record(schemas.SOCIETY_ROUND.name, key), "summary").to_pylist()[0]
        for key in run.rounds
    ]
