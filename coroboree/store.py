"""The result store: content-addressed jobs, one folder each, Parquet tables inside.

Layout under the store root (default ``./store``; ``--store DIR`` or
``CORO_STORE`` override)::

    jobs/<kind>/<key[:2]>/<key>/
        key.json        the key's ingredients: kind, params, inputs, versions
        <table>.parquet one file per table, written with an explicit schema
        done.json       written last: sha256, size and rows of every table
    failed/<kind>/<key>.json   the error of a job that raised (not done)
    quarantine/...             corrupt job folders moved aside, never deleted
    tmp/                       staging folders of jobs being written

A job is done only when its folder holds a ``done.json`` whose checksums
match its tables. A job is staged in ``tmp/`` and moved into place with one
``os.replace`` of its folder, so a reader never sees half a job, and two
writers of the same job cannot mix their files.
"""

from __future__ import annotations

import hashlib
import json
import os
import secrets
import shutil
import socket
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq

from coroboree.schemas import JobKind, table_schema
from coroboree.seeds import key_seed

SCHEMA_VERSION = 1
DEFAULT_STORE = "store"
STORE_ENV = "CORO_STORE"


class StoreError(RuntimeError):
    """A store entry that is missing, corrupt or inconsistent (message names the path)."""


def canonical_json(value: Any) -> str:
    """JSON with sorted keys and no whitespace: the form that is hashed."""
    return json.dumps(
        value, sort_keys=True, separators=(",", ":"), ensure_ascii=True, allow_nan=False
    )


def sha256_file(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


@dataclass(frozen=True)
class JobSpec:
    """What a job computes: its kind, parameters and the keys of its input jobs.

    ``version`` is the code version of this job kind: bump it when the
    computation changes so old results are not reused. params must be plain
    JSON (numbers, strings, lists, dicts).
    """

    kind: str
    params: Mapping[str, Any]
    inputs: Mapping[str, str] = field(default_factory=dict)
    version: int = 1

    def ingredients(self) -> dict[str, Any]:
        return {
            "kind": self.kind,
            "params": dict(self.params),
            "inputs": dict(self.inputs),
            "code_version": self.version,
            "schema_version": SCHEMA_VERSION,
        }

    @property
    def key(self) -> str:
        """sha256 of the canonical JSON of the ingredients."""
        return hashlib.sha256(canonical_json(self.ingredients()).encode()).hexdigest()

    def seed(self, salt: str = "") -> int:
        """A 63-bit seed derived from the key (and an optional salt)."""
        return key_seed(self.key, salt)


def job_spec(
    kind: JobKind, params: Mapping[str, Any], inputs: Mapping[str, str] | None = None
) -> JobSpec:
    """The spec of a job of a registered kind (its name and code version from the registry)."""
    return JobSpec(kind.name, params, dict(inputs or {}), version=kind.version)


def resolve_root(store: str | os.PathLike[str] | None) -> Path:
    """The store root: the argument, else $CORO_STORE, else ./store."""
    if store is not None:
        return Path(store)
    return Path(os.environ.get(STORE_ENV) or DEFAULT_STORE)


def _temp_name(stem: str) -> str:
    return f"{stem}.{socket.gethostname()}.{os.getpid()}.{secrets.token_hex(4)}"


def _write_json(path: Path, value: Any) -> None:
    tmp = path.with_name(_temp_name("." + path.name))
    tmp.write_text(json.dumps(value, sort_keys=True, indent=1) + "\n")
    os.replace(tmp, path)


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


class Store:
    """A store root on disk. Creating it creates nothing until the first write."""

    def __init__(self, root: str | os.PathLike[str] | None = None) -> None:
        self.root = resolve_root(root)

    # Paths -------------------------------------------------------------
    def job_dir(self, kind: str, key: str) -> Path:
        return self.root / "jobs" / kind / key[:2] / key

    def failed_path(self, kind: str, key: str) -> Path:
        return self.root / "failed" / kind / f"{key}.json"

    def checkpoint_dir(self, kind: str, key: str) -> Path:
        """Where a long job keeps its checkpoints until it is done."""
        return self.root / "checkpoints" / kind / key

    def write_checkpoint(self, kind: str, key: str, name: str, data: bytes) -> Path:
        """Write ``data`` atomically as checkpoint file ``name`` of a job."""
        folder = self.checkpoint_dir(kind, key)
        folder.mkdir(parents=True, exist_ok=True)
        path = folder / name
        tmp = path.with_name(_temp_name("." + name))
        tmp.write_bytes(data)
        os.replace(tmp, path)
        return path

    def clear_checkpoints(self, kind: str, key: str) -> None:
        shutil.rmtree(self.checkpoint_dir(kind, key), ignore_errors=True)

    # Reading -----------------------------------------------------------
    def _load_record(self, kind: str, key: str) -> JobRecord | None:
        path = self.job_dir(kind, key)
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

    def record(self, kind: str, key: str) -> JobRecord | None:
        """The done job ``key`` of ``kind``, or None if it is not done."""
        return self._load_record(kind, key)

    def is_done(self, spec: JobSpec) -> bool:
        return self.record(spec.kind, spec.key) is not None

    def _verified_path(self, rec: JobRecord, name: str) -> Path:
        meta = rec.done["tables"].get(name)
        path = rec.path / f"{name}.parquet"
        if meta is None:
            raise StoreError(f"job {rec.path} has no table {name!r}")
        if not path.exists():
            raise StoreError(f"missing table {path}")
        if path.stat().st_size != meta["bytes"] or sha256_file(path) != meta["sha256"]:
            raise StoreError(f"corrupt or truncated table {path} (checksum mismatch)")
        return path

    def verify(self, rec: JobRecord) -> None:
        """Check every table's size and sha256 against the done record."""
        for name in rec.done["tables"]:
            self._verified_path(rec, name)

    def read_table(self, rec: JobRecord, name: str, schema: pa.Schema | None = None) -> pa.Table:
        """Read table ``name`` of a done job, verified against its checksum and schema.

        ``schema`` defaults to the registered schema of the job's kind and table.
        """
        schema = schema if schema is not None else table_schema(rec.kind, name)
        path = self._verified_path(rec, name)
        try:
            table = pq.read_table(path)
        except Exception as exc:  # pyarrow raises several types for bad files
            raise StoreError(f"unreadable table {path}: {exc}") from None
        if schema is not None and not table.schema.equals(schema, check_metadata=False):
            raise StoreError(f"table {path} does not have the expected schema")
        return table

    def status(self, spec: JobSpec) -> str:
        """ "done", "corrupt" (a folder that fails its checks), "failed" or "missing"."""
        path = self.job_dir(spec.kind, spec.key)
        if path.exists():
            if self._usable(spec.kind, spec.key) is not None:
                return "done"
            return "corrupt"
        if self.failed_path(spec.kind, spec.key).exists():
            return "failed"
        return "missing"

    def iter_records(self, kind: str) -> Iterator[JobRecord]:
        """Every done job of ``kind``, in key order."""
        base = self.root / "jobs" / kind
        if not base.is_dir():
            return
        for shard in sorted(base.iterdir()):
            if not shard.is_dir():
                continue
            for job in sorted(shard.iterdir()):
                if job.is_dir():
                    rec = self._load_record(kind, job.name)
                    if rec is not None:
                        yield rec

    def find_key(self, key: str) -> list[Path]:
        """Folders of jobs (done or not) whose key starts with ``key``."""
        base = self.root / "jobs"
        if len(key) < 2 or not base.is_dir():
            return []
        return sorted(p for p in base.glob(f"*/{key[:2]}/{key}*") if p.is_dir())

    # Writing -----------------------------------------------------------
    def write_job(
        self,
        spec: JobSpec,
        tables: Mapping[str, pa.Table],
        info: Mapping[str, Any] | None = None,
    ) -> JobRecord:
        """Write a finished job atomically and return its record.

        If another writer finished the same job first, its result is kept and
        returned; a corrupt folder in the way is moved to ``quarantine/``.
        """
        key = spec.key
        final = self.job_dir(spec.kind, key)
        stage_root = self.root / "tmp"
        stage_root.mkdir(parents=True, exist_ok=True)
        stage = stage_root / _temp_name(key)
        stage.mkdir()
        try:
            (stage / "key.json").write_text(
                json.dumps(spec.ingredients(), sort_keys=True, indent=1) + "\n"
            )
            metas = {}
            for name, table in tables.items():
                path = stage / f"{name}.parquet"
                pq.write_table(table, path)
                metas[name] = {
                    "sha256": sha256_file(path),
                    "bytes": path.stat().st_size,
                    "rows": table.num_rows,
                }
            done = {
                "key": key,
                "kind": spec.kind,
                "tables": metas,
                "info": dict(info or {}),
                "host": socket.gethostname(),
                "pid": os.getpid(),
            }
            _write_json(stage / "done.json", done)
            final.parent.mkdir(parents=True, exist_ok=True)
            if final.exists():
                existing = self._usable(spec.kind, key)
                if existing is not None:
                    return existing
                self._quarantine(final)
            try:
                os.replace(stage, final)
            except OSError:
                existing = self._usable(spec.kind, key)
                if existing is None:
                    raise
                return existing
        finally:
            if stage.exists():
                shutil.rmtree(stage, ignore_errors=True)
        self.clear_failure(spec)
        rec = self._load_record(spec.kind, key)
        assert rec is not None
        return rec

    def _usable(self, kind: str, key: str) -> JobRecord | None:
        try:
            rec = self._load_record(kind, key)
            if rec is not None:
                self.verify(rec)
            return rec
        except StoreError:
            return None

    def _quarantine(self, path: Path) -> Path:
        rel = path.relative_to(self.root)
        dest = self.root / "quarantine" / rel.parent / _temp_name(path.name)
        dest.parent.mkdir(parents=True, exist_ok=True)
        os.replace(path, dest)
        return dest

    def record_failure(self, spec: JobSpec, error: str) -> Path:
        """Record that ``spec`` raised ``error``; it stays not done."""
        path = self.failed_path(spec.kind, spec.key)
        path.parent.mkdir(parents=True, exist_ok=True)
        _write_json(path, {"key": spec.key, "ingredients": spec.ingredients(), "error": error})
        return path

    def clear_failure(self, spec: JobSpec) -> None:
        path = self.failed_path(spec.kind, spec.key)
        if path.exists():
            path.unlink(missing_ok=True)

    def kinds(self) -> list[str]:
        """Job kinds that have a folder (done or failed jobs) in the store."""
        names = set()
        for sub in ("jobs", "failed"):
            base = self.root / sub
            if base.is_dir():
                names |= {p.name for p in base.iterdir() if p.is_dir()}
        return sorted(names)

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

    # Summaries -----------------------------------------------------------
    def summary(self) -> list[dict[str, Any]]:
        """Per job kind: how many job folders are done, corrupt, and how many jobs failed."""
        rows = []
        for kind in self.kinds():
            done = corrupt = 0
            base = self.root / "jobs" / kind
            for job in sorted(base.glob("*/*")) if base.is_dir() else []:
                if self._usable(kind, job.name) is None:
                    corrupt += 1
                else:
                    done += 1
            rows.append(
                {"kind": kind, "done": done, "corrupt": corrupt, "failed": len(self.failures(kind))}
            )
        return rows

    def explain(self, prefix: str) -> list[dict[str, Any]]:
        """Everything the store knows about the jobs whose key starts with ``prefix``.

        One entry per job folder (kind, key, path, ingredients, status and, for a
        done job, its tables and info) and per recorded failure.
        """
        out = []
        for path in self.find_key(prefix):
            kind = path.parent.parent.name
            entry: dict[str, Any] = {"kind": kind, "key": path.name, "path": str(path)}
            try:
                entry["ingredients"] = json.loads((path / "key.json").read_text())
            except (OSError, ValueError) as exc:
                entry["ingredients"] = f"unreadable key.json: {exc}"
            status = "done"
            try:
                rec = self.record(kind, path.name)
                if rec is None:
                    status = "corrupt (no done-record)"
                else:
                    self.verify(rec)
                    entry["tables"] = rec.done["tables"]
                    entry["info"] = rec.done.get("info", {})
            except StoreError as exc:
                status = f"corrupt ({exc})"
            entry["status"] = status
            out.append(entry)
        for kind in self.kinds():
            for rec in self.failures(kind):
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
