"""Open a door: find the handle, grasp it, turn it far enough to unlatch, pull hard enough.

Each door is different (handle height, latch angle, hinge stiffness) and every skill can
fail, so a good FSA retries what may fail and uses parameters that suit every door: a turn
past the stiffest latch but short of the handle's stop, a pull above the stiffest hinge.
"""

from __future__ import annotations

from dataclasses import dataclass

from fsa_evolve.api import Episode, ParamSpec, Skill, SkillLibrary, SkillSpec, Task


@dataclass
class DoorWorld:
    """One door, drawn from the episode's random numbers, and what the robot did to it."""

    handle_height: float  # m
    latch_angle: float  # degrees the handle must turn to unlatch
    stiffness: float  # N the hinge needs
    found: bool = False
    holding: bool = False
    unlatched: bool = False
    opened: bool = False

    @classmethod
    def random(cls, rng) -> "DoorWorld":
        return cls(handle_height=rng.uniform(0.8, 1.1), latch_angle=rng.uniform(30.0, 60.0),
                   stiffness=rng.uniform(20.0, 50.0))


def find_handle(values, world, blackboard, rng):
    """Look for the handle; seen nine times in ten. Puts its height on the blackboard."""
    if rng.random() < 0.9:
        world.found = True
        blackboard["handle_height"] = world.handle_height + rng.normal(0.0, 0.01)
        return "found"
    return "not_found"


def grasp_handle(values, world, blackboard, rng):
    """Close the hand on the handle with ``grip`` newtons; a weak grip slips off."""
    (grip,) = values
    if world.found and grip >= 15.0 and rng.random() < 0.9:
        world.holding = True
        return "holding"
    world.holding = False
    return "missed"


def turn_handle(values, world, blackboard, rng):
    """Turn the held handle by ``angle`` degrees; past 80 it hits its stop and the hand slips."""
    (angle,) = values
    if not world.holding:
        return "slipped"
    if angle > 80.0 or rng.random() < 0.05:
        world.holding = False
        return "slipped"
    if angle >= world.latch_angle:
        world.unlatched = True
        return "unlatched"
    return "latched"


def pull(values, world, blackboard, rng):
    """Pull with ``force`` newtons; an unlatched door opens if the force beats its hinge."""
    (force,) = values
    if world.holding and world.unlatched and force >= world.stiffness and rng.random() < 0.95:
        world.opened = True
        return "opened"
    return "stuck"


def release(values, world, blackboard, rng):
    """Let go of the handle."""
    world.holding = False
    return "done"


SKILLS = SkillLibrary.of([
    Skill(SkillSpec("find_handle", ("found", "not_found"), doc=find_handle.__doc__), find_handle),
    Skill(SkillSpec("grasp_handle", ("holding", "missed"), (ParamSpec("grip", 0.0, 40.0, "N"),),
                    doc=grasp_handle.__doc__), grasp_handle),
    Skill(SkillSpec("turn_handle", ("unlatched", "latched", "slipped"), (ParamSpec("angle", 0.0, 90.0, "deg"),),
                    doc=turn_handle.__doc__), turn_handle),
    Skill(SkillSpec("pull", ("opened", "stuck"), (ParamSpec("force", 0.0, 80.0, "N"),), doc=pull.__doc__), pull),
    Skill(SkillSpec("release", ("done",), doc=release.__doc__), release),
])


def score(world: DoorWorld, episode: Episode) -> tuple[float, bool]:
    """0 for an open door and an FSA that says so; partial credit for each stage reached."""
    if world.opened and episode.outcome == "succeeded":
        return 0.0, True
    progress = 0.2 * world.found + 0.2 * world.holding + 0.3 * world.unlatched + 0.2 * world.opened
    return 1.0 - progress, False


def make_task() -> Task:
    return Task("door", "open a door: find, grasp, turn and pull its handle", SKILLS, DoorWorld.random, score,
                defaults={"population": 60, "generations": 150, "trials": 10, "budget": 20,
                          "initial_states": 6, "target_fitness": 0.02})
