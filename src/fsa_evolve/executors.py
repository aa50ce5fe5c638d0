"""Executors: the one ``map`` through which every evaluation passes (serial, process pool).

``map(fn, items)`` returns results in the order of ``items``; ``fn`` and items must pickle.
A distributed executor plugs in behind the same two methods. The pool starts workers with
``forkserver`` (no fork of a threaded parent), so a script of your own that makes one needs
the ``if __name__ == "__main__":`` guard; the ``fsa-evolve`` command has it.
"""

from __future__ import annotations

import concurrent.futures
import multiprocessing
import signal
from typing import Callable, Iterable, Protocol, Sequence, TypeVar

from fsa_evolve.errors import InputError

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

    def close(self) -> None:
        pass

    def __enter__(self) -> "SerialExecutor":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _ignore_sigint() -> None:
    # Ctrl-C is the parent's to handle: it stops the pool and keeps the last checkpoint.
    signal.signal(signal.SIGINT, signal.SIG_IGN)


class ProcessPoolExecutor:
    """A local pool of ``workers`` processes, started once and reused for every generation."""

    def __init__(self, workers: int) -> None:
        self.workers = workers
        self._pool = concurrent.futures.ProcessPoolExecutor(
            max_workers=workers,
            mp_context=multiprocessing.get_context("forkserver"),
            initializer=_ignore_sigint,
        )

    def map(self, fn: Callable[[T], R], items: Sequence[T]) -> list[R]:
        chunks = max(1, len(items) // (self.workers * 4))
        return list(self._pool.map(fn, items, chunksize=chunks))

    def close(self) -> None:
        self._pool.shutdown(wait=True, cancel_futures=True)

    def __enter__(self) -> "ProcessPoolExecutor":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def make_executor(workers: int | str) -> SerialExecutor | ProcessPoolExecutor:
    """``1`` is serial; ``N > 1`` a local process pool."""
    try:
        count = int(workers)
    except (TypeError, ValueError):
        raise InputError("--workers", f"{workers!r} is not a number of workers") from None
    if count < 1:
        raise InputError("--workers", f"{count} is below 1")
    return SerialExecutor() if count == 1 else ProcessPoolExecutor(count)


def collect(parts: Iterable[list[T]]) -> list[T]:
    return [x for part in parts for x in part]
