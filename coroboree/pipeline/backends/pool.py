"""One pool of workers for a whole run: every job and every evaluation goes to it.

The engine (:mod:`coroboree.pipeline.engine`) hands its worker jobs to a :class:`Pool` with
``submit`` and its evolution jobs, which run in threads of this process, map their
generations' evaluations over the same pool with ``map``; both may be called from any thread
at once. The pools are thin: loky's reusable executor (or a thread pool), a Dask client (a
LocalCluster, a scheduler, Slurm worker jobs) or Ray, each behind
``concurrent.futures.Future``.
"""

from __future__ import annotations

import os
import signal
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import Future, ThreadPoolExecutor
from contextlib import contextmanager, nullcontext, suppress
from typing import Any

from coroboree.config import RunnerConfig
from coroboree.errors import CoroError
from coroboree.pipeline.backends.dask_client import (
    DASK_BACKENDS,
    dask_batch,
    dask_client,
    dask_window,
)
from coroboree.pipeline.backends.numerics import single_threaded_numerics


class Pool:
    """Calls on workers. ``parallel``: whether calls run beside the caller (False: in its
    thread, one at a time); ``window``: calls the engine keeps in flight."""

    parallel = True
    window = 1

    def submit(self, fn: Callable[..., Any], *args: Any) -> Future:
        raise NotImplementedError

    def map(self, fn: Callable[[Any], Any], tasks: Sequence[Any]) -> list[Any]:
        """``[fn(t) for t in tasks]`` on the workers, in order (a generation's evaluations)."""
        futures = [self.submit(fn, t) for t in tasks]
        return [f.result() for f in futures]

    def batch_size(self, n_jobs: int) -> int:
        """Jobs per call when ``n_jobs`` cheap jobs are ready (1 but on Dask)."""
        return 1


class InlinePool(Pool):
    """The caller's own thread: each call runs when it is submitted."""

    parallel = False

    def submit(self, fn: Callable[..., Any], *args: Any) -> Future:
        future: Future = Future()
        try:
            future.set_result(fn(*args))
        except BaseException as exc:  # handed to whoever reads the future
            future.set_exception(exc)
        return future

    def map(self, fn: Callable[[Any], Any], tasks: Sequence[Any]) -> list[Any]:
        return [fn(t) for t in tasks]


class ExecutorPool(Pool):
    """A ``concurrent.futures`` executor: loky's reusable worker processes (their compiled
    models stay warm between calls) or threads."""

    def __init__(self, executor: Any, workers: int) -> None:
        self.executor = executor
        self.window = 2 * workers

    def submit(self, fn: Callable[..., Any], *args: Any) -> Future:
        return self.executor.submit(fn, *args)


class DaskPool(Pool):
    """A Dask client; its futures are handed on as ``concurrent.futures`` ones."""

    def __init__(self, client: Any, runner: RunnerConfig, workers: int) -> None:
        self.client = client
        self.runner = runner
        self.window = dask_window(runner, workers)

    def submit(self, fn: Callable[..., Any], *args: Any) -> Future:
        out: Future = Future()

        def settle(done: Any) -> None:
            try:
                out.set_result(done.result())
            except BaseException as exc:
                out.set_exception(exc)

        self.client.submit(fn, *args, pure=False).add_done_callback(settle)
        return out

    def map(self, fn: Callable[[Any], Any], tasks: Sequence[Any]) -> list[Any]:
        return self.client.gather(self.client.map(fn, list(tasks), pure=False))

    def batch_size(self, n_jobs: int) -> int:
        return dask_batch(n_jobs, self.runner)


class RayPool(Pool):
    """Ray tasks (a local instance, or the cluster ``RAY_ADDRESS`` names)."""

    def __init__(self, workers: int) -> None:
        import ray

        if not ray.is_initialized():
            ray.init(num_cpus=None if "RAY_ADDRESS" in os.environ else workers)
        self.ray = ray
        self.window = 2 * workers
        self._remote: dict[Any, Any] = {}

    def _task(self, fn: Callable[..., Any]) -> Any:
        if fn not in self._remote:
            self._remote[fn] = self.ray.remote(fn)
        return self._remote[fn]

    def submit(self, fn: Callable[..., Any], *args: Any) -> Future:
        return self._task(fn).remote(*args).future()

    def map(self, fn: Callable[[Any], Any], tasks: Sequence[Any]) -> list[Any]:
        task = self._task(fn)
        return self.ray.get([task.remote(t) for t in tasks])


@contextmanager
def open_pool(runner: RunnerConfig, workers: int | None = None) -> Iterator[Pool]:
    """The pool of ``runner`` with ``workers`` (default: the runner's) as a context; its
    workers are stopped when it closes. One BLAS thread per worker (``numerics``)."""
    n = max(1, workers or runner.workers)
    if runner.backend == "sequential" or (n == 1 and runner.backend in ("loky", "threading")):
        yield InlinePool()
        return
    with single_threaded_numerics():
        if runner.backend in DASK_BACKENDS:
            with dask_client(runner, n) as client:
                yield DaskPool(client, runner, n)
            return
        if runner.backend == "ray":
            try:
                pool = RayPool(n)
            except ImportError:
                raise CoroError("the ray backend needs ray (pip install 'ray')") from None
            yield pool
            return
        if runner.backend == "threading":
            with ThreadPoolExecutor(n) as executor:
                yield ExecutorPool(executor, n)
            return
        from joblib.externals.loky import get_reusable_executor

        executor = get_reusable_executor(max_workers=n, reuse=True)
        finished = False
        try:
            yield ExecutorPool(executor, n)
            finished = True
        finally:  # an interruption does not wait for the calls in flight
            if not finished:
                stop_workers(executor)
            executor.shutdown(wait=finished, kill_workers=not finished)


def stop_workers(executor: Any) -> int:
    """SIGKILL every worker process of a loky executor now, and forget them, so that its
    shutdown has none left to kill: loky's own kill needs psutil or the ``pgrep`` command, and
    without both its manager thread fails and the shutdown waits for ever (an interrupted run
    then hangs). Our workers start no processes of their own. Returns how many were stopped."""
    processes = getattr(executor, "_processes", None)
    lock = getattr(executor, "_processes_management_lock", None)
    if not processes:
        return 0
    with lock if lock is not None else nullcontext():
        stopped = list(processes.items())
        processes.clear()  # first: loky's manager thread must find none to kill
    for pid, _ in stopped:
        with suppress(OSError):  # already gone
            os.kill(pid, getattr(signal, "SIGKILL", signal.SIGTERM))
    for _, process in stopped:
        process.join(timeout=5)
    return len(stopped)
