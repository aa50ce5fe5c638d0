"""Benchmark of the executors: whole-GA evaluations/s serial, through the process pool and
through Dask (a LocalCluster of 1 and 2 workers), and each one's overhead per job, so a user
knows from what job length a cluster pays off.

    python bench/bench_dask.py [--generations 10] [--population 100]

Writes bench/results/dask.json and prints a table. Reported, never asserted.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from bench_engine import bench_ga, machine

from fsa_evolve.executors import make_executor
from record import write_result

ROOT = Path(__file__).resolve().parents[1]


def _noop(x: int) -> int:
    return x


def overhead(workers: int | str, jobs: int = 2000) -> float:
    """Seconds per job of mapping a function that does nothing (after a warm-up map)."""
    with make_executor(workers) as executor:
        executor.map(_noop, list(range(50)))
        start = time.perf_counter()
        executor.map(_noop, list(range(jobs)))
        return (time.perf_counter() - start) / jobs


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--generations", type=int, default=10)
    parser.add_argument("--population", type=int, default=100)
    args = parser.parse_args()
    rows = []
    for workers in (1, 2, "local:1", "local:2"):
        for trials in (1, 10):
            row = bench_ga(workers, trials, args.generations, args.population)
            row["workers"] = str(workers)
            row["overhead_us_per_job"] = overhead(workers) * 1e6
            rows.append(row)
            print(f"{row['workers']:>8} workers, {trials:>2} trials: {row['evaluations_per_s']:8.0f} evaluations/s, "
                  f"overhead {row['overhead_us_per_job']:7.0f} us/job", flush=True)
    out = ROOT / "bench" / "results" / "dask.json"
    write_result(out, {"rows": rows})
    print(f"written: {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
