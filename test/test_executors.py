"""Executors: ``map`` and ``stream`` give the same results in the same order on every executor,
and ``stream`` lets a free worker take the next job while another is still on a long one."""

from __future__ import annotations

import time
from pathlib import Path

import pytest

from fsa_evolve.executors import DaskExecutor, ProcessPoolExecutor, SerialExecutor, stream


def square(x: int) -> int:
    return x * x


class WaitForLater:
    """Job 0 waits (up to 60 s) until job ``later`` has started; every job notes that it ran."""

    def __init__(self, folder: Path, later: int) -> None:
        self.folder, self.later = folder, later

    def __call__(self, k: int) -> str:
        (self.folder / f"started{k}").touch()
        if k != 0:
            return "ran"
        deadline = time.monotonic() + 60
        while not (self.folder / f"started{self.later}").exists():
            if time.monotonic() > deadline:
                return f"job {self.later} never started while job 0 ran"
            time.sleep(0.05)
        return "ran"


class NoImap:
    """An executor of one's own that has only ``map``."""

    workers = 1

    def map(self, fn, items):
        return [fn(x) for x in items]


@pytest.mark.parametrize("make", [SerialExecutor, lambda: ProcessPoolExecutor(2), lambda: DaskExecutor(local_workers=2),
                                  NoImap], ids=["serial", "pool", "dask", "map-only"])
def test_stream_gives_maps_results_in_order(make) -> None:
    executor = make()
    try:
        items = list(range(23))
        assert list(stream(executor, square, items)) == executor.map(square, items) == [x * x for x in items]
    finally:
        if hasattr(executor, "close"):
            executor.close()


def test_a_long_job_does_not_hold_back_the_jobs_after_it(tmp_path: Path) -> None:
    """With two workers, job 0 is still running when job 9 starts (a batch of four at a time
    would start job 9 only after job 0 ended, and job 0 would report so)."""
    with ProcessPoolExecutor(2) as pool:
        results = list(stream(pool, WaitForLater(tmp_path, later=9), list(range(10))))
    assert results == ["ran"] * 10


def test_progress_off_a_terminal_is_a_line_at_the_start_and_at_each_tenth() -> None:
    import io

    from fsa_evolve.progress import LineProgress, progress_bar

    log = io.StringIO()
    with progress_bar("calibrate", "sample", stream=log) as bar:
        assert isinstance(bar, LineProgress)
        bar.total = 20  # as a command learns it once the work is planned
        for _ in range(20):
            bar.update(1)
    lines = log.getvalue().splitlines()
    assert [line.split(" (")[0] for line in lines] == \
        ["calibrate: 1/20 samples", *(f"calibrate: {n}/20 samples" for n in range(2, 21, 2))]
    assert lines[-1].startswith("calibrate: 20/20 samples (100 %), ") and lines[-1].endswith(" s")
