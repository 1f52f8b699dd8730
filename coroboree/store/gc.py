"""``coro gc``: find and free what the store no longer needs; done jobs are never touched.

gc only ever deletes, and :func:`apply_gc` refuses anything else:

- ``staging``: folders in ``tmp/`` of writers that are gone. Their name says who wrote them
  (``<key>.<host>.<pid>.<hex>``): on this host, a writer whose pid is not alive
  (``os.kill(pid, 0)``); of another host, only when nothing in the folder changed for
  :data:`FOREIGN_AGE_S` (24 h), since its pid cannot be checked from here.
- ``temp-file``: stray temp files of atomic writes (``.<name>.<host>.<pid>.<hex>``) of
  writers gone by the same rule, in ``failed/``, ``checkpoints/`` and ``state/``.
- ``checkpoints``: ``checkpoints/<kind>/<key>/`` of an evolution or calibration run whose job
  is done (its folder passes the checks of ``Store.usable``).
- ``quarantine``: corrupt job folders moved aside, only when asked for.

Job folders (``jobs/``) and failed records are never removed, so nothing that a done job or
a config names can go. Items tied to a key in ``keep`` (the jobs a given config names) are
left alone as well, and listed as kept.
"""

from __future__ import annotations

import os
import re
import shutil
import socket
import time
from dataclasses import dataclass
from pathlib import Path

from coroboree.store.store import Store, StoreError

FOREIGN_AGE_S = 24 * 3600.0

STAGING = "staging"
TEMP_FILE = "temp-file"
CHECKPOINTS = "checkpoints"
QUARANTINE = "quarantine"
CATEGORIES = {
    STAGING: "staging folders of dead writers in tmp/",
    TEMP_FILE: "stray temp files of dead writers",
    CHECKPOINTS: "checkpoints of done jobs",
    QUARANTINE: "corrupt job folders in quarantine/",
}
#: Where each category may delete (top folders of the store); jobs/ is in none.
ALLOWED = {
    STAGING: ("tmp",),
    TEMP_FILE: ("failed", "checkpoints", "state"),
    CHECKPOINTS: ("checkpoints",),
    QUARANTINE: ("quarantine",),
}

# <stem>.<host>.<pid>.<hex>, as store._temp_name writes them; the host may hold dots.
_TEMP = re.compile(r"^(?P<rest>.+)\.(?P<pid>[0-9]+)\.(?P<hex>[0-9a-f]{8})$")
_KEY = re.compile(r"^[0-9a-f]{64}")


@dataclass(frozen=True)
class GcItem:
    """One thing gc would free: a folder or file, its category, its size and its job key."""

    path: Path
    category: str
    bytes: int
    key: str = ""


@dataclass(frozen=True)
class GcPlan:
    """What gc found in a store: ``items`` to free, ``kept`` because a config names them."""

    root: Path
    items: tuple[GcItem, ...]
    kept: tuple[GcItem, ...] = ()
    include_quarantine: bool = False

    @property
    def total_bytes(self) -> int:
        return sum(i.bytes for i in self.items)

    def by_category(self) -> dict[str, list[GcItem]]:
        """The items of every category, in the order of :data:`CATEGORIES`."""
        return {c: [i for i in self.items if i.category == c] for c in CATEGORIES}


def pid_alive(pid: int) -> bool:
    """Whether process ``pid`` exists on this host (one of another user counts)."""
    if pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _tree_stats(path: Path) -> tuple[int, float]:
    """Bytes of the files under ``path`` (or of the file) and the newest mtime there
    (FileNotFoundError when ``path`` is gone; entries vanishing meanwhile are skipped)."""
    st = path.lstat()
    if not path.is_dir() or path.is_symlink():
        return st.st_size, st.st_mtime
    total, newest = 0, st.st_mtime
    for folder, dirs, files in os.walk(path):
        for name in dirs + files:
            try:
                st = os.lstat(os.path.join(folder, name))
            except FileNotFoundError:
                continue
            newest = max(newest, st.st_mtime)
            if name in files:
                total += st.st_size
    return total, newest


def writer_gone(
    name: str, newest_mtime: float, stem: str | None = None, now: float | None = None
) -> bool:
    """Whether the writer of temp name ``name`` (``<stem>.<host>.<pid>.<hex>``) is gone: on
    this host its pid is not alive; of another host, nothing changed for FOREIGN_AGE_S.

    stem: the known stem (a staging folder's key), which makes the host exact; without it a
    name whose stem ends in ``.<this host>`` counts as this host's. False for other names.
    """
    m = _TEMP.match(name)
    if m is None:
        return False
    host = socket.gethostname()
    here = m["rest"] == f"{stem}.{host}" if stem else m["rest"].endswith("." + host)
    if here:
        return not pid_alive(int(m["pid"]))
    now = time.time() if now is None else now
    return now - newest_mtime > FOREIGN_AGE_S


def _key(name: str) -> str:
    m = _KEY.match(name.lstrip("."))
    return m.group(0) if m else ""


def _children(folder: Path) -> list[Path]:
    return sorted(folder.iterdir()) if folder.is_dir() else []


def _staging(store: Store) -> list[GcItem]:
    out = []
    for path in _children(store.root / "tmp"):
        key = _key(path.name)
        if not key or not path.is_dir():
            continue
        try:  # a live writer's folder may be moved into place meanwhile
            size, newest = _tree_stats(path)
        except FileNotFoundError:
            continue
        if writer_gone(path.name, newest, stem=key):
            out.append(GcItem(path, STAGING, size, key))
    return out


def _temp_files(store: Store, inside: list[GcItem]) -> list[GcItem]:
    """Stray temp files, except those inside the folders of ``inside`` (freed with them)."""
    skip = {i.path for i in inside}
    out = []
    for top in ALLOWED[TEMP_FILE]:
        base = store.root / top
        for path in sorted(base.rglob(".*")) if base.is_dir() else []:
            if not _TEMP.match(path.name) or skip & set(path.parents):
                continue
            try:
                st = path.lstat()
            except FileNotFoundError:
                continue
            if path.is_file() and not path.is_symlink() and writer_gone(path.name, st.st_mtime):
                parent_key = _key(path.parent.name) if top == "checkpoints" else ""
                out.append(GcItem(path, TEMP_FILE, st.st_size, _key(path.name) or parent_key))
    return out


def _checkpoints(store: Store) -> list[GcItem]:
    out = []
    for kind_dir in _children(store.root / "checkpoints"):
        for path in _children(kind_dir):
            if path.is_dir() and store.usable(kind_dir.name, path.name):
                out.append(GcItem(path, CHECKPOINTS, _tree_stats(path)[0], path.name))
    return out


def _quarantine(store: Store) -> list[GcItem]:
    """The quarantined folders (named ``<key>.<host>.<pid>.<hex>``) or, where the layout is
    unknown, every file."""
    base = store.root / "quarantine"
    out = []

    def visit(folder: Path) -> None:
        for path in sorted(folder.iterdir()):
            if _TEMP.match(path.name) or not path.is_dir() or path.is_symlink():
                out.append(GcItem(path, QUARANTINE, _tree_stats(path)[0], _key(path.name)))
            else:
                visit(path)

    if base.is_dir():
        visit(base)
    return out


def plan_gc(
    store: Store, include_quarantine: bool = False, keep: frozenset[str] = frozenset()
) -> GcPlan:
    """Everything gc would free in ``store`` (see the module docstring); deletes nothing.

    keep: job keys whose staging folders, checkpoints and quarantined copies stay.
    """
    checkpoints = _checkpoints(store)
    found = _staging(store) + _temp_files(store, checkpoints) + checkpoints
    if include_quarantine:
        found += _quarantine(store)
    items = tuple(i for i in found if not (i.key and i.key in keep))
    kept = tuple(i for i in found if i.key and i.key in keep)
    return GcPlan(store.root, items, kept, include_quarantine)


def _allowed(root: Path, item: GcItem) -> bool:
    """Whether ``item`` lies where its category may delete (never in jobs/, never the root)."""
    try:
        parts = item.path.relative_to(root).parts
    except ValueError:
        return False
    if len(parts) < 2 or parts[0] not in ALLOWED.get(item.category, ()):
        return False
    return item.category != TEMP_FILE or bool(_TEMP.match(parts[-1]) and parts[-1][0] == ".")


def apply_gc(plan: GcPlan) -> int:
    """Delete the items of ``plan``; returns the bytes freed. Items already gone are skipped;
    an item outside the folders gc may delete in raises StoreError before anything goes."""
    for item in plan.items:
        if not _allowed(plan.root, item):
            raise StoreError(f"gc refuses to delete {item.path} (not a {item.category} item)")
    freed = 0
    for item in plan.items:
        try:
            if item.path.is_dir() and not item.path.is_symlink():
                shutil.rmtree(item.path)
            else:
                item.path.unlink()
        except FileNotFoundError:
            continue
        except OSError as exc:
            raise StoreError(f"cannot delete {item.path}: {exc}") from None
        freed += item.bytes
        _prune_empty(item.path.parent, plan.root / item.path.relative_to(plan.root).parts[0])
    return freed


def _prune_empty(folder: Path, top: Path) -> None:
    """Remove the empty folders from ``folder`` up to (not including) ``top``."""
    while folder != top and top in folder.parents:
        try:
            folder.rmdir()
        except OSError:
            return
        folder = folder.parent
