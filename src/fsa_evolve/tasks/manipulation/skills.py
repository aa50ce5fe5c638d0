"""The manipulation skills, written once for any ``Physics``: their functions, their specs
(outcomes, parameters in their units) and ``library``, which binds names to both."""

from __future__ import annotations

import numpy as np

from fsa_evolve.skills import Blackboard, ParamSpec, Skill, SkillLibrary, SkillSpec
from fsa_evolve.tasks.manipulation.net import NN_HIDDEN, NN_INIT, NN_INPUTS, NN_ITERATIONS, NN_MOTION, \
    NN_OUTPUTS, NN_PARAMS, NN_RANGE, NN_WEIGHT_RANGE, NN_WEIGHTS, nn_step
from fsa_evolve.tasks.manipulation.world import Physics

def _target(bb: Blackboard, world: Physics) -> str:
    """The selected object (by default the first); while it is in the hand, the next one, so
    that after a grasp the skills turn to where the held object should go."""
    name = bb.get("target") or world.names()[0]
    if bb.get("holding") == name:
        others = [other for other in world.names() if other != name]
        if others:
            return others[0]
    return name


def _estimate(bb: Blackboard, world: Physics) -> tuple[float, float] | None:
    seen = bb.get("objects")
    return None if seen is None else seen.get(_target(bb, world))


def _moved(bb: Blackboard, dx: float, dy: float) -> None:
    """Dead reckoning: shift the estimates by the motion commanded."""
    seen = bb.get("objects")
    if seen:
        bb["objects"] = {name: (x - dx, y - dy) for name, (x, y) in seen.items()}


def detect(values: tuple[float, ...], world: Physics, bb: Blackboard, rng: np.random.Generator) -> str:
    seen = world.observe(rng)
    if seen is None or _target(bb, world) not in seen:
        return "failed"
    bb["objects"] = seen
    return "succeeded"


def select(values: tuple[float, ...], world: Physics, bb: Blackboard, rng: np.random.Generator) -> str:
    (which,) = values
    names = world.names()
    bb["target"] = names[min(int(which * len(names)), len(names) - 1)]
    return "succeeded"


MOVE_FORWARD = (-0.6, 0.6)  # robot frame: metres forward (+) or back
MOVE_LEFT = (-0.6, 0.6)
STAND_X = (0.30, 1.00)  # object frame: where the object should end up ahead of the base
STAND_Y = (-0.80, 0.60)  # ... and to its left (+) or right (-): the right arm reaches right


def _drive(world: Physics, bb: Blackboard, dx: float, dy: float, rng: np.random.Generator) -> str:
    outcome = world.move_base(dx, dy, rng)
    if outcome != "failed":
        _moved(bb, dx, dy)  # the robot believes it went where it was told
    return outcome


def move_base(values: tuple[float, ...], world: Physics, bb: Blackboard, rng: np.random.Generator) -> str:
    forward, left = values
    return _drive(world, bb, forward, left, rng)


def approach(values: tuple[float, ...], world: Physics, bb: Blackboard, rng: np.random.Generator) -> str:
    ahead, left = values
    estimate = _estimate(bb, world)
    if estimate is None:
        return "failed"
    return _drive(world, bb, estimate[0] - ahead, estimate[1] - left, rng)


def nn_move(values: tuple[float, ...], world: Physics, bb: Blackboard, rng: np.random.Generator) -> str:
    estimate = _estimate(bb, world)
    if estimate is None:
        return "failed"
    o0, o1 = nn_step(values, estimate[0] / NN_RANGE, (estimate[1] + NN_RANGE) / (2 * NN_RANGE))
    return _drive(world, bb, (2 * o0 - 1) * NN_MOTION, (2 * o1 - 1) * NN_MOTION, rng)


def check_reachable(values: tuple[float, ...], world: Physics, bb: Blackboard, rng: np.random.Generator) -> str:
    (mode,) = values
    estimate = _estimate(bb, world)
    if estimate is None:
        return "unreachable"
    kind = "push" if mode < 0.5 else "top_grasp"
    return "reachable" if world.reachable(kind, _target(bb, world), *estimate, rng) else "unreachable"


def push(values: tuple[float, ...], world: Physics, bb: Blackboard, rng: np.random.Generator) -> str:
    (distance,) = values
    estimate = _estimate(bb, world)
    if estimate is None:
        return "failed"
    name = _target(bb, world)
    outcome = world.push(name, estimate, distance, rng)
    bb["objects"] = {k: v for k, v in bb["objects"].items() if k != name}  # it has moved: look again
    return outcome


def grasp(values: tuple[float, ...], world: Physics, bb: Blackboard, rng: np.random.Generator) -> str:
    estimate = _estimate(bb, world)
    if estimate is None:
        return "failed"
    outcome = world.grasp(_target(bb, world), estimate, rng)
    if outcome == "succeeded":
        bb["holding"] = _target(bb, world)
    return outcome


def place(values: tuple[float, ...], world: Physics, bb: Blackboard, rng: np.random.Generator) -> str:
    estimate = _estimate(bb, world)
    if estimate is None:
        return "failed"
    outcome = world.place(_target(bb, world), estimate, rng)
    if world.held is None:  # placed, or dropped on the way
        bb.pop("holding", None)
    return outcome


def open_gripper(values: tuple[float, ...], world: Physics, bb: Blackboard, rng: np.random.Generator) -> str:
    world.release()
    bb.pop("holding", None)
    return "succeeded"


_MOVE_OUTCOMES = ("succeeded", "failed", "collided")
SPECS = {spec.name: spec for spec in (
    SkillSpec("detect", ("succeeded", "failed"),
              doc="Look at the table; write the objects' positions (robot frame) to the blackboard. "
                  "Fails on a miss or when the target object is not in view."),
    SkillSpec("select", ("succeeded",),
              (ParamSpec("which", 0.0, 1.0, doc="which object later skills act on, in scenario order"),),
              doc="Choose the target object of the skills that follow."),
    SkillSpec("move_base", _MOVE_OUTCOMES,
              (ParamSpec("forward", *MOVE_FORWARD, "m", "robot frame, forward"),
               ParamSpec("left", *MOVE_LEFT, "m", "robot frame, to the left")),
              doc="Drive the base by a fixed motion (holonomic, facing the table); "
                  "stops and says 'collided' at the table."),
    SkillSpec("approach", _MOVE_OUTCOMES,
              (ParamSpec("ahead", *STAND_X, "m", "where the target should end up ahead of the base"),
               ParamSpec("left", *STAND_Y, "m", "... and to the left of it (negative: right)")),
              doc="Drive the base so the target (where it was seen) ends at a chosen spot in the robot frame."),
    SkillSpec("nn_move", _MOVE_OUTCOMES,
              tuple(ParamSpec(f"w{i}", *NN_WEIGHT_RANGE, init=NN_INIT) for i in range(NN_WEIGHTS))
              + tuple(ParamSpec(f"b{i}", *NN_WEIGHT_RANGE, init=NN_INIT) for i in range(NN_PARAMS - NN_WEIGHTS)),
              doc=f"A fully recurrent net ({NN_INPUTS} inputs, {NN_HIDDEN} hidden, {NN_OUTPUTS} outputs, "
                  f"{NN_ITERATIONS} iterations) maps the target's position to a base motion."),
    SkillSpec("check_reachable", ("reachable", "unreachable"),
              (ParamSpec("mode", 0.0, 1.0, doc="below 0.5: a push; else: a grasp from above"),),
              doc="Ask IK (the map, symbolically) whether the arm reaches the target where it was seen."),
    SkillSpec("push", ("succeeded", "failed"),
              (ParamSpec("distance", 0.06, 0.20, "m", "how far to push the object forward"),),
              doc="Push the target forward with the gripper at where it was seen."),
    SkillSpec("grasp", ("succeeded", "failed"),
              doc="Grasp the target from above at where it was seen, and lift it."),
    SkillSpec("place", ("succeeded", "failed"),
              doc="Put the held object on (or into) the target, at where it was seen."),
    SkillSpec("open_gripper", ("succeeded",), doc="Open the hand; a held object drops."),
)}
RUN = {"detect": detect, "select": select, "move_base": move_base, "approach": approach, "nn_move": nn_move,
        "check_reachable": check_reachable, "push": push, "grasp": grasp, "place": place,
        "open_gripper": open_gripper}


SKILLS = tuple(SPECS)  # every skill that acts in a manipulation world, in the order of SPECS


def library(names: tuple[str, ...], backend: str = "symbolic") -> SkillLibrary:
    """The skills called ``names``; the backend is the world they are given, the name a label."""
    return SkillLibrary.of(Skill(SPECS[name], RUN[name], backend) for name in names)
