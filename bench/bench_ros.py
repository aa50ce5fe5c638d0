"""Validation through ROS against in-process Drake: the shipped FSAs on the simulated PR2.

    python bench/bench_ros.py [--fsa config/fsa/reach.yaml] [--trials 50] [--workers 2] [--rate 4]

Runs ``fsa-evolve validate FSA --backend ros --compare drake --json`` as a subprocess (as a
user would) and writes its report to bench/results/ros-<task>.json, with where the wall time
of the ROS trials went: per skill, planning (IK paths and queries, in the skill server),
waiting on the arm, the gripper, the base and perception (the simulated robot's work, at
``--rate`` simulated seconds per second, and the messages), from the skill server's
``took`` events; and the simulated seconds each trial took.
"""

from __future__ import annotations

import argparse
import re
from collections import defaultdict
from pathlib import Path

from record import run_json, write_result

ROOT = Path(__file__).resolve().parents[1]
TOOK = re.compile(r"^(\w+) took ([0-9.]+) s: ?(.*)$")


def time_split(per_trial: list[dict]) -> dict:
    """Seconds per trial: in skills (by kind of wait) and outside them (executive, messages, resets)."""
    kinds: dict[str, float] = defaultdict(float)
    skills: dict[str, float] = defaultdict(float)
    in_skills = 0.0
    for trial in per_trial:
        for line in trial["events"]:
            match = TOOK.match(line)
            if not match:
                continue
            skill, total, rest = match.group(1), float(match.group(2)), match.group(3)
            skills[skill] += total
            in_skills += total
            for part in filter(None, rest.split(", ")):
                kind, seconds, _ = part.split(" ")
                kinds[kind] += float(seconds)
    n = len(per_trial)
    wall = sum(t["wall_seconds"] for t in per_trial)
    sim = sum(t["referee"]["sim_seconds"] for t in per_trial if t["referee"])
    return {"wall_per_trial": wall / n, "sim_seconds_per_trial": sim / n, "in_skills_per_trial": in_skills / n,
            "outside_skills_per_trial": (wall - in_skills) / n,
            "by_kind_per_trial": {k: v / n for k, v in sorted(kinds.items())},
            "by_skill_per_trial": {k: v / n for k, v in sorted(skills.items())}}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fsa", default=str(ROOT / "config" / "fsa" / "reach.yaml"))
    parser.add_argument("--trials", type=int, default=50)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--rate", type=float, default=4.0)
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    report = run_json(["validate", args.fsa, "--backend", "ros", "--compare", "drake", "--trials", str(args.trials),
                       "--workers", str(args.workers), "--rate", str(args.rate), "--seed", str(args.seed)])
    if report is None:
        return 1
    fsa = Path(args.fsa).resolve()
    report["fsa"] = str(fsa.relative_to(ROOT)) if fsa.is_relative_to(ROOT) else args.fsa
    report["time_split"] = time_split(report["per_trial"])
    out = ROOT / "bench" / "results" / f"ros-{report['task']}.json"
    write_result(out, report)
    split = report["time_split"]
    print(f"{out.relative_to(ROOT)}: ros {report['successes']}/{report['trials']}, drake "
          f"{report['drake_successes']}/{report['trials']}, {len(report['disagreements'])} disagreements; "
          f"{split['wall_per_trial']:.1f} s per trial through ROS, "
          f"{sum(report['drake_trial_wall_seconds']) / report['trials']:.2f} s in-process")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
