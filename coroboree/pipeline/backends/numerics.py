"""One BLAS thread per worker process: the parallelism is across jobs (loky, Dask and the
forkserver of a LocalCluster's workers start under it)."""

from __future__ import annotations

import os


class single_threaded_numerics:
    """Keep BLAS in each worker to one thread: the parallelism is across jobs."""

    def __enter__(self) -> None:
        self._old = {
            k: os.environ.get(k)
            for k in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")
        }
        for k in self._old:
            os.environ.setdefault(k, "1")

    def __exit__(self, *exc: object) -> None:
        for k, v in self._old.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
