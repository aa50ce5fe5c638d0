"""Task "stack": two objects of different shapes on the table; put one on (or into) the other.

The small object is a box, a cylinder or a bottle; the large one a box, a cylinder or an
open bag. Either may be out of the arm's reach at the start. Success: at the end one rests
on the other (symbolically: a place the support can hold; in Drake: the top object rests
on, or in, the other after settling) and the FSA ends with ``succeeded``.

Two variants make the paper's argument for reuse: ``stack`` may call the evolved
move_to_grasp FSA as a skill (``fsa:move_to_grasp.yaml``, the file shipped in
``config/fsa``: it drives until the selected object is within the grasp's reach and leaves
it standing); ``stack_flat`` has the same skills without it, so it must evolve its own way of
moving to the objects. Neither has a hand-made motion. ``stack_approach`` adds ``approach``
(the base motion relative to a detected object) and may call the evolved reach FSA
(``fsa:reach.yaml``, with which its shipped FSA was evolved and measured): every skill of the
world that stacking can use; ``stack_approach_flat`` is the same without the reach FSA.
"""

from __future__ import annotations

import math

import numpy as np

from fsa_evolve.fsa import Episode
from fsa_evolve.paths import config_dir
from fsa_evolve.runtime import fsa_skill
from fsa_evolve.tasks import Task
from fsa_evolve.tasks.manipulation import SKILLS, TABLE_X, Scenario, SymbolicWorld, Thing, WorldFactory, library

FLAT_SKILLS = ("select", "detect", "nn_move", "check_reachable", "grasp", "place", "open_gripper")
# The evolved FSA each variant may reuse, and the skills its states run: stack's moves the
# robot until the selected object is within the grasp's reach; stack_approach's is reach.
REUSED = {False: ("fsa:move_to_grasp.yaml", ("detect", "nn_move", "check_reachable")),
          True: ("fsa:reach.yaml", ("detect", "nn_move", "check_reachable", "push"))}
EDGE = (0.40, 0.80)
DEPTH = (0.05, 0.30)
LATERAL = (-0.90, 0.70)
SMALL = {"box": (0.05, 0.05, 0.08), "cylinder": (0.05, 0.05, 0.10), "bottle": (0.06, 0.06, 0.18)}
LARGE = {"box": (0.10, 0.10, 0.06), "cylinder": (0.11, 0.11, 0.06), "bag": (0.14, 0.14, 0.10)}
GRASP_SPOT = (0.60, -0.15)  # a base-frame spot the arm grasps and places from easily: the shaping target


def make_scenario(rng: np.random.Generator) -> Scenario:
    e = EDGE[0] + (EDGE[1] - EDGE[0]) * rng.random()
    small_kind = tuple(SMALL)[int(rng.integers(len(SMALL)))]
    large_kind = tuple(LARGE)[int(rng.integers(len(LARGE)))]
    while True:
        u = DEPTH[0] + (DEPTH[1] - DEPTH[0]) * rng.random(2)
        y = LATERAL[0] + (LATERAL[1] - LATERAL[0]) * rng.random(2)
        if abs(y[0] - y[1]) >= 0.25:
            break
    small = Thing("small", small_kind, *SMALL[small_kind], x=TABLE_X + u[0], y=y[0], mass=0.2)
    large = Thing("large", large_kind, *LARGE[large_kind], x=TABLE_X + u[1], y=y[1],
                  mass=0.4 if large_kind == "bag" else 1.5)
    return Scenario(robot=(TABLE_X - e, 0.0), things=(small, large))


def score(world: SymbolicWorld, episode: Episode) -> tuple[float, bool]:
    """0 for a clean stack (plus 0.05 per collision with the table); 0.8 for a stack not
    reported; 2 for a false claim or a small object knocked off the table; holding it, 1 to
    1.2 by how far the large object is from an easy placing spot; else 1.3 to 1.8 by how far
    the small one is from an easy grasping spot."""
    if world.stacked is not None:
        if episode.outcome == "succeeded":
            return 0.05 * min(world.collisions, 4), True
        return 0.8, False
    if episode.outcome == "succeeded" or "small" in world.fallen:
        return 2.0, False
    if world.held is not None:
        return 1.0 + 0.2 * _gap(world, "large"), False
    return 1.3 + 0.5 * _gap(world, "small"), False


def _gap(world: SymbolicWorld, name: str) -> float:
    bx, by = world.in_base(name)
    return min(math.hypot(bx - GRASP_SPOT[0], by - GRASP_SPOT[1]) / 1.5, 1.0)


# What differs from fsa_evolve.config's defaults. 20 scenarios per evaluation: with 10, an FSA
# that fails one stack in ten often scored a clean 0 and the GA latched on to such luck (10
# seeds: 82-96 % on 200 scenarios); 20 halves that noise. A run ends only when its stop test
# is sure of 95 %. 80 steps fit two pick-and-places with retries: with 40, a place that fails
# twice runs out of steps (19 of 20 untuned seeds at 95 %); 80 gives 20 of 20, 120 no more
# at 1.6 times the cost (docs/results.md).
DEFAULTS = {"trials": 20, "budget": 80, "target_fitness": 0.03, "target_success": 0.95}
# With approach, 4-state loops stack 95 to 99 % in 40 steps and the GA finds them within tens
# of generations; 0.015 asks for at most one failure in 100 scenarios before the stop test, and
# the stop test for 98 % (docs/results.md measures these settings on untuned seeds).
APPROACH_DEFAULTS = {**DEFAULTS, "budget": 40, "target_fitness": 0.015, "target_success": 0.98}


def make_task(reuse: bool = True, approach: bool = False) -> Task:
    skills = library(FLAT_SKILLS + (("approach",) if approach else ()))
    reused, inner = REUSED[approach]
    if reuse:
        skills = type(skills).of([*skills.skills.values(), fsa_skill(reused, library(inner))])
    return Task(
        name="stack" + ("_approach" if approach else "") + ("" if reuse else "_flat"),
        description=("stack one of two objects on the other" + (", with the hand-made approach" if approach else "")
                     + (f", with the evolved FSA {reused[4:]} as a skill" if reuse
                        else ", without reusing an evolved FSA")),
        library=skills,
        make_world=WorldFactory(make_scenario, calibration=config_dir("calibration", "stack.yaml")),
        score=score,
        defaults=APPROACH_DEFAULTS if approach else DEFAULTS,
        world_skills=library(SKILLS),
    )
