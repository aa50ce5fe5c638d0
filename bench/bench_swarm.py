"""Benchmark of the swarm simulator: wall time of one 25-minute on-line evolution run, and how it
grows with 50, 100 and 200 robots in a proportionally larger arena (same density), and with
500, 1,000 and 2,000 robots over 5 simulated minutes; with the compiled kernels and with the
numpy arena (the same runs). Then the paper's study at 100 runs:
``fsa-evolve swarm --runs 100 --workers 2 --out DIR``, the whole command.

    python bench/bench_swarm.py [--repeats 3] [--robots 20 50 100 200] [--minutes 25] [--large 500 1000 2000]
                                [--kernels compiled numpy] [--study-runs 100]

One core for the single runs, no worker processes. Writes bench/results/swarm.json and prints
a table. Timings are wall-clock on this machine; reported, never asserted.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from bench_engine import machine

from fsa_evolve.swarm.arena import warm_kernels
from fsa_evolve.swarm.cli import DEFAULT_START
from fsa_evolve.swarm.onboard import SwarmConfig, run_swarm
from fsa_evolve.swarm.phenome import encode, read_phenome
from record import write_result

ROOT = Path(__file__).resolve().parents[1]


def bench(robots: int, minutes: float, repeats: int, reduction: str, kernels: str) -> dict:
    base = SwarmConfig()
    config = SwarmConfig(robots=robots, minutes=minutes, reduction=reduction,
                         arena=base.arena.scaled(robots) if robots > base.robots else base.arena)
    start = encode(read_phenome(str(DEFAULT_START)))
    times = []
    for r in range(repeats):
        t0 = time.perf_counter()
        run = run_swarm(start, config, seed=1, run=r, kernels=kernels)
        times.append(time.perf_counter() - t0)
    times.sort()
    wall = times[len(times) // 2]
    simulated = minutes * 60
    return {"robots": robots, "minutes": minutes, "reduction": reduction, "kernels": kernels, "arena_m": [config.arena.width,
            config.arena.length], "wall_s_median": wall, "wall_s_all": times, "times_real_time": simulated / wall,
            "us_per_robot_tick": wall / config.ticks / robots * 1e6, "clones": run.counts["clones"],
            "mutations": run.counts["mutations"]}


def study(runs: int) -> dict:
    """The whole ``fsa-evolve swarm`` command at ``runs`` runs on 2 workers, files included."""
    with tempfile.TemporaryDirectory() as out:
        command = [sys.executable, "-m", "fsa_evolve", "swarm", "--runs", str(runs), "--workers", "2", "--out", out]
        t0 = time.perf_counter()
        subprocess.run(command, check=True, stdout=subprocess.DEVNULL)
        wall = time.perf_counter() - t0
    return {"command": "fsa-evolve swarm --runs %d --workers 2 --out DIR" % runs, "runs": runs, "wall_s": wall}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--robots", type=int, nargs="+", default=[20, 50, 100, 200])
    parser.add_argument("--minutes", type=float, default=25.0)
    parser.add_argument("--large", type=int, nargs="*", default=[500, 1000, 2000], help="robots, 5 minutes each")
    parser.add_argument("--kernels", nargs="+", default=["compiled", "numpy"], choices=["compiled", "numpy"])
    parser.add_argument("--study-runs", type=int, default=100, help="runs of the study (0: none)")
    args = parser.parse_args()
    warm_kernels()
    rows = []
    for kernels in args.kernels:
        rows += [bench(20, args.minutes, args.repeats, "plausibility", kernels)] if 20 in args.robots else []
        rows += [bench(n, args.minutes, args.repeats if n <= 50 else 1, "none", kernels) for n in args.robots]
        rows += [bench(n, 5.0, 1, "none", kernels) for n in args.large]
    result = {"rows": rows}
    if args.study_runs:
        result["study"] = study(args.study_runs)
    out = ROOT / "bench" / "results" / "swarm.json"
    write_result(out, result)
    print(f"{'robots':>6} {'min':>4} {'reduction':>12} {'kernels':>8} {'arena (m)':>13} {'wall s':>7} "
          f"{'x real time':>11} {'us/robot-tick':>13}")
    for r in rows:
        print(f"{r['robots']:>6} {r['minutes']:>4g} {r['reduction']:>12} {r['kernels']:>8} {r['arena_m'][0]:5.2f} x "
              f"{r['arena_m'][1]:5.2f} {r['wall_s_median']:7.2f} {r['times_real_time']:11.0f} "
              f"{r['us_per_robot_tick']:13.1f}")
    if args.study_runs:
        print(f"{result['study']['command']}: {result['study']['wall_s']:.1f} s")
    print(f"written: {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
