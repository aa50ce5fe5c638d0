"""Executors: the one ``map`` through which every evaluation passes (serial, process pool, Dask).

``map(fn, items)`` returns results in the order of ``items``; items must pickle, and ``fn``
is sent with cloudpickle, so a job may carry a task built in a script or a notebook (its
functions go by value). ``map`` sends items in chunks, which suits many short jobs (a
generation's children); ``stream`` sends them one by one to whichever worker is free and
yields the results in order as they come, which suits few long and uneven ones (Drake
trials, swarm runs): no worker waits for another's slowest job.
Every job carries its own seed stream, fixed before dispatch, so which worker runs it (or
runs it again after another worker died) never changes a result. The pool starts workers with
``forkserver`` (no fork of a threaded parent), so a script of your own that makes one needs
the ``if __name__ == "__main__":`` guard; the ``fsa-evolve`` command has it.
"""

from __future__ import annotations

import concurrent.futures
import functools
import multiprocessing
import os
import signal
import threading
import time
import warnings
from concurrent.futures.process import BrokenProcessPool
from typing import Callable, Iterable, Iterator, Protocol, Sequence, TypeVar

from fsa_evolve.errors import FsaEvolveError, InputError

T = TypeVar("T")
R = TypeVar("R")


class Executor(Protocol):
    workers: int

    def map(self, fn: Callable[[T], R], items: Sequence[T]) -> list[R]: ...

    def close(self) -> None: ...


class SerialExecutor:
    workers = 1

    def map(self, fn: Callable[[T], R], items: Sequence[T]) -> list[R]:
        return [fn(item) for item in items]

    def imap(self, fn: Callable[[T], R], items: Sequence[T]) -> Iterator[R]:
        return (fn(item) for item in items)

    def close(self) -> None:
        pass

    def __enter__(self) -> "SerialExecutor":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


PARENT_POLL = 0.5  # seconds between a pool worker's looks at the process that started the pool


def _worker_start(parent: int, born: float) -> None:
    """A pool worker's start: Ctrl-C is the parent's to handle (it stops the pool and keeps the
    last checkpoint), and the worker ends when the parent is gone however it ended. A killed
    parent leaves its workers waiting on a queue whose writing end they hold themselves, and
    every worker holds the forkserver's lifeline: without this all of them would stay."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    threading.Thread(target=_end_with, args=(parent, born), name="end-with-parent", daemon=True).start()


def _end_with(parent: int, born: float) -> None:
    import psutil

    while True:
        time.sleep(PARENT_POLL)
        try:
            process = psutil.Process(parent)
            alive = process.create_time() == born and process.status() != psutil.STATUS_ZOMBIE
        except psutil.Error:
            alive = False
        if not alive:
            os._exit(1)


def _identity() -> tuple[int, float]:
    import psutil

    me = psutil.Process()
    return me.pid, me.create_time()


class WorkerLost(FsaEvolveError):
    """Worker processes of a pool kept dying (killed, or out of memory) while a batch ran."""


POOL_RESTARTS = 3  # times a batch is run again on a new pool after a worker died


class ProcessPoolExecutor:
    """A local pool of ``workers`` processes, started once and reused for every generation. A
    worker that dies (killed, out of memory) breaks the pool: a new one is started and the batch,
    or what of it has not come back, runs again; its jobs carry their own seeds, so the results
    are the ones the first pool would have given. After POOL_RESTARTS in one batch: WorkerLost."""

    def __init__(self, workers: int) -> None:
        self.workers = workers
        self.restarts = 0  # pools started again after a worker died, over this executor's life
        self._pool = self._start()

    def _start(self) -> concurrent.futures.ProcessPoolExecutor:
        return concurrent.futures.ProcessPoolExecutor(
            max_workers=self.workers,
            mp_context=multiprocessing.get_context("forkserver"),
            initializer=_worker_start,
            initargs=_identity(),
        )

    def _restart(self, failures: int) -> None:
        self._pool.shutdown(wait=True, cancel_futures=True)
        if failures > POOL_RESTARTS:
            raise WorkerLost(f"a worker process of the pool died {failures} times in one batch (killed, or out "
                             "of memory?); nothing of the batch is kept")
        self.restarts += 1
        self._pool = self._start()

    def map(self, fn: Callable[[T], R], items: Sequence[T]) -> list[R]:
        chunks = max(1, len(items) // (self.workers * 4))
        failures = 0
        while True:
            try:
                return list(self._pool.map(_ByValue(fn), items, chunksize=chunks))
            except BrokenProcessPool:
                failures += 1
                self._restart(failures)

    def imap(self, fn: Callable[[T], R], items: Sequence[T]) -> Iterator[R]:
        failures, done = 0, 0
        results = self._pool.map(_ByValue(fn), items, chunksize=1)  # all submitted now, taken as workers free up
        while True:
            try:
                for result in results:
                    yield result
                    done += 1
                return
            except BrokenProcessPool:
                failures += 1
                self._restart(failures)
                results = self._pool.map(_ByValue(fn), items[done:], chunksize=1)

    def close(self) -> None:
        self._pool.shutdown(wait=True, cancel_futures=True)

    def terminate(self) -> None:
        """Stop now: the workers are killed, not waited for (after Ctrl-C or a SIGTERM)."""
        for process in list((self._pool._processes or {}).values()):
            process.kill()
        self._pool.shutdown(wait=True, cancel_futures=True)

    def __enter__(self) -> "ProcessPoolExecutor":
        return self

    def __exit__(self, kind: type | None, *exc: object) -> None:
        if kind is not None and issubclass(kind, KeyboardInterrupt):
            self.terminate()
        else:
            self.close()


class _ByValue:
    """``fn``, pickled with cloudpickle (as Dask does): what plain pickle refuses, such as a
    task whose functions were defined in ``__main__``, reaches the pool's workers too."""

    def __init__(self, fn: Callable) -> None:
        self.fn = fn

    def __reduce__(self) -> tuple:
        import cloudpickle

        return _unpickled, (cloudpickle.dumps(self.fn),)

    def __call__(self, item: object) -> object:
        return self.fn(item)


@functools.lru_cache(maxsize=4)
def _unpickled(blob: bytes) -> "_ByValue":
    """One object per distinct job function in each worker, however many chunks carry it."""
    import cloudpickle

    return _ByValue(cloudpickle.loads(blob))


class DaskExecutor:
    """Jobs on Dask distributed: an existing cluster (``address``, e.g. tcp://HOST:8786) or a
    LocalCluster of ``local_workers`` single-threaded worker processes. A worker that dies has
    its jobs run again elsewhere (Dask's own bookkeeping), so nothing is lost or counted twice."""

    def __init__(self, address: str | None = None, local_workers: int | None = None, timeout: float = 10) -> None:
        import dask
        from distributed import Client, LocalCluster

        dask.config.set({"distributed.scheduler.allowed-failures": 10})
        self.cluster = None
        try:
            if address:
                self.client = Client(address, timeout=timeout)
            else:
                with warnings.catch_warnings():  # the scheduler's HTTP port: another if 8787 is taken, silently
                    warnings.filterwarnings("ignore", message="Port .* is already in use", category=UserWarning)
                    self.cluster = LocalCluster(n_workers=local_workers or 1, threads_per_worker=1, processes=True,
                                                dashboard_address=None, silence_logs=50)
                self.client = Client(self.cluster, timeout=timeout)
        except (OSError, TimeoutError) as exc:
            raise InputError("--scheduler", f"cannot reach the Dask scheduler at {address}: {exc}") from None
        self.workers = max(1, len(self.client.scheduler_info().get("workers", {})))

    def map(self, fn: Callable[[T], R], items: Sequence[T]) -> list[R]:
        """Jobs go out in chunks (as the pool's ``chunksize``): Dask costs milliseconds per task."""
        items = list(items)
        size = max(1, len(items) // (self.workers * 4))
        chunks = [items[k:k + size] for k in range(0, len(items), size)]
        futures = self.client.map(_Chunk(fn), chunks, pure=False)
        return [r for part in self.client.gather(futures) for r in part]

    def imap(self, fn: Callable[[T], R], items: Sequence[T]) -> Iterator[R]:
        futures = self.client.map(fn, list(items), pure=False)
        return (future.result() for future in futures)

    def close(self) -> None:
        self.client.close()
        if self.cluster is not None:
            self.cluster.close()

    def __enter__(self) -> "DaskExecutor":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class _Chunk:
    def __init__(self, fn: Callable) -> None:
        self.fn = fn

    def __call__(self, items: list) -> list:
        return [self.fn(x) for x in items]


WORKERS_PER_CORE = 4  # local processes beyond this many per core only share the same cores


def max_workers() -> int:
    """The most local worker processes a command starts: WORKERS_PER_CORE per core of the machine."""
    return WORKERS_PER_CORE * (os.cpu_count() or 1)


def _check_count(text: str, count: int) -> None:
    if count > max_workers():
        raise ValueError(f"{text!r}: {count:,} processes on a {os.cpu_count()}-core machine; at most "
                         f"{max_workers()} ({WORKERS_PER_CORE} per core), or a Dask cluster with --scheduler")


def parse_workers(text: str) -> int | str:
    """``--workers``: a number of local processes, or ``local:N`` for a Dask LocalCluster."""
    if text.startswith("local:"):
        count = text[len("local:"):]
        if not count.isdigit() or int(count) < 1:
            raise ValueError(f"{text!r}: local:N needs N of 1 or more")
        _check_count(text, int(count))
        return text
    if not text.isdigit() or int(text) < 1:
        raise ValueError(f"{text!r} is not a number of workers (1 or more) or local:N")
    _check_count(text, int(text))
    return int(text)


def make_executor(workers: int | str, scheduler: str | None = None
                  ) -> SerialExecutor | ProcessPoolExecutor | DaskExecutor:
    """``1`` is serial; ``N > 1`` a local process pool; ``local:N`` a Dask LocalCluster;
    ``scheduler`` (tcp://HOST:PORT) an existing Dask cluster."""
    if scheduler:
        return DaskExecutor(address=scheduler)
    try:
        parsed = parse_workers(str(workers))
    except ValueError as exc:
        raise InputError("--workers", str(exc)) from None
    if isinstance(parsed, str):
        return DaskExecutor(local_workers=int(parsed[len("local:"):]))
    count = parsed
    return SerialExecutor() if count == 1 else ProcessPoolExecutor(count)


def stream(executor: Executor, fn: Callable[[T], R], items: Sequence[T]) -> Iterator[R]:
    """``fn`` over ``items``, the results in order as they come, each item run by the next free
    worker (see the module's note); an executor without ``imap`` runs them as one ``map``."""
    imap = getattr(executor, "imap", None)
    return iter(imap(fn, items) if imap is not None else executor.map(fn, items))


def collect(parts: Iterable[list[T]]) -> list[T]:
    return [x for part in parts for x in part]
