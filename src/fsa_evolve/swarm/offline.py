"""Offline evolution of a swarm automaton: the paper's open question of evolving in simulation
first and copying the result to the robots.

A generational GA over phenomes with the on-board operator (one to three atomic mutations per
child, no crossover: the robots have none either), tournament selection and elitism. An
automaton's fitness is what ``CalcFitness_CollAvoid`` says of it when every robot of a swarm
runs it, without on-board evolution: the mean over robots and over the run after its first
30 s. Each generation is evaluated on fresh arenas ``(seed, 10, generation, index)``; breeding
uses ``(seed, 11)`` in the main process, so workers change nothing but the wall time.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

import numpy as np

from fsa_evolve.atomic import write_atomic
from fsa_evolve.executors import Executor
from fsa_evolve.streams import Stream, make_rng
from fsa_evolve.swarm.mutation import MutationConfig, mutate
from fsa_evolve.swarm.onboard import SwarmConfig, run_swarm
from fsa_evolve.swarm.phenome import decode_cached, dump_yaml, encode

WARM_UP = 30.0  # s of each evaluation not counted


@dataclass(frozen=True)
class OfflineConfig:
    population: int = 20
    generations: int = 20
    elitism: int = 2
    tournament: int = 3
    max_mutations: int = 3
    mutation: MutationConfig = MutationConfig()


def swarm_fitness(job: tuple[bytes, SwarmConfig, int, tuple[int, ...]]) -> float:
    """Mean CalcFitness of a swarm all running one automaton (after the warm-up)."""
    data, config, seed, key = job
    run = run_swarm(data, config, seed, evolve=False, key=key)
    keep = run.times >= WARM_UP
    return float(run.fitness[keep].mean())


@dataclass
class OfflineResult:
    best: bytes
    best_fitness: float
    start_fitness: float
    history: list[dict[str, Any]]
    seed: int
    config: OfflineConfig
    swarm: SwarmConfig
    seconds: float

    def summary(self) -> dict[str, Any]:
        return {"seed": self.seed, "generations": self.config.generations, "population": self.config.population,
                "minutes_per_evaluation": self.swarm.minutes, "robots": self.swarm.robots,
                "best_fitness": self.best_fitness, "start_fitness": self.start_fitness,
                "best_bytes": len(self.best), "best_states": len(decode_cached(self.best).states),
                "best_hex": self.best.hex(), "seconds": self.seconds}


def evolve_offline(start: bytes, config: OfflineConfig, swarm: SwarmConfig, *, seed: int, executor: Executor,
                   progress: Callable[[int], None] | None = None) -> OfflineResult:
    t0 = time.perf_counter()
    rng = make_rng(seed, Stream.SWARM_OFFLINE_BREED)

    def child(parent: bytes) -> bytes:
        a = decode_cached(parent)
        for _ in range(1 + int(rng.integers(config.max_mutations))):
            a, _, _ = mutate(a, rng=rng, config=config.mutation)
        return encode(a)

    population = [start] + [child(start) for _ in range(config.population - 1)]
    history: list[dict[str, Any]] = []
    start_fitness = float("nan")
    best, best_fitness = start, float("-inf")
    for g in range(config.generations):
        jobs = [(p, swarm, seed, (Stream.SWARM_OFFLINE_EVALUATE, g, i)) for i, p in enumerate(population)]
        fitness = np.array(executor.map(swarm_fitness, jobs))
        if g == 0:
            start_fitness = float(fitness[0])
        order = np.argsort(-fitness, kind="stable")
        best, best_fitness = population[int(order[0])], float(fitness[order[0]])
        history.append({"generation": g, "best": best_fitness, "mean": float(fitness.mean()),
                        "best_bytes": len(best)})
        if progress is not None:
            progress(g + 1)
        if g == config.generations - 1:
            break
        elites = [population[int(i)] for i in order[:config.elitism]]

        def pick() -> bytes:
            entrants = rng.integers(len(population), size=config.tournament)
            return population[int(entrants[np.argmax(fitness[entrants])])]

        population = elites + [child(pick()) for _ in range(config.population - len(elites))]
    return OfflineResult(best, best_fitness, start_fitness, history, seed, config, swarm,
                         time.perf_counter() - t0)


def write_offline(result: OfflineResult, out: Path) -> dict[str, Path]:
    from fsa_evolve.figures import pyplot as _pyplot, save_figure as _save

    out.mkdir(parents=True, exist_ok=True)
    write_atomic(out / "best.bin", result.best)
    write_atomic(out / "best.yaml", dump_yaml(decode_cached(result.best), {
        "evolved": "offline", "seed": result.seed, "generations": result.config.generations,
        "population": result.config.population, "fitness": round(result.best_fitness, 2)}))
    write_atomic(out / "history.json", json.dumps({"summary": result.summary(), "history": result.history},
                                                  indent=1) + "\n")
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6, 3.5))
    gens = [h["generation"] for h in result.history]
    ax.plot(gens, [h["best"] for h in result.history], label="generation best", color="#1565c0")
    ax.plot(gens, [h["mean"] for h in result.history], label="mean", color="#90a4ae")
    ax.axhline(result.start_fitness, color="#c62828", linestyle=":", label="hand-written start")
    ax.set_xlabel("generation")
    ax.set_ylabel("swarm fitness (higher is better)")
    ax.grid(alpha=0.3)
    ax.legend()
    return {"best": out / "best.bin", "yaml": out / "best.yaml", "history": out / "history.json",
            "fitness": _save(fig, out / "fitness.png", dpi=110)}
