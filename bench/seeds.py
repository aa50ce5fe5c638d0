"""The many-seed experiments of docs/results.md: evolve a task with seeds 1..N, then report.

    python bench/seeds.py reach [--seeds 10] [--parallel 2] [--drake 40] [--out bench/results/seeds] [--config FILE]

Each run is ``fsa-evolve evolve --task T --seed S --out OUT/T-sS`` as a subprocess (a run that
finished earlier is kept, one that did not is resumed), ``--parallel`` at a time; then
``fsa-evolve report`` over all of them (395 symbolic scenarios each, and ``--drake`` Drake
scenarios each) writes OUT/T-report/summary.md and its figures, and the compact result file
bench/results/seeds-T.json (per seed: generations, stop reason, states, wall time, successes)
that docs/results.md is made from (``--name`` changes its T).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from record import RESULTS, ROOT, write_result


def evolve(task: str, seed: int, run: Path, config: str | None = None) -> Path:
    """``run``, evolved (its log beside it, RUN.log); kept if finished, resumed if interrupted."""
    if (run / "summary.json").is_file():
        return run
    args = [sys.executable, "-m", "fsa_evolve", "evolve", "--task", task, "--seed", str(seed), "--out", str(run)]
    if config is not None:
        args += ["--config", config]
    if (run / "checkpoint.json").is_file():
        args.append("--resume")
    with open(run.parent / f"{run.name}.log", "w") as log:
        done = subprocess.run(args, stdout=log, stderr=subprocess.STDOUT)
    if done.returncode not in (0, 1):  # 1: the run ended, its best FSA succeeding on no confirmation scenario
        raise subprocess.CalledProcessError(done.returncode, args)
    return run


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("task")
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--parallel", type=int, default=2)
    parser.add_argument("--drake", type=int, default=0, help="Drake scenarios per best FSA in the report")
    parser.add_argument("--workers", type=int, default=2, help="processes of the report's evaluations")
    parser.add_argument("--out", default=str(ROOT / "bench" / "results" / "seeds"))
    parser.add_argument("--config", help="evolution settings (YAML) for every run; default the task's")
    parser.add_argument("--trials", type=int, default=395, help="fresh symbolic scenarios per best FSA; default 395")
    parser.add_argument("--name", help="the result file is bench/results/seeds-NAME.json; default the task")
    args = parser.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    with ThreadPoolExecutor(args.parallel) as pool:
        runs = list(pool.map(lambda s: evolve(args.task, s, out / f"{args.task}-s{s}", args.config),
                             range(1, args.seeds + 1)))
    report = out / f"{args.task}-report"
    subprocess.run([sys.executable, "-m", "fsa_evolve", "report", *map(str, runs), "--out", str(report),
                    "--drake", str(args.drake), "--workers", str(args.workers), "--trials", str(args.trials)],
                   check=True)
    print((report / "summary.md").read_text())
    full = json.loads((report / "report.json").read_text())
    rows = [{"seed": r["seed"], "generations": r["generations"], "stop_reason": r["stop_reason"],
             "states": r["states"], "seconds": r["seconds"], "symbolic_successes": r["symbolic"]["successes"],
             "symbolic_trials": r["symbolic"]["trials"],
             "drake_successes": r["drake"]["successes"] if r["drake"] else None,
             "drake_trials": r["drake"]["trials"] if r["drake"] else None}
            for r in full["tasks"][args.task]["runs"]]
    result = {"task": args.task, "config": args.config, "parallel": args.parallel, "test_seed": full["seed"],
              "test_trials": full["trials"], "rows": rows}
    print(f"wrote {write_result(RESULTS / f'seeds-{args.name or args.task}.json', result)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
