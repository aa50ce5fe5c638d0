"""Fitness evaluation: trials of an FSA on seeded scenarios, as picklable callables for executors.

Every random number of a trial comes from ``SeedSequence(seed, spawn_key=(stream, ...))``,
fixed before dispatch, so results do not depend on which worker ran what. Within one
generation, trial ``k`` is the same scenario for every individual (common random
numbers); the next generation draws fresh scenarios, so an elite is re-tested each time.
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from fsa_evolve.fsa import CompiledFsa, SkillFsa
from fsa_evolve.tasks import get_task

ENGINE_STREAM = 0  # parent selection in the main process
VARIATION_STREAM = 5  # breeding one child: (stream, generation, index)
EVOLVE_STREAM = 1  # scenarios of the GA's evaluations: (stream, generation, trial)
EVALUATE_STREAM = 2  # scenarios of 'fsa-evolve evaluate': (stream, trial), disjoint from evolution's
CONFIRM_STREAM = 3  # re-test of a generation's best that reached the target: (stream, generation, trial)
FINAL_STREAM = 4  # the end-of-run re-test of the finalists: (stream, trial)
VALIDATE_STREAM = 6  # 'fsa-evolve validate': (stream, trial, 0 scenario | 1 skills | 2 Drake IK)


def make_rng(seed: int, *key: int) -> np.random.Generator:
    return np.random.Generator(np.random.PCG64(np.random.SeedSequence(seed, spawn_key=key)))


@dataclass(frozen=True)
class Trial:
    fitness: float
    success: bool
    outcome: str
    steps: int


def run_trial(task_name: str, compiled: CompiledFsa, rng: np.random.Generator, budget: int) -> Trial:
    task = get_task(task_name)
    world = task.make_world(rng)
    episode = compiled.run(world, rng=rng, budget=budget, record=False)
    fitness, success = task.score(world, episode)
    return Trial(fitness, success, episode.outcome, episode.steps)


@dataclass(frozen=True)
class GenerationEvaluator:
    """``(fsa, generation) -> (mean fitness, successes, steps)`` over ``trials`` scenarios."""

    task: str
    seed: int
    trials: int
    budget: int

    def __call__(self, item: tuple[SkillFsa, int]) -> tuple[float, int, int]:
        fsa, generation = item
        compiled = CompiledFsa(fsa, get_task(self.task).library)
        total = 0.0
        successes = steps = 0
        for k in range(self.trials):
            trial = run_trial(self.task, compiled, make_rng(self.seed, EVOLVE_STREAM, generation, k),
                              self.budget)
            total += trial.fitness
            successes += trial.success
            steps += trial.steps
        return total / self.trials, successes, steps


@dataclass(frozen=True)
class TrialBatch:
    """Trials ``first .. first + count - 1`` of one FSA on the seed stream ``key``."""

    task: str
    fsa: SkillFsa
    seed: int
    budget: int
    key: tuple[int, ...] = (EVALUATE_STREAM,)

    def __call__(self, span: tuple[int, int]) -> list[Trial]:
        first, count = span
        compiled = CompiledFsa(self.fsa, get_task(self.task).library)
        return [run_trial(self.task, compiled, make_rng(self.seed, *self.key, k), self.budget)
                for k in range(first, first + count)]


def spans(total: int, parts: int) -> list[tuple[int, int]]:
    """Split ``range(total)`` into ``parts`` contiguous (first, count) spans."""
    parts = max(1, min(parts, total))
    edges = [total * i // parts for i in range(parts + 1)]
    return [(a, b - a) for a, b in zip(edges, edges[1:]) if b > a]


def wilson_interval(successes: int, trials: int, z: float = 1.959964) -> tuple[float, float]:
    """The Wilson score interval of a binomial proportion (95 % by default)."""
    if trials == 0:
        return 0.0, 1.0
    p = successes / trials
    denom = 1 + z * z / trials
    centre = (p + z * z / (2 * trials)) / denom
    half = z * math.sqrt(p * (1 - p) / trials + z * z / (4 * trials * trials)) / denom
    # At 0 or all successes the bound is exactly the rate; rounding left 0.9999999999999999.
    low = 0.0 if successes == 0 else max(0.0, centre - half)
    high = 1.0 if successes == trials else min(1.0, centre + half)
    return low, high


def summarise(trials: Sequence[Trial]) -> dict[str, Any]:
    n = len(trials)
    successes = sum(t.success for t in trials)
    low, high = wilson_interval(successes, n)
    return {
        "trials": n,
        "successes": successes,
        "success_rate": successes / n if n else 0.0,
        "success_rate_ci95": [low, high],
        "mean_fitness": sum(t.fitness for t in trials) / n if n else 0.0,
        "mean_steps": sum(t.steps for t in trials) / n if n else 0.0,
        "outcomes": dict(sorted(Counter(t.outcome for t in trials).items())),
    }
