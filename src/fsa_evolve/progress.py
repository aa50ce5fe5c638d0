"""Progress of long work on stderr: a tqdm bar on a terminal; elsewhere (a log, CI, a pipe) one
line at the start and at each further tenth of the work, with the seconds so far."""

from __future__ import annotations

import sys
import time
from typing import IO, Any


class LineProgress:
    """What a command's code asks of a tqdm bar (``n``, ``total``, ``update``), as lines."""

    def __init__(self, desc: str, unit: str, total: int | None, stream: IO[str]) -> None:
        self.desc, self.unit, self.total, self.stream = desc, unit, total, stream
        self.n = 0
        self._tenth = -1
        self._started = time.monotonic()

    def update(self, k: int = 1) -> None:
        self.n += k
        if not self.total:
            return
        tenth = min(10, int(10 * self.n / self.total))
        if tenth > self._tenth:
            self._tenth = tenth
            print(f"{self.desc}: {self.n}/{self.total} {self.unit}s ({100 * self.n / self.total:.0f} %), "
                  f"{time.monotonic() - self._started:.0f} s", file=self.stream, flush=True)

    def close(self) -> None:
        pass

    def __enter__(self) -> "LineProgress":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def progress_bar(desc: str, unit: str, total: int | None = None, stream: IO[str] | None = None) -> Any:
    """A tqdm bar on a terminal, else a ``LineProgress``; either is a context manager."""
    stream = sys.stderr if stream is None else stream
    if stream.isatty():
        from tqdm import tqdm

        return tqdm(desc=desc, unit=unit, total=total, file=stream)
    return LineProgress(desc, unit, total, stream)
