"""Does the arm reach less with the table nearer than the map's 0.40 m? Direct IK says.

Run inside `. ./env.sh` as `python bench/table_distance.py [--cells 30] [--distances 0.05 0.1 ...]`.
For each mode (push, top grasp, the tool pointing down at 0.95 m) it draws ``--cells`` cells
the shipped map calls reachable, asks IK for each again with the table's edge at each
distance ahead of the base, and prints how many stay reachable. The map is built with the
edge 0.40 m ahead; a base stopped by the table has it 0.04 m ahead (symbolic world) or 0.05
to 0.07 m (Drake's base motion, checked every 2 cm). Writes
bench/results/table_distance.json. Figures are reported, never asserted.
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

import numpy as np

os.environ.setdefault("DRAKE_ALLOW_NETWORK", "none")

from bench_engine import machine  # noqa: E402

from fsa_evolve.drake.pr2 import TableSpec  # noqa: E402
from fsa_evolve.drake.reachability import ObjectSpec, query, query_down  # noqa: E402
from fsa_evolve.streams import make_rng  # noqa: E402
from fsa_evolve.reachability import load_map  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
DOWN_HEIGHT = 0.95


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cells", type=int, default=30)
    parser.add_argument("--distances", type=float, nargs="+", default=[0.05, 0.06, 0.08, 0.10, 0.15, 0.20, 0.30])
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    rmap = load_map()
    rng = make_rng(args.seed)
    layer = int(np.abs(rmap.zs - DOWN_HEIGHT).argmin())
    grids = {"push": rmap.grids["push"], "top_grasp": rmap.grids["top_grasp"],
             f"down_{DOWN_HEIGHT:.2f}": rmap.top_down[:, :, layer]}
    picks = {}
    for mode, grid in grids.items():
        cells = np.argwhere(grid)
        picks[mode] = cells[rng.choice(len(cells), min(args.cells, len(cells)), replace=False)]
    results = {}
    started = time.perf_counter()
    print(f"{'table edge ahead':>17} | " + " | ".join(f"{mode:>10}" for mode in grids))
    for d in args.distances:
        table = TableSpec(near_x=d)
        row = {}
        for mode, cells in picks.items():
            ok = 0
            for n, (i, j) in enumerate(cells):
                x, y, r = float(rmap.xs[i]), float(rmap.ys[j]), make_rng(args.seed, n, int(i), int(j))
                if mode.startswith("down"):
                    ok += query_down(x, y, DOWN_HEIGHT, table=table, rng=r)
                else:
                    ok += query(mode, x, y, table=table, obj=ObjectSpec(), rng=r)
            row[mode] = ok
        results[f"{d:.2f}"] = row
        print(f"{d:>15.2f} m | " + " | ".join(f"{row[mode]:>5} / {len(picks[mode]):<2}" for mode in grids), flush=True)
    report = {"machine": machine(), "cells_per_mode": args.cells, "seed": args.seed,
              "reachable_at_0.40": "all, by the map", "still_reachable": results,
              "seconds": round(time.perf_counter() - started, 1)}
    out = ROOT / "bench" / "results" / "table_distance.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(report, indent=1))
    print(f"{report['seconds']} s; wrote {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
