"""Calibration of the symbolic world: the skills run in the continuous Drake world over a
spread of states and parameters, each beside the symbolic world's own verdict on the same
state, so the symbolic odds can be set from what the physics did.

A sample puts the robot at a random stand relative to the task's first object (ahead 0.35
to 0.85 m, to the left -0.6 to 0.2 m; the base stops at the table) in one of the task's
scenarios, looks until it sees the objects (at most ``LOOKS`` times), and runs one skill
through the robot's own skills (``fsa_evolve.drake.robot_skills``), as validation does:

- ``push``: a distance drawn from the skill's range;
- ``grasp``: then, if it lifted the object, a look and a ``place`` on the other object.

For each attempt the record holds which of the symbolic world's checks that state passes
(``region``, from ``SymbolicWorld.checks``: ``met`` when the estimate is within
``AIM_TOLERANCE`` of the truth, the path in the reachability map, the object upright and
spanned by the gripper, for a place also a support that holds it; ``off_aim``, ``short`` or
``unmet`` otherwise),
what the physics said, and which objects ended knocked over (on the table, tilted past
``TIPPED``) or off the table. ``fsa_evolve.calibration`` turns records into odds.

A first attempt that fails and leaves its object standing is tried once more after a look
(a ``retry``: the calibrated world's odds of the same attempt in the same state). Each
attempt also records where its object stood in the robot's base frame (``at``), which gives
the calibration's ``spread``.

Sample ``i`` draws from ``(seed, Stream.CALIBRATE, i, 0)`` (the state), ``(..., 1)`` (the
robot's random events), ``(..., 2)`` (IK restarts) and ``(..., 3)`` (the skills); a held-out
sample's calibrated world from ``(..., 4)`` (first attempts) and ``(..., 5)`` (retries).
"""

from __future__ import annotations

import math
import time
from functools import partial
from dataclasses import dataclass
from typing import Any, Callable, Sequence

import numpy as np

from fsa_evolve.drake.physics import TIPPED, _tilt
from fsa_evolve.drake.robot_sim import RobotSim
from fsa_evolve.drake.robot_skills import DirectRobot, RobotWorld
from fsa_evolve.drake.validate import factory
from fsa_evolve.calibration import Calibration, from_records, held_out
from fsa_evolve.errors import InputError
from fsa_evolve.executors import Executor, stream
from fsa_evolve.runtime import PREFIX
from fsa_evolve.streams import Stream, make_rng
from fsa_evolve.tasks import Task, TaskRef, as_task, task_ref
from fsa_evolve.tasks.manipulation import (BASE_CLEARANCE, GRIPPER_MAX, RUN, SPECS, TABLE_HEIGHT, TABLE_X,
                                           CalibratedWorld, Scenario, SymbolicWorld)

LOOKS = 5  # detections tried before a sample gives up on seeing its objects
AHEAD = (0.35, 0.85)  # where the first object stands ahead of the base, metres
LEFT = (-0.60, 0.20)  # ... and to its left
SAMPLED = ("push", "grasp")  # what a sample starts with (a lifted object is then placed)


def _state(sim: RobotSim) -> dict[str, str]:
    """Each object's state: held, upright, toppled (on the table, knocked over) or fallen (off it)."""
    held = sim._in_air()
    state = {}
    for name, X in sim.poses.items():
        if name == held:
            state[name] = "held"
        elif X.translation()[2] < TABLE_HEIGHT:
            state[name] = "fallen"
        else:
            state[name] = "toppled" if _tilt(X) > TIPPED else "upright"
    return state


@dataclass(frozen=True)
class CalibrationSample:
    """One sample (see the module's docstring); picklable, for process pools."""

    task: TaskRef
    seed: int
    skill: str  # one of SAMPLED
    # With a calibration: each attempt also says how often the calibrated symbolic world,
    # given the same state and estimate, succeeds (and knocks over), over ``draws`` draws.
    calibration: Calibration | None = None
    draws: int = 100

    def __call__(self, i: int) -> dict[str, Any]:
        task = as_task(self.task)
        make = factory(task)
        rng = make_rng(self.seed, Stream.CALIBRATE, i, 0)
        base = make.make_scenario(rng)
        first = base.things[0]
        ahead = AHEAD[0] + (AHEAD[1] - AHEAD[0]) * rng.random()
        left = LEFT[0] + (LEFT[1] - LEFT[0]) * rng.random()
        robot = (min(first.x - ahead, TABLE_X - BASE_CLEARANCE), first.y - left)
        scenario = Scenario(robot=robot, things=base.things)
        sim = RobotSim(scenario, make.config, make_rng(self.seed, Stream.CALIBRATE, i, 1))
        robot_world = RobotWorld(DirectRobot(sim), [t.name for t in scenario.things],
                                 make_rng(self.seed, Stream.CALIBRATE, i, 2))
        twin = SymbolicWorld(scenario, make.config, make.rmap)  # the symbolic world's view of the same state
        skill_rng = make_rng(self.seed, Stream.CALIBRATE, i, 3)
        board: dict[str, Any] = {}
        record: dict[str, Any] = {"sample": i, "robot": [round(v, 4) for v in robot], "attempts": []}
        if not self._look(robot_world, board, skill_rng):
            record["unseen"] = True
            return record
        name = first.name
        if self.skill == "push":
            spec = SPECS["push"].params[0]
            distance = spec.lo + (spec.hi - spec.lo) * float(skill_rng.random())
            for retry in (False, True):
                if retry and not self._retry(record, sim, robot_world, board, skill_rng, twin, name):
                    break
                aim = board["objects"][name]
                region = twin.checks(name, aim, partial(twin.push_path_reachable, distance=distance))
                symbolic = self._symbolic(i, twin, lambda w, r: w.push(name, aim, distance, r), name, retry=retry)
                outcome = RUN["push"]((distance,), robot_world, board, skill_rng)
                sim.advance(60.0)
                moved = float(sim.poses[name].translation()[0] + sim.truth.rx - twin.pos[name][0])
                record["attempts"].append({"skill": "push", "object": name, "kind": first.kind,
                                           "region": region, "retry": retry, "at": _at(twin, name), "distance": round(distance, 4),
                                           "aim_error": _error(twin, name, aim), "outcome": outcome,
                                           "moved": round(moved, 4), "after": _state(sim), **symbolic})
            return record
        if first.width > GRIPPER_MAX:  # the robot's grasp refuses it without moving: nothing to measure
            record["refused"] = True
            return record
        for retry in (False, True):
            if retry and not self._retry(record, sim, robot_world, board, skill_rng, twin, name):
                return record
            aim = board["objects"][name]
            region = twin.checks(name, aim, partial(twin.grasp_path_reachable, height=first.height))
            symbolic = self._symbolic(i, twin, lambda w, r: w.grasp(name, aim, r), name, retry=retry)
            outcome = RUN["grasp"]((), robot_world, board, skill_rng)
            sim.advance(60.0)
            record["attempts"].append({"skill": "grasp", "object": name, "kind": first.kind,
                                       "region": region, "retry": retry, "at": _at(twin, name), "aim_error": _error(twin, name, aim),
                                       "outcome": outcome, "after": _state(sim), **symbolic})
            if outcome == "succeeded":
                break
        if outcome != "succeeded" or len(scenario.things) < 2:
            return record
        other = scenario.things[1]
        for retry in (False, True):
            if not self._look(robot_world, board, skill_rng) or other.name not in board["objects"]:
                record["unseen_after_grasp" if not retry else "unseen_before_retry"] = True
                return record
            _sync(twin, sim)
            twin.held = name
            aim = board["objects"][other.name]
            region = twin.checks(other.name, aim, partial(twin.place_path_reachable, name, other.name),
                                 twin.can_hold(other, first))
            symbolic = self._symbolic(i, twin, lambda w, r: w.place(other.name, aim, r), other.name, top=name,
                                      retry=retry)
            outcome = RUN["place"]((), robot_world, board, skill_rng)
            sim.advance(60.0)
            record["attempts"].append({"skill": "place", "object": other.name, "top": name, "kind": other.kind,
                                       "top_kind": first.kind, "region": region, "retry": retry,
                                       "at": _at(twin, other.name), "aim_error": _error(twin, other.name, aim), "outcome": outcome,
                                       "let_go": robot_world.held is None, "after": _state(sim), **symbolic})
            if outcome == "succeeded" or robot_world.held is None:
                break
        return record

    def _retry(self, record: dict[str, Any], sim: RobotSim, world: RobotWorld, board: dict,
               rng: np.random.Generator, twin: SymbolicWorld, name: str) -> bool:
        """After a first attempt on ``name``: whether a retry is due (it failed and left the
        object standing) and the robot, looking again, sees it; the twin then takes the truth."""
        if record["attempts"][-1]["outcome"] == "succeeded" or _state(sim)[name] != "upright":
            return False
        if not self._look(world, board, rng) or name not in board["objects"]:
            record["unseen_before_retry"] = True
            return False
        _sync(twin, sim)
        return True

    def _symbolic(self, i: int, twin: SymbolicWorld, act: Callable[[Any, np.random.Generator], str], name: str,
                  top: str | None = None, retry: bool = False) -> dict[str, Any]:
        """How often the calibrated world, from ``twin``'s state, succeeds at ``act`` and knocks
        ``name`` (for a place: the object put down, ``top``) over; nothing without a calibration.
        With ``retry`` the world knows the same attempt just failed in that state."""
        if self.calibration is None:
            return {}
        rng = make_rng(self.seed, Stream.CALIBRATE, i, 4 + retry)
        skill = "place" if top is not None else "push" if self.skill == "push" else "grasp"
        wins = knocked = 0
        for _ in range(self.draws):
            world = CalibratedWorld(twin.scenario, twin.config, twin.rmap, self.calibration)
            world.rx, world.ry, world.pos, world.held = twin.rx, twin.ry, dict(twin.pos), twin.held
            if retry:
                world.note_failure(skill, name)
            wins += act(world, rng) == "succeeded"
            knocked += (top or name) in world.toppled
        return {"symbolic_success": wins / self.draws, "symbolic_topple": knocked / self.draws}

    @staticmethod
    def _look(world: RobotWorld, board: dict, rng: np.random.Generator) -> bool:
        for _ in range(LOOKS):
            if RUN["detect"]((), world, board, rng) == "succeeded":
                return True
        return False


def _sync(twin: SymbolicWorld, sim: RobotSim) -> None:
    """The twin takes the simulation's truth: where the robot and the objects are."""
    twin.rx, twin.ry = sim.truth.rx, sim.truth.ry
    twin.pos = dict(sim.truth.pos)


def _at(twin: SymbolicWorld, name: str) -> list[float]:
    return [round(float(v), 4) for v in twin.in_base(name)]


def _error(twin: SymbolicWorld, name: str, aim: tuple[float, float]) -> float:
    bx, by = twin.in_base(name)
    return round(math.hypot(aim[0] - bx, aim[1] - by), 4)


def sampled_skills(task: Task) -> tuple[str, ...]:
    """The skills of ``SAMPLED`` that the task's FSAs can run (its own, and those its ``fsa:``
    skills call); a grasp sample also places, if the task has ``place``."""
    names = set(task.library.skills)
    for skill in task.library.skills.values():
        inner = getattr(skill.run, "library", None)
        if skill.name.startswith(PREFIX) and inner is not None:
            names |= set(inner.skills)
    return tuple(name for name in SAMPLED if name in names)


HELD_OUT = 1_000_000  # the first sample number of held-out samples: they draw streams no calibration does


def _samples(ref: TaskRef, seed: int, skills: Sequence[str], samples: int, first: int, against: Calibration | None,
             executor: Executor, progress: Callable[[int], None]) -> list[dict[str, Any]]:
    records: list[dict[str, Any]] = []
    for s, skill in enumerate(skills):
        job = CalibrationSample(ref, seed, skill, against)
        for record in stream(executor, job, list(range(first + s * samples, first + (s + 1) * samples))):
            records.append({"skill": skill, **record})
            progress(1)
    return records


def calibrate(task: TaskRef, *, samples: int, seed: int, executor: Executor, skills: Sequence[str] | None = None,
              check: int = 0, progress: Callable[[int, int], None] | None = None
              ) -> tuple[Calibration, list[dict[str, Any]]]:
    """``samples`` samples of each of ``skills`` (default ``sampled_skills``): the calibration
    they give and the records themselves. Sample numbers run on across skills, so each draws
    its own streams. With ``check``, as many held-out samples per skill (numbered from
    ``HELD_OUT``) then compare the calibrated symbolic world with the physics on their states
    (``fsa_evolve.calibration.held_out``), in the provenance's ``held_out``."""
    task = as_task(task)
    factory(task)
    skills = tuple(skills) if skills is not None else sampled_skills(task)
    unknown = sorted(set(skills) - set(SAMPLED))
    if unknown or not skills:
        raise InputError("--skills", f"{unknown[0] if unknown else 'nothing'!r}: calibration samples "
                                     f"{', '.join(SAMPLED)}")
    ref = task_ref(task)
    started = time.perf_counter()
    total, done = (samples + check) * len(skills), [0]

    def step(n: int) -> None:
        done[0] += n
        if progress is not None:
            progress(done[0], total)

    records = _samples(ref, seed, skills, samples, 0, None, executor, step)
    calibration_seconds = time.perf_counter() - started
    usable = [r for r in records if not r.get("unseen") and not r.get("refused")]
    provenance: dict[str, Any] = {
        "samples": {skill: samples for skill in skills}, "seed": seed,
        "unseen": sum(bool(r.get("unseen")) for r in records),
        "refused": sum(bool(r.get("refused")) for r in records),
        "workers": executor.workers, "wall_seconds": round(calibration_seconds, 1)}
    calibration = from_records(task.name, usable, provenance=provenance)
    if check:
        held = _samples(ref, seed, skills, check, HELD_OUT, calibration, executor, step)
        calibration.provenance["held_out"] = {
            "samples": {skill: check for skill in skills}, "first_sample": HELD_OUT,
            "wall_seconds": round(time.perf_counter() - started - calibration_seconds, 1),
            **held_out(calibration, held)}
        records += held
    return calibration, records
