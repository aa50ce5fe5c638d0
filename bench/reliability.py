"""How often evolution works: one task, seeds no one tuned to (11 to 30 by default), under
the task's defaults and under variants of them, each FSA re-tested on fresh scenarios.

    python bench/reliability.py reach [--seeds 20] [--first 11] [--variants defaults staged restarts islands]
                                      [--target T] [--parallel 2] [--trials 395]

Variant ``defaults`` is the task's own settings; the others set (``--target`` is the success
rate the run must reach):

- ``staged``: the staged stop rule (``target_success``), nothing else;
- ``restarts``: the staged rule, and a population stalled 30 generations restarts from its best;
- ``islands``: the staged rule, and 4 islands that pass their best on every 10 generations;
- ``uncapped``: the staged rule, and no stop on stall: every run that does not pass goes on
  to the generation cap;
- ``strict``: the staged rule with no margin (it passes an FSA only when sure it is above the
  target itself, not 2 points below);
- ``resample``: ``strict``, and elites keep their trials (the best so far is the genome that
  leads on all its trials);
- ``resample_restarts``: ``resample``, and a restart when one genome has led 30 generations;
- ``trials20``: ``strict``, with 20 scenarios per evaluation instead of the task's;
- ``strict_restarts``: ``strict``, and a population stalled 30 generations restarts from its best;
- ``strict_uncapped``: ``strict``, and no stop on stall;
- ``strict_long``: ``strict_uncapped``, with a cap of 600 generations instead of the task's;
- ``resample_long``: ``resample``, no stop on stall and a cap of 600 generations;
- ``trials20_restarts``, ``trials20_uncapped``: ``trials20``, and restarts or no stop on stall;
- ``budget40``, ``budget80``, ``budget120``: the task's settings with a step budget of 40, 80
  or 120 per episode;
- ``cap100``: the task's settings with a cap of 100 generations instead of the task's.

Each run is ``fsa-evolve evolve --task T --seed S --config VARIANT.yaml`` as a subprocess
(``--parallel`` at a time; a finished run is kept, an interrupted one resumed); then ``fsa-evolve
report`` per variant re-tests every best FSA on ``--trials`` fresh scenarios and draws the
seeds. Writes bench/results/reliability-T.json: per variant and seed the generations,
evaluations, stop reason, wall time, the stop test, and successes on the fresh scenarios
with their Wilson interval; per variant the settings the runs ran with (``config``, from their
run.json) and the share of seeds at the target.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from record import RESULTS, write_result
from seeds import evolve

from fsa_evolve.atomic import write_atomic
from fsa_evolve.evaluation import wilson_interval

VARIANTS = {
    "defaults": {},
    "staged": {"target_success": None},
    "restarts": {"target_success": None, "restart_after": 30},
    "islands": {"target_success": None, "islands": 4, "migration_every": 10},
    "uncapped": {"target_success": None, "stall_generations": None},
    "strict": {"target_success": None, "target_margin": 0.0},
    "resample": {"target_success": None, "target_margin": 0.0, "resample": True},
    "resample_restarts": {"target_success": None, "target_margin": 0.0, "resample": True, "restart_after": 30},
    "trials20": {"target_success": None, "target_margin": 0.0, "trials": 20},
    "strict_restarts": {"target_success": None, "target_margin": 0.0, "restart_after": 30},
    "strict_uncapped": {"target_success": None, "target_margin": 0.0, "stall_generations": None},
    "strict_long": {"target_success": None, "target_margin": 0.0, "stall_generations": None, "generations": 600},
    "resample_long": {"target_success": None, "target_margin": 0.0, "resample": True, "stall_generations": None,
                      "generations": 600},
    "trials20_restarts": {"target_success": None, "target_margin": 0.0, "trials": 20, "restart_after": 30},
    "trials20_uncapped": {"target_success": None, "target_margin": 0.0, "trials": 20, "stall_generations": None},
    "budget40": {"budget": 40},
    "budget80": {"budget": 80},
    "budget120": {"budget": 120},
    "cap100": {"generations": 100},
}


def settings(variant: str, target: float) -> dict:
    return {k: (target if k == "target_success" else v) for k, v in VARIANTS[variant].items()}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("task")
    parser.add_argument("--seeds", type=int, default=20)
    parser.add_argument("--first", type=int, default=11, help="the first seed; default 11 (1 to 10 were tuned on)")
    parser.add_argument("--variants", nargs="+", default=["defaults"], choices=list(VARIANTS),
                        help="default: defaults")
    parser.add_argument("--target", type=float,
                        help="success rate a run must reach; default the task's target_success, else 0.95")
    parser.add_argument("--parallel", type=int, default=2)
    parser.add_argument("--workers", type=int, default=2, help="processes of the report's re-tests")
    parser.add_argument("--trials", type=int, default=395, help="fresh scenarios per best FSA; default 395")
    parser.add_argument("--out", default=str(RESULTS / "reliability"))
    parser.add_argument("--name", help="the result file is bench/results/reliability-NAME.json; default the task")
    args = parser.parse_args()
    if args.target is None:
        from fsa_evolve.config import make_config
        from fsa_evolve.tasks import get_task

        args.target = make_config(get_task(args.task).defaults, source=args.task).target_success or 0.95
    seeds = list(range(args.first, args.first + args.seeds))
    result: dict = {"task": args.task, "seeds": seeds, "target": args.target, "trials": args.trials,
                    "parallel": args.parallel, "variants": {}}
    for variant in args.variants:
        out = Path(args.out) / f"{args.task}-{variant}"
        out.mkdir(parents=True, exist_ok=True)
        config = out / "config.yaml"
        write_atomic(config, json.dumps(settings(variant, args.target)) + "\n")  # JSON is YAML
        with ThreadPoolExecutor(args.parallel) as pool:
            runs = list(pool.map(lambda s: evolve(args.task, s, out / f"s{s}", str(config)), seeds))
        report = out / "report"
        subprocess.run([sys.executable, "-m", "fsa_evolve", "report", *map(str, runs), "--out", str(report),
                        "--workers", str(args.workers), "--trials", str(args.trials)], check=True,
                       stdout=subprocess.DEVNULL)
        tested = {r["seed"]: r for r in json.loads((report / "report.json").read_text())["tasks"][args.task]["runs"]}
        rows = []
        for seed, run in zip(seeds, runs):
            summary = json.loads((run / "summary.json").read_text())
            k, n = tested[seed]["symbolic"]["successes"], tested[seed]["symbolic"]["trials"]
            rows.append({"seed": seed, "generations": summary["generations"], "evaluations": summary["evaluations"],
                         "stop_reason": summary["stop_reason"], "seconds": summary["seconds"],
                         "resumed": summary.get("resumed", False), "seconds_before": summary.get("seconds_before"),
                         "states": summary["states"], "stop_test": summary.get("stop_test"),
                         "successes": k, "trials": n, "success_rate": k / n,
                         "success_rate_ci95": list(wilson_interval(k, n))})
        reached = sum(r["success_rate"] >= args.target for r in rows)
        ran = json.loads((runs[0] / "run.json").read_text())["config"]
        result["variants"][variant] = {"settings": settings(variant, args.target), "config": ran, "rows": rows,
                                       "reached": reached, "share_reached": reached / len(rows)}
        print(f"{variant}: {reached}/{len(rows)} seeds at {args.target:.0%} or more on {args.trials} fresh scenarios; "
              f"median {sorted(r['success_rate'] for r in rows)[len(rows) // 2]:.1%}, "
              f"{sum(r['seconds'] for r in rows) / len(rows):.0f} s per run")
    print(f"wrote {write_result(RESULTS / f'reliability-{args.name or args.task}.json', result)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
