"""The state record: what was verified, by os.stat, so that status need not re-hash every table.

As dvc keeps one: the record of a kind says job ``key`` was verified when its done.json,
key.json and tables had these (size, mtime_ns, ctime_ns, inode), and the tables had these
sha256. ``status`` and ``summary`` trust a job whose done.json and tables all still stat the
same (two stats for a job of one table) and hash only what changed; a truncated or rewritten
table (size, mtime or ctime differ) is re-hashed and found corrupt, and a removed done.json or
job folder is seen. The trade-off: bytes changed in place with size and all timestamps
unchanged (bit rot, raw writes) go unnoticed there, and so does an in-place edit of a job's
small key.json, which ``coro`` never rewrites (a job folder arrives whole, by one rename);
``coro status --verify`` re-hashes everything and ignores the record, reading a job parses its
done.json and key.json, and ``Store.read_table`` always checks the sha256, so no corrupt table
is ever read.

A kind's record is two files under ``state/``:

- ``<kind>.jsonl``, the log: one line per verified job, appended (one write of a
  self-checksummed line, safe with several writers); a torn, malformed or missing line only
  means hashing again, never an error; a line with only the key drops the job;
- ``<kind>.npz``, the snapshot: the log folded into arrays (NumPy's format, read without
  pickle) once the log has ``STATE_COMPACT_LINES`` lines, so that a record of 100,000 jobs
  loads in a few hundredths of a second rather than parsing 100,000 lines of JSON. The log's
  lines override the snapshot's. A snapshot that cannot be read is ignored (hashing again).

A store that cannot be written to is still read.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from coroboree.store import batch_stat
from coroboree.store.files import file_signature, replace_text
from coroboree.store.snapshot import _MASK, _MIX, Snapshot, folded, write_snapshot

STATE_COMPACT_LINES = 256  # fold the log into the snapshot once it has this many lines

Entry = dict[str, Any]  # {"key", "done", "ingredients", "tables": {name: [*signature, sha256]}}


def state_line(entry: Entry) -> str:
    """One line of a state record: a 16-hex checksum of the entry's JSON, then the JSON."""
    text = json.dumps(entry, sort_keys=True, separators=(",", ":"))
    return f"{hashlib.sha256(text.encode()).hexdigest()[:16]} {text}\n"


def read_state(path: Path) -> tuple[dict[str, Entry], dict[str, str], int]:
    """The entries of a log by key (the last valid line wins), their lines and how many lines
    it has. Unreadable, torn or malformed lines are skipped."""
    try:
        data = path.read_bytes()
    except OSError:
        return {}, {}, 0
    entries: dict[str, Entry] = {}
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


def entry_holds(entry: Entry, folder: str) -> bool:
    """Whether the done.json and every table of ``entry`` (a job in ``folder``) stat as when
    the job was verified."""
    try:  # str paths: pathlib costs more than the stat
        tables = entry["tables"]
        if not tables or file_signature(f"{folder}/done.json") != entry["done"]:
            return False
        return all(
            file_signature(f"{folder}/{name}.parquet") == state[:4]
            for name, state in tables.items()
        )
    except (OSError, KeyError, TypeError, AttributeError, ValueError):
        return False


class ShardFolders:
    """The shard folders ``<base><key[:2]>`` of one status, each opened once for stats relative
    to it and closed at the end; a folder that cannot be opened is -1, so every stat in it
    fails (``OSError``, or size -1 from :func:`batch_stat.signatures`)."""

    def __init__(self, base: str) -> None:
        self.base = base
        self.fds: dict[str, int] = {}

    def fd(self, key: str) -> int:
        """The open shard folder of job ``key``."""
        fd = self.fds.get(key[:2])
        if fd is None:
            try:
                fd = os.open(self.base + key[:2], os.O_RDONLY | os.O_DIRECTORY)
            except OSError:
                fd = -1
            self.fds[key[:2]] = fd
        return fd

    def __enter__(self) -> ShardFolders:
        return self

    def __exit__(self, *exc: object) -> None:
        for fd in self.fds.values():
            if fd >= 0:
                os.close(fd)


class Entries(Mapping[str, Entry]):
    """A kind's record by key: the log's entries over the snapshot's."""

    def __init__(self, snapshot: Snapshot | None, log: dict[str, Entry]) -> None:
        self.snapshot = snapshot
        self.log = log

    def __getitem__(self, key: str) -> Entry:
        if key in self.log:
            return self.log[key]
        i = self.snapshot.index.get(key) if self.snapshot else None
        if i is None:
            raise KeyError(key)
        return self.snapshot.entry(i, key)

    def __iter__(self) -> Iterator[str]:
        yield from self.log
        if self.snapshot:
            yield from (k for k in self.snapshot.index if k not in self.log)

    def __len__(self) -> int:
        extra = sum(k not in self.log for k in self.snapshot.index) if self.snapshot else 0
        return len(self.log) + extra

    def holds_many(self, keys: list[str], base: str) -> list[bool]:
        """Whether each job key (its folder ``<base><key[:2]>/<key>``) was verified and its
        done.json and tables stat the same as then: one loop, for a status of many jobs (the
        snapshot's comparison by :func:`digest`, inlined). For many jobs each shard folder
        ``<key[:2]>`` is opened once and its jobs' files are statted relative to it (``dir_fd``),
        so the kernel walks two path components per stat instead of the whole path. From
        :data:`batch_stat.MIN_FILES` files (two a job, counted roughly) the snapshot's jobs are
        statted by :meth:`_holds_batched` instead, where :func:`batch_stat.available`."""
        many = 2 * len(keys) >= batch_stat.MIN_FILES
        if self.snapshot is not None and many and batch_stat.available():
            return self._holds_batched(keys, base)
        snap, log = self.snapshot, self.log
        index = snap.index if snap else {}
        offsets, names = (snap.offsets, snap.names) if snap else ([], [])
        done, digests = (snap.done, snap.digests) if snap else ([], [])
        m0, m1, m2, m3 = _MIX
        stat = os.stat
        relative = len(keys) > 1 and os.stat in os.supports_dir_fd
        out = []
        with ShardFolders(base) as shards:
            for key in keys:
                entry = log.get(key)
                if entry is not None:
                    out.append(entry_holds(entry, f"{base}{key[:2]}/{key}"))
                    continue
                i = index.get(key)
                if i is None:
                    out.append(False)
                    continue
                lo, hi = offsets[i], offsets[i + 1]
                try:
                    if relative:
                        where, folder = shards.fd(key), key + "/"
                    else:
                        where, folder = None, f"{base}{key[:2]}/{key}/"
                    st = stat(folder + "done.json", dir_fd=where)
                    d = (st.st_size * m0) ^ (st.st_mtime_ns * m1) ^ (st.st_ctime_ns * m2)
                    ok = hi > lo and (d ^ (st.st_ino * m3)) & _MASK == done[i]
                    j = lo
                    while ok and j < hi:
                        st = stat(folder + names[j] + ".parquet", dir_fd=where)
                        d = (st.st_size * m0) ^ (st.st_mtime_ns * m1) ^ (st.st_ctime_ns * m2)
                        ok = (d ^ (st.st_ino * m3)) & _MASK == digests[j]
                        j += 1
                except OSError:
                    ok = False
                out.append(ok)
        return out

    def _holds_batched(self, keys: list[str], base: str) -> list[bool]:
        """:meth:`holds_many` with the snapshot's jobs statted in one compiled loop
        (:func:`batch_stat.signatures`) and compared with the snapshot's signatures as arrays
        (whole signatures, not their digests); the log's jobs as in the loop."""
        snap, log = self.snapshot, self.log
        assert snap is not None
        out = np.zeros(len(keys), dtype=bool)
        get = snap.index.get
        where = np.array([get(k, -1) for k in keys], dtype=np.int64)  # row in the snapshot
        for n, key in enumerate(keys) if log else ():
            entry = log.get(key)
            if entry is not None:  # the log's entry overrides the snapshot's
                out[n] = entry_holds(entry, f"{base}{key[:2]}/{key}")
                where[n] = -1
        rows = np.flatnonzero(where >= 0)
        jobs = where[rows]
        a = snap.arrays
        first = a["offsets"][jobs]
        counts = a["offsets"][jobs + 1] - first
        # each job's tables: rows first[j] .. first[j] + counts[j] - 1 of the table arrays
        owner = np.repeat(np.arange(len(jobs)), counts)
        tables = np.arange(len(owner)) + np.repeat(first - (np.cumsum(counts) - counts), counts)
        mine = [keys[n] for n in rows.tolist()]
        names = [f"{k}/done.json" for k in mine]
        names += [
            f"{mine[j]}/{t}.parquet"
            for j, t in zip(owner.tolist(), a["table_names"][tables].tolist(), strict=True)
        ]
        with ShardFolders(base) as shards:
            at = [shards.fd(k) for k in mine]
            folders = np.array(at + [at[j] for j in owner.tolist()], dtype=np.int32)
            got = batch_stat.signatures(folders, names)
        same = (got == np.concatenate([a["done"][jobs], a["table_sigs"][tables]])).all(axis=1)
        m = len(jobs)
        wrong_tables = np.bincount(owner[~same[m:]], minlength=m)
        out[rows] = same[:m] & (counts > 0) & (wrong_tables == 0)
        return out.tolist()


class StateRecords:
    """The state records under ``<root>/state/``, each read once (and folded when long)."""

    def __init__(self, root: Path) -> None:
        self.root = root
        self._entries: dict[str, Entries] = {}  # records read, by kind

    def path(self, kind: str) -> Path:
        """The log of ``kind``."""
        return self.root / "state" / f"{kind}.jsonl"

    def snapshot_path(self, kind: str) -> Path:
        return self.root / "state" / f"{kind}.npz"

    def entries(self, kind: str) -> Entries:
        """The state record of ``kind`` by key."""
        entries = self._entries.get(kind)
        if entries is None:
            log, _, n_lines = read_state(self.path(kind))
            entries = Entries(Snapshot.read(self.snapshot_path(kind)), log)
            if n_lines >= STATE_COMPACT_LINES:
                # lines another writer appends meanwhile may be lost: they are hashed again
                with contextlib.suppress(OSError, ValueError):
                    arrays = folded(entries.snapshot, log)
                    snapshot = Snapshot(arrays)  # raises before writing if inconsistent
                    write_snapshot(self.snapshot_path(kind), arrays)
                    replace_text(self.path(kind), "")
                    entries = Entries(snapshot, {})
            self._entries[kind] = entries
        return entries

    def append(self, kind: str, entry: Entry) -> None:
        """Append one verified job to the log (a read-only store just skips it)."""
        path = self.path(kind)
        flags = os.O_WRONLY | os.O_APPEND | os.O_CREAT
        try:
            try:
                fd = os.open(path, flags, 0o644)
            except FileNotFoundError:
                path.parent.mkdir(parents=True, exist_ok=True)
                fd = os.open(path, flags, 0o644)
            try:
                os.write(fd, state_line(entry).encode())
            finally:
                os.close(fd)
        except OSError:
            return
        entries = self._entries.get(kind)
        if entries is not None:  # a record not read yet holds the line when it is read
            entries.log[entry["key"]] = entry

    def forget(self, kind: str, key: str) -> None:
        """Drop job ``key``'s entry (by appending an empty one), if it has one."""
        if self.entries(kind).get(key, {}).get("tables"):
            self.append(kind, {"key": key})
