"""Start-up and exit of the command line, as whole commands a user types.

    python bench/bench_startup.py [--repeats 21]

Times, as wall clock from the process's start to its end (the median of ``--repeats``, the
runs of all commands interleaved): ``python -c pass`` (the interpreter alone, this machine's
floor), ``fsa-evolve --help``, ``fsa-evolve tasks``, ``fsa-evolve show config/fsa/stack.yaml``.
And the exit of an evolution at the original Graph-Evolve's run shape (``stack``, population
300, 20 generations, 1 trial per evaluation): the time from its last line of output to the
end of its process. Writes bench/results/startup.json. Wall-clock on this machine; reported,
never asserted.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from record import RESULTS, ROOT, write_result

COMMANDS = {
    "python -c pass": [sys.executable, "-c", "pass"],
    "fsa-evolve --help": [sys.executable, "-m", "fsa_evolve", "--help"],
    "fsa-evolve tasks": [sys.executable, "-m", "fsa_evolve", "tasks"],
    "fsa-evolve show config/fsa/stack.yaml": [sys.executable, "-m", "fsa_evolve", "show", "config/fsa/stack.yaml"],
}
EVOLVE = ["evolve", "--task", "stack", "--population", "300", "--generations", "20", "--trials", "1"]


def whole(argv: list[str]) -> float:
    start = time.perf_counter()
    subprocess.run(argv, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
    return time.perf_counter() - start


def exit_seconds(seed: int) -> tuple[float, float]:
    """(whole command, from its last line of output to its end) of one evolution."""
    with tempfile.TemporaryDirectory() as tmp:
        config = Path(tmp) / "config.yaml"
        config.write_text("target_fitness: 0.0\nstall_generations: null\ntarget_success: null\n")
        argv = [sys.executable, "-m", "fsa_evolve", *EVOLVE, "--seed", str(seed), "--config", str(config),
                "--out", str(Path(tmp) / "run")]
        start = time.perf_counter()
        proc = subprocess.Popen(argv, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True,
                                env={**os.environ, "PYTHONUNBUFFERED": "1"})  # each line as it is printed
        last = start
        for _ in proc.stdout:
            last = time.perf_counter()
        proc.wait()
        end = time.perf_counter()
        if proc.returncode not in (0, 1):
            raise SystemExit(f"bench_startup: {' '.join(argv)} exited with {proc.returncode}")
        return end - start, end - last


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=21)
    parser.add_argument("--evolutions", type=int, default=5, help="evolutions timed for their exit; default 5")
    args = parser.parse_args()
    times: dict[str, list[float]] = {name: [] for name in COMMANDS}
    for _ in range(args.repeats):
        for name, argv in COMMANDS.items():
            times[name].append(whole(argv))
    runs = [exit_seconds(seed) for seed in range(1, args.evolutions + 1)]
    result = {"repeats": args.repeats,
              "commands": [{"command": name, "median_s": statistics.median(t), "min_s": min(t), "max_s": max(t)}
                           for name, t in times.items()],
              "evolve": {"argv": ["fsa-evolve", *EVOLVE, "--config", "(no early stop)"],
                         "runs": [{"seed": seed, "whole_s": w, "exit_s": e} for seed, (w, e) in enumerate(runs, 1)],
                         "exit_median_s": statistics.median(e for _, e in runs)}}
    for row in result["commands"]:
        print(f"{row['command']:40s} {row['median_s'] * 1000:7.0f} ms (median of {args.repeats})")
    print(f"evolution's exit (last output to the end), median of {len(runs)}: "
          f"{result['evolve']['exit_median_s'] * 1000:.0f} ms")
    print(f"wrote {write_result(RESULTS / 'startup.json', result)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
