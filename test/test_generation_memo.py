"""What a process remembers within a generation changes nothing but the work done: a repeated
FSA is evaluated once, a parent picked again is decoded once, and the numbers stay the same."""

from __future__ import annotations

import dataclasses

import numpy as np

from fsa_evolve import engine, evaluation
from fsa_evolve.config import make_config
from fsa_evolve.engine import Breeder, Job
from fsa_evolve.evaluation import GenerationEvaluator
from fsa_evolve.genome import genome_to_fsa, random_genome, to_data
from fsa_evolve.streams import make_rng
from fsa_evolve.tasks import get_task


class CountingWorlds:
    """The task's scenarios, counted."""

    def __init__(self, make_world) -> None:
        self.make_world, self.calls = make_world, 0

    def __call__(self, rng: np.random.Generator):
        self.calls += 1
        return self.make_world(rng)


def counted_task(name: str):
    task = get_task(name)
    worlds = CountingWorlds(task.make_world)
    return dataclasses.replace(task, make_world=worlds), worlds


def forget() -> None:
    evaluation._memos.value = evaluation._GenerationMemo()
    engine._decoded.value = engine._Decoded()


def population(task, n: int, seed: int) -> list:
    rng = np.random.default_rng(seed)
    return [genome_to_fsa(random_genome(task.library.specs, rng=rng, n_states=3, outcomes=task.outcomes))
            for _ in range(n)]


def test_a_repeated_fsa_is_evaluated_once_with_the_numbers_a_fresh_process_gets() -> None:
    task, worlds = counted_task("stack")
    fsas = population(task, 6, seed=1)
    generation = fsas + fsas[:3] + fsas[:1]  # clones, as elitism and unchanged children make them
    evaluate = GenerationEvaluator(task, seed=4, trials=3, budget=40)
    fresh = []
    for fsa in generation:
        forget()
        fresh.append(evaluate((fsa, 2)))
    assert worlds.calls == 3 * len(generation)
    forget()
    worlds.calls = 0
    remembered = [evaluate((fsa, 2)) for fsa in generation]
    assert remembered == fresh
    assert worlds.calls == 3 * len(fsas)
    assert len({e.steps for e in fresh}) > 1  # the FSAs differ, so a stale answer would show


def test_another_generation_seed_or_budget_is_not_answered_from_memory() -> None:
    task, worlds = counted_task("stack")
    fsa = population(task, 1, seed=2)[0]
    forget()
    calls = []
    for seed, generation, budget in ((4, 0, 40), (4, 0, 40), (4, 1, 40), (5, 1, 40), (5, 1, 3), (5, 1, 3)):
        before = worlds.calls
        got = GenerationEvaluator(task, seed=seed, trials=2, budget=budget)((fsa, generation))
        calls.append(worlds.calls - before)
        evaluation._memos.value = evaluation._GenerationMemo()  # the same numbers from a process that knew nothing
        assert got == GenerationEvaluator(task, seed=seed, trials=2, budget=budget)((fsa, generation))
    assert calls == [2, 0, 2, 2, 2, 0]


def test_the_trial_streams_start_where_seeding_them_starts() -> None:
    forget()
    memo = evaluation._memos.value
    memo.enter(("task", 7, 3, 40, 5))
    for k in (2, 0, 1, 2):
        expected = make_rng(7, evaluation.Stream.EVOLVE, 5, k).random(4)
        assert np.array_equal(memo.trial_rng(7, 5, k).random(4), expected)


def test_a_bred_child_is_the_same_whether_its_parents_were_decoded_before_or_not() -> None:
    task = get_task("stack")
    config = make_config({"population": 10, "trials": 2}, source="test", base=make_config(task.defaults, source="d"))
    rng = np.random.default_rng(3)
    parents = [to_data(random_genome(task.library.specs, rng=rng, n_states=4, outcomes=task.outcomes))
               for _ in range(3)]
    jobs = [Job(1, i, (parents[i % 3], parents[(i + 1) % 3]) if i % 2 else (parents[i % 3],), elite=i == 0)
            for i in range(8)]
    breed = Breeder("stack", 11, config)
    cold = []
    for job in jobs:
        forget()
        cold.append(breed(job))
    forget()
    warm = [breed(job) for job in jobs]
    assert warm == cold
    assert warm[0][0] is parents[0]  # an elite is carried over as it came


def test_a_task_named_by_an_equal_string_keeps_the_generation_in_memory() -> None:
    """Workers unpickle the task's name anew; an equal name is the same task."""
    fsa = population(get_task("stack"), 1, seed=3)[0]
    forget()
    GenerationEvaluator("stack", seed=4, trials=1, budget=40)((fsa, 0))
    memo = evaluation._memos.value
    GenerationEvaluator("".join(["st", "ack"]), seed=4, trials=1, budget=40)((fsa, 0))
    assert evaluation._memos.value is memo and fsa in memo.results
    memo.enter(("reach", 4, 1, 40, 0))
    assert fsa not in memo.results
