"""Validation timing: the shipped reach FSA on 395 scenarios, symbolic and Drake (the paper's protocol).

    python bench/bench_validate.py [--trials 395] [--workers 2] [--fsa config/fsa/reach.yaml]

Runs ``fsa-evolve validate`` as a subprocess (as a user would) and writes its JSON report,
with the wall time, to bench/results/validate-<task>-<trials>.json.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from record import run_json, write_result

ROOT = Path(__file__).resolve().parents[1]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fsa", default=str(ROOT / "config" / "fsa" / "reach.yaml"))
    parser.add_argument("--trials", type=int, default=395)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    report = run_json(["validate", args.fsa, "--trials", str(args.trials), "--workers", str(args.workers),
                       "--seed", str(args.seed)])
    if report is None:
        return 1
    fsa = Path(args.fsa).resolve()
    report["fsa"] = str(fsa.relative_to(ROOT)) if fsa.is_relative_to(ROOT) else args.fsa  # no path of this machine
    wall = report["bench_wall_seconds"]
    out = ROOT / "bench" / "results" / f"validate-{report['task']}-{args.trials}.json"
    write_result(out, report)
    per_trial = report["trial_wall_seconds"]
    print(f"{args.fsa}: {args.trials} scenarios on {args.workers} workers in {wall:.0f} s "
          f"(median trial {per_trial[len(per_trial) // 2]:.1f} s, slowest {per_trial[-1]:.1f} s)")
    print(f"  drake    {report['success_rate']:.1%} ({report['successes']}/{report['trials']}), "
          f"outcomes {report['outcomes']}")
    print(f"  symbolic {report['symbolic_success_rate']:.1%} ({report['symbolic_successes']}/{report['trials']}), "
          f"outcomes {report['symbolic_outcomes']}")
    print(f"  disagreements: {len(report['disagreements'])}; written to {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
