"""File primitives of the store: sha256 and stat signatures, atomic writes by os.replace.

Temp files and staging folders are named ``<stem>.<host>.<pid>.<hex>`` so that ``coro gc``
can tell whether their writer is gone.
"""

from __future__ import annotations

import hashlib
import json
import os
import secrets
import socket
from pathlib import Path
from typing import Any

from coroboree.store.record import StoreError


def sha256_file(path: Path) -> str:
    """The sha256 of a file's bytes (hex), read in 1 MiB blocks."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def file_signature(path: str | os.PathLike[str]) -> list[int]:
    """[size, mtime_ns, ctime_ns, inode] of a file: what the state record compares."""
    st = os.stat(path)
    return [st.st_size, st.st_mtime_ns, st.st_ctime_ns, st.st_ino]


def temp_name(stem: str) -> str:
    """``<stem>.<host>.<pid>.<hex>``: a name no other writer uses."""
    return f"{stem}.{socket.gethostname()}.{os.getpid()}.{secrets.token_hex(4)}"


def replace_text(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` atomically (a temp file beside it, then os.replace)."""
    tmp = path.with_name(temp_name("." + path.name))
    tmp.write_text(text)
    os.replace(tmp, path)


def replace_bytes(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically (a temp file beside it, then os.replace)."""
    tmp = path.with_name(temp_name("." + path.name))
    tmp.write_bytes(data)
    os.replace(tmp, path)


def write_json(path: Path, value: Any) -> None:
    """``value`` as indented, key-sorted JSON, written atomically."""
    replace_text(path, json.dumps(value, sort_keys=True, indent=1) + "\n")


def check_root(root: Path) -> None:
    """Raise a StoreError when ``root`` (or the nearest of its folders that exists) is not a
    folder: a store is a folder, and nothing could be written under a file."""
    for path in (root, *root.parents):
        if path.exists():
            if not path.is_dir():
                where = "is" if path == root else f"is under {path}, which is"
                raise StoreError(f"the store {root} {where} a file, not a folder")
            return
