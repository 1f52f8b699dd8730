"""The store itself: garbage collection, a job's story, SQL over the tables (coro gc, why, sql)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from coroboree.config import ExperimentConfig
from coroboree.errors import CoroError
from coroboree.store.gc import GcPlan, apply_gc, plan_gc
from coroboree.store.store import Store

if TYPE_CHECKING:  # DuckDB is imported only by the sql commands
    import pyarrow as pa

    from coroboree.store.sql import ViewInfo


def existing_store(store: Store) -> Store:
    """``store`` when its root folder exists; else the one-line error every command gives."""
    if not store.root.is_dir():
        raise CoroError(
            f"the store {store.root} does not exist: nothing has run there "
            "(give --store DIR or set $CORO_STORE)"
        )
    return store


def collect_garbage(
    store: Store, cfgs: list[ExperimentConfig], include_quarantine: bool, delete: bool
) -> tuple[GcPlan, int | None]:
    """``coro gc``: what the store no longer needs (see ``store.gc``), keeping whatever the
    configs' jobs own; freed only with ``delete``. Returns the plan and the bytes freed."""
    existing_store(store)
    from coroboree.pipeline import stages  # the simulator's imports, only for gc with configs

    keep = frozenset(
        s.key for cfg in cfgs for st in stages.config_stages(cfg, store) for s in st.specs
    )
    found = plan_gc(store, include_quarantine, keep)
    return found, apply_gc(found) if delete else None


def explain(store: Store, key: str) -> list[dict[str, Any]]:
    """``coro why``: everything the store knows about jobs whose key starts with ``key``."""
    if len(key) < 4:
        raise CoroError("give at least 4 characters of the key")
    out = store.explain(key)
    if not out:
        raise CoroError(f"no job with a key starting {key!r} in the store {store.root}")
    return out


def sql_query(store: Store, query: str, left_out: list[str] | None = None) -> pa.Table:
    """``coro sql QUERY``: the result of DuckDB SQL over the store's views; the tables left out
    of the views are appended to ``left_out`` when given (see ``store.sql``)."""
    from coroboree.store import sql

    return sql.query(existing_store(store), query, left_out)


def sql_schema(store: Store, left_out: list[str] | None = None) -> list[ViewInfo]:
    """``coro sql --schema``: every view, its columns, jobs and rows (``ViewInfo.to_dict``
    gives each one's JSON); tables left out are appended to ``left_out`` when given."""
    from coroboree.store import sql

    return sql.schema(existing_store(store), left_out)
