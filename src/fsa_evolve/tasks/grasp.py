"""The first symbolic task: detect an object on a table, bring the gripper to it, grasp, check.

A fair model of the original grasp world. Detection misses, moves fail or overshoot,
a grasp works 6 times in 10 when the gripper is on the object and its aperture fits,
may knock the object away, and sometimes reports success with an empty hand. A good
FSA therefore needs loops (retry, re-detect, re-align) and branches (check the grasp).
"""

from __future__ import annotations

import math

import numpy as np

from fsa_evolve.fsa import Episode
from fsa_evolve.skills import Blackboard, ParamSpec, Skill, SkillLibrary, SkillSpec
from fsa_evolve.tasks import Task

P_DETECT = 0.85
P_MOVE = 0.85
MOVE_NOISE = 0.04  # standard deviation per axis, as a fraction of the distance moved
P_GRASP = 0.6
GRASP_REACH = 0.012  # metres between gripper and object centre for a grasp to close on it
FIT_MIN, FIT_MAX = 0.005, 0.07  # the aperture must exceed the width by this much, at most that
P_KNOCK = 0.3
P_FALSE_SUCCESS = 0.1
WIDTHS = (0.03, 0.08)
RADII = (0.10, 0.45)


class GraspWorld:
    __slots__ = ("gx", "gy", "ox", "oy", "width", "holding")

    def __init__(self, ox: float, oy: float, width: float) -> None:
        self.gx = 0.0
        self.gy = 0.0
        self.ox = ox
        self.oy = oy
        self.width = width
        self.holding = False

    def distance(self) -> float:
        return math.hypot(self.ox - self.gx, self.oy - self.gy)


def make_world(rng: np.random.Generator) -> GraspWorld:
    r = RADII[0] + (RADII[1] - RADII[0]) * rng.random()
    a = math.pi * (rng.random() - 0.5)  # in front of the robot, never behind it
    width = WIDTHS[0] + (WIDTHS[1] - WIDTHS[0]) * rng.random()
    return GraspWorld(r * math.cos(a), r * math.sin(a), width)


def detect(values: tuple[float, ...], w: GraspWorld, bb: Blackboard, rng: np.random.Generator) -> str:
    if w.holding or rng.random() >= P_DETECT:
        return "failed"
    bb["object"] = (w.ox + 0.003 * rng.normal(), w.oy + 0.003 * rng.normal())
    bb["width"] = w.width + 0.002 * rng.normal()
    return "succeeded"


def move_gripper(values: tuple[float, ...], w: GraspWorld, bb: Blackboard, rng: np.random.Generator) -> str:
    target = bb.get("object")
    if target is None or rng.random() >= P_MOVE:
        return "failed"
    (fraction,) = values
    dx = fraction * (target[0] - w.gx)
    dy = fraction * (target[1] - w.gy)
    spread = MOVE_NOISE * math.hypot(dx, dy)
    w.gx += dx + spread * rng.normal()
    w.gy += dy + spread * rng.normal()
    if w.holding:
        w.ox, w.oy = w.gx, w.gy
    return "succeeded"


def check_aligned(values: tuple[float, ...], w: GraspWorld, bb: Blackboard, rng: np.random.Generator) -> str:
    target = bb.get("object")
    if target is None:
        return "misaligned"
    (tolerance,) = values
    close = math.hypot(target[0] - w.gx, target[1] - w.gy) <= tolerance
    return "aligned" if close else "misaligned"


def grasp(values: tuple[float, ...], w: GraspWorld, bb: Blackboard, rng: np.random.Generator) -> str:
    if w.holding:
        return "succeeded"
    (aperture,) = values
    fits = w.width + FIT_MIN <= aperture <= w.width + FIT_MAX
    if fits and w.distance() <= GRASP_REACH and rng.random() < P_GRASP:
        w.holding = True
        return "succeeded"
    if aperture >= w.width and w.distance() <= 2 * GRASP_REACH and rng.random() < P_KNOCK:
        w.ox += 0.02 * rng.normal()
        w.oy += 0.02 * rng.normal()
    return "succeeded" if rng.random() < P_FALSE_SUCCESS else "failed"


def check_grasp(values: tuple[float, ...], w: GraspWorld, bb: Blackboard, rng: np.random.Generator) -> str:
    return "holding" if w.holding else "empty"


SPECS = (
    SkillSpec("detect", ("succeeded", "failed"),
              doc="Look for the object; on success write its position and width to the blackboard."),
    SkillSpec("move_gripper", ("succeeded", "failed"),
              (ParamSpec("fraction", 0.2, 1.2, doc="share of the way to the detected object"),),
              doc="Move the gripper towards the detected object; fails without a detection."),
    SkillSpec("check_aligned", ("aligned", "misaligned"),
              (ParamSpec("tolerance", 0.002, 0.05, "m", "largest gripper-object gap called aligned"),),
              doc="Compare the gripper position with the detected object position."),
    SkillSpec("grasp", ("succeeded", "failed"),
              (ParamSpec("aperture", 0.02, 0.14, "m", "finger opening before closing"),),
              doc="Close the gripper; may knock the object and may misreport success."),
    SkillSpec("check_grasp", ("holding", "empty"), doc="Feel whether the gripper holds the object."),
)
_RUN = {"detect": detect, "move_gripper": move_gripper, "check_aligned": check_aligned,
        "grasp": grasp, "check_grasp": check_grasp}


def score(world: GraspWorld, episode: Episode) -> tuple[float, bool]:
    """0 for a clean success; 0.8 holding but not saying so; 2 for a false claim; else 1 + gap.

    Every unsuccessful episode costs at least 0.8, so a mean fitness of f means at most
    f / 0.8 of the episodes failed: the target fitness bounds the failure rate.
    """
    if world.holding:
        return (0.0, True) if episode.outcome == "succeeded" else (0.8, False)
    if episode.outcome == "succeeded":
        return 2.0, False
    return 1.0 + min(world.distance() / RADII[1], 1.0), False


def make_task() -> Task:
    library = SkillLibrary.of(Skill(spec, _RUN[spec.name]) for spec in SPECS)
    return Task(
        name="grasp",
        description="find an object on the table, align the gripper, grasp it and check the grasp",
        library=library,
        make_world=make_world,
        score=score,
        defaults={"target_fitness": 0.04, "target_success": 0.95},  # what differs from fsa_evolve.config's
    )
