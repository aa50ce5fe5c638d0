"""Fitness evaluation: trials of an FSA on seeded scenarios, as picklable callables for executors.

Every random number of a trial comes from ``SeedSequence(seed, spawn_key=(stream, ...))``
(``fsa_evolve.streams``),
fixed before dispatch, so results do not depend on which worker ran what. Within one
generation, trial ``k`` is the same scenario for every individual (common random
numbers); the next generation draws fresh scenarios, so an elite is re-tested each time.
"""

from __future__ import annotations

import math
import threading
from collections import Counter
from dataclasses import dataclass
from typing import Any, Callable, NamedTuple, Sequence

import numpy as np

from fsa_evolve.errors import FsaEvolveError, UserCodeError, user_code_error
from fsa_evolve.executors import Executor, collect
from fsa_evolve.fsa import SkillFsa
from fsa_evolve.runtime import Machine, Plan, compile_fsa
from fsa_evolve.streams import Fixed, Stream, fixed_rng, make_rng
from fsa_evolve.tasks import Task, TaskRef, as_task


@dataclass(frozen=True)
class Trial:
    fitness: float
    success: bool
    outcome: str
    steps: int


def run_trial(task: Task, compiled: Machine, rng: np.random.Generator, budget: int) -> Trial:
    """One episode; the task's code (world, skills, score) is a boundary: what it raises, or a
    score that is not a pair (finite fitness, success), ends the run as one UserCodeError."""
    doing = "make_world"
    try:
        world = task.make_world(rng)
        doing = "a skill"
        episode = compiled.run(world, rng=rng, budget=budget, record=False)
        doing = "score"
        result = task.score(world, episode)
    except FsaEvolveError:
        raise
    except Exception as exc:
        raise user_code_error(task.name, doing, exc) from None
    try:
        fitness, success = result
        fitness = float(fitness)
    except (TypeError, ValueError):
        raise UserCodeError(f"task '{task.name}': score returned {_short(result)}, not a pair "
                            "(fitness, success)") from None
    if not math.isfinite(fitness):
        raise UserCodeError(f"task '{task.name}': score returned the fitness {fitness}, not a finite number")
    return Trial(fitness, bool(success), episode.outcome, episode.steps)


def _short(value: Any) -> str:
    text = repr(value)
    return f"{text[:60]}... (a {type(value).__name__})" if len(text) > 60 else f"{text} (a {type(value).__name__})"


class Evaluation(NamedTuple):
    """One FSA on one generation's scenarios."""

    fitness: float  # mean trial fitness
    successes: int
    steps: int  # over all trials


class _GenerationMemo:
    """What this process already knows of one generation: the evaluation of each FSA it has
    evaluated (a clone of a parent, or two children bred alike, is evaluated once), and the
    start state of each trial's Generator (setting a state costs a tenth of seeding one).

    Exact, not approximate: within a generation every individual meets the same scenarios
    from the same streams, and an evaluation is a function of the FSA and those streams
    only, so a repeated FSA would get the same numbers again. A new scope (another task,
    seed, trial count, budget or generation) forgets everything. One per thread."""

    def __init__(self) -> None:
        self.scope: tuple[Any, ...] | None = None
        self.results: dict[SkillFsa, Evaluation] = {}
        self.states: list[dict[str, Any]] = []
        self.rng = fixed_rng(Fixed.MEMO)  # its state is replaced by a saved one before each use

    def enter(self, scope: tuple[Any, ...]) -> None:
        old = self.scope
        # A task name is compared by value, a task object by identity (the memo holds it, so
        # its id cannot be reused by another object while the scope lasts).
        same = (old is not None and old[1:] == scope[1:]
                and (old[0] is scope[0] or (isinstance(scope[0], str) and old[0] == scope[0])))
        if not same:
            self.scope, self.results, self.states = scope, {}, []

    def trial_rng(self, seed: int, generation: int, k: int) -> np.random.Generator:
        """The Generator of ``(seed, Stream.EVOLVE, generation, k)`` at its start; the same
        object each call, so one trial must be finished before the next one asks."""
        states = self.states
        while len(states) <= k:
            states.append(make_rng(seed, Stream.EVOLVE, generation, len(states)).bit_generator.state)
        self.rng.bit_generator.state = states[k]
        return self.rng


class PerThread(threading.local):
    """``make()``'s value, made once in each thread that asks for ``.value``."""

    def __init__(self, make: Callable[[], Any]) -> None:
        self.value = make()


_memos = PerThread(_GenerationMemo)


@dataclass(frozen=True)
class GenerationEvaluator:
    """``(fsa, generation) -> Evaluation`` over ``trials`` scenarios."""

    task: TaskRef
    seed: int
    trials: int
    budget: int

    def __call__(self, item: tuple[SkillFsa, int]) -> Evaluation:
        fsa, generation = item
        memo = _memos.value
        memo.enter((self.task, self.seed, self.trials, self.budget, generation))
        known = memo.results.get(fsa)
        if known is not None:
            return known
        task = as_task(self.task)
        compiled = compile_fsa(fsa, task.library)
        total = 0.0
        successes = steps = 0
        for k in range(self.trials):
            trial = run_trial(task, compiled, memo.trial_rng(self.seed, generation, k), self.budget)
            total += trial.fitness
            successes += trial.success
            steps += trial.steps
        evaluation = memo.results[fsa] = Evaluation(total / self.trials, successes, steps)
        return evaluation


@dataclass(frozen=True)
class TrialBatch:
    """Trials ``first .. first + count - 1`` of one FSA (or plan: a file's FSA with the files its
    ``fsa:`` states run) on the seed stream ``key``."""

    task: TaskRef
    fsa: SkillFsa | Plan
    seed: int
    budget: int
    key: tuple[int, ...] = (Stream.EVALUATE,)

    def __call__(self, span: tuple[int, int]) -> list[Trial]:
        first, count = span
        task = as_task(self.task)
        compiled = compile_fsa(self.fsa, task.all_skills)
        return [run_trial(task, compiled, make_rng(self.seed, *self.key, k), self.budget)
                for k in range(first, first + count)]


def evaluate_fsa(task: TaskRef, fsa: SkillFsa | Plan, *, trials: int, seed: int, budget: int,
                 executor: Executor) -> dict[str, Any]:
    """``fsa`` on trials ``0 .. trials - 1`` of the stream ``(seed, Stream.EVALUATE)``, spread
    over the executor's workers; the ``summarise`` of them (what ``fsa-evolve evaluate`` prints)."""
    batch = TrialBatch(task, fsa, seed, budget)
    return summarise(collect(executor.map(batch, spans(trials, executor.workers * 4))))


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


def mcnemar_exact(a: Sequence[bool], b: Sequence[bool]) -> dict[str, Any]:
    """The exact two-sided McNemar test of paired successes: ``only_a`` and ``only_b`` count the
    trials where exactly one succeeded, ``p`` the chance of a split at least that uneven if
    both were equally likely to be the one (1.0 when no trial splits them)."""
    from scipy.stats import binomtest

    only_a = sum(bool(x) and not bool(y) for x, y in zip(a, b, strict=True))
    only_b = sum(bool(y) and not bool(x) for x, y in zip(a, b, strict=True))
    n = only_a + only_b
    p = float(binomtest(only_a, n, 0.5).pvalue) if n else 1.0
    return {"only_a": only_a, "only_b": only_b, "p": min(1.0, p)}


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
