"""The state record: what was verified, by os.stat, so that status need not re-hash every table.

As dvc keeps one: each line of ``state/<kind>.jsonl`` says job ``key`` was verified when its
done.json, key.json and tables had these (size, mtime_ns, ctime_ns, inode), and the tables had
these sha256. ``status`` and ``summary`` trust a job whose files all still stat the same and
hash only what changed; a truncated or rewritten table (size, mtime or ctime differ) is
re-hashed and found corrupt. The trade-off: bytes changed in place with size and all
timestamps unchanged (bit rot, raw writes) go unnoticed there; ``coro status --verify``
re-hashes everything and ignores the record, and ``Store.read_table`` always checks the
sha256, so no corrupt table is ever read. Lines are appended (one write of a self-checksummed
line, safe with several writers); a torn, malformed or missing record only means hashing
again, never an error, and a store that cannot be written to is still read.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
from pathlib import Path
from typing import Any

from coroboree.store.files import file_signature, replace_text

STATE_COMPACT_LINES = 256  # rewrite a state record once it has this many lines and half are stale

Entry = dict[str, Any]  # {"key", "done", "ingredients", "tables": {name: [*signature, sha256]}}


def state_line(entry: Entry) -> str:
    """One line of a state record: a 16-hex checksum of the entry's JSON, then the JSON."""
    text = json.dumps(entry, sort_keys=True, separators=(",", ":"))
    return f"{hashlib.sha256(text.encode()).hexdigest()[:16]} {text}\n"


def read_state(path: Path) -> tuple[dict[str, Entry], dict[str, str], int]:
    """The entries of a state record by key (the last valid line wins), their lines and how
    many lines it has. Unreadable, torn or malformed lines are skipped."""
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


class StateRecords:
    """The state records under ``<root>/state/``, each read once (and compacted when stale)."""

    def __init__(self, root: Path) -> None:
        self.root = root
        self._entries: dict[str, dict[str, Entry]] = {}  # records read, by kind

    def path(self, kind: str) -> Path:
        return self.root / "state" / f"{kind}.jsonl"

    def entries(self, kind: str) -> dict[str, Entry]:
        """The state record of ``kind`` by key."""
        entries = self._entries.get(kind)
        if entries is None:
            path = self.path(kind)
            entries, lines, n_lines = read_state(path)
            if n_lines >= STATE_COMPACT_LINES and n_lines > 2 * len(entries):
                # lines another writer appends meanwhile may be lost: they are hashed again
                with contextlib.suppress(OSError):
                    replace_text(path, "".join(lines.values()))
            self._entries[kind] = entries
        return entries

    def append(self, kind: str, entry: Entry) -> None:
        """Append one verified job to the state record (a read-only store just skips it)."""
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
            entries[entry["key"]] = entry

    def forget(self, kind: str, key: str) -> None:
        """Drop job ``key``'s entry (by appending an empty one), if it has one."""
        if self.entries(kind).get(key, {}).get("tables"):
            self.append(kind, {"key": key})

    def holds(self, kind: str, key: str, folder: str) -> bool:
        """Whether the record says job ``key`` (in ``folder``) was verified and all its files
        stat the same as then."""
        entry = self.entries(kind).get(key)
        if entry is None:
            return False
        try:  # str paths: pathlib costs more than the stat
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
