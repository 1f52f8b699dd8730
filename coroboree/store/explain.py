"""``coro why``: everything the store knows about the jobs whose key starts with a prefix."""

from __future__ import annotations

import json
from typing import TYPE_CHECKING, Any

from coroboree.store.record import StoreError

if TYPE_CHECKING:
    from pathlib import Path

    from coroboree.store.store import Store


def _folder_entry(store: Store, path: Path) -> dict[str, Any]:
    """One job folder: kind, key, path, ingredients, status and (done) its tables and info."""
    kind = path.parent.parent.name
    entry: dict[str, Any] = {"kind": kind, "key": path.name, "path": str(path)}
    try:
        entry["ingredients"] = json.loads((path / "key.json").read_text())
    except (OSError, ValueError) as exc:
        entry["ingredients"] = f"unreadable key.json: {exc}"
    status = "done"
    try:
        rec = store.record(kind, path.name)
        if rec is None:
            status = "corrupt (no done-record)"
        else:
            store.verify(rec)
            entry["tables"] = rec.done["tables"]
            entry["info"] = rec.done.get("info", {})
    except StoreError as exc:
        status = f"corrupt ({exc})"
    entry["status"] = status
    return entry


def explain(store: Store, prefix: str) -> list[dict[str, Any]]:
    """One entry per job folder whose key starts with ``prefix`` and per recorded failure."""
    out = [_folder_entry(store, path) for path in store.find_key(prefix)]
    for kind in store.kinds():
        for rec in store.failures(kind):
            if str(rec.get("key", "")).startswith(prefix):
                out.append(
                    {
                        "kind": kind,
                        "key": rec["key"],
                        "status": "failed",
                        "error": rec.get("error", ""),
                        "ingredients": rec.get("ingredients"),
                    }
                )
    return out
