"""Task "move_to_grasp", the paper's first experiment as it was meant: drive until the object
on the table is within the grasp's reach, and leave it standing where it was.

The scenarios are those of ``reach``: the object stands on the table at most 1.5 m from the
robot and never behind it, the robot faces the table 0.4 to 0.9 m from its edge. The skills
only look, ask whether the arm reaches, and drive (the recurrent net makes the motion). It
succeeds when the FSA ends with ``succeeded`` and, where the object really is, the grasp's
own reachability test passes (``grasp_reachable``: the path of a grasp from above, down onto
the grip and up to carrying height, in the reachability map), the object standing within
``STILL`` of where it started, nothing pushed or knocked over. The same test judges an FSA in
every world: symbolic, in Drake (on the referee's final poses) and through ROS.
"""

from __future__ import annotations

import math

from fsa_evolve.fsa import Episode
from fsa_evolve.reachability import ReachabilityMap, load_map
from fsa_evolve.tasks import Task
from fsa_evolve.tasks.manipulation import SKILLS as WORLD_SKILLS, WorldFactory, library
from fsa_evolve.tasks.manipulation.world import GRASP_APPROACH, WorldState, carry_height, grip_height
from fsa_evolve.tasks.reach import RANGE, make_scenario

SKILLS = ("detect", "nn_move", "check_reachable")  # the net is the only way to move; nothing touches the object
STILL = 0.02  # m: how far the object may have moved and still stand where it was
SWEET = (0.56, -0.20)  # the centre of the map's grasp region for the object (base frame): the shaping target

_MAP: list[ReachabilityMap] = []


def grasp_reachable(world: WorldState, name: str) -> bool:
    """The grasp's own reachability test (the symbolic grasp's path check) at where ``name``
    really is, in the shipped reachability map."""
    if not _MAP:
        _MAP.append(load_map())
    bx, by = world.in_base(name)
    grip = grip_height(world.things[name].height)
    return _MAP[0].reachable_down(bx, by, grip, max(grip + GRASP_APPROACH, carry_height(world.things[name].height)))


def undisturbed(world: WorldState, name: str) -> bool:
    """Whether ``name`` stands where it started: not pushed, held, knocked over or moved."""
    start = next(t for t in world.scenario.things if t.name == name)
    x, y = world.pos[name]
    return (not world.pushed and world.held is None and name not in world.fallen | world.toppled
            and math.hypot(x - start.x, y - start.y) <= STILL)


def score(world: WorldState, episode: Episode) -> tuple[float, bool]:
    """0 for success (plus 0.05 per collision with the table on the way); 2 for the object
    disturbed or a false claim; 0.8 for the object in reach without a claim; else 1 + its
    distance from the centre of the grasp region."""
    if not undisturbed(world, "object"):
        return 2.0, False
    reachable = grasp_reachable(world, "object")
    if episode.outcome == "succeeded":
        return (0.05 * min(world.collisions, 4), True) if reachable else (2.0, False)
    if reachable:
        return 0.8, False
    bx, by = world.in_base("object")
    return 1.0 + min(math.hypot(bx - SWEET[0], by - SWEET[1]) / RANGE, 1.0), False


# What differs from fsa_evolve.config's defaults: those of reach, whose motion problem it shares.
DEFAULTS = {"trials": 20, "target_fitness": 0.04, "target_success": 0.95}


def make_task() -> Task:
    return Task(
        name="move_to_grasp",
        description="drive until an object on the table (it may be 1.5 m away) is within the grasp's reach, "
                    "leaving it standing where it was",
        library=library(SKILLS),
        make_world=WorldFactory(make_scenario),
        score=score,
        defaults=DEFAULTS,
        world_skills=library(WORLD_SKILLS),
    )
