"""One FSA in the three worlds on the same scenarios: symbolic, continuous Drake in-process,
and through ROS on the simulated PR2.

    python bench/three_worlds.py --fsa config/fsa/reach.yaml [--trials 200] [--seed 2027] [--workers 2]

Runs ``fsa-evolve validate FSA --backend ros --compare drake --json`` as a subprocess (as a
user would): each trial's scenario runs through ROS, in the continuous Drake world in-process
and in the (calibrated) symbolic world. Writes bench/results/worlds-<task>.json: the three
success rates with their intervals, for each pair the exact two-sided McNemar test on the
paired trials, and every trial on which any two worlds disagree, with the traces and the
robot's account.
"""

from __future__ import annotations

import argparse
from itertools import combinations
from pathlib import Path

from record import run_json, write_result

from fsa_evolve.evaluation import mcnemar_exact, wilson_interval

ROOT = Path(__file__).resolve().parents[1]
WORLDS = ("symbolic", "drake", "ros")


def compare(per_trial: list[dict]) -> dict:
    """Rates, pairwise tests and the disagreeing trials of a ROS report with ``--compare drake``."""
    n = len(per_trial)
    column = {"ros": [t["success"] for t in per_trial], "drake": [t["drake"] for t in per_trial],
              "symbolic": [t["symbolic"] for t in per_trial]}
    rates = {w: {"successes": sum(column[w]), "trials": n, "rate": sum(column[w]) / n,
                 "ci95": list(wilson_interval(sum(column[w]), n))} for w in WORLDS}
    pairs = {}
    for a, b in combinations(WORLDS, 2):
        test = mcnemar_exact(column[a], column[b])
        pairs[f"{a}-{b}"] = {f"only_{a}": test["only_a"], f"only_{b}": test["only_b"], "p": test["p"],
                             "points": round(100 * (rates[a]["rate"] - rates[b]["rate"]), 2)}
    split = [{"trial": t["trial"], "ros": t["success"], "drake": t["drake"], "symbolic": t["symbolic"],
              "ros_outcome": t["outcome"], "ros_trace": t["trace"], "ros_events": t["events"][-6:],
              "ros_referee": t["referee"]}
             for t in per_trial if len({t["success"], t["drake"], t["symbolic"]}) > 1]
    return {"worlds": rates, "pairs": pairs, "disagreeing_trials": split}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fsa", default="config/fsa/reach.yaml")
    parser.add_argument("--trials", type=int, default=200)
    parser.add_argument("--seed", type=int, default=2027)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--rate", type=float, default=4.0)
    args = parser.parse_args()
    report = run_json(["validate", args.fsa, "--backend", "ros", "--compare", "drake", "--trials", str(args.trials),
                       "--workers", str(args.workers), "--rate", str(args.rate), "--seed", str(args.seed)])
    if report is None:
        return 1
    result = {"fsa": args.fsa, "task": report["task"], "seed": args.seed, "budget": report["budget"],
              "rate": args.rate, "workers": args.workers, "trials": report["trials"],
              **compare(report["per_trial"]),
              "wall_seconds": {"ros": report["ros_wall_seconds"], "drake": report["drake_wall_seconds"],
                               "command": report["bench_wall_seconds"]},
              "per_trial": [{"trial": t["trial"], "ros": t["success"], "drake": t["drake"], "symbolic": t["symbolic"]}
                            for t in report["per_trial"]]}
    out = write_result(ROOT / "bench" / "results" / f"worlds-{report['task']}.json", result)
    rates = result["worlds"]
    print(f"{out.relative_to(ROOT)}: " + ", ".join(f"{w} {rates[w]['successes']}/{rates[w]['trials']}"
                                                  for w in WORLDS)
          + "; " + ", ".join(f"{pair} p = {row['p']:.3f}" for pair, row in result["pairs"].items()))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
