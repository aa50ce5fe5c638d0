"""The generational GA: select, breed and evaluate, report, stop; reporters see it all, it prints nothing.

The loop is here; whether a candidate holds the target, what the champion does on held-out
scenarios and which finalist is the champion are asked of a ``fsa_evolve.judge.Judge``.
One seed decides a run. The main process only selects parents, with one Generator that the
checkpoint carries. Each child is a job for the executor: bred from its parents with its own
stream ``(seed, Stream.VARIATION, generation, index)``, then evaluated on the generation's scenarios
``(seed, Stream.EVOLVE, generation, trial)``. So breeding and evaluation both spread over workers,
and a run gives the same result, bit for bit, on 1 worker or many, and after any resume.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol, Sequence

import numpy as np

from fsa_evolve.checkpoint import Best, RunState, Score
from fsa_evolve.config import EvolutionConfig
from fsa_evolve.evaluation import GenerationEvaluator, PerThread, spans
from fsa_evolve.executors import Executor
from fsa_evolve.fsa import SkillFsa
from fsa_evolve.genome import Genome, from_data, genome_to_fsa, random_genome, to_data
from fsa_evolve.judge import GenomeData, Judge
from fsa_evolve.streams import Stream, make_rng, resumed_rng
from fsa_evolve.errors import UserCodeError, user_code_error
from fsa_evolve.operators import BUILT_IN, REGISTRIES, registered
from fsa_evolve.tasks import Task, TaskRef, as_task, task_ref


@dataclass(frozen=True)
class RunResult:
    best: SkillFsa
    best_fitness: float  # the fitness evolution saw (with the size penalty)
    confirmation: dict[str, Any]  # summary of the champion's confirmation trials
    generations: int
    evaluations: int
    stop_reason: str
    history: list[dict[str, Any]]
    holdout: dict[str, Any] | None = None  # the champion on the run's fixed held-out scenarios (holdout_every)
    race: list[dict[str, Any]] | None = None  # the finalists' race (target_success set, the target not passed)


class Reporter(Protocol):
    """What hears of a run as it goes (``evolve(..., reporters=[...])``, ``Engine.reporters``):
    a progress bar, the run directory's files, a ROS status topic, a page. Each hook is called
    in the evolving process, in the order the reporters were given."""

    def on_start(self, state: RunState) -> None:
        """Before the first generation this process runs (a resumed run: from its checkpoint's state)."""

    def on_generation(self, stats: dict[str, Any], state: RunState) -> None:
        """After each generation: ``stats`` is the line ``stats.jsonl`` gets."""

    def on_checkpoint(self, state: RunState) -> None:
        """At the start of a new run and after each generation, once ``on_generation`` has run
        (the run directory writes checkpoint.json)."""

    def on_finished(self, result: RunResult) -> None:
        """Once, with the run's result."""


@dataclass(frozen=True)
class Job:
    """One child of generation ``generation``: no parents (random), one, or two (crossover)."""

    generation: int
    index: int
    parents: tuple[GenomeData, ...] = ()
    elite: bool = False  # carried over unchanged, and tested again on this generation's scenarios
    source: int | None = None  # an elite's slot in the last generation (whose trials it keeps, with resample)


class _Decoded:
    """Genome data this process has seen, with its genome and FSA: a parent picked again (or
    a child of this process that became a parent) is not parsed and named again. Keyed by
    the data object itself, which the entry holds, so an id is never reused while cached;
    genomes are never changed once made, so sharing them is safe. Bounded: it forgets all
    when full (a process pool's workers get new objects with every job, and simply miss)."""

    LIMIT = 4096

    def __init__(self) -> None:
        self.entries: dict[int, tuple[GenomeData, Genome, SkillFsa | None]] = {}

    def genome(self, data: GenomeData) -> Genome:
        entry = self.entries.get(id(data))
        if entry is not None and entry[0] is data:
            return entry[1]
        genome = from_data(data)
        self.put(data, genome, None)
        return genome

    def fsa(self, data: GenomeData, genome: Genome) -> SkillFsa:
        entry = self.entries.get(id(data))
        if entry is not None and entry[0] is data and entry[2] is not None:
            return entry[2]
        fsa = genome_to_fsa(genome)
        self.put(data, genome, fsa)
        return fsa

    def put(self, data: GenomeData, genome: Genome, fsa: SkillFsa | None) -> None:
        if len(self.entries) >= self.LIMIT:
            self.entries.clear()
        self.entries[id(data)] = (data, genome, fsa)


_decoded = PerThread(_Decoded)


def _operate(task: Task, kind: str, name: str, *args: Any, **kwargs: Any) -> Any:
    """The ``kind`` operator ``name`` applied; a registered one is user code: what it raises,
    or a result that is not a genome (two, for a crossover; an index into the fitness, for a
    selection), is one line naming it."""
    fn = REGISTRIES[kind][name]
    if name in BUILT_IN[kind]:
        return fn(*args, **kwargs)
    try:
        result = fn(*args, **kwargs)
    except Exception as exc:  # noqa: BLE001 -- user code: any failure becomes one line
        raise user_code_error(task.name, f"the {kind} '{name}'", exc) from None
    if kind == "selection":
        if isinstance(result, (int, np.integer)) and not isinstance(result, bool) and 0 <= result < len(args[0]):
            return int(result)
        raise UserCodeError(f"task '{task.name}': the selection '{name}' returned {result!r}, not an index "
                            f"from 0 to {len(args[0]) - 1}")
    genomes = result if kind == "crossover" and isinstance(result, tuple) and len(result) == 2 else (result,)
    if kind == "crossover" and len(genomes) != 2 or not all(isinstance(g, Genome) for g in genomes):
        wanted = "a tuple of two Genomes" if kind == "crossover" else "a Genome"
        raise UserCodeError(f"task '{task.name}': the {kind} '{name}' returned {type(result).__name__}, "
                            f"not {wanted}")
    return result


@dataclass(frozen=True)
class Breeder:
    """``Job -> (child genome data, its Score)``; runs in workers.

    ``operators``: registered operators the config names, carried to the workers with a task
    that goes by value (a task that goes by name registers its operators again as a worker
    imports its module)."""

    task: TaskRef
    seed: int
    config: EvolutionConfig
    operators: tuple[tuple[str, str, Any], ...] = ()

    def __call__(self, job: Job) -> tuple[GenomeData, Score]:
        config = self.config
        task = as_task(self.task)
        for kind, name, fn in self.operators:
            REGISTRIES[kind].setdefault(name, fn)
        specs = task.library.specs
        decoded = _decoded.value
        rng = make_rng(self.seed, Stream.VARIATION, job.generation, job.index)
        if not job.parents:
            genome = random_genome(specs, rng=rng, n_states=config.initial_states, outcomes=task.outcomes)
            data = to_data(genome)
        else:
            parent = decoded.genome(job.parents[0])
            genome = parent
            if not job.elite:
                if len(job.parents) == 2:
                    genome = _operate(task, "crossover", config.crossover, parent, decoded.genome(job.parents[1]),
                                      rng=rng, config=config, specs=specs)[0]
                genome = _operate(task, "mutation", config.mutation, genome, rng=rng, config=config, specs=specs)
            data = job.parents[0] if genome is parent else to_data(genome)
        evaluator = GenerationEvaluator(self.task, self.seed, config.trials, config.budget)
        evaluation = evaluator((decoded.fsa(data, genome), job.generation))
        return data, Score(evaluation.fitness, evaluation.successes, evaluation.steps, len(genome), config.trials)


class Engine:
    def __init__(
        self,
        task: Task,
        config: EvolutionConfig,
        *,
        seed: int,
        executor: Executor,
        reporters: Sequence[Reporter] = (),
    ) -> None:
        self.task = task
        self.config = config
        self.seed = seed
        self.executor = executor
        self.reporters = list(reporters)
        self.specs = task.library.specs
        self.ref = task_ref(task)  # how jobs name the task: by name, or the task itself
        self.breeder = Breeder(self.ref, seed, config, registered(config) if isinstance(self.ref, Task) else ())
        self.judge = Judge(self.ref, seed, config, executor)

    @property
    def identity(self) -> dict[str, Any]:
        """What makes two runs the same run (a checkpoint must match it to be resumed)."""
        return {"task": self.task.name, "seed": self.seed, "config": self.config.to_dict()}

    def initial_state(self) -> RunState:
        return RunState(generation=-1, population=[], scores=[],
                        rng_state=make_rng(self.seed, Stream.SELECTION).bit_generator.state)

    def run(self, state: RunState | None = None) -> RunResult:
        state = self.initial_state() if state is None else state
        for reporter in self.reporters:
            reporter.on_start(state)
            if state.generation < 0:
                reporter.on_checkpoint(state)
        while not state.finished:
            state = self._generation(state)
            for reporter in self.reporters:
                reporter.on_checkpoint(state)
        result = self._finish(state)
        for reporter in self.reporters:
            reporter.on_finished(result)
        return result

    def fitness(self, scores: Sequence[Score]) -> np.ndarray:
        """Mean trial fitness plus the size penalty: what selection minimises."""
        return np.array([s.fitness + self.config.size_penalty * s.states for s in scores])

    def shrunk(self, scores: Sequence[Score]) -> np.ndarray:
        """``fitness`` with each genome's mean pulled towards the population's mean by one
        evaluation's worth of trials (``config.trials``): an estimate that trusts a mean over
        many trials more than a lucky one over few. It ranks genomes of equal trials as
        ``fitness`` does; with resample it decides which genome leads."""
        fitness = self.fitness(scores)
        n = np.array([s.trials for s in scores], dtype=float)
        prior = float(np.mean(fitness))
        return (n * fitness + self.config.trials * prior) / (n + self.config.trials)

    def leader(self, scores: Sequence[Score]) -> int:
        """With resample, the genome that leads: the best ``shrunk`` estimate among those tested
        on more than one generation's scenarios (any genome when none is)."""
        shrunk = self.shrunk(scores)
        tried = [i for i, s in enumerate(scores) if s.trials > self.config.trials]
        return min(tried or range(len(scores)), key=lambda i: (shrunk[i], i))

    def _jobs(self, state: RunState, rng: np.random.Generator) -> list[Job]:
        config = self.config
        g = state.generation + 1
        if state.generation < 0:
            return [Job(0, i) for i in range(config.population)]
        if config.restart_after is not None and state.stall and state.stall % config.restart_after == 0:
            return self._restart(state, g)
        fitness = self.fitness(state.scores)
        lead = self.leader(state.scores) if config.resample else None
        if config.islands == 1:
            return self._island(state, rng, g, fitness, 0, config.population, None, lead)
        bounds = spans(config.population, config.islands)
        best = [first + int(np.argmin(fitness[first:first + count])) for first, count in bounds]
        migrate = g % config.migration_every == 0
        jobs: list[Job] = []
        for k, (first, count) in enumerate(bounds):
            migrant = best[k - 1] if migrate else None  # from the previous island, a ring
            mine = lead if lead is not None and first <= lead < first + count else None  # the leader stays home
            jobs += self._island(state, rng, g, fitness, first, count, migrant, mine)
        return jobs

    def _island(self, state: RunState, rng: np.random.Generator, g: int, fitness: np.ndarray, first: int,
                count: int, migrant: int | None, lead: int | None = None) -> list[Job]:
        """The children of the population's slots first .. first + count - 1, bred from its
        parents there: the leader (with resample, when it is not among them) and the elites,
        a migrant from slot ``migrant`` (carried over, as an elite is), then offspring of
        tournaments among those slots."""
        config, population = self.config, state.population[first:first + count]
        fitness = fitness[first:first + count]
        order = [first + int(i) for i in np.argsort(fitness, kind="stable")[:config.elitism]]
        if lead is not None and lead not in order:
            order = [lead] + order
        jobs = [Job(g, first + k, (state.population[i],), elite=True, source=i) for k, i in enumerate(order)]
        if migrant is not None:
            jobs.append(Job(g, first + len(jobs), (state.population[migrant],), elite=True, source=migrant))
        def select() -> int:
            return _operate(self.task, "selection", config.selection, fitness, rng=rng, size=config.tournament_size)

        while len(jobs) < count:
            i = select()
            if rng.random() < config.p_crossover:
                j = select()
                parents: tuple[GenomeData, ...] = (population[i], population[j])
            else:
                parents = (population[i],)
            jobs.append(Job(g, first + len(jobs), parents))
        return jobs

    def _restart(self, state: RunState, g: int) -> list[Job]:
        """A stalled population starts again from the best so far: it, then half the slots its
        mutants, the other half new random genomes."""
        assert state.best is not None
        population = self.config.population
        source = state.population.index(state.best.genome) if state.best.genome in state.population else None
        jobs = [Job(g, 0, (state.best.genome,), elite=True, source=source)]
        jobs += [Job(g, i, (state.best.genome,)) for i in range(1, population // 2)]
        jobs += [Job(g, i) for i in range(population // 2, population)]
        return jobs

    def _generation(self, state: RunState) -> RunState:
        config = self.config
        rng = resumed_rng(state.rng_state)
        jobs = self._jobs(state, rng)
        g = jobs[0].generation
        results = self.executor.map(self.breeder, jobs)
        population = [data for data, _ in results]
        scores = [score for _, score in results]
        if config.resample:  # an elite keeps the trials it had, and adds this generation's
            scores = [_merge(state.scores[job.source], score) if job.elite and job.source is not None else score
                      for job, score in zip(jobs, scores)]
        fitness = self.fitness(scores)
        sizes = np.array([s.states for s in scores], dtype=float)
        b = int(np.argmin(fitness))
        best, stall = state.best, state.stall
        if config.resample:  # the best so far is the genome that leads; a stall, generations it has led
            lead = self.leader(scores)
            if best is not None and population[lead] == best.genome:
                best, stall = Best(best.genome, float(fitness[lead]), int(scores[lead].successes), best.generation), \
                    stall + 1
            else:
                best, stall = Best(population[lead], float(fitness[lead]), int(scores[lead].successes), g), 0
        elif best is None or fitness[b] < best.fitness:
            best, stall = Best(population[b], float(fitness[b]), int(scores[b].successes), g), 0
        else:
            stall += 1
        done = len(state.history) + 1
        stats = {
            "generation": g,
            "evaluations": done * config.population,
            "episodes": done * config.population * config.trials,
            "best": float(fitness[b]),
            "mean": float(fitness.mean()),
            "std": float(fitness.std()),
            "median": float(np.median(fitness)),
            "worst": float(fitness.max()),
            "best_success_rate": scores[b].successes / scores[b].trials,
            "mean_success_rate": float(np.mean([s.successes / s.trials for s in scores])) if config.resample
            else float(np.mean([s.successes for s in scores])) / config.trials,
            "mean_episode_steps": sum(s.steps for s in scores) / sum(s.trials for s in scores),
            "best_size": int(sizes[b]),
            "mean_size": float(sizes.mean()),
            "best_so_far": best.fitness,
            "stall": stall,
        }
        if config.resample:
            stats["best_so_far_trials"] = int(scores[lead].trials)
        stop, contender = None, state.contender
        judge = self.judge
        c = judge.candidate(state.history, population, scores, fitness,
                            self.shrunk(scores) if config.resample else fitness)
        if c is not None:
            passed, contender = judge.stop_test(state, population, c, float(sizes[c]), g, stats)
            if passed:
                stop = "target"
        if stop is None and config.stall_generations is not None and stall >= config.stall_generations:
            stop = "stall"
        if stop is None and g + 1 >= config.generations:
            stop = "generations"
        if config.holdout_every is not None and (g % config.holdout_every == 0 or stop is not None):
            staged = stop == "target" and "stop_test" in stats  # then the FSA that passed is the champion
            stats["holdout"] = judge.holdout(population[c] if staged else best.genome, g if staged else best.generation)
        new = RunState(g, population, scores, rng.bit_generator.state, best, stall, state.history + [stats],
                       stop is not None, stop, contender)
        for reporter in self.reporters:
            reporter.on_generation(stats, new)
        return new

    def _finish(self, state: RunState) -> RunResult:
        """Re-test the best-so-far and the last generation's leaders on fresh scenarios.

        Evolution's fitness is a mean over a few noisy trials, so its best-so-far is biased
        towards lucky genomes; the champion is the finalist with the best confirmed fitness (with
        ``target_success`` set, the winner of a race of the finalists), or, when the staged
        stop rule ended the run, the FSA it passed.
        """
        assert state.best is not None
        order = np.argsort(self.shrunk(state.scores) if self.config.resample else self.fitness(state.scores),
                           kind="stable")
        finalists = self.judge.finalists(state, [int(i) for i in order])
        index, champion, summary, race = self.judge.champion(finalists)
        holdout = self.judge.holdout(finalists[index]) if self.config.holdout_every is not None else None
        return RunResult(
            best=champion,
            best_fitness=state.best.fitness,
            confirmation=summary,
            generations=len(state.history),
            evaluations=len(state.history) * self.config.population,
            stop_reason=state.stop_reason or "generations",
            history=state.history,
            holdout=holdout,
            race=race,
        )


def _merge(old: Score, new: Score) -> Score:
    """One genome's score over the trials of both."""
    trials = old.trials + new.trials
    return Score((old.fitness * old.trials + new.fitness * new.trials) / trials, old.successes + new.successes,
                 old.steps + new.steps, new.states, trials)
