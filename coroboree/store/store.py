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
    state/<kind>.jsonl         the state record: what was verified, by os.stat (below)

A job is done only when its folder holds a ``done.json`` whose checksums
match its tables. A job is staged in ``tmp/`` and moved into place with one
``os.replace`` of its folder, so a reader never sees half a job, and two
writers of the same job cannot mix their files.

The state record (as dvc keeps one) spares status the sha256 of every table
on every call. Each line of ``state/<kind>.jsonl`` says: job ``key`` was
verified when its done.json, key.json and tables had these (size, mtime_ns,
ctime_ns, inode), and the tables had these sha256. ``status`` and ``summary``
trust a job whose files all still stat the same and hash only what changed;
a truncated or rewritten table (size, mtime or ctime differ) is re-hashed and
found corrupt. The trade-off: bytes changed in place with size and all
timestamps unchanged (bit rot, raw writes) go unnoticed there; ``coro status
--verify`` re-hashes everything and ignores the record, and ``read_table``
always checks the sha256, so no corrupt table is ever read. Lines are
appended (one write of a self-checksummed line, safe with several writers);
a torn, malformed or missing record only means hashing again, never an
error, and a store that cannot be written to is still read.
"""

from __future__ import annotations

import contextlib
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

from coroboree.seeds import key_seed
from coroboree.store.schemas import JobKind, table_schema

SCHEMA_VERSION = 1
DEFAULT_STORE = "store"
STORE_ENV = "CORO_STORE"
STATE_COMPACT_LINES = 256  # rewrite a state record once it has this many lines and half are stale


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


def _replace_text(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` atomically (a temp file beside it, then os.replace)."""
    tmp = path.with_name(_temp_name("." + path.name))
    tmp.write_text(text)
    os.replace(tmp, path)


def _write_json(path: Path, value: Any) -> None:
    _replace_text(path, json.dumps(value, sort_keys=True, indent=1) + "\n")


def file_signature(path: str | os.PathLike[str]) -> list[int]:
    """[size, mtime_ns, ctime_ns, inode] of a file: what the state record compares."""
    st = os.stat(path)
    return [st.st_size, st.st_mtime_ns, st.st_ctime_ns, st.st_ino]


def _state_line(entry: dict[str, Any]) -> str:
    text = json.dumps(entry, sort_keys=True, separators=(",", ":"))
    return f"{hashlib.sha256(text.encode()).hexdigest()[:16]} {text}\n"


def _read_state(path: Path) -> tuple[dict[str, dict[str, Any]], dict[str, str], int]:
    """The entries of a state record by key (the last valid line wins), their lines and how
    many lines it has. Unreadable, torn or malformed lines are skipped."""
    try:
        data = path.read_bytes()
    except OSError:
        return {}, {}, 0
    entries: dict[str, dict[str, Any]] = {}
    lines: dict[str, str] = {}
    *complete, tail = data.split(b"\n")  # a tail without its newline is torn
    for raw in complete:
        check, _, body = raw.partition(b" ")
        if hashlib.sha256(body).hexdigest()[:16].encode() != check:
            continue
        try:
            entry = json.loads(body)
        except ValueError:  # UnicodeDecodeError included
            continue
        if isinstance(entry, dict) and isinstance(entry.get("key"), str):
            entries[entry["key"]] = entry
            lines[entry["key"]] = raw.decode() + "\n"
    return entries, lines, len(complete) + bool(tail)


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
        self._states: dict[str, dict[str, dict[str, Any]]] = {}  # state records read, by kind

    # Paths -------------------------------------------------------------
    def job_dir(self, kind: str, key: str) -> Path:
        return self.root / "jobs" / kind / key[:2] / key

    def _job_folder(self, kind: str, key: str) -> str:
        """``job_dir`` as a str, for the many-job paths."""
        return os.path.join(self.root, "jobs", kind, key[:2], key)

    def failed_path(self, kind: str, key: str) -> Path:
        return self.root / "failed" / kind / f"{key}.json"

    def state_path(self, kind: str) -> Path:
        """The state record of ``kind`` (see the module docstring)."""
        return self.root / "state" / f"{kind}.jsonl"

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

    def _state(self, kind: str) -> dict[str, dict[str, Any]]:
        """The state record of ``kind`` by key, read once per Store (compacted when stale)."""
        entries = self._states.get(kind)
        if entries is None:
            path = self.state_path(kind)
            entries, lines, n_lines = _read_state(path)
            if n_lines >= STATE_COMPACT_LINES and n_lines > 2 * len(entries):
                # lines another writer appends meanwhile may be lost: they are hashed again
                with contextlib.suppress(OSError):
                    _replace_text(path, "".join(lines.values()))
            self._states[kind] = entries
        return entries

    def _record_state(self, kind: str, entry: dict[str, Any]) -> None:
        """Append one verified job to the state record (a read-only store just skips it)."""
        path = self.state_path(kind)
        flags = os.O_WRONLY | os.O_APPEND | os.O_CREAT
        try:
            try:
                fd = os.open(path, flags, 0o644)
            except FileNotFoundError:
                path.parent.mkdir(parents=True, exist_ok=True)
                fd = os.open(path, flags, 0o644)
            try:
                os.write(fd, _state_line(entry).encode())
            finally:
                os.close(fd)
        except OSError:
            return
        self._state(kind)[entry["key"]] = entry

    def _forget_state(self, kind: str, key: str) -> None:
        """Drop job ``key``'s entry (by appending an empty one), if it has one."""
        if self._state(kind).get(key, {}).get("tables"):
            self._record_state(kind, {"key": key})

    def _state_holds(self, kind: str, key: str) -> bool:
        """Whether the state record says job ``key`` was verified and all its files stat the
        same as then."""
        entry = self._state(kind).get(key)
        if entry is None:
            return False
        folder = self._job_folder(kind, key)  # str paths: pathlib costs more than the stat
        try:
            if file_signature(f"{folder}/done.json") != entry["done"]:
                return False
            if file_signature(f"{folder}/key.json") != entry["ingredients"]:
                return False
            return all(
                file_signature(f"{folder}/{name}.parquet") == state[:4]
                for name, state in entry["tables"].items()
            )
        except (OSError, KeyError, TypeError, AttributeError):
            return False

    def usable(self, kind: str, key: str, verify: bool = False) -> bool:
        """Whether job folder ``kind/key`` is done and passes its checks.

        By default the state record spares the sha256 of files that stat as when last
        verified (and is updated); ``verify`` re-hashes every table and ignores the record.
        """
        if not verify and self._state_holds(kind, key):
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
            metas, states = {}, {}
            for name, table in tables.items():
                path = stage / f"{name}.parquet"
                pq.write_table(table, path)
                sig = file_signature(path)
                metas[name] = {"sha256": sha256_file(path), "bytes": sig[0], "rows": table.num_rows}
                states[name] = [*sig, metas[name]["sha256"]]
            done = {
                "key": key,
                "kind": spec.kind,
                "tables": metas,
                "info": dict(info or {}),
                "host": socket.gethostname(),
                "pid": os.getpid(),
            }
            _write_json(stage / "done.json", done)
            state = {  # the files keep inode and timestamps when the folder is moved
                "key": key,
                "done": file_signature(stage / "done.json"),
                "ingredients": file_signature(stage / "key.json"),
                "tables": states,
            }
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
    def summary(self, verify: bool = False) -> list[dict[str, Any]]:
        """Per job kind: how many job folders are done, corrupt, and how many jobs failed.

        verify: re-hash every table instead of trusting the state record (``usable``).
        """
        rows = []
        for kind in self.kinds():
            done = corrupt = 0
            for key in self._folder_names(kind):
                if self.usable(kind, key, verify):
                    done += 1
                else:
                    corrupt += 1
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
