"""Validation: run an FSA with Drake-backed skills on randomised scenarios, beside the symbolic run.

Trial ``k`` draws its scenario from ``(seed, Stream.VALIDATE, k, 0)`` and its skills' random
events from ``(seed, Stream.VALIDATE, k, 1)`` on both backends, so the two runs of a trial
start alike and see the same detection noise and aborted motions until their physics
differ; IK restarts in Drake draw from ``(seed, Stream.VALIDATE, k, 2)``. A trial's result
depends on nothing else, so any number of workers gives the same report.
"""

from __future__ import annotations

import time
from collections import Counter
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Sequence

from fsa_evolve.drake.replay import clips_in, meshcat_allowed, write_replay
from fsa_evolve.drake.world import DrakeWorld
from fsa_evolve.errors import InputError
from fsa_evolve.evaluation import wilson_interval
from fsa_evolve.executors import Executor, stream
from fsa_evolve.streams import Stream, make_rng
from fsa_evolve.fsa import Episode, SkillFsa
from fsa_evolve.runtime import Plan, compile_fsa
from fsa_evolve.skills import Skill, SkillLibrary
from fsa_evolve.tasks import Task, TaskRef, as_task, task_ref
from fsa_evolve.tasks.manipulation import SymbolicWorld, WorldFactory


def drake_library(task: Task) -> SkillLibrary:
    """The task's skills bound to Drake physics: the same specs, hence the same FSA files."""
    return SkillLibrary.of(Skill(skill.spec, skill.run, "drake") for skill in task.all_skills.skills.values())


def factory(task: Task, source: str = "--task") -> WorldFactory:
    if not isinstance(task.make_world, WorldFactory):
        raise InputError(source, f"task '{task.name}' has no Drake backend; the manipulation tasks have one")
    return task.make_world


def _episode(world: Any, episode: Episode, score: tuple[float, bool]) -> dict[str, Any]:
    return {"outcome": episode.outcome, "success": bool(score[1]), "fitness": float(score[0]),
            "steps": episode.steps, "trace": [f"{state}:{outcome}" for state, outcome in episode.trace],
            "collisions": world.collisions}


@dataclass(frozen=True)
class ValidationTrial:
    """One scenario, run symbolically and in Drake. Picklable, for process pools."""

    task: TaskRef
    fsa: SkillFsa | Plan  # a plan: a file's FSA with the files its fsa: states run
    seed: int
    budget: int
    record: str | None = None  # a folder for the pictures of this trial's Drake run
    odds: str = "symbolic"  # "symbolic": Drake skills first draw the symbolic odds; "none": physics alone

    def __call__(self, k: int) -> dict[str, Any]:
        started = time.perf_counter()
        task = as_task(self.task)
        make = factory(task)
        scenario = make.make_scenario(make_rng(self.seed, Stream.VALIDATE, k, 0))
        symbolic = SymbolicWorld(scenario, make.config, make.rmap)
        episode = compile_fsa(self.fsa, task.all_skills).run(
            symbolic, rng=make_rng(self.seed, Stream.VALIDATE, k, 1), budget=self.budget)
        sym = _episode(symbolic, episode, task.score(symbolic, episode))
        drake = DrakeWorld(scenario, make.config, ik_rng=make_rng(self.seed, Stream.VALIDATE, k, 2),
                           record=None if self.record is None else Path(self.record) / f"trial{k:03d}",
                           odds=self.odds == "symbolic")
        episode = compile_fsa(self.fsa, drake_library(task)).run(
            drake, rng=make_rng(self.seed, Stream.VALIDATE, k, 1), budget=self.budget)
        drk = {**_episode(drake, episode, task.score(drake, episode)), "physics": drake.events}
        if self.record is not None:
            folder = Path(self.record) / f"trial{k:03d}"
            clips = clips_in(folder)
            if clips and meshcat_allowed():
                write_replay(clips, folder / "replay.html",
                             title=f"trial {k}: {drk['outcome']} after {drk['steps']} step(s)")
        return {"trial": k, "robot": list(scenario.robot),
                "objects": {t.name: [t.kind, round(t.x, 4), round(t.y, 4)] for t in scenario.things},
                "symbolic": sym, "drake": drk, "wall_seconds": time.perf_counter() - started}


ODDS = ("symbolic", "none")


def validate(task: TaskRef, fsa: SkillFsa | Plan, *, trials: int, seed: int, budget: int, executor: Executor,
             record: str | Path | None = None, record_trials: int = 1,
             progress: Callable[[int, int], None] | None = None, odds: str = "symbolic") -> dict[str, Any]:
    """Run ``trials`` scenarios on both backends; return the report (see ``summarise_validation``).
    ``odds``: "symbolic" (Drake skills first draw the symbolic world's odds) or "none"."""
    if odds not in ODDS:
        raise InputError("--odds", f"{odds!r} is not one of {', '.join(ODDS)}")
    task = as_task(task)
    factory(task)
    ref = task_ref(task)
    started = time.perf_counter()
    results: list[dict[str, Any]] = []
    if record is not None:  # the recorded trials run here, first; the rest go to the pool
        recorder = ValidationTrial(ref, fsa, seed, budget, str(record), odds)
        for k in range(min(record_trials, trials)):
            results.append(recorder(k))
    job = ValidationTrial(ref, fsa, seed, budget, odds=odds)
    for result in stream(executor, job, list(range(len(results), trials))):
        results.append(result)
        if progress is not None:
            progress(len(results), trials)
    report = summarise_validation(results)
    report.update(task=task.name, seed=seed, budget=budget, odds=odds, workers=executor.workers,
                  wall_seconds=round(time.perf_counter() - started, 2))
    return report


def summarise_validation(results: Sequence[dict[str, Any]]) -> dict[str, Any]:
    n = len(results)
    report: dict[str, Any] = {"trials": n}
    for backend, prefix in (("drake", ""), ("symbolic", "symbolic_")):
        successes = sum(r[backend]["success"] for r in results)
        report[f"{prefix}successes"] = successes
        report[f"{prefix}success_rate"] = successes / n if n else 0.0
        report[f"{prefix}success_rate_ci95"] = list(wilson_interval(successes, n))
        report[f"{prefix}outcomes"] = dict(sorted(Counter(r[backend]["outcome"] for r in results).items()))
        report[f"{prefix}mean_steps"] = sum(r[backend]["steps"] for r in results) / n if n else 0.0
    report["disagreements"] = [
        {"trial": r["trial"], "robot": r["robot"], "objects": r["objects"],
         "symbolic": r["symbolic"]["success"], "drake": r["drake"]["success"],
         "symbolic_trace": r["symbolic"]["trace"], "drake_trace": r["drake"]["trace"],
         "drake_physics": r["drake"]["physics"]}
        for r in results if r["symbolic"]["success"] != r["drake"]["success"]]
    report["per_trial"] = [{"trial": r["trial"], "robot": r["robot"], "objects": r["objects"],
                            "symbolic": r["symbolic"]["success"], "drake": r["drake"]["success"],
                            "drake_outcome": r["drake"]["outcome"]} for r in results]
    report["trial_wall_seconds"] = sorted(round(r["wall_seconds"], 2) for r in results)
    return report
