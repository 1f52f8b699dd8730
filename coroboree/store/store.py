"""The result store: content-addressed jobs, one folder each, Parquet tables inside.

Layout under the store root (default ``./store``; ``--store DIR`` or
``CORO_STORE`` override)::

    jobs/<kind>/<key[:2]>/<key>/
        key.json        the key's ingredients: kind, params, inputs, versions
        <table>.parquet one file per table, written with an explicit schema
        done.json       written last: sha256, size and rows of every table
    failed/<kind>/<key>.json   the error of a job that raised (not done)
    quarantine/...             corrupt job folders moved aside (only ``coro gc --quarantine``
                               deletes them)
    tmp/                       staging folders of jobs being written
    checkpoints/<kind>/<key>/  checkpoints of a long job until it is done
    state/<kind>.jsonl, .npz   the state record (its log and its snapshot): what was
                               verified, by os.stat (``coroboree.store.state``)

A job is done only when its folder holds a ``done.json`` whose checksums
match its tables. A job is staged in ``tmp/`` and moved into place with one
``os.replace`` of its folder, so a reader never sees half a job, and two
writers of the same job cannot mix their files. This layout is known only in
``coroboree.store``: everything else asks the :class:`Store` (``record``,
``iter_records``, ``find_records``, ``status``).

The pieces: ``keys`` (JobSpec and the key), ``record`` (JobRecord, StoreError),
``files`` (hashes, signatures, atomic writes), ``writing`` (staging a job),
``state`` and ``snapshot`` (the state record), ``failures`` (failure records and
checkpoints), ``explain`` (``coro why``); this module re-exports their names.
"""

from __future__ import annotations

import contextlib
import os
import shutil
from collections.abc import Iterable, Iterator, Mapping
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq

from coroboree.store import explain as _explain
from coroboree.store.failures import Checkpoints, FailureRecords
from coroboree.store.files import (
    check_root,
    file_signature,
    sha256_file,
    temp_name,
)
from coroboree.store.keys import SCHEMA_VERSION, JobSpec, canonical_json, job_spec
from coroboree.store.record import JobRecord, StoreError, read_record
from coroboree.store.schemas import table_schema
from coroboree.store.state import STATE_COMPACT_LINES, StateRecords
from coroboree.store.writing import new_stage, write_stage

DEFAULT_STORE = "store"
STORE_ENV = "CORO_STORE"

__all__ = [
    "DEFAULT_STORE",
    "SCHEMA_VERSION",
    "STATE_COMPACT_LINES",
    "STORE_ENV",
    "JobRecord",
    "JobSpec",
    "Store",
    "StoreError",
    "canonical_json",
    "file_signature",
    "job_spec",
    "resolve_root",
    "sha256_file",
]


def resolve_root(store: str | os.PathLike[str] | None) -> Path:
    """The store root: the argument, else $CORO_STORE, else ./store."""
    if store is not None:
        return Path(store)
    return Path(os.environ.get(STORE_ENV) or DEFAULT_STORE)


class Store(FailureRecords, Checkpoints):
    """A store root on disk. Creating it creates nothing until the first write."""

    def __init__(self, root: str | os.PathLike[str] | None = None) -> None:
        self.root = resolve_root(root)
        check_root(self.root)
        self._states = StateRecords(self.root)

    # Paths -------------------------------------------------------------
    def job_dir(self, kind: str, key: str) -> Path:
        return self.root / "jobs" / kind / key[:2] / key

    def _job_folder(self, kind: str, key: str) -> str:
        """``job_dir`` as a str, for the many-job paths."""
        return os.path.join(self.root, "jobs", kind, key[:2], key)

    def state_path(self, kind: str) -> Path:
        """The state record of ``kind`` (``coroboree.store.state``)."""
        return self._states.path(kind)

    # Reading -----------------------------------------------------------
    def _load_record(self, kind: str, key: str) -> JobRecord | None:
        return read_record(self.job_dir(kind, key), kind, key)

    def record(self, kind: str, key: str) -> JobRecord | None:
        """The done job ``key`` of ``kind``, or None if it is not done."""
        return self._load_record(kind, key)

    def is_done(self, spec: JobSpec) -> bool:
        return self.record(spec.kind, spec.key) is not None

    def _check_table(self, rec: JobRecord, name: str, known: Any = None) -> list[Any]:
        """Check table ``name`` against the done record; returns its state ([*signature,
        sha256]). The sha256 is skipped when ``known`` (its state as recorded) still holds."""
        meta = rec.done["tables"].get(name)
        path = rec.path / f"{name}.parquet"
        if meta is None:
            raise StoreError(f"job {rec.path} has no table {name!r}")
        try:
            sig = file_signature(path)
        except OSError:
            raise StoreError(f"missing table {path}") from None
        if sig[0] != meta["bytes"]:
            raise StoreError(f"corrupt or truncated table {path} (checksum mismatch)")
        if known == [*sig, meta["sha256"]]:
            return known
        if sha256_file(path) != meta["sha256"]:
            raise StoreError(f"corrupt or truncated table {path} (checksum mismatch)")
        return [*sig, meta["sha256"]]

    def _verified_path(self, rec: JobRecord, name: str) -> Path:
        """The path of a table whose sha256 matches; on a mismatch the job's state record is
        dropped, so that status finds the job corrupt from then on."""
        try:
            self._check_table(rec, name)
        except StoreError:
            self._forget_state(rec.kind, rec.key)
            raise
        return rec.path / f"{name}.parquet"

    def verify(self, rec: JobRecord) -> None:
        """Check every table's size and sha256 against the done record (no state record)."""
        for name in rec.done["tables"]:
            self._check_table(rec, name)

    # The state record (coroboree.store.state) ------------------------------------
    def _state(self, kind: str) -> dict[str, dict[str, Any]]:
        """The state record of ``kind`` by key, read once per Store (compacted when stale)."""
        return self._states.entries(kind)

    def _record_state(self, kind: str, entry: dict[str, Any]) -> None:
        """Append one verified job to the state record (a read-only store just skips it)."""
        self._states.append(kind, entry)

    def _forget_state(self, kind: str, key: str) -> None:
        """Drop job ``key``'s entry (by appending an empty one), if it has one."""
        self._states.forget(kind, key)

    def _state_holds(self, kind: str, keys: list[str]) -> list[bool]:
        """Whether the state record says each job of ``keys`` was verified and its done.json
        and tables stat the same as then (one pass over them all)."""
        base = os.path.join(self.root, "jobs", kind, "")
        return self._states.entries(kind).holds_many(keys, base)

    def usable(self, kind: str, key: str, verify: bool = False) -> bool:
        """Whether job folder ``kind/key`` is done and passes its checks.

        By default the state record spares the sha256 of files that stat as when last
        verified (and is updated); ``verify`` re-hashes every table and ignores the record.
        """
        if not verify and self._state_holds(kind, [key])[0]:
            return True
        folder = self.job_dir(kind, key)
        try:
            sigs = [file_signature(folder / n) for n in ("done.json", "key.json")]
        except OSError:
            return False
        try:
            rec = self._load_record(kind, key)
            if rec is None:
                return False
            if verify:
                try:
                    self.verify(rec)
                except StoreError:
                    self._forget_state(kind, key)
                    raise
                return True
            known = self._state(kind).get(key, {}).get("tables")
            known = known if isinstance(known, dict) else {}
            tables = {
                name: self._check_table(rec, name, known.get(name)) for name in rec.done["tables"]
            }
        except StoreError:
            return False
        entry = {"key": key, "done": sigs[0], "ingredients": sigs[1], "tables": tables}
        self._record_state(kind, entry)
        return True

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

    def status(self, spec: JobSpec, verify: bool = False) -> str:
        """ "done", "corrupt" (a folder that fails its checks), "failed" or "missing".

        verify: re-hash every table instead of trusting the state record (``usable``).
        """
        if not verify and self._state_holds(spec.kind, [spec.key])[0]:  # the common case
            return "done"
        return self._status_checked(spec, verify)

    def statuses(self, specs: Iterable[JobSpec], verify: bool = False) -> list[str]:
        """``status`` of each spec, in order: one pass, for many jobs (``coro status CONFIG``,
        a run's skip list); the state record's check of a job costs a stat of its done.json and
        one per table."""
        specs = list(specs)
        held = [False] * len(specs)
        if not verify:
            by_kind: dict[str, list[int]] = {}
            for n, spec in enumerate(specs):
                by_kind.setdefault(spec.kind, []).append(n)
            for kind, where in by_kind.items():
                keys = [specs[n].key for n in where]
                for n, ok in zip(where, self._state_holds(kind, keys), strict=True):
                    held[n] = ok
        return [
            "done" if ok else self._status_checked(spec, verify)
            for spec, ok in zip(specs, held, strict=True)
        ]

    def _status_checked(self, spec: JobSpec, verify: bool) -> str:
        """``status`` without the state record's shortcut."""
        key = spec.key
        if os.path.exists(self._job_folder(spec.kind, key)):
            return "done" if self.usable(spec.kind, key, verify) else "corrupt"
        if self.failed_path(spec.kind, key).exists():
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

    def _folder_names(self, kind: str) -> list[str]:
        """The names of the entries in ``jobs/<kind>/*/`` (job folders, done or not)."""
        names = []
        with contextlib.suppress(FileNotFoundError, NotADirectoryError):
            for shard in os.scandir(self.root / "jobs" / kind):
                if shard.is_dir() and not shard.name.startswith("."):
                    names += [e.name for e in os.scandir(shard.path) if not e.name.startswith(".")]
        return sorted(names)

    def find_key(self, key: str) -> list[Path]:
        """Folders of jobs (done or not) whose key starts with ``key``."""
        base = self.root / "jobs"
        if len(key) < 2 or not base.is_dir():
            return []
        return sorted(p for p in base.glob(f"*/{key[:2]}/{key}*") if p.is_dir())

    def find_records(self, prefix: str, kind: str | None = None) -> list[JobRecord]:
        """The done jobs whose key starts with ``prefix`` (at least 2 characters), of ``kind``
        only when it is given, in (kind, key) order; StoreError for a corrupt done-record."""
        found = []
        for path in self.find_key(prefix):
            job_kind = path.parent.parent.name
            if kind is None or job_kind == kind:
                rec = self.record(job_kind, path.name)
                if rec is not None:
                    found.append(rec)
        return found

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
        stage = new_stage(self.root / "tmp", key)
        try:
            state = write_stage(stage, spec, tables, info)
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
        self._record_state(spec.kind, state)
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
        dest = self.root / "quarantine" / rel.parent / temp_name(path.name)
        dest.parent.mkdir(parents=True, exist_ok=True)
        os.replace(path, dest)
        return dest

    def kinds(self) -> list[str]:
        """Job kinds that have a folder (done or failed jobs) in the store."""
        names = set()
        for sub in ("jobs", "failed"):
            base = self.root / sub
            if base.is_dir():
                names |= {p.name for p in base.iterdir() if p.is_dir()}
        return sorted(names)

    # Summaries -----------------------------------------------------------
    def summary(self, verify: bool = False) -> list[dict[str, Any]]:
        """Per job kind: how many job folders are done, corrupt, and how many jobs failed.

        verify: re-hash every table instead of trusting the state record (``usable``).
        """
        rows = []
        for kind in self.kinds():
            names = self._folder_names(kind)
            held = [False] * len(names) if verify else self._state_holds(kind, names)
            done = sum(held) + sum(
                self.usable(kind, key, verify)
                for key, ok in zip(names, held, strict=True)
                if not ok
            )
            corrupt = len(names) - done
            rows.append(
                {"kind": kind, "done": done, "corrupt": corrupt, "failed": len(self.failures(kind))}
            )
        return rows

    def explain(self, prefix: str) -> list[dict[str, Any]]:
        """Everything the store knows about the jobs whose key starts with ``prefix``.

        One entry per job folder (kind, key, path, ingredients, status and, for a
        done job, its tables and info) and per recorded failure.
        """
        return _explain.explain(self, prefix)
