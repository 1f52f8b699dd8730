"""The state record's snapshot: a kind's log folded into NumPy arrays (``<kind>.npz``, read
without pickle), and the log's entries folded into them (``coroboree.store.state``)."""

from __future__ import annotations

import contextlib
import os
from collections.abc import Mapping
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np

from coroboree.store.files import temp_name

Entry = dict[str, Any]  # {"key", "done", "ingredients", "tables": {name: [*signature, sha256]}}


#: Multipliers of :func:`digest` (odd 64-bit constants).
_MIX = (0x9E3779B97F4A7C15, 0xC2B2AE3D27D4EB4F, 0x165667B19E3779F9, 0xD6E8FEB86659FD93)
_MASK = (1 << 64) - 1


def digest(size: int, mtime_ns: int, ctime_ns: int, inode: int) -> int:
    """A 64-bit digest of a file signature (what a snapshot compares per table; two
    signatures that differ share a digest with a chance of about 2⁻⁶⁴)."""
    a, b, c, d = _MIX
    return ((size * a) ^ (mtime_ns * b) ^ (ctime_ns * c) ^ (inode * d)) & _MASK


def _digests(sigs: np.ndarray) -> list[int]:
    """:func:`digest` of each row of a (t, 4) int64 array, at NumPy's speed."""
    u = sigs.astype(np.uint64)
    out = np.zeros(len(u), dtype=np.uint64)
    for col, m in enumerate(_MIX):
        out ^= u[:, col] * np.uint64(m)  # uint64 arithmetic wraps as & _MASK does
    return out.tolist()


class Snapshot:
    """A folded record: per job its done.json's digest and the index of its tables, per table
    its name and digest; the rest stays in the arrays until an entry is asked for."""

    def __init__(self, arrays: Mapping[str, np.ndarray]) -> None:
        keys = arrays["keys"]
        offsets = arrays["offsets"]
        n, t = len(keys), len(arrays["table_names"])
        if not (
            arrays["done"].shape == arrays["ingredients"].shape == (n, 4)
            and offsets.shape == (n + 1,)
            and arrays["table_sigs"].shape == (t, 4)
            and arrays["table_sha"].shape == (t,)
            and offsets[0] == 0
            and offsets[-1] == t
            and bool(np.all(np.diff(offsets) >= 0))
        ):
            raise ValueError("inconsistent state snapshot")
        self.arrays = arrays
        self.index = dict(zip(keys.astype(str).tolist(), range(n), strict=True))

    # what the Python loop of Entries.holds_many reads, as lists (the compiled check reads the
    # arrays, so a large status does not build them)
    @cached_property
    def offsets(self) -> list[int]:
        return self.arrays["offsets"].tolist()

    @cached_property
    def names(self) -> list[str]:
        return self.arrays["table_names"].tolist()

    @cached_property
    def done(self) -> list[int]:
        return _digests(self.arrays["done"])

    @cached_property
    def digests(self) -> list[int]:
        return _digests(self.arrays["table_sigs"])

    @classmethod
    def read(cls, path: Path) -> Snapshot | None:
        """The snapshot at ``path``, or None when there is none or it cannot be read."""
        try:
            with np.load(path, allow_pickle=False) as z:
                return cls({name: z[name] for name in z.files})
        except Exception:  # noqa: BLE001 - any unreadable snapshot only means hashing again
            return None

    def entry(self, i: int, key: str) -> Entry:
        a = self.arrays
        lo, hi = self.offsets[i], self.offsets[i + 1]
        tables = {
            self.names[j]: [*a["table_sigs"][j].tolist(), a["table_sha"][j].decode()]
            for j in range(lo, hi)
        }
        return {
            "key": key,
            "done": a["done"][i].tolist(),
            "ingredients": a["ingredients"][i].tolist(),
            "tables": tables,
        }


def log_arrays(log: Mapping[str, Entry]) -> dict[str, np.ndarray]:
    """A snapshot's arrays of the log's entries that have tables (the others are left out)."""
    rows = []
    for key, e in log.items():
        tables = e.get("tables")
        try:
            if isinstance(tables, dict) and tables:
                sig = [list(map(int, e["done"])), list(map(int, e["ingredients"]))]
                cols = [(str(n), list(map(int, s[:4])), str(s[4])) for n, s in tables.items()]
                if len(sig[0]) == len(sig[1]) == 4 and all(len(c[1]) == 4 for c in cols):
                    rows.append((key, *sig, cols))
        except (KeyError, TypeError, ValueError, IndexError):
            continue
    tables = [c for r in rows for c in r[3]]
    return {
        "keys": np.array([r[0] for r in rows], dtype="S"),
        "done": np.array([r[1] for r in rows], dtype=np.int64).reshape(-1, 4),
        "ingredients": np.array([r[2] for r in rows], dtype=np.int64).reshape(-1, 4),
        "offsets": np.cumsum([0] + [len(r[3]) for r in rows], dtype=np.int64),
        "table_names": np.array([c[0] for c in tables], dtype="U"),
        "table_sigs": np.array([c[1] for c in tables], dtype=np.int64).reshape(-1, 4),
        "table_sha": np.array([c[2] for c in tables], dtype="S"),
    }


def folded(snapshot: Snapshot | None, log: Mapping[str, Entry]) -> dict[str, np.ndarray]:
    """The arrays of the log folded into the snapshot: the snapshot's jobs that the log does not
    name, then the log's (array operations; no entry of the snapshot is rebuilt)."""
    new = log_arrays(log)
    if snapshot is None:
        return new
    old = snapshot.arrays
    keep = ~np.isin(old["keys"], np.array(list(log), dtype="S"))
    counts = np.diff(old["offsets"])
    keep_tables = np.repeat(keep, counts)
    out = {}
    for name in ("keys", "done", "ingredients"):
        out[name] = np.concatenate([old[name][keep], new[name]])
    for name in ("table_names", "table_sigs", "table_sha"):
        out[name] = np.concatenate([old[name][keep_tables], new[name]])
    out["offsets"] = np.cumsum(
        np.concatenate([[0], counts[keep], np.diff(new["offsets"])]), dtype=np.int64
    )
    return out


def write_snapshot(path: Path, arrays: Mapping[str, np.ndarray]) -> None:
    """Write a snapshot's arrays to ``path`` atomically."""
    tmp = path.with_name(temp_name("." + path.name))  # a name coro gc knows (a file object:
    # np.savez adds no suffix)
    try:
        with open(tmp, "wb") as f:
            np.savez(f, **arrays)
        os.replace(tmp, path)
    finally:
        with contextlib.suppress(OSError):
            tmp.unlink()
