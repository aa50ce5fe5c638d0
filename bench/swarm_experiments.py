"""The swarm paper's experiments (docs/results.md): its six runs, 100 runs without and with
the plausibility reduction, and offline evolution copied to the robots.

    python bench/swarm_experiments.py [--runs 100] [--workers 2] [--seed 1] [--out bench/results/swarm]

Writes, under --out: paper/, none/, plausibility/, offline/ and from-offline/ (each as
``fsa-evolve swarm --out`` writes it), and summary.md / summary.json with the tables; and the
compact result file bench/results/swarm_experiments.json (the summaries, the comparisons, the offline GA).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from fsa_evolve.executors import make_executor
from fsa_evolve.swarm.cli import DEFAULT_START
from fsa_evolve.swarm.experiment import HEADLINE, compare, run_experiment, write_experiment
from fsa_evolve.swarm.offline import OfflineConfig, evolve_offline, write_offline
from fsa_evolve.swarm.onboard import SwarmConfig
from fsa_evolve.swarm.phenome import encode, read_phenome

from record import RESULTS, ROOT, write_result
LABELS = {"unclustered_positive_fitness": "unclustered with positive fitness",
          "collision_avoidance": "unclustered showing collision avoidance", "clustered": "clustered at the end"}


def _row(name: str, s: dict) -> str:
    cells = [f"{s[k]:.1%} [{s[k + '_ci95'][0]:.1%}, {s[k + '_ci95'][1]:.1%}]" for k in HEADLINE]
    tail = f" | {s['mean_fitness']:.0f} | {s['seconds_per_run']:.2f} |"
    return f"| {name} | {s['runs']} | " + " | ".join(cells) + tail


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=100)
    parser.add_argument("--paper-runs", type=int, default=6)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--out", default=str(ROOT / "bench" / "results" / "swarm"))
    args = parser.parse_args()
    out = Path(args.out)
    hand = encode(read_phenome(str(DEFAULT_START)))
    t0 = time.perf_counter()
    summaries, facts = {}, {}
    with make_executor(args.workers) as executor:
        def experiment(name: str, start: bytes, runs: int, reduction: str = "none") -> None:
            exp = run_experiment(start, SwarmConfig(reduction=reduction), seed=args.seed, runs=runs, executor=executor)
            write_experiment(exp, out / name, start)
            summaries[name], facts[name] = exp.summary(), exp.facts
            print(_row(name, summaries[name]), flush=True)

        experiment("paper", hand, args.paper_runs)
        experiment("none", hand, args.runs)
        experiment("plausibility", hand, args.runs, "plausibility")
        offline = evolve_offline(hand, OfflineConfig(), SwarmConfig(minutes=3.0), seed=args.seed, executor=executor)
        write_offline(offline, out / "offline")
        print(f"offline: best {offline.best_fitness:.1f} (hand-written {offline.start_fitness:.1f}), "
              f"{offline.seconds:.0f} s", flush=True)
        experiment("from-offline", offline.best, args.runs)
    comparisons = {"plausibility - none": compare(facts["none"], facts["plausibility"], args.seed),
                   "from-offline - none": compare(facts["none"], facts["from-offline"], args.seed)}
    lines = ["| experiment | runs | " + " | ".join(LABELS[k] for k in HEADLINE) + " | mean fitness | s/run |",
             "|---|---|" + "---|" * len(HEADLINE) + "---|---|"]
    lines += [_row(name, s) for name, s in summaries.items()]
    lines += ["", "| difference (bootstrap 95 % CI) | " + " | ".join(LABELS[k] for k in HEADLINE) + " |",
              "|---|" + "---|" * len(HEADLINE)]
    for name, c in comparisons.items():
        lines.append(f"| {name} | " + " | ".join(
            f"{c[k]['difference']:+.1%} [{c[k]['ci95'][0]:+.1%}, {c[k]['ci95'][1]:+.1%}]" for k in HEADLINE) + " |")
    lines += ["", f"offline GA: {offline.config.generations} generations x {offline.config.population} automata, "
              f"3 simulated minutes each: swarm fitness {offline.best_fitness:.1f} against {offline.start_fitness:.1f} "
              f"for the hand-written automaton ({offline.seconds:.0f} s).",
              f"total wall time {time.perf_counter() - t0:.0f} s on {args.workers} worker(s)."]
    (out / "summary.md").write_text("\n".join(lines) + "\n")
    (out / "summary.json").write_text(json.dumps({"summaries": summaries, "comparisons": comparisons,
                                                  "offline": offline.summary()}, indent=1) + "\n")
    write_result(RESULTS / "swarm_experiments.json", {"runs": args.runs, "paper_runs": args.paper_runs, "seed": args.seed,
                                          "workers": args.workers, "summaries": summaries, "comparisons": comparisons,
                                          "offline": offline.summary(), "wall_seconds": time.perf_counter() - t0})
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
