"""Where the GA's time goes, per evaluation, at the original Graph-Evolve's stacking run shape:
task stack, population 300, 20 generations, 1 trial per evaluation, no early stop, one
process. Writes bench/results/ga_split.json.

    python bench/profile_ga.py [--generations 20] [--population 300] [--seeds 1 2 3]

Each phase is timed by wrapping the functions that do it (a few hundred nanoseconds per call,
far less than a profiler's distortion): breeding (random genomes, crossover, mutation),
conversion (genome data <-> graph <-> FSA), compiling (an FSA to its machine), scenario (a
trial's world), episode (the FSA's steps), scoring, selection (parents and jobs), files (the
run directory's statistics, best FSA and checkpoint). "Other" is the rest of each generation
(statistics, job objects, the loop). The final confirmation of the champion (500 trials of
finalists) is timed apart. The whole command is timed as a subprocess too.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path
from typing import Any, Callable

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "bench"))

from record import RESULTS, write_result  # noqa: E402

import fsa_evolve.engine as engine_module  # noqa: E402
import fsa_evolve.evaluation as evaluation_module  # noqa: E402
from fsa_evolve import rundir  # noqa: E402
from fsa_evolve.config import make_config  # noqa: E402
from fsa_evolve.executors import SerialExecutor  # noqa: E402
from fsa_evolve.reporters import BestFsaReporter, CheckpointReporter, StatisticsReporter  # noqa: E402
from fsa_evolve.tasks import get_task  # noqa: E402

PHASES = ("breeding", "conversion", "compiling", "scenario", "episode", "scoring", "selection", "files")


class Clock:
    def __init__(self) -> None:
        self.reset()

    def reset(self) -> None:
        self.part = "generations"
        self.seconds: dict[str, dict[str, float]] = {"generations": defaultdict(float), "final": defaultdict(float)}
        self.calls: dict[str, int] = defaultdict(int)
        self.episodes = {"steps": 0, "episodes": 0}

    def wrap(self, phase: str, fn: Callable) -> Callable:
        def timed(*args: Any, **kwargs: Any) -> Any:
            started = time.perf_counter()
            try:
                return fn(*args, **kwargs)
            finally:
                self.seconds[self.part][phase] += time.perf_counter() - started
                self.calls[phase] += 1
        return timed


def instrument(clock: Clock) -> None:
    e, v = engine_module, evaluation_module
    for name in ("from_data", "to_data", "genome_to_fsa"):
        setattr(e, name, clock.wrap("conversion", getattr(e, name)))
    e.random_genome = clock.wrap("breeding", e.random_genome)
    for table in (e.CROSSOVERS, e.MUTATIONS):
        for key in list(table):
            table[key] = clock.wrap("breeding", table[key])
    v.compile_fsa = clock.wrap("compiling", v.compile_fsa)
    def run_trial(task: Any, compiled: Any, rng: Any, budget: int) -> Any:
        world = clock.wrap("scenario", task.make_world)(rng)
        episode = clock.wrap("episode", compiled.run)(world, rng=rng, budget=budget, record=False)
        fitness, success = clock.wrap("scoring", task.score)(world, episode)
        if clock.part == "generations":
            clock.episodes["steps"] += episode.steps
            clock.episodes["episodes"] += 1
        return v.Trial(fitness, success, episode.outcome, episode.steps)

    v.run_trial = run_trial
    e.Engine._jobs = clock.wrap("selection", e.Engine._jobs)
    for cls, method in ((StatisticsReporter, "on_generation"), (BestFsaReporter, "on_generation"),
                        (CheckpointReporter, "on_checkpoint")):
        setattr(cls, method, clock.wrap("files", getattr(cls, method)))


def measure(clock: Clock, generations: int, population: int, seed: int) -> dict[str, Any]:
    task = get_task("stack")
    config = make_config({"population": population, "generations": generations, "trials": 1,
                          "target_fitness": None, "stall_generations": None},
                         source="profile", base=make_config(task.defaults, source="stack defaults"))
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "run"
        rundir.prepare(out, resume=False)
        engine = engine_module.Engine(task, config, seed=seed, executor=SerialExecutor())
        rundir.attach(engine, out, progress=False)
        generation = engine_module.Engine._generation
        finish = engine_module.Engine._finish
        spent = {"generations": 0.0, "final": 0.0}

        def timed_generation(self: Any, state: Any) -> Any:
            started = time.perf_counter()
            try:
                return generation(self, state)
            finally:
                spent["generations"] += time.perf_counter() - started

        def timed_finish(self: Any, state: Any) -> Any:
            clock.part = "final"
            started = time.perf_counter()
            try:
                return finish(self, state)
            finally:
                spent["final"] += time.perf_counter() - started
                clock.part = "generations"

        engine_module.Engine._generation, engine_module.Engine._finish = timed_generation, timed_finish
        try:
            started = time.perf_counter()
            result = engine.run()
            total = time.perf_counter() - started
        finally:
            engine_module.Engine._generation, engine_module.Engine._finish = generation, finish
    evaluations = result.evaluations
    gen = clock.seconds["generations"]
    other = spent["generations"] - sum(gen.values())
    split = {p: gen.get(p, 0.0) / evaluations * 1e6 for p in PHASES}
    split["other"] = other / evaluations * 1e6
    episodes = clock.episodes
    return {"task": "stack", "population": population, "generations": generations, "trials": 1, "seed": seed,
            "evaluations": evaluations, "generation_seconds": round(spent["generations"], 3),
            "final_seconds": round(spent["final"], 3), "run_seconds": round(total, 3),
            "evaluations_per_s_generations": round(evaluations / spent["generations"], 1),
            "evaluations_per_s_run": round(evaluations / total, 1),
            "mean_episode_steps": round(episodes["steps"] / max(episodes["episodes"], 1), 2),
            "episodes_per_evaluation": round(episodes["episodes"] / evaluations, 3),
            "us_per_evaluation": {k: round(v, 1) for k, v in split.items()},
            "overhead_over_episode": round(sum(v for k, v in split.items() if k != "episode") / split["episode"], 2)}


def whole_command(generations: int, population: int, seed: int) -> dict[str, Any]:
    with tempfile.TemporaryDirectory() as tmp:
        cfg = Path(tmp) / "shape.yaml"
        cfg.write_text(f"population: {population}\ngenerations: {generations}\ntrials: 1\ntarget_fitness: null\n"
                       "stall_generations: null\n")
        started = time.perf_counter()
        args = [sys.executable, "-m", "fsa_evolve", "evolve", "--task", "stack", "--seed", str(seed),
                "--config", str(cfg), "--out", str(Path(tmp) / "run")]
        done = subprocess.run(args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        if done.returncode not in (0, 1):  # 1: the run ended and its best FSA solved no confirmation scenario
            raise subprocess.CalledProcessError(done.returncode, args)
        seconds = time.perf_counter() - started
    return {"seconds": round(seconds, 2), "evaluations_per_s": round(population * generations / seconds, 1)}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--generations", type=int, default=20)
    parser.add_argument("--population", type=int, default=300)
    parser.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    args = parser.parse_args()
    clock = Clock()
    instrument(clock)
    runs = []
    for seed in args.seeds:  # the whole command first, in a fresh process, then the timed run here
        command = whole_command(args.generations, args.population, seed)
        clock.reset()
        data = measure(clock, args.generations, args.population, seed)
        data["command_seconds"], data["command_evaluations_per_s"] = command["seconds"], command["evaluations_per_s"]
        runs.append(data)
        print(f"seed {seed}: " + ", ".join(f"{k} {v:.0f} µs" for k, v in data["us_per_evaluation"].items()))
        print(f"  {data['mean_episode_steps']:.1f} steps per episode; {data['evaluations_per_s_generations']:,.0f} "
              f"evaluations/s in the generations, {data['command_evaluations_per_s']:,.0f}/s for the whole command")
    print(f"written: {write_result(RESULTS / 'ga_split.json', {'runs': runs})}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
