"""How the symbolic world, as it is now, judges the scenarios of an earlier Drake validation.

    python bench/symbolic_on_validation.py FSA.yaml VALIDATION.json [FSA.yaml VALIDATION.json ...]

VALIDATION.json is the output of ``fsa-evolve validate --json``. Each trial's scenario and
random events are drawn from the validation's own streams, so a change to the symbolic world
can be judged against Drake results that it leaves unchanged, without re-running Drake.
"""

from __future__ import annotations

import json
import sys

from fsa_evolve.errors import FsaEvolveError
from fsa_evolve.streams import Stream, make_rng
from fsa_evolve.runtime import compile_fsa
from fsa_evolve.fsa_io import load_fsa
from fsa_evolve.tasks import get_task


def judge(fsa_path: str, report_path: str) -> dict:
    with open(report_path) as handle:
        report = json.load(handle)
    task = get_task(report["task"])
    make = task.make_world
    compiled = compile_fsa(load_fsa(fsa_path, task.library.specs), task.library)
    drake = {r["trial"]: r["drake"] for r in report["per_trial"]}
    now = {}
    for k in sorted(drake):
        scenario = make.make_scenario(make_rng(report["seed"], Stream.VALIDATE, k, 0))
        world = make.symbolic(scenario)
        episode = compiled.run(world, rng=make_rng(report["seed"], Stream.VALIDATE, k, 1), budget=report["budget"])
        now[k] = bool(task.score(world, episode)[1])
    return {"fsa": fsa_path, "trials": len(now), "symbolic_now": sum(now.values()),
            "symbolic_then": report["symbolic_successes"], "drake": report["successes"],
            "agree_now": sum(now[k] == drake[k] for k in now), "agree_then": len(now) - len(report["disagreements"])}


def main() -> int:
    args = sys.argv[1:]
    if not args or len(args) % 2:
        print(__doc__.strip().splitlines()[2].strip(), file=sys.stderr)
        return 2
    for fsa_path, report_path in zip(args[::2], args[1::2]):
        try:
            print(json.dumps(judge(fsa_path, report_path)))
        except FsaEvolveError as exc:
            print(f"symbolic_on_validation: error: {exc}", file=sys.stderr)
            return 2
        except (OSError, ValueError, KeyError, TypeError) as exc:
            print(f"symbolic_on_validation: error: {report_path}: not a readable 'fsa-evolve validate --json' report "
                  f"({type(exc).__name__}: {exc})", file=sys.stderr)
            return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
