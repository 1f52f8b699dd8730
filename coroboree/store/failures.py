"""Failure records and checkpoints: the error of a job that raised, under
``failed/<kind>/<key>.json`` (the job stays not done, and ``--resume`` or a retry runs it
again); the checkpoints a long job keeps under ``checkpoints/<kind>/<key>/`` until it is done."""

from __future__ import annotations

import json
import shutil
from pathlib import Path
from typing import Any

from coroboree.store.files import replace_bytes, write_json
from coroboree.store.keys import JobSpec


class FailureRecords:
    """The failure records of the store at ``root`` (a part of :class:`~coroboree.store.Store`)."""

    root: Path

    def failed_path(self, kind: str, key: str) -> Path:
        return self.root / "failed" / kind / f"{key}.json"

    def record_failure(self, spec: JobSpec, error: str) -> Path:
        """Record that ``spec`` raised ``error``; it stays not done."""
        path = self.failed_path(spec.kind, spec.key)
        path.parent.mkdir(parents=True, exist_ok=True)
        write_json(path, {"key": spec.key, "ingredients": spec.ingredients(), "error": error})
        return path

    def clear_failure(self, spec: JobSpec) -> None:
        path = self.failed_path(spec.kind, spec.key)
        if path.exists():
            path.unlink(missing_ok=True)

    def failure_message(self, spec: JobSpec) -> str:
        """The first line of the recorded error of a failed job ('' if none is recorded)."""
        for rec in self.failures(spec.kind):
            if rec.get("key") == spec.key:
                return str(rec.get("error", "")).splitlines()[0]
        return ""

    def failures(self, kind: str) -> list[dict[str, Any]]:
        base = self.root / "failed" / kind
        if not base.is_dir():
            return []
        out = []
        for p in sorted(base.glob("*.json")):
            try:
                out.append(json.loads(p.read_text()))
            except (OSError, ValueError):
                continue
        return out


class Checkpoints:
    """The checkpoints of the store at ``root`` (a part of :class:`~coroboree.store.Store`)."""

    root: Path

    def checkpoint_dir(self, kind: str, key: str) -> Path:
        """Where a long job keeps its checkpoints until it is done."""
        return self.root / "checkpoints" / kind / key

    def write_checkpoint(self, kind: str, key: str, name: str, data: bytes) -> Path:
        """Write ``data`` atomically as checkpoint file ``name`` of a job."""
        folder = self.checkpoint_dir(kind, key)
        folder.mkdir(parents=True, exist_ok=True)
        path = folder / name
        replace_bytes(path, data)
        return path

    def clear_checkpoints(self, kind: str, key: str) -> None:
        shutil.rmtree(self.checkpoint_dir(kind, key), ignore_errors=True)
