"""Benchmark of the Drake layer: IK query times, pushing physics speed, reachability map build.

Run inside `. ./env.sh` as `python bench/bench_drake.py [--quick]`. Writes
bench/results/drake.json and prints a table. Figures are reported, never asserted.
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

import numpy as np

os.environ.setdefault("DRAKE_ALLOW_NETWORK", "none")

from fsa_evolve.drake.physics import simulate_grasp_and_place, simulate_push  # noqa: E402
from fsa_evolve.drake.pr2 import TableSpec  # noqa: E402
from fsa_evolve.drake.reachability import ObjectSpec, kinematics, query  # noqa: E402
from fsa_evolve.reachability import MODES, load_map  # noqa: E402
from fsa_evolve.streams import make_rng  # noqa: E402
from record import write_result

ROOT = Path(__file__).resolve().parents[1]


def bench_ik(points: int) -> dict:
    kinematics(TableSpec())  # build the model outside the timing
    rng = make_rng(0)
    xy = np.column_stack([rng.uniform(0.4, 1.1, points), rng.uniform(-1.0, 0.6, points)])
    out = {}
    for mode in MODES:
        times, reachable = [], 0
        for k, (x, y) in enumerate(xy):
            start = time.perf_counter()
            reachable += query(mode, x, y, table=TableSpec(), obj=ObjectSpec(), rng=make_rng(k))
            times.append(time.perf_counter() - start)
        ms = np.array(times) * 1000
        out[mode] = {"median_ms": float(np.median(ms)), "p95_ms": float(np.percentile(ms, 95)),
                     "reachable": reachable / points}
    return out


def _simulations(runs: int, seed: int, simulate) -> dict:
    """``runs`` simulations at random reachable places: success count and speed."""
    rng = make_rng(seed)
    rows = []
    while len(rows) < runs:
        result = simulate(rng)
        if result.outcome != "unreachable":
            rows.append(result)
    sim = sum(r.sim_seconds for r in rows)
    wall = sum(r.wall_seconds for r in rows)
    return {"runs": runs, "succeeded": sum(r.outcome == "succeeded" for r in rows),
            "sim_seconds": float(sim), "wall_seconds": float(wall), "wall_per_sim_second": float(wall / sim)}


def bench_push(runs: int) -> dict:
    return _simulations(runs, 1, lambda rng: simulate_push(rng.uniform(0.5, 0.75), rng.uniform(-0.4, 0.0)))


def bench_grasp_place(runs: int) -> dict:
    def one(rng: np.random.Generator):
        x, y = rng.uniform(0.55, 0.7), rng.uniform(-0.35, -0.15)
        return simulate_grasp_and_place((x, y), (x, y + 0.2))

    return _simulations(runs, 2, one)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args()
    rmap = load_map()
    result = {"ik": bench_ik(20 if args.quick else 200), "push": bench_push(3 if args.quick else 20),
              "grasp_place": bench_grasp_place(2 if args.quick else 10),
              "map": {k: rmap.meta.get(k) for k in ("build_seconds", "build_workers", "step", "check")}}
    out = ROOT / "bench" / "results" / "drake.json"
    write_result(out, result)
    print("IK query (collision-free, 2 mm, approach within 0.2 rad; random points over the map's grid):")
    for mode, row in result["ik"].items():
        print(f"  {mode:<11} median {row['median_ms']:.1f} ms, p95 {row['p95_ms']:.1f} ms "
              f"({row['reachable']:.0%} reachable)")
    p = result["push"]
    print(f"push (lagged contact, 2 ms steps, IK path included): {p['wall_per_sim_second']:.2f} wall s per "
          f"simulated s over {p['runs']} pushes ({p['succeeded']} succeeded)")
    g = result["grasp_place"]
    print(f"grasp and place (lagged contact, 1 ms steps, IK path included): {g['wall_per_sim_second']:.2f} wall s "
          f"per simulated s over {g['runs']} runs ({g['succeeded']} stacked)")
    m = result["map"]
    print(f"shipped reachability map: built in {m['build_seconds']} s on {m['build_workers']} workers, "
          f"step {m['step']} m, held-out agreement {m['check']['agreement']:.1%}")
    print(f"wrote {out.relative_to(ROOT)}")


if __name__ == "__main__":
    main()
