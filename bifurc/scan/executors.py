"""Where the points of a scan are computed: serially, in a local process pool, or on dask.distributed.

Every executor has one method, :meth:`Executor.run`, which takes a picklable
top-level function and a list of tasks and yields ``(task, result)`` as each
finishes, in whatever order. The scan's result does not depend on that order
(:mod:`.grid`), so it is the same whichever executor ran it.

- :class:`SerialExecutor`: in this process (Model objects that are not files
  can be scanned only here).
- :class:`ProcessExecutor` (the default): a local pool of ``workers``
  processes started with ``spawn`` (the compiled integrators hold threads,
  which ``fork`` does not copy safely).
- :class:`DaskExecutor`: a ``distributed.LocalCluster`` of ``workers``
  processes, or an existing cluster at ``scheduler`` (``tcp://host:port``).
  A worker that dies has its tasks rescheduled by dask on the others.

Ctrl-C at a terminal reaches the workers of a local pool or cluster too (one
process group): it is this process's to handle (it stops the run and keeps
what finished), so an idle pool worker and a local dask worker ignore it
instead of dying with a traceback on stderr; a pool worker inside a task
still stops it at once.
"""
from __future__ import annotations

import logging
import os
from .._checks import is_integer

__all__ = ["Executor", "SerialExecutor", "ProcessExecutor", "DaskExecutor", "make_executor", "EXECUTORS"]

EXECUTORS = ("serial", "process", "dask")


class Executor:
    """Base class: a context manager with :meth:`run`."""

    name = "base"

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False

    def close(self):
        pass

    def run(self, fn, tasks):  # pragma: no cover
        raise NotImplementedError


class SerialExecutor(Executor):
    """Compute the tasks one after the other in this process."""

    name = "serial"

    def run(self, fn, tasks):
        for t in tasks:
            yield t, fn(t)


_BUSY = False  # a pool worker: inside a task (Ctrl-C stops it) or idle (Ctrl-C is the parent's)


def _sigint_in_pool_worker(signum, frame):
    if _BUSY:
        raise KeyboardInterrupt


def _pool_worker_init():
    import signal
    signal.signal(signal.SIGINT, _sigint_in_pool_worker)


def _pool_call(fn, task):
    global _BUSY
    _BUSY = True
    try:
        return fn(task)
    finally:
        _BUSY = False


def dask_setup(worker):
    """The preload of the local cluster's workers (``preload=["bifurc.scan.executors"]``): SIGINT ignored.

    Their tasks run in a thread, which a signal does not interrupt; the
    worker's event loop stopped by Ctrl-C only kills the worker (a traceback
    per worker and dask's "Worker process died unexpectedly" on stderr)."""
    import signal
    import threading
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, signal.SIG_IGN)


class ProcessExecutor(Executor):
    """A local process pool (``concurrent.futures``, ``spawn`` start method).

    Parameters
    ----------
    workers : int, optional
        Processes (default: the CPUs this process may use).
    """

    name = "process"

    def __init__(self, workers: int | None = None):
        import concurrent.futures as cf
        import multiprocessing as mp
        if workers is None:
            n = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
        else:
            n = workers
        if not (is_integer(n) and n >= 1):
            raise ValueError(f"workers = {workers!r}; expected an integer >= 1")
        self.workers = n
        self._pool = cf.ProcessPoolExecutor(max_workers=n, mp_context=mp.get_context("spawn"),
                                            initializer=_pool_worker_init)

    def close(self):
        # cancel what has not started: an interrupted run keeps only finished points
        self._pool.shutdown(wait=True, cancel_futures=True)

    def run(self, fn, tasks):
        import concurrent.futures as cf
        futs = {self._pool.submit(_pool_call, fn, t): t for t in tasks}
        for f in cf.as_completed(futs):
            yield futs[f], f.result()


class DaskExecutor(Executor):
    """dask.distributed: a new ``LocalCluster`` of ``workers`` processes, or the cluster at ``scheduler``.

    Parameters
    ----------
    workers : int, optional
        Worker processes of a new local cluster (one thread each).
    scheduler : str, optional
        Address of an existing scheduler (``tcp://host:port``); exclusive with ``workers``.
    processes : bool
        Local cluster only: workers as processes (True) or threads of this
        process (False: one worker, the cheap choice for tests).
    """

    name = "dask"

    def __init__(self, workers: int | None = None, scheduler: str | None = None, processes: bool = True):
        try:
            from distributed import Client, LocalCluster
        except ImportError as exc:  # pragma: no cover - the optional dependency
            raise ImportError("the dask executor needs dask.distributed: pip install 'bifurc[dask]'") from exc
        if workers is not None and scheduler is not None:
            raise ValueError("give either workers (a new local cluster) or scheduler (an existing one), not both")
        self._cluster = None
        if scheduler is not None:
            if not isinstance(scheduler, str) or "://" not in scheduler:
                raise ValueError(f"scheduler = {scheduler!r}; expected an address like tcp://host:8786")
            try:
                self.client = Client(scheduler)
            except OSError as exc:  # nothing answers there (dask's connect timeout): the address is wrong
                raise ValueError(f"scheduler = {scheduler!r}: no dask scheduler answered there ({exc})") from None
        else:
            n = 1 if workers is None else workers
            if not (is_integer(n) and n >= 1):
                raise ValueError(f"workers = {workers!r}; expected an integer >= 1")
            self._cluster = LocalCluster(n_workers=n if processes else 1, threads_per_worker=1,
                                         processes=processes, dashboard_address=None,
                                         # the warnings of the tasks cancelled on Ctrl-C are no news
                                         silence_logs=logging.ERROR,
                                         **({"preload": [__name__]} if processes else {}))
            self.client = Client(self._cluster)

    def close(self):
        self.client.close()
        if self._cluster is not None:
            self._cluster.close()

    def run(self, fn, tasks):
        from distributed import as_completed
        # pure=False: a task is one computation even if dask could hash it equal to another
        futs = self.client.map(fn, tasks, pure=False)
        index = {f.key: t for f, t in zip(futs, tasks)}
        try:
            for f in as_completed(futs):
                yield index[f.key], f.result()
        finally:
            self.client.cancel(futs)


def make_executor(kind: str = "process", *, workers: int | None = None, scheduler: str | None = None,
                  processes: bool = True) -> Executor:
    """The executor named ``kind`` (one of :data:`EXECUTORS`).

    ``workers`` or ``scheduler`` given with the default kind selects dask
    (the CLI's ``--workers N`` / ``--scheduler ADDRESS``).
    """
    if kind not in EXECUTORS:
        raise ValueError(f"executor = {kind!r}; expected one of {EXECUTORS}")
    if kind == "serial":
        return SerialExecutor()
    if kind == "process":
        return ProcessExecutor(workers)
    return DaskExecutor(workers, scheduler, processes)
