"""The compiled loop of :mod:`coroboree.store.batch_stat`: ``statx(2)`` of many files from numba,
without the GIL (a module of its own so that the store imports numba only when it uses it)."""

from __future__ import annotations

import numpy as np
from numba import njit, types

# int statx(int dirfd, const char *path, int flags, unsigned int mask, struct statx *buf);
# the two pointers are passed as integers (addresses), as the x86-64 and AArch64 ABIs allow.
_statx = types.ExternalFunction(
    "statx", types.int32(types.int32, types.intp, types.int32, types.uint32, types.intp)
)
_BASIC_STATS = 0x7FF  # STATX_BASIC_STATS
_NS = 1_000_000_000


@njit(nogil=True, cache=True)
def statx_range(folders, paths, starts, out, lo, hi):  # pragma: no cover - compiled
    """Fill ``out[i] = [size, mtime_ns, ctime_ns, inode]`` of file i (its NUL-terminated name at
    ``paths[starts[i]:]``, relative to the open folder ``folders[i]``) for lo ≤ i < hi; a file
    that cannot be statted gets size -1."""
    buf = np.zeros(32, np.int64)  # struct statx, 256 bytes, read as 64-bit words
    base = paths.ctypes.data
    for i in range(lo, hi):
        if _statx(folders[i], base + starts[i], 0, _BASIC_STATS, buf.ctypes.data) != 0:
            out[i, 0] = -1
            continue
        out[i, 0] = buf[5]  # stx_size (byte 40)
        out[i, 1] = buf[14] * _NS + (buf[15] & 0xFFFFFFFF)  # stx_mtime (byte 112): s, ns
        out[i, 2] = buf[12] * _NS + (buf[13] & 0xFFFFFFFF)  # stx_ctime (byte 96)
        out[i, 3] = buf[4]  # stx_ino (byte 32)
