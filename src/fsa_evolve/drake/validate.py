"""Validation: run an FSA on randomised scenarios in Drake, beside the symbolic run.

Two Drake worlds (``WORLDS``):

- ``continuous`` (the default): a trial is one contact simulation from its first skill to
  its last, the simulated PR2 of ``fsa_evolve.drake.robot_sim`` driven in-process through
  the ``Robot`` protocol by the robot's own skills (``fsa_evolve.drake.robot_skills``), the
  same decisions the ROS backend takes from the robot's topics. Objects stay where the
  physics leaves them (moved, knocked over, dropped, off the table), the arm starts each
  skill where the last one left it, and the referee of the simulated robot, at rest after
  the last skill, decides the task's score. Through ROS the same run differs only by the
  transport (and by the wall time that passes while a skill plans).
- ``episodic``: each push, grasp and place is a contact simulation of its own, built afresh
  with every object standing upright where the world last put it (``DrakeWorld``); what a
  skill does to the world outlives it only as the objects' positions. With ``odds``
  "symbolic" its skills first draw the symbolic world's odds.

Trial ``k`` draws its scenario from ``(seed, Stream.VALIDATE, k, 0)`` and its robot's random
events (detection misses and noise, aborted and noisy base motions) from
``(seed, Stream.VALIDATE, k, 1)``, as the symbolic run of the trial does; IK restarts in
Drake draw from ``(seed, Stream.VALIDATE, k, 2)``. A trial's result depends on nothing else,
so any number of workers gives the same report.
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
from fsa_evolve.runtime import PREFIX, Observer, Plan, Step, compile_fsa
from fsa_evolve.skills import Skill, SkillLibrary
from fsa_evolve.tasks import Task, TaskRef, as_task, task_ref
from fsa_evolve.tasks.manipulation import SKILLS, WorldFactory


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


ROBOT_SKILLS = SKILLS  # the skills a robot has (``RobotWorld`` answers their questions): the manipulation ones
WORLDS = ("continuous", "episodic")


def robot_skills_of(task: Task, source: str = "--task") -> None:
    """Refuse a task with a skill the robot does not have (every skill but ``fsa:`` ones, which
    run the robot's skills)."""
    unknown = sorted(name for name in task.all_skills.skills if not name.startswith(PREFIX)
                     and name not in ROBOT_SKILLS)
    if unknown:
        raise InputError(source, f"task '{task.name}' has skill {unknown[0]!r}, which the simulated robot does "
                                 f"not have (it has {', '.join(ROBOT_SKILLS)}); validate it with --world episodic")


class _Clips(Observer):
    """Cuts the recorded simulation into one clip and strip per skill a robot runs."""

    def __init__(self, sim: Any, recorder: Any, folder: Path) -> None:
        self.sim, self.recorder, self.folder, self.count = sim, recorder, folder, 0

    def stepped(self, step: Step) -> None:
        if step.skill.startswith(PREFIX):  # its inner steps have their clips
            return
        self.count += 1
        self.recorder.cut(self.sim, self.folder / f"step{self.count:02d}_{step.skill}",
                          f"step {self.count}: {step.where} ({step.skill}) {step.outcome}")


@dataclass(frozen=True)
class ValidationTrial:
    """One scenario, run symbolically and in Drake. Picklable, for process pools."""

    task: TaskRef
    fsa: SkillFsa | Plan  # a plan: a file's FSA with the files its fsa: states run
    seed: int
    budget: int
    record: str | None = None  # a folder for the pictures of this trial's Drake run
    odds: str = "symbolic"  # episodic world: "symbolic": Drake skills first draw the symbolic odds; "none"
    world: str = "continuous"  # see WORLDS

    def __call__(self, k: int) -> dict[str, Any]:
        started = time.perf_counter()
        task = as_task(self.task)
        make = factory(task)
        scenario = make.make_scenario(make_rng(self.seed, Stream.VALIDATE, k, 0))
        symbolic = make.symbolic(scenario)
        episode = compile_fsa(self.fsa, task.all_skills).run(
            symbolic, rng=make_rng(self.seed, Stream.VALIDATE, k, 1), budget=self.budget)
        sym = _episode(symbolic, episode, task.score(symbolic, episode))
        folder = None if self.record is None else Path(self.record) / f"trial{k:03d}"
        drk = self._continuous(task, make, scenario, k, folder) if self.world == "continuous" \
            else self._episodic(task, make, scenario, k, folder)
        if folder is not None:
            clips = clips_in(folder)
            if clips and meshcat_allowed():
                write_replay(clips, folder / "replay.html",
                             title=f"trial {k}: {drk['outcome']} after {drk['steps']} step(s)")
        return {"trial": k, "robot": list(scenario.robot),
                "objects": {t.name: [t.kind, round(t.x, 4), round(t.y, 4)] for t in scenario.things},
                "symbolic": sym, "drake": drk, "wall_seconds": time.perf_counter() - started}

    def _episodic(self, task: Task, make: WorldFactory, scenario: Any, k: int, folder: Path | None
                  ) -> dict[str, Any]:
        drake = DrakeWorld(scenario, make.config, ik_rng=make_rng(self.seed, Stream.VALIDATE, k, 2),
                           record=folder, odds=self.odds == "symbolic")
        episode = compile_fsa(self.fsa, drake_library(task)).run(
            drake, rng=make_rng(self.seed, Stream.VALIDATE, k, 1), budget=self.budget)
        return {**_episode(drake, episode, task.score(drake, episode)), "physics": drake.events}

    def _continuous(self, task: Task, make: WorldFactory, scenario: Any, k: int, folder: Path | None
                    ) -> dict[str, Any]:
        from fsa_evolve.drake.robot_sim import RobotSim, SimRecorder, truth_world
        from fsa_evolve.drake.robot_skills import DirectRobot, RobotWorld

        sim = RobotSim(scenario, make.config, make_rng(self.seed, Stream.VALIDATE, k, 1))
        robot = DirectRobot(sim)
        world = RobotWorld(robot, [t.name for t in scenario.things], make_rng(self.seed, Stream.VALIDATE, k, 2),
                           effort=float(robot.p["gripper_effort"]))
        observer = None
        if folder is not None:
            folder.mkdir(parents=True, exist_ok=True)
            recorder = SimRecorder()
            sim.record(recorder)
            observer = _Clips(sim, recorder, folder)
        # The skills draw from the skill server's stream, as through ROS (the robot's skills
        # draw nothing: the robot's randomness is the simulation's).
        episode = compile_fsa(self.fsa, drake_library(task)).run(
            world, rng=make_rng(self.seed, Stream.SKILL_SERVER, 1), budget=self.budget, observer=observer)
        robot.settle()
        referee = sim.referee()
        truth = truth_world(scenario, make.config, referee)
        return {**_episode(truth, episode, task.score(truth, episode)), "physics": list(world.events),
                "referee": referee}


ODDS = ("symbolic", "none")


def validate(task: TaskRef, fsa: SkillFsa | Plan, *, trials: int, seed: int, budget: int, executor: Executor,
             record: str | Path | None = None, record_trials: int = 1,
             progress: Callable[[int, int], None] | None = None, odds: str = "symbolic",
             world: str = "continuous") -> dict[str, Any]:
    """Run ``trials`` scenarios on both backends; return the report (see ``summarise_validation``).
    ``world``: one of ``WORLDS``; ``odds`` (episodic world): "symbolic" (Drake skills first draw
    the symbolic world's odds) or "none"."""
    if odds not in ODDS:
        raise InputError("--odds", f"{odds!r} is not one of {', '.join(ODDS)}")
    if world not in WORLDS:
        raise InputError("--world", f"{world!r} is not one of {', '.join(WORLDS)}")
    task = as_task(task)
    factory(task)
    if world == "continuous":
        robot_skills_of(task)
    ref = task_ref(task)
    started = time.perf_counter()
    results: list[dict[str, Any]] = []
    if record is not None:  # the recorded trials run here, first; the rest go to the pool
        recorder = ValidationTrial(ref, fsa, seed, budget, str(record), odds, world)
        for k in range(min(record_trials, trials)):
            results.append(recorder(k))
    job = ValidationTrial(ref, fsa, seed, budget, odds=odds, world=world)
    for result in stream(executor, job, list(range(len(results), trials))):
        results.append(result)
        if progress is not None:
            progress(len(results), trials)
    report = summarise_validation(results)
    report.update(task=task.name, seed=seed, budget=budget, world=world,
                  **({"odds": odds} if world == "episodic" else {}), workers=executor.workers,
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
