"""Many files' signatures in one compiled loop: Linux's ``statx(2)`` called from numba
(:mod:`coroboree.store.statx_kernel`, imported only when a status is that large).

A status of a large store compares two or more file signatures per job with the state record
(:mod:`coroboree.store.state`). In a Python loop each ``os.stat`` costs about 4.6 µs on the
project's machine, more than half of it building the ``stat_result`` object; the system call
itself is about 2.6 µs. :func:`signatures` makes the calls from a numba loop that releases the
GIL, split over a few threads, so the kernel's work is all that is left (and on a network
filesystem, where a stat waits on the server, several are in flight at once).

numba's start in a process (its first call, even from the on-disk cache) costs 0.45–0.65 s
here, its import 0.3 s more where nothing imported it yet, so the store uses this only for
:data:`MIN_FILES` files or more, where the saving pays for it. Where ``statx`` is missing (not
Linux, an old C library) or disagrees with ``os.stat`` on a probe file, :func:`available` is
False and the store keeps its Python loop.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from functools import cache

import numpy as np

from coroboree.store.files import file_signature

MIN_FILES = 100_000  # fewer: the Python loop is as quick as numba's start plus the loop here
MAX_THREADS = 8  # stats in flight at once (more help on a network filesystem)
_CHUNK = 20_000  # files per thread, at least


def _encoded(names: Sequence[str]) -> tuple[np.ndarray, np.ndarray]:
    """The names as one buffer of NUL-terminated bytes and each one's start in it."""
    data = np.frombuffer(os.fsencode("\0".join(names) + "\0"), dtype=np.uint8)
    ends = np.flatnonzero(data == 0)  # no file name holds a NUL
    if len(ends) != len(names):
        raise ValueError("a file name holds a NUL byte")
    return data, np.concatenate([[0], ends + 1])


def _run(folders: np.ndarray, names: Sequence[str]) -> np.ndarray:
    n = len(names)
    out = np.empty((n, 4), dtype=np.int64)
    if n == 0:
        return out
    from coroboree.store.statx_kernel import statx_range  # numba's import, only when used

    paths, starts = _encoded(names)
    threads = max(1, min(MAX_THREADS, os.cpu_count() or 1, n // _CHUNK))
    bounds = np.linspace(0, n, threads + 1).astype(int)
    ranges = list(zip(bounds[:-1].tolist(), bounds[1:].tolist(), strict=True))
    if threads == 1:
        statx_range(folders, paths, starts, out, 0, n)
    else:
        with ThreadPoolExecutor(threads) as pool:
            list(pool.map(lambda r: statx_range(folders, paths, starts, out, *r), ranges))
    return out


@cache
def available() -> bool:
    """Whether :func:`signatures` works here: Linux, a C library with ``statx``, and the same
    signature as ``os.stat`` for this module's own file."""
    if not sys.platform.startswith("linux"):
        return False
    folder, name = os.path.split(os.path.abspath(__file__))
    try:
        fd = os.open(folder, os.O_RDONLY | os.O_DIRECTORY)
        try:
            got = _run(np.array([fd], dtype=np.int32), [name])
        finally:
            os.close(fd)
        return got[0].tolist() == file_signature(os.path.join(folder, name))
    except Exception:  # noqa: BLE001 - no statx, no compiler target: the Python loop stays
        return False


def signatures(folders: np.ndarray, names: Sequence[str]) -> np.ndarray:
    """``[size, mtime_ns, ctime_ns, inode]`` of each file ``names[i]``, relative to the open
    folder with descriptor ``folders[i]`` (int32; -100 = the working folder), as
    :func:`coroboree.store.files.file_signature` gives it; -1 as size where the file cannot be
    statted. Only where :func:`available`."""
    folders = np.ascontiguousarray(folders, dtype=np.int32)
    if len(folders) != len(names):
        raise ValueError("one folder per name")
    return _run(folders, names)
