"""Task "reach", the paper's moving to grasp: get an object on the table within the arm's reach,
and push it.

The object stands on the table at most 1.5 m from the robot and never behind it, often out
of reach although close. The robot starts facing the table, 0.4 to 0.9 m from its edge. It
succeeds when it pushes the object at least 5 cm (in Drake: as measured on the object after
a contact simulation) and then ends its FSA with ``succeeded``.
"""

from __future__ import annotations

import math

import numpy as np

from fsa_evolve.fsa import Episode
from fsa_evolve.paths import config_dir
from fsa_evolve.tasks import Task
from fsa_evolve.tasks.manipulation import SKILLS as WORLD_SKILLS, TABLE_X, Scenario, SymbolicWorld, WorldFactory, \
    box, library

SKILLS = ("detect", "nn_move", "check_reachable", "push")  # the net is the only way to move
EDGE = (0.40, 0.90)  # the robot's distance to the table's edge at the start
DEPTH = (0.05, 0.35)  # the object's centre behind the edge
RANGE = 1.5  # the object's greatest distance from the robot
SWEET = (0.65, -0.15)  # a base-frame spot the arm pushes from easily: the shaping target


def make_scenario(rng: np.random.Generator) -> Scenario:
    e = EDGE[0] + (EDGE[1] - EDGE[0]) * rng.random()
    u = DEPTH[0] + (DEPTH[1] - DEPTH[0]) * rng.random()
    reach_y = math.sqrt(RANGE**2 - (e + u) ** 2)
    y = reach_y * (2 * rng.random() - 1)
    return Scenario(robot=(TABLE_X - e, 0.0), things=(box("object", TABLE_X + u, y),))


def score(world: SymbolicWorld, episode: Episode) -> tuple[float, bool]:
    """0 for a clean push (plus 0.05 per collision with the table on the way); 0.8 for a push
    not reported; 2 for a false claim; else 1 + the object's distance from an easy push spot."""
    if world.pushed:
        if episode.outcome == "succeeded":
            return 0.05 * min(world.collisions, 4), True
        return 0.8, False
    if episode.outcome == "succeeded":
        return 2.0, False
    bx, by = world.in_base("object")
    return 1.0 + min(math.hypot(bx - SWEET[0], by - SWEET[1]) / RANGE, 1.0), False


# What differs from fsa_evolve.config's defaults: 20 scenarios per evaluation, and a run that
# ends only when its stop test is sure of 95 % (the settings that did best on untuned seeds;
# docs/results.md measures them).
DEFAULTS = {"trials": 20, "target_fitness": 0.04, "target_success": 0.95}


def make_task() -> Task:
    return Task(
        name="reach",
        description="bring an object on the table within the arm's reach (it may be 1.5 m away) and push it",
        library=library(SKILLS),
        make_world=WorldFactory(make_scenario, calibration=config_dir("calibration", "reach.yaml")),
        score=score,
        defaults=DEFAULTS,
        world_skills=library(WORLD_SKILLS),
    )
