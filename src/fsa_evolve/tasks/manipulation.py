"""The manipulation world of the PR2 tasks: a base in front of a table, objects on it, one gripper.

The skills (detect, move_base, approach, nn_move, check_reachable, push, grasp, place, open_gripper,
select) are written once, against a small physics interface that two worlds implement:

- ``SymbolicWorld`` (here, pure Python): the fast simulator the GA evolves in. Which object
  positions the arm can push or grasp comes from the Drake-built reachability map;
  actions fail with configurable probabilities; base motion is noisy; the base stops at the
  table's edge and reports a collision.
- ``fsa_evolve.drake.world.DrakeWorld``: the same interface, acted out in Drake (IK on the
  robot model, contact simulation of pushes and grasps, base collision geometry).

An FSA file therefore runs unchanged on either backend. The frame of the world is the
table's: its near edge runs along ``x = TABLE_X``, the robot keeps facing it (the base moves
holonomically and never turns; the map and the Drake scenes assume a table square to it).

What the robot knows lives on the blackboard: ``detect`` writes noisy estimates of the
objects in the robot's frame, and base motions update them by dead reckoning (by the
motion commanded, not the one that happened), so estimates go stale and a good FSA
re-detects. The physics acts on the true poses.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Protocol

import numpy as np

from fsa_evolve.reachability import ReachabilityMap, load_map
from fsa_evolve.skills import Blackboard, ParamSpec, Skill, SkillLibrary, SkillSpec

TABLE_X = 0.40  # the table's near edge, world frame (where the Drake map put it)
TABLE_DEPTH = 1.2
TABLE_HALF_WIDTH = 2.0
TABLE_HEIGHT = 0.75
# The base meets the table when its origin comes closer than this to the edge: the base rolls
# under the table top, the torso column stops it. Measured on the Drake model (a test checks).
BASE_CLEARANCE = 0.04
AIM_TOLERANCE = 0.02  # metres between an estimate and the truth beyond which a push or grasp misses
PUSH_BACKOFF = 0.04  # a push starts with the tool this far behind its contact pose (as in Drake)
GRIPPER_MAX = 0.08  # the widest object the gripper closes on
KINDS = ("box", "cylinder", "bottle", "bag")
# The heights of a grasp and a place, shared by both backends (tool heights above the floor):
GRIP_DEPTH = 0.025  # the fingertips close this far below the top of what they hold
GRASP_APPROACH = 0.10  # a grasp comes down onto the object from this far above its grip
CARRY_MARGIN = 0.06  # carried, the fingertips ride this far above the height of the object's top at rest
BAG_WALL = 0.006  # a bag's walls and floor are this thick


def grip_height(top_height: float, table_height: float = TABLE_HEIGHT) -> float:
    """The fingertips around an object standing on the table."""
    return table_height + top_height - GRIP_DEPTH


def carry_height(top_height: float, bottom_height: float = 0.0, table_height: float = TABLE_HEIGHT) -> float:
    """The fingertips while carrying an object of ``top_height`` over one of ``bottom_height``
    (0: over the table): its bottom 8.5 cm clear of it."""
    return table_height + bottom_height + top_height + CARRY_MARGIN


def release_height(top_height: float, bottom_kind: str, bottom_height: float,
                   table_height: float = TABLE_HEIGHT, wall: float = BAG_WALL) -> float:
    """The fingertips when they let go: the object 5 mm above where it will rest, on the other
    object or 1 cm above a bag's floor."""
    rest = table_height + (wall + 0.01 if bottom_kind == "bag" else bottom_height)
    return rest + top_height - GRIP_DEPTH + 0.005


@dataclass(frozen=True)
class WorldConfig:
    """Probabilities and noise of the symbolic world (the original used 0.6 for moves and grasps)."""

    p_move: float = 0.6  # a base motion is carried out (else aborted where it starts)
    p_grasp: float = 0.6  # a reachable, well-aimed grasp closes on the object
    p_place: float = 0.8
    p_push: float = 0.9
    p_detect: float = 0.85
    detect_noise: float = 0.005  # metres, standard deviation per axis
    move_noise: float = 0.02  # metres per metre moved, standard deviation per axis


@dataclass(frozen=True)
class Thing:
    """An object on the table: kind, size (depth along x, width, height) and where it stands."""

    name: str
    kind: str
    depth: float
    width: float
    height: float
    x: float
    y: float
    mass: float = 0.3


@dataclass(frozen=True)
class Scenario:
    """The start of an episode: where the robot stands and what is on the table (world frame)."""

    robot: tuple[float, float]
    things: tuple[Thing, ...]


class Physics(Protocol):
    """What the skills ask of a world; ``SymbolicWorld`` and ``DrakeWorld`` answer it."""

    scenario: Scenario
    held: str | None  # the object in the hand, if any

    def names(self) -> tuple[str, ...]: ...
    def move_base(self, dx: float, dy: float, rng: np.random.Generator) -> str: ...
    def observe(self, rng: np.random.Generator) -> dict[str, tuple[float, float]] | None: ...
    def reachable(self, mode: str, name: str, bx: float, by: float, rng: np.random.Generator) -> bool: ...
    def push(self, name: str, aim: tuple[float, float], distance: float, rng: np.random.Generator) -> str: ...
    def grasp(self, name: str, aim: tuple[float, float], rng: np.random.Generator) -> str: ...
    def place(self, name: str, aim: tuple[float, float], rng: np.random.Generator) -> str: ...
    def release(self) -> None: ...


class WorldState:
    """The mutable truth both backends keep: robot, object poses, what is held, what happened."""

    def __init__(self, scenario: Scenario, config: WorldConfig) -> None:
        self.scenario = scenario
        self.config = config
        self.rx, self.ry = scenario.robot
        self.things = {t.name: t for t in scenario.things}
        self.pos = {t.name: (t.x, t.y) for t in scenario.things}
        self.held: str | None = None
        self.pushed = False
        self.fallen: set[str] = set()
        self.stacked: tuple[str, str] | None = None  # (top, bottom)
        self.collisions = 0
        # The symbolic world's odds of a push, grasp or place (the config's p_push, p_grasp,
        # p_place): drawn on both backends, so the random streams stay aligned; with False the
        # draw is made and ignored, and physics alone decides (a Drake world's "--odds none").
        self.odds = True

    def lucky(self, p: float, rng: np.random.Generator) -> bool:
        """Whether the config's odds ``p`` let this attempt go on (always, with odds off)."""
        return rng.random() < p or not self.odds

    def names(self) -> tuple[str, ...]:
        return tuple(self.things)

    def in_base(self, name: str) -> tuple[float, float]:
        x, y = self.pos[name]
        return x - self.rx, y - self.ry

    def on_table(self, x: float, y: float) -> bool:
        return TABLE_X <= x <= TABLE_X + TABLE_DEPTH and abs(y) <= TABLE_HALF_WIDTH

    def shift_robot(self, x: float, y: float) -> None:
        """Put the base at (x, y); a held object moves with it."""
        if self.held is not None:
            hx, hy = self.pos[self.held]
            self.pos[self.held] = (hx + x - self.rx, hy + y - self.ry)
        self.rx, self.ry = x, y

    def observe(self, rng: np.random.Generator) -> dict[str, tuple[float, float]] | None:
        """Noisy base-frame positions of the objects standing on the table, or None on a miss."""
        config = self.config
        if rng.random() >= config.p_detect:
            return None
        seen = {}
        for name in self.things:
            if name == self.held or name in self.fallen:
                continue
            bx, by = self.in_base(name)
            seen[name] = (bx + config.detect_noise * rng.normal(), by + config.detect_noise * rng.normal())
        return seen

    def plan_motion(self, dx: float, dy: float, rng: np.random.Generator) -> tuple[float, float] | None:
        """The motion that will happen for a command, or None if it is aborted.

        Both backends draw these numbers in this order, so a scenario replayed on each sees
        the same noise until their physics part ways.
        """
        aborted = rng.random() >= self.config.p_move
        sigma = self.config.move_noise * math.hypot(dx, dy)
        nx, ny = rng.normal(size=2)
        return None if aborted else (dx + sigma * nx, dy + sigma * ny)

    def aimed(self, name: str, aim: tuple[float, float]) -> bool:
        bx, by = self.in_base(name)
        return math.hypot(aim[0] - bx, aim[1] - by) <= AIM_TOLERANCE

    def grasp_allowed(self, name: str, rng: np.random.Generator) -> bool:
        """What a grasp checks and draws before any physics, the same on both backends: an empty
        hand, the odds of the config, an object the gripper spans and nothing standing on it."""
        if self.held is not None or not self.lucky(self.config.p_grasp, rng):
            return False
        return not (self.things[name].width > GRIPPER_MAX or self.stacked is not None and self.stacked[1] == name)

    def take(self, name: str) -> None:
        self.held = name
        if self.stacked is not None and self.stacked[0] == name:
            self.stacked = None

    def place_allowed(self, name: str, rng: np.random.Generator) -> bool:
        """What a place checks and draws before any physics: something held, another object."""
        return not (self.held is None or self.held == name or not self.lucky(self.config.p_place, rng))

    def release(self) -> None:
        """Open the hand: a held object drops where it is (onto the table, or off it)."""
        if self.held is None:
            return
        name, self.held = self.held, None
        if not self.on_table(*self.pos[name]):
            self.fallen.add(name)

    def can_hold(self, bottom: Thing, top: Thing) -> bool:
        if bottom.kind == "bag":
            return top.depth < bottom.depth - 0.02 and top.width < bottom.width - 0.02
        if bottom.kind == "bottle":
            return False
        return bottom.depth >= 0.8 * top.depth and bottom.width >= 0.8 * top.width


class SymbolicWorld(WorldState):
    """The fast simulator: reachability from the map, outcomes drawn with the config's odds."""

    def __init__(self, scenario: Scenario, config: WorldConfig, rmap: ReachabilityMap) -> None:
        super().__init__(scenario, config)
        self.rmap = rmap

    def move_base(self, dx: float, dy: float, rng: np.random.Generator) -> str:
        motion = self.plan_motion(dx, dy, rng)
        if motion is None:
            return "failed"
        x, y = self.rx + motion[0], self.ry + motion[1]
        limit = TABLE_X - BASE_CLEARANCE
        if x > limit:  # the torso meets the edge: stop there
            self.shift_robot(limit, self.ry + (y - self.ry) * (limit - self.rx) / (x - self.rx)
                             if x != self.rx else y)
            self.collisions += 1
            return "collided"
        self.shift_robot(x, y)
        return "succeeded"

    def reachable(self, mode: str, name: str, bx: float, by: float, rng: np.random.Generator) -> bool:
        # The map's modes, for its 10 cm box, whatever the object (Drake asks IK for the object
        # itself); the reach FSA was evolved with these answers.
        return self.rmap.reachable(mode, bx, by)

    def push(self, name: str, aim: tuple[float, float], distance: float, rng: np.random.Generator) -> str:
        if self.held is not None or not self.lucky(self.config.p_push, rng):
            return "failed"
        if not (self.aimed(name, aim) and self.push_path_reachable(aim, distance)):
            return "failed"
        x, y = self.pos[name]
        self.pos[name] = (x + distance, y)
        if not self.on_table(x + distance, y):
            self.fallen.add(name)
            return "failed"
        self.pushed = True
        return "succeeded"

    def push_path_reachable(self, aim: tuple[float, float], distance: float) -> bool:
        """The whole stroke must be in the map: its start, the contact and its end (the map is
        keyed by where the object stands, and the tool moves with it)."""
        bx, by = aim
        return all(self.rmap.reachable("push", x, by) for x in (bx - PUSH_BACKOFF, bx, bx + distance + 0.01))

    def grasp(self, name: str, aim: tuple[float, float], rng: np.random.Generator) -> str:
        if not self.grasp_allowed(name, rng):
            return "failed"
        if not (self.aimed(name, aim) and self.grasp_path_reachable(aim, self.things[name].height)):
            return "failed"
        self.take(name)
        return "succeeded"

    def grasp_path_reachable(self, aim: tuple[float, float], height: float) -> bool:
        """Drake's grasp path, over the point aimed at: down onto the grip, up to carrying height."""
        grip = grip_height(height)
        return self.rmap.reachable_down(*aim, grip, max(grip + GRASP_APPROACH, carry_height(height)))

    def place_path_reachable(self, top: str, bottom: str, aim: tuple[float, float]) -> bool:
        """Drake's place path: from where the object is held, at carrying height, over the point
        aimed at (every 5 cm of the way), down to the release and back up."""
        t, b = self.things[top], self.things[bottom]
        carry = carry_height(t.height, b.height)
        release = release_height(t.height, b.kind, b.height)
        hx, hy = self.in_base(top)
        steps = max(1, math.ceil(math.hypot(aim[0] - hx, aim[1] - hy) / 0.05))
        on_the_way = all(self.rmap.reachable_down(hx + (aim[0] - hx) * k / steps, hy + (aim[1] - hy) * k / steps, carry)
                         for k in range(steps))
        return on_the_way and self.rmap.reachable_down(*aim, release, max(carry, release + GRASP_APPROACH))

    def place(self, name: str, aim: tuple[float, float], rng: np.random.Generator) -> str:
        top = self.held
        if not self.place_allowed(name, rng):
            return "failed"
        if not self.place_path_reachable(top, name, aim):
            return "failed"
        self.held = None
        if not self.aimed(name, aim):  # lowered where the other one was thought to be, and let go
            x, y = aim[0] + self.rx, aim[1] + self.ry
            self.pos[top] = (x, y)
            if not self.on_table(x, y):
                self.fallen.add(top)
            return "failed"
        if not self.can_hold(self.things[name], self.things[top]):
            x, y = self.pos[name]  # it slides off onto the table beside the other one
            self.pos[top] = (x, y + 0.5 * (self.things[name].width + self.things[top].width))
            return "failed"
        self.pos[top] = self.pos[name]
        self.stacked = (top, name)
        return "succeeded"


# ---------------------------------------------------------------------------------------------
# The skills, written once for any Physics.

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


# The recurrent network: 2 inputs (the object's position in the robot frame, normalised),
# 3 hidden units, 2 outputs (a base motion); every non-input unit reads every unit.
NN_INPUTS, NN_HIDDEN, NN_OUTPUTS = 2, 3, 2
NN_UNITS = NN_INPUTS + NN_HIDDEN + NN_OUTPUTS
NN_WEIGHTS = (NN_UNITS - NN_INPUTS) * NN_UNITS
NN_PARAMS = NN_WEIGHTS + (NN_UNITS - NN_INPUTS)  # weights, then one bias per non-input unit
NN_WEIGHT_RANGE = (-4.0, 4.0)
NN_INIT = 0.1  # new nets draw weights from the middle tenth of the range: [-0.4, 0.4]
NN_ITERATIONS = 20
NN_RANGE = 1.5  # metres: inputs are x / NN_RANGE and (y + NN_RANGE) / (2 NN_RANGE)
NN_MOTION = 1.5  # outputs o in (0, 1) mean a motion of (2 o - 1) NN_MOTION metres


# sigmoid(z) = (1 + tanh(z / 2)) / 2, so with v = 2 u - 1 for the non-input units one
# iteration is v <- tanh(c + M v): c = (W_in x + b) / 2 + W_h 1 / 4 and M = W_h / 4, and the
# units' start at u = 0 is v = -1. The same net, in a third of the arithmetic.
_HIDDEN_AND_OUT = NN_UNITS - NN_INPUTS
assert _HIDDEN_AND_OUT == 5, "nn_step below is written out for 5 non-input units"


def _split(values: tuple[float, ...] | np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    w = np.asarray(values, dtype=float)
    weights = w[:NN_WEIGHTS].reshape(_HIDDEN_AND_OUT, NN_UNITS)
    w_in, w_h = weights[:, :NN_INPUTS], weights[:, NN_INPUTS:]
    return 0.5 * w_in, 0.5 * w[NN_WEIGHTS:] + 0.25 * w_h.sum(axis=1), 0.25 * w_h


def nn_outputs(values: tuple[float, ...] | np.ndarray, inputs: np.ndarray) -> np.ndarray:
    """Iterate the net on fixed ``inputs`` (shape (..., 2)); return its outputs (..., 2).

    Vectorised over leading axes, so a whole grid of inputs runs in one call.
    """
    w_in, c0, m = _split(values)
    inputs = np.asarray(inputs, dtype=float)
    c = inputs @ w_in.T + c0
    v = np.full(inputs.shape[:-1] + (_HIDDEN_AND_OUT,), -1.0)
    for _ in range(NN_ITERATIONS):
        v = np.tanh(c + v @ m.T)
    return (v[..., -NN_OUTPUTS:] + 1.0) / 2.0


_NETS: dict[tuple[float, ...], tuple[list, list, list]] = {}


def nn_step(values: tuple[float, ...], x0: float, x1: float) -> tuple[float, float]:
    """``nn_outputs`` for one input, in plain floats: an FSA step calls the net once, and at
    this size numpy's per-call overhead costs more than the arithmetic (27 against 78 us)."""
    net = _NETS.get(values)
    if net is None:
        w_in, c0, m = _split(values)
        if len(_NETS) > 4096:
            _NETS.clear()
        net = _NETS[values] = (w_in.tolist(), c0.tolist(), m.tolist())
    w_in, c0, m = net
    c = [ci + r[0] * x0 + r[1] * x1 for r, ci in zip(w_in, c0)]
    r0, r1, r2, r3, r4 = m
    c_0, c_1, c_2, c_3, c_4 = c
    v0 = v1 = v2 = v3 = v4 = -1.0
    tanh = math.tanh
    for _ in range(NN_ITERATIONS):
        v0, v1, v2, v3, v4 = (
            tanh(c_0 + r0[0] * v0 + r0[1] * v1 + r0[2] * v2 + r0[3] * v3 + r0[4] * v4),
            tanh(c_1 + r1[0] * v0 + r1[1] * v1 + r1[2] * v2 + r1[3] * v3 + r1[4] * v4),
            tanh(c_2 + r2[0] * v0 + r2[1] * v1 + r2[2] * v2 + r2[3] * v3 + r2[4] * v4),
            tanh(c_3 + r3[0] * v0 + r3[1] * v1 + r3[2] * v2 + r3[3] * v3 + r3[4] * v4),
            tanh(c_4 + r4[0] * v0 + r4[1] * v1 + r4[2] * v2 + r4[3] * v3 + r4[4] * v4))
    return (v3 + 1.0) / 2.0, (v4 + 1.0) / 2.0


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
_RUN = {"detect": detect, "select": select, "move_base": move_base, "approach": approach, "nn_move": nn_move,
        "check_reachable": check_reachable, "push": push, "grasp": grasp, "place": place,
        "open_gripper": open_gripper}


def library(names: tuple[str, ...], backend: str = "symbolic") -> SkillLibrary:
    """The skills called ``names``; the backend is the world they are given, the name a label."""
    return SkillLibrary.of(Skill(SPECS[name], _RUN[name], backend) for name in names)


@dataclass
class WorldFactory:
    """Scenario generator plus symbolic world for a task (picklable, the map loaded lazily)."""

    make_scenario: Callable[[np.random.Generator], Scenario]
    config: WorldConfig = field(default_factory=WorldConfig)
    _map: ReachabilityMap | None = field(default=None, repr=False)

    @property
    def rmap(self) -> ReachabilityMap:
        if self._map is None:
            self._map = load_map()
        return self._map

    def __call__(self, rng: np.random.Generator) -> SymbolicWorld:
        return SymbolicWorld(self.make_scenario(rng), self.config, self.rmap)


def box(name: str, x: float, y: float, size: tuple[float, float, float] = (0.06, 0.06, 0.10),
        kind: str = "box", mass: float = 0.3) -> Thing:
    return Thing(name, kind, *size, x=x, y=y, mass=mass)

