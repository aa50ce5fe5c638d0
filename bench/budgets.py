"""The best FSAs of a reliability result given more steps: does the step budget bind?

    python bench/budgets.py stack-strict [stack_flat-strict ...] [--budgets 40 60 80 120] [--workers 2]

For each result file bench/results/reliability-NAME.json and each of its variants, every
seed's best FSA (kept by ``bench/reliability.py`` in bench/results/reliability/T-VARIANT/sS)
is re-tested on the file's fresh scenarios (the same ones, seed 1 of ``fsa-evolve report``)
with each budget of steps per episode. The task's own budget must give the successes the
file records, or the script stops: the runs on disk are not the ones the file describes.
Writes bench/results/budgets-NAME.json: per variant and seed the successes at each budget.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from record import RESULTS, write_result

from fsa_evolve import api
from fsa_evolve.config import make_config
from fsa_evolve.tasks import get_task

REPORT_SEED = 1  # the scenarios of ``fsa-evolve report``, which bench/reliability.py re-tests on


def error(message: str) -> int:
    print(f"budgets: error: {message}", file=sys.stderr)
    return 2


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("names", nargs="+", help="NAME of bench/results/reliability-NAME.json")
    parser.add_argument("--budgets", nargs="+", type=int, default=[40, 60, 80, 120])
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--runs", default=str(RESULTS / "reliability"), help="where bench/reliability.py kept the runs")
    args = parser.parse_args()
    for name in args.names:
        source = RESULTS / f"reliability-{name}.json"
        if not source.is_file():
            return error(f"{source}: no such result file (bench/reliability.py T --name {name} writes it)")
        data = json.loads(source.read_text())
        task = data["task"]
        own = make_config(get_task(task).defaults, source=task).budget
        budgets = sorted({own, *args.budgets})
        result = {"source": source.name, "task": task, "own_budget": own, "budgets": budgets,
                  "target": data["target"], "trials": data["trials"], "variants": {}}
        for variant, v in data["variants"].items():
            rows = []
            for row in v["rows"]:
                best = Path(args.runs) / f"{task}-{variant}" / f"s{row['seed']}" / "best.yaml"
                if not best.is_file():
                    return error(f"{best}: no such file (--runs: where bench/reliability.py kept the runs)")
                successes = {}
                for budget in budgets:
                    tested = api.evaluate(task, best, trials=data["trials"], seed=REPORT_SEED, budget=budget,
                                          workers=args.workers)
                    successes[str(budget)] = tested["successes"]
                if successes[str(own)] != row["successes"]:
                    return error(f"{best}: {successes[str(own)]} successes in {own} steps, {source.name} "
                                 f"records {row['successes']}")
                rows.append({"seed": row["seed"], "successes": successes})
                print(f"{name} {variant} s{row['seed']}: " + ", ".join(f"{b} steps {successes[str(b)]}"
                                                                       for b in budgets), flush=True)
            result["variants"][variant] = {"rows": rows}
        print(f"wrote {write_result(RESULTS / f'budgets-{name}.json', result)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
