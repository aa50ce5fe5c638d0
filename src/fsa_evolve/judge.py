"""What a run's noisy fitness does not decide: an FSA tested on fresh scenarios.

``Judge`` holds every test of an evolution that runs an FSA on scenarios evolution never saw:
the stop test of a candidate that reaches the target fitness (a plain confirmation on
``CONFIRM_TRIALS`` scenarios, or the staged rule of ``fsa_evolve.stopping`` when the config
sets ``target_success``), the champion on the run's fixed held-out scenarios, and at the end
the choice of the champion among the finalists (each confirmed, or raced). Each draws its
scenarios from its own stream of the run's seed (``CONFIRM``, ``HOLDOUT``, ``FINAL``) and runs
its trials on the run's executor, so the verdicts, like the run, do not depend on how many
workers there are. The generational loop (``fsa_evolve.engine.Engine``) asks; it never runs
a trial itself.
"""

from __future__ import annotations

import hashlib
import json
from typing import Any, Sequence

import numpy as np

from fsa_evolve import stopping
from fsa_evolve.checkpoint import RunState, Score
from fsa_evolve.config import EvolutionConfig
from fsa_evolve.evaluation import TrialBatch, spans, summarise, wilson_interval
from fsa_evolve.executors import Executor, collect
from fsa_evolve.fsa import SkillFsa
from fsa_evolve.genome import from_data, genome_to_fsa
from fsa_evolve.streams import Stream
from fsa_evolve.tasks import TaskRef

CONFIRM_TRIALS = 100  # fresh scenarios on which a candidate champion is re-tested
FINALISTS = 5  # best-so-far and the last generation's leaders, re-tested at the end

GenomeData = dict[str, Any]


def digest(genome: GenomeData) -> str:
    """A short name of a genome's data, for telling whether it was tested before."""
    return hashlib.sha256(json.dumps(genome, sort_keys=True, separators=(",", ":")).encode()).hexdigest()[:16]


class Judge:
    """The fresh-scenario tests of one run (see the module docstring)."""

    def __init__(self, ref: TaskRef, seed: int, config: EvolutionConfig, executor: Executor) -> None:
        self.ref, self.seed, self.config, self.executor = ref, seed, config, executor
        self._holdout_memo: tuple[GenomeData, dict[str, Any]] | None = None

    # --- trials ------------------------------------------------------------------------------
    def trials(self, fsa: SkillFsa, trials: int, key: tuple[int, ...], first: int = 0) -> list:
        """``fsa`` on scenarios ``first .. first + trials - 1`` of the stream ``key``, on the executor."""
        batch = TrialBatch(self.ref, fsa, self.seed, self.config.budget, key)
        return collect(self.executor.map(batch, [(first + a, n) for a, n in spans(trials, self.executor.workers)]))

    def confirm(self, fsa: SkillFsa, trials: int, key: tuple[int, ...], first: int = 0) -> dict[str, Any]:
        """``trials`` summarised (``fsa_evolve.evaluation.summarise``)."""
        return summarise(self.trials(fsa, trials, key, first))

    # --- during the run ----------------------------------------------------------------------
    def candidate(self, history: Sequence[dict[str, Any]], population: list[GenomeData], scores: list[Score],
                  fitness: np.ndarray, rank: np.ndarray) -> int | None:
        """The genome a stop test re-tests this generation, if any: the generation's best when it
        reaches the target fitness. With the staged rule, no genome is tested twice (the best
        one not yet tested, at the target fitness, is); with resample, only genomes tried on more
        than one generation's scenarios are candidates, best ``rank`` (the shrunk estimate) first."""
        config = self.config
        if config.target_fitness is None:
            return None
        if config.target_success is None and not config.resample:
            b = int(np.argmin(fitness))
            return b if fitness[b] <= config.target_fitness else None
        tested = {row["stop_test"].get("genome") for row in history if "stop_test" in row}
        for i in np.argsort(rank, kind="stable"):
            i = int(i)
            if fitness[i] <= config.target_fitness and (not config.resample or scores[i].trials > config.trials) \
                    and (config.target_success is None or digest(population[i]) not in tested):
                return i
        return None

    def stop_test(self, state: RunState, population: list[GenomeData], c: int, size: float, g: int,
                  stats: dict[str, Any]) -> tuple[bool, GenomeData | None]:
        """Whether candidate ``c`` of generation ``g`` holds the target on fresh scenarios (a few
        noisy trials can flatter a genome), and the finalist the run keeps for its end (the
        surest of the FSAs that failed the staged rule). Adds ``confirmed`` and, with the staged
        rule, ``stop_test`` to the generation's ``stats``."""
        config = self.config
        fsa = genome_to_fsa(from_data(population[c]))
        contender = state.contender
        if config.target_success is None:
            summary = self.confirm(fsa, CONFIRM_TRIALS, (Stream.CONFIRM, g))
            confirmed = summary["mean_fitness"] + config.size_penalty * size
            passed = confirmed <= config.target_fitness
        else:
            tests = [row["stop_test"] for row in state.history if "stop_test" in row]
            test = self.staged_test(fsa, size, g, len(tests) + 1)
            stats["stop_test"] = {**test, "index": c, "genome": digest(population[c])}
            confirmed, passed = test["fitness"], test["passed"]
            if not passed and all(test["success_rate_ci95"][0] > t["success_rate_ci95"][0] for t in tests):
                contender = population[c]
        stats["confirmed"] = float(confirmed)
        return bool(passed), contender

    def staged_test(self, fsa: SkillFsa, size: float, g: int, attempt: int = 1) -> dict[str, Any]:
        """The run's ``attempt``-th test of the staged stop rule (``fsa_evolve.stopping``) on
        ``fsa``: fresh scenarios of ``(CONFIRM, g)``, the first stage being the plain rule's.
        The target fitness chose the candidate; its success rate alone decides (a task's
        fitness also charges steps, which the success target does not ask about)."""
        config = self.config
        assert config.target_success is not None
        floor = max(config.target_success - config.target_margin, 0.0)
        give_up = max(config.target_success - stopping.MARGIN, 0.0)
        level = stopping.level(attempt)
        trials: list = []
        for stage in stopping.STAGES:
            trials += self.trials(fsa, stage - len(trials), (Stream.CONFIRM, g), first=len(trials))
            summary = summarise(trials)
            k, n = summary["successes"], summary["trials"]
            fitness = summary["mean_fitness"] + config.size_penalty * size
            v = stopping.verdict(k, n, floor, level, give_up)
            passed = v == "pass"
            if v != "more":
                break
        return {"trials": n, "successes": k, "success_rate": k / n, "success_rate_ci95": list(wilson_interval(k, n)),
                "fitness": float(fitness), "floor": floor, "p_value": stopping.p_value(k, n, floor), "level": level,
                "attempt": attempt, "passed": passed}

    def holdout(self, genome: GenomeData, of_generation: int | None = None) -> dict[str, Any]:
        """A champion (the best so far, found in ``of_generation`` when given) on the run's fixed
        held-out scenarios ``(HOLDOUT, 0 .. holdout_trials - 1)``: what it really does, beside
        the noisy score that made it the best. The last answer is re-used while the champion
        stays; each call returns a dict of its own."""
        memo = self._holdout_memo
        if memo is None or memo[0] != genome:
            summary = self.confirm(genome_to_fsa(from_data(genome)), self.config.holdout_trials, (Stream.HOLDOUT,))
            memo = self._holdout_memo = (genome, {k: summary[k] for k in (
                "trials", "successes", "success_rate", "success_rate_ci95", "mean_fitness")})
        return {**memo[1], **({} if of_generation is None else {"of_generation": of_generation})}

    # --- at the end --------------------------------------------------------------------------
    def finalists(self, state: RunState, order: Sequence[int]) -> list[GenomeData]:
        """The FSAs the champion is chosen from: the one the staged rule passed, when it ended
        the run; else the best so far, the contender, and the last generation's leaders in
        ``order``, ``FINALISTS`` in all."""
        assert state.best is not None
        test = state.history[-1].get("stop_test") if state.history else None
        if state.stop_reason == "target" and test is not None:
            return [state.population[test["index"]]]
        finalists = [state.best.genome]
        if state.contender is not None and state.contender not in finalists:
            finalists.append(state.contender)
        for i in order:
            if len(finalists) == FINALISTS:
                break
            if state.population[int(i)] not in finalists:
                finalists.append(state.population[int(i)])
        return finalists

    def champion(self, finalists: list[GenomeData]
                 ) -> tuple[int, SkillFsa, dict[str, Any], list[dict[str, Any]] | None]:
        """(index, FSA, its summary, the race) of the champion among ``finalists``: with
        ``target_success`` set, the winner of their race; else the best confirmed fitness on the
        same fresh scenarios ``(FINAL, ...)``."""
        if self.config.target_success is not None and len(finalists) > 1:
            return self.race(finalists)
        scored = []
        for data in finalists:
            genome = from_data(data)
            fsa = genome_to_fsa(genome)
            summary = self.confirm(fsa, CONFIRM_TRIALS, (Stream.FINAL,))
            scored.append((summary["mean_fitness"] + self.config.size_penalty * len(genome), len(scored), fsa, summary))
        _, index, fsa, summary = min(scored, key=lambda s: (s[0], s[1]))
        return index, fsa, summary, None

    def race(self, finalists: list[GenomeData]) -> tuple[int, SkillFsa, dict[str, Any], list[dict[str, Any]]]:
        """Finalists raced on growing sets of common fresh scenarios ``(FINAL, trial)``
        (``stopping.RACE_STAGES``): after each set, the one with the best mean fitness (size
        penalty included) leads and those that succeed significantly less often than it
        (``stopping.worse``) drop out. The champion leads the survivors of the last set."""
        penalty = self.config.size_penalty
        entries = []
        for data in finalists:
            genome = from_data(data)
            entries.append({"fsa": genome_to_fsa(genome), "states": len(genome), "trials": [], "dropped_after": None})
        alive = list(range(len(entries)))

        def score(i: int) -> tuple[float, int]:
            e = entries[i]
            return sum(t.fitness for t in e["trials"]) / len(e["trials"]) + penalty * e["states"], i

        for stage in stopping.RACE_STAGES:
            for i in alive:
                done = entries[i]["trials"]
                done += self.trials(entries[i]["fsa"], stage - len(done), (Stream.FINAL,), first=len(done))
            leader = min(alive, key=score)
            lead = [t.success for t in entries[leader]["trials"]]
            for i in alive:
                if i != leader and stopping.worse(lead, [t.success for t in entries[i]["trials"]]):
                    entries[i]["dropped_after"] = stage
            alive = [i for i in alive if entries[i]["dropped_after"] is None]
            if len(alive) == 1:
                break
        index = min(alive, key=score)
        record = []
        for i, e in enumerate(entries):
            summary = summarise(e["trials"])
            record.append({"trials": summary["trials"], "successes": summary["successes"],
                           "mean_fitness": summary["mean_fitness"], "states": e["states"],
                           "dropped_after": e["dropped_after"], "champion": i == index})
        return index, entries[index]["fsa"], summarise(entries[index]["trials"]), record
