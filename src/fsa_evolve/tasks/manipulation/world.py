"""The manipulation world's state and rules: the table, the objects, the gripper, the
``Physics`` interface the skills act through, and ``SymbolicWorld``, the fast simulator the
GA evolves in (``fsa_evolve.drake.world.DrakeWorld`` is the other implementation)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import partial
from pathlib import Path
from typing import Any, Callable, Protocol

import numpy as np

from fsa_evolve.reachability import ReachabilityMap, load_map

TABLE_X = 0.40  # the table's near edge, world frame (where the Drake map put it)
TABLE_DEPTH = 1.2
TABLE_HALF_WIDTH = 2.0
TABLE_HEIGHT = 0.75
# The base meets the table when its origin comes closer than this to the edge: the base rolls
# under the table top, the torso column stops it. Measured on the Drake model (a test checks).
BASE_CLEARANCE = 0.04
AIM_TOLERANCE = 0.02  # metres between an estimate and the truth beyond which a push or grasp misses
SHORT_STEP, SHORT_STEPS = 0.05, 10  # how far out along its line a path is looked for (short_of_reach)
PUSH_BACKOFF = 0.04  # a push starts with the tool this far behind its contact pose (as in Drake)
GRIPPER_MAX = 0.08  # the widest object the gripper closes on
KINDS = ("box", "cylinder", "bottle", "bag")
# The heights of a grasp and a place, shared by both backends (tool heights above the floor):
GRIP_DEPTH = 0.025  # the fingertips close this far below the top of what they hold
GRASP_APPROACH = 0.10  # a grasp comes down onto the object from this far above its grip
CARRY_MARGIN = 0.06  # carried, the fingertips ride this far above the height of the object's top at rest
CARRY_CLEARANCE = CARRY_MARGIN + GRIP_DEPTH  # ... so its bottom rides this far above the table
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
        self.fallen: set[str] = set()  # off the table
        self.toppled: set[str] = set()  # knocked over, lying on the table (a calibrated world's)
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

    def checks(self, name: str, aim: tuple[float, float], path: Callable[[tuple[float, float]], bool],
               other: bool = True) -> str:
        """Which of the world's checks an attempt at ``aim`` passes, ``path`` being its path
        check at an aim and ``other`` the rest: ``met`` (all), ``off_aim`` (all but the aim),
        ``short`` (the path passes somewhere farther out on the aim's line, every 5 cm up to
        50 cm: the object is nearer than the map's reach) or ``unmet`` (beyond or beside it)."""
        if other and path(aim):
            return "met" if self.aimed(name, aim) else "off_aim"
        if other and any(path((aim[0] + SHORT_STEP * k, aim[1])) for k in range(1, SHORT_STEPS + 1)):
            return "short"
        return "unmet"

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


class CalibratedWorld(SymbolicWorld):
    """The symbolic world with the odds of push, grasp and place measured in physics (a
    ``fsa_evolve.calibration.Calibration``), and what outlives a skill.

    An attempt first meets the symbolic world's checks or not (aim, path in the map, an
    upright object; for a place a support that holds it) and then succeeds with the measured
    odds of its region (checks met; all met but the aim; the path missed with the object
    nearer than the map's reach; some other check missed) and, for a push, its distance. A retry (the same skill on the same
    object after its failure, with robot, object and hand unmoved) has its own measured odds;
    an attempt that misses the checks where the calibration measured nothing (its object
    outside the calibration's ``spread``) fails, as in the uncalibrated world. What a failure
    leaves behind is
    drawn with the measured odds too: a failed push or grasp may knock its object over (a
    push carries it forward as it falls); a failed place may open the hand, the object then
    dropping where it was lowered, and knock either object over. An object knocked over
    stays down: it is still seen where it lies, but a grasp aimed at its standing height
    closes on nothing, a push does not count and nothing rests on it. A skill the
    calibration did not measure keeps the uncalibrated rule (with the config's odds).

    A base motion while holding carries the held object ``CARRY_CLEARANCE`` above the table
    (its bottom, as the grasp lifts it): an upright object taller than that whose footprint
    the carried one's crosses on the way is knocked over (``carried_into``).
    """

    def __init__(self, scenario: Scenario, config: WorldConfig, rmap: ReachabilityMap, calibration: Any) -> None:
        super().__init__(scenario, config, rmap)
        self.calibration = calibration
        self.failed: dict[str, tuple] = {}  # skill -> the state its last attempt failed in

    def _key(self, name: str) -> tuple:
        return (name, self.rx, self.ry, self.pos[name], self.held, frozenset(self.toppled))

    def _region(self, skill: str, name: str, aim: tuple[float, float], path: Callable[[tuple[float, float]], bool],
                other: bool = True) -> str | None:
        """The calibration's cell of an attempt at ``aim`` whose path check is ``path`` (and
        whose ``other`` checks pass or not), or None where the calibration measured nothing."""
        region = self.checks(name, aim, path, other)
        if region == "unmet" and not self.calibration.within(*self.in_base(name)):
            return None  # a retry there is no better
        return "success_retry" if self.failed.get(skill) == self._key(name) else f"success_{region}"

    def note_failure(self, skill: str, name: str) -> None:
        """``skill`` on ``name`` has just failed in the present state: its next attempt here,
        with robot, object and hand unmoved, draws the retry odds."""
        self.failed[skill] = self._key(name)

    def _after(self, skill: str, name: str, outcome: str) -> str:
        if outcome == "succeeded":
            self.failed.pop(skill, None)
        else:
            self.note_failure(skill, name)
        return outcome

    def upright(self, name: str) -> bool:
        return name not in self.toppled and name not in self.fallen

    def move_base(self, dx: float, dy: float, rng: np.random.Generator) -> str:
        held = self.held
        start = self.pos[held] if held is not None else None
        outcome = super().move_base(dx, dy, rng)
        if start is not None and outcome != "failed":
            for name in self.carried_into(held, start, self.pos[held]):
                self._knock_over(name)
        return outcome

    def carried_into(self, held: str, start: tuple[float, float], end: tuple[float, float]) -> list[str]:
        """The upright objects taller than ``CARRY_CLEARANCE`` whose footprints the held
        object's crosses between ``start`` and ``end`` (world frame; boxes aligned with the axes)."""
        h = self.things[held]
        hit = []
        for name, thing in self.things.items():
            if name == held or not self.upright(name) or thing.height <= CARRY_CLEARANCE:
                continue
            ox, oy = self.pos[name]
            half = ((h.depth + thing.depth) / 2, (h.width + thing.width) / 2)
            if _segment_meets_box((ox - start[0], oy - start[1]), (ox - end[0], oy - end[1]), half):
                hit.append(name)
        return hit

    def _knock_over(self, name: str) -> None:
        (self.fallen if not self.on_table(*self.pos[name]) else self.toppled).add(name)

    def push(self, name: str, aim: tuple[float, float], distance: float, rng: np.random.Generator) -> str:
        cal = self.calibration
        if not cal.calibrated("push"):
            return super().push(name, aim, distance, rng)
        if self.held is not None or not self.upright(name):
            return "failed"
        region = self._region("push", name, aim, partial(self.push_path_reachable, distance=distance))
        if region is None:
            return self._after("push", name, "failed")
        x, y = self.pos[name]
        if rng.random() < cal.odds("push", region, distance):
            self.pos[name] = (x + distance, y)
            if not self.on_table(x + distance, y):
                self.fallen.add(name)
                return self._after("push", name, "failed")
            self.pushed = True
            return self._after("push", name, "succeeded")
        if rng.random() < cal.odds("push", "topple", distance):
            self.pos[name] = (x + distance, y)
            self._knock_over(name)
        return self._after("push", name, "failed")

    def grasp(self, name: str, aim: tuple[float, float], rng: np.random.Generator) -> str:
        cal = self.calibration
        if not cal.calibrated("grasp"):
            return super().grasp(name, aim, rng)
        thing = self.things[name]
        if (self.held is not None or thing.width > GRIPPER_MAX or not self.upright(name)
                or self.stacked is not None and self.stacked[1] == name):
            return "failed"
        region = self._region("grasp", name, aim, partial(self.grasp_path_reachable, height=thing.height))
        if region is None:
            return self._after("grasp", name, "failed")
        if rng.random() < cal.odds("grasp", region):
            self.take(name)
            return self._after("grasp", name, "succeeded")
        if rng.random() < cal.odds("grasp", "topple"):
            self._knock_over(name)
        return self._after("grasp", name, "failed")

    def place(self, name: str, aim: tuple[float, float], rng: np.random.Generator) -> str:
        cal = self.calibration
        if not cal.calibrated("place"):
            return super().place(name, aim, rng)
        top = self.held
        if top is None or top == name:
            return "failed"
        aimed = self.aimed(name, aim)
        region = self._region("place", name, aim, partial(self.place_path_reachable, top, name),
                              self.upright(name) and self.can_hold(self.things[name], self.things[top]))
        if region is None:
            return self._after("place", name, "failed")
        if rng.random() < cal.odds("place", region):
            self.held = None
            self.pos[top] = self.pos[name]
            self.stacked = (top, name)
            return self._after("place", name, "succeeded")
        if rng.random() >= cal.odds("place", "let_go"):
            return self._after("place", name, "failed")  # the arm never got there: still holding
        self.held = None
        if aimed:  # it lands beside the other one
            x, y = self.pos[name]
            self.pos[top] = (x, y + 0.5 * (self.things[name].width + self.things[top].width))
        else:  # lowered where the other one was thought to be
            self.pos[top] = (aim[0] + self.rx, aim[1] + self.ry)
        if not self.on_table(*self.pos[top]):
            self.fallen.add(top)
        elif rng.random() < cal.odds("place", "topple_top"):
            self.toppled.add(top)
        if rng.random() < cal.odds("place", "topple_bottom"):
            self._knock_over(name)
        return self._after("place", name, "failed")


def _segment_meets_box(a: tuple[float, float], b: tuple[float, float], half: tuple[float, float]) -> bool:
    """Whether the segment from ``a`` to ``b`` meets the box of half-sizes ``half`` about the origin."""
    t0, t1 = 0.0, 1.0
    for p, q, h in zip(a, b, half):
        d = q - p
        if abs(d) < 1e-12:
            if abs(p) > h:
                return False
            continue
        lo, hi = sorted(((-h - p) / d, (h - p) / d))
        t0, t1 = max(t0, lo), min(t1, hi)
        if t0 > t1:
            return False
    return True


@dataclass
class WorldFactory:
    """Scenario generator plus symbolic world for a task (picklable, the map and the
    calibration loaded lazily). With ``calibration`` (a calibration file's path) the world is
    a ``CalibratedWorld``; without, the ``SymbolicWorld`` with the config's odds."""

    make_scenario: Callable[[np.random.Generator], Scenario]
    config: WorldConfig = field(default_factory=WorldConfig)
    calibration: str | Path | None = None
    _map: ReachabilityMap | None = field(default=None, repr=False)
    _calibration: Any = field(default=None, repr=False)

    @property
    def rmap(self) -> ReachabilityMap:
        if self._map is None:
            self._map = load_map()
        return self._map

    @property
    def odds(self) -> Any:
        """The ``Calibration`` the world draws from, or None (the config's odds)."""
        if self.calibration is not None and self._calibration is None:
            from fsa_evolve.calibration import load_calibration

            self._calibration = load_calibration(self.calibration)
        return self._calibration

    def symbolic(self, scenario: Scenario) -> SymbolicWorld:
        """The symbolic world of ``scenario``: calibrated if the factory is."""
        if self.calibration is None:
            return SymbolicWorld(scenario, self.config, self.rmap)
        return CalibratedWorld(scenario, self.config, self.rmap, self.odds)

    def describe(self) -> str:
        """What the symbolic world is, for provenance: calibrated by which file, or not."""
        if self.calibration is None:
            return "symbolic, uncalibrated (the config's odds)"
        return f"symbolic, calibrated by {Path(self.calibration).name}"

    def __call__(self, rng: np.random.Generator) -> SymbolicWorld:
        return self.symbolic(self.make_scenario(rng))


def box(name: str, x: float, y: float, size: tuple[float, float, float] = (0.06, 0.06, 0.10),
        kind: str = "box", mass: float = 0.3) -> Thing:
    return Thing(name, kind, *size, x=x, y=y, mass=mass)
