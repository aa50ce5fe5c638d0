"""Benchmark of the skill-FSA core: interpreter steps/s, episodes/s, whole-GA evaluations/s.

Run with `make bench` (or `python bench/bench_engine.py [--quick]` inside `. ./env.sh`).
Writes bench/results/engine.json and prints a table. Timings are wall-clock on this machine;
they are reported, never asserted.
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

from fsa_evolve.config import make_config
from fsa_evolve.engine import Engine, Job
from fsa_evolve.streams import make_rng
from fsa_evolve.executors import make_executor
from fsa_evolve.runtime import compile_fsa
from fsa_evolve.fsa_io import load_fsa
from fsa_evolve.genome import genome_to_fsa, random_genome
from fsa_evolve.tasks import get_task
from record import machine, write_result

ROOT = Path(__file__).resolve().parents[1]
ORIGINAL_EVALS_PER_S = 154.0  # the original Graph-Evolve: stacking GA, one trial per evaluation, Python 2.7, one process


def budget_of(task) -> int:
    """The task's step budget: its own default, else evolution's."""
    return make_config(task.defaults, source=task.name).budget


def bench_episodes(episodes: int) -> dict:
    task = get_task("grasp")
    fsa = load_fsa(ROOT / "bench" / "grasp_solution.yaml", task.library.specs)
    compiled = compile_fsa(fsa, task.library)
    rngs = [make_rng(0, k) for k in range(episodes)]
    worlds = [task.make_world(rng) for rng in rngs]
    warm = make_rng(1, 0)  # one episode first, untimed: loading the compiled net is start-up, not a step
    compiled.run(task.make_world(warm), rng=warm, budget=budget_of(task), record=False)
    steps = 0
    start = time.perf_counter()
    for world, rng in zip(worlds, rngs):
        steps += compiled.run(world, rng=rng, budget=30, record=False).steps
    seconds = time.perf_counter() - start
    # Random genomes stand in for early generations: long, aimless episodes.
    rng = make_rng(0)
    randoms = [compile_fsa(genome_to_fsa(random_genome(task.library.specs, rng=rng, n_states=12)),
                           task.library) for _ in range(200)]
    r_steps = 0
    start = time.perf_counter()
    for k in range(episodes):
        r = make_rng(1, k)
        r_steps += randoms[k % 200].run(task.make_world(r), rng=r, budget=30, record=False).steps
    r_seconds = time.perf_counter() - start
    return {"episodes": episodes, "steps_per_s": steps / seconds, "episodes_per_s": episodes / seconds,
            "mean_steps": steps / episodes, "random_fsa_steps_per_s": r_steps / r_seconds,
            "random_fsa_episodes_per_s": episodes / r_seconds, "random_fsa_mean_steps": r_steps / episodes}


SHIPPED = ("reach", "stack", "stack_approach")  # the tasks with an FSA in config/fsa


def bench_shipped(name: str, episodes: int) -> dict | None:
    """Episodes of the evolved FSA shipped for a manipulation task (config/fsa/<task>.yaml)."""
    path = ROOT / "config" / "fsa" / f"{name}.yaml"
    if not path.is_file():
        return None
    task = get_task(name)
    compiled = compile_fsa(load_fsa(path, task.library.specs), task.library)
    rngs = [make_rng(0, k) for k in range(episodes)]
    worlds = [task.make_world(rng) for rng in rngs]
    warm = make_rng(1, 0)  # one episode first, untimed: loading the compiled net is start-up, not a step
    compiled.run(task.make_world(warm), rng=warm, budget=budget_of(task), record=False)
    steps = 0
    start = time.perf_counter()
    for world, rng in zip(worlds, rngs):
        steps += compiled.run(world, rng=rng, budget=budget_of(task), record=False).steps
    seconds = time.perf_counter() - start
    return {"task": name, "episodes": episodes, "steps_per_s": steps / seconds, "us_per_step": 1e6 * seconds / steps,
            "episodes_per_s": episodes / seconds, "mean_steps": steps / episodes}


def _job_batch(_: int) -> float:
    """Wall seconds of one fixed batch of breed-and-evaluate jobs (for the capacity probe)."""
    task = get_task("grasp")
    config = make_config({"population": 100, "trials": 10}, source="bench",
                         base=make_config(task.defaults, source="bench"))
    engine = Engine(task, config, seed=1, executor=make_executor(1))
    jobs = [Job(0, i) for i in range(100)]
    [engine.breeder(job) for job in jobs]  # warm up
    start = time.perf_counter()
    for _ in range(15):
        [engine.breeder(job) for job in jobs]
    return time.perf_counter() - start


def bench_capacity() -> dict:
    """How much of a second core this machine really gives this workload.

    The same batch (about a second) runs in one process, then in two processes at once;
    capacity is 2 * alone / together (2.0: two full cores; 1.0: no gain at all).
    """
    import multiprocessing

    ctx = multiprocessing.get_context("forkserver")
    with ctx.Pool(2) as pool:
        alone = pool.map(_job_batch, [0])[0]
        together = max(pool.map(_job_batch, [0, 1]))
    return {"alone_s": alone, "together_s": together, "capacity": 2 * alone / together}


def bench_ga(workers: int, trials: int, generations: int, population: int) -> dict:
    task = get_task("grasp")
    config = make_config({"population": population, "generations": generations, "trials": trials,
                          "target_fitness": None, "stall_generations": None}, source="bench",
                          base=make_config(task.defaults, source="bench"))
    with make_executor(workers) as executor:
        engine = Engine(task, config, seed=1, executor=executor)
        executor.map(engine.breeder, [Job(0, i) for i in range(2 * executor.workers)])  # start workers, warm caches
        start, cpu = time.perf_counter(), time.process_time()
        state = engine.initial_state()
        while not state.finished:
            state = engine._generation(state)
        seconds, cpu = time.perf_counter() - start, time.process_time() - cpu
    evaluations = generations * population
    steps = sum(row["mean_episode_steps"] for row in state.history) / len(state.history)
    return {"workers": workers, "trials": trials, "generations": generations, "population": population,
            "seconds": seconds, "evaluations_per_s": evaluations / seconds,
            "episodes_per_s": evaluations * trials / seconds, "mean_episode_steps": steps,
            "vs_original": evaluations / seconds / ORIGINAL_EVALS_PER_S, "main_cpu_share": cpu / seconds}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--quick", action="store_true", help="smaller runs (a smoke test)")
    args = parser.parse_args()
    scale = 0.1 if args.quick else 1.0
    result = {"machine": machine(), "interpreter": bench_episodes(int(20000 * scale)),
              "capacity": bench_capacity(), "ga": [],
              "shipped": [r for r in (bench_shipped(t, int(5000 * scale)) for t in SHIPPED) if r]}
    for trials in (1, 10):
        for workers in (1, 2):
            gens = max(2, int((200 if trials == 1 else 40) * scale))
            result["ga"].append(bench_ga(workers, trials, gens, 100))
    out = ROOT / "bench" / "results" / "engine.json"
    write_result(out, result)
    m, i = result["machine"], result["interpreter"]
    print(f"machine: {m['cpu']}, {m['cores']} cores, Python {m['python']}")
    print(f"interpreter, evolved grasp FSA: {i['steps_per_s']:,.0f} steps/s, {i['episodes_per_s']:,.0f} "
          f"episodes/s ({i['mean_steps']:.1f} steps each)")
    print(f"interpreter, random FSAs:       {i['random_fsa_steps_per_s']:,.0f} steps/s, "
          f"{i['random_fsa_episodes_per_s']:,.0f} episodes/s ({i['random_fsa_mean_steps']:.1f} steps each)")
    for r in result["shipped"]:
        print(f"interpreter, shipped {r['task']} FSA: {r['us_per_step']:.1f} us/step, {r['episodes_per_s']:,.0f} "
              f"episodes/s ({r['mean_steps']:.1f} steps each; an fsa: skill's inner steps count as one)")
    c = result["capacity"]
    print(f"parallel capacity of this machine for this workload: {c['capacity']:.2f} cores of 2 "
          f"(a batch alone {c['alone_s']:.2f} s, two at once {c['together_s']:.2f} s)")
    print("whole GA on 'grasp' (population 100, GA overhead included):")
    print("  trials  workers  evaluations/s  episodes/s  steps/episode  vs original (154/s)  main CPU")
    for row in result["ga"]:
        print(f"  {row['trials']:>6}  {row['workers']:>7}  {row['evaluations_per_s']:>13,.0f}  "
              f"{row['episodes_per_s']:>10,.0f}  {row['mean_episode_steps']:>13.1f}  {row['vs_original']:>18.1f}x"
              f"  {row['main_cpu_share']:>7.0%}")
    print(f"wrote {out.relative_to(ROOT)}")


if __name__ == "__main__":
    main()
