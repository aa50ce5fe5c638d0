"""The shipped FSAs validated in Drake twice on the same scenarios: with the symbolic world's
odds of a push, grasp and place drawn first (``--odds symbolic``, what evolution saw) and with
physics alone deciding (``--odds none``).

    python bench/drake_odds.py [--workers 2] [--only reach ...] [--out bench/results/drake_odds.json]

Writes one row per FSA and mode: Drake successes (with the 95 % Wilson interval), the symbolic
successes on the same scenarios, and the wall time. Rows of other FSAs already in ``--out``
are kept, so the three can be run one at a time.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from fsa_evolve.config import make_config
from fsa_evolve.drake.validate import ODDS, validate
from fsa_evolve.executors import make_executor
from fsa_evolve.fsa_io import load_fsa, read_fsa_document
from fsa_evolve.tasks import get_task
from record import RESULTS, ROOT, write_result

SHIPPED = {"reach": 100, "stack": 50, "stack_approach": 200}  # FSA (config/fsa/NAME.yaml) -> trials


def run(name: str, trials: int, workers: int, seed: int) -> list[dict]:
    path = ROOT / "config" / "fsa" / f"{name}.yaml"
    task = get_task(read_fsa_document(path)["task"])
    fsa = load_fsa(path, task.library.specs)
    budget = make_config(task.defaults, source=task.name).budget
    rows = []
    for odds in ODDS:
        with make_executor(workers) as executor:
            report = validate(task.name, fsa, trials=trials, seed=seed, budget=budget, executor=executor, odds=odds)
        rows.append({"fsa": f"config/fsa/{name}.yaml", "task": task.name, "odds": odds, "trials": trials, "seed": seed,
                     "drake_successes": report["successes"], "drake_ci95": report["success_rate_ci95"],
                     "symbolic_successes": report["symbolic_successes"], "wall_seconds": report["wall_seconds"],
                     "workers": workers, "drake_per_trial": [t["drake"] for t in report["per_trial"]]})
        print(f"{name:15s} odds {odds:8s} drake {report['successes']:3d}/{trials}  symbolic "
              f"{report['symbolic_successes']:3d}/{trials}  {report['wall_seconds']:.0f} s", flush=True)
    return rows


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--only", nargs="+", choices=sorted(SHIPPED))
    parser.add_argument("--out", default=str(RESULTS / "drake_odds.json"))
    args = parser.parse_args()
    out = Path(args.out)
    rows = json.loads(out.read_text())["rows"] if out.is_file() else []
    for name in args.only or SHIPPED:
        rows = [r for r in rows if r["fsa"] != f"config/fsa/{name}.yaml"] + run(name, SHIPPED[name], args.workers,
                                                                                 args.seed)
        write_result(out, {"rows": rows})
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
