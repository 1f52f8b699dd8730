"""A done job as found in the store (:class:`JobRecord`), and the store's error."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any


class StoreError(RuntimeError):
    """A store entry that is missing, corrupt or inconsistent (message names the path)."""


@dataclass(frozen=True)
class JobRecord:
    """A finished job as found in the store."""

    kind: str
    key: str
    path: Path
    ingredients: dict[str, Any]
    done: dict[str, Any]

    @property
    def params(self) -> dict[str, Any]:
        return self.ingredients["params"]

    @property
    def tables(self) -> list[str]:
        return sorted(self.done["tables"])


def read_record(path: Path, kind: str, key: str) -> JobRecord | None:
    """The record of job folder ``path`` (None without a done.json); StoreError when its
    done.json or key.json is unreadable or names another job."""
    done_path = path / "done.json"
    if not done_path.exists():
        return None
    try:
        done = json.loads(done_path.read_text())
        ingredients = json.loads((path / "key.json").read_text())
    except (OSError, ValueError) as exc:
        raise StoreError(f"corrupt job record in {path}: {exc}") from None
    if done.get("key") != key or ingredients.get("kind") != kind:
        raise StoreError(f"job record in {path} does not match its key")
    return JobRecord(kind=kind, key=key, path=path, ingredients=ingredients, done=done)
