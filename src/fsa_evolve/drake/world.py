"""The manipulation world acted out in Drake: the physics behind the Drake-backed skills.

``DrakeWorld`` answers the same questions as the symbolic world
(``fsa_evolve.tasks.manipulation.Physics``), so the skills, and the FSA files that name
them, are the same on both backends; what differs is what decides an outcome:

- ``move_base``: the base follows the (noisy) motion on its planar joint and stops at its
  first contact with the table, checked on the model's collision geometry.
- ``check_reachable``: IK on the robot model for the pose seen, with the table where it is.
- ``push``: a contact simulation of the gripper pushing the object, aimed at where the
  robot believes the object is; the object's resulting pose decides.
- ``grasp``: a simulation of closing the fingers and lifting; ``place``: one that starts with
  the object in the closed hand at carrying height (where the grasp left it, relative to
  the base), carries it over the other, lowers it and lets go.

Random events that are not physics (a detection missed, a motion aborted, noise on a
motion) come from the same draws as in the symbolic world. So do, by default, the symbolic
world's odds of a push, grasp or place (``p_push`` 0.9, ``p_grasp`` 0.6, ``p_place`` 0.8),
drawn before any physics: a Drake success is then physics *and* that coin. With
``odds=False`` the coin is drawn (the streams stay aligned) and ignored: physics alone decides. Drake scenes put the robot at
the origin, the table's near edge where it really is, and a 2.4 m wide table centred in
front of the robot: wider than anything the arm can reach.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from fsa_evolve.drake.physics import BaseMotion, Item, simulate_grasp_and_place, simulate_place, simulate_push
from fsa_evolve.drake.pr2 import TableSpec
from fsa_evolve.drake.reachability import ObjectSpec, query
from fsa_evolve.tasks.manipulation import (TABLE_HALF_WIDTH, TABLE_HEIGHT, TABLE_X, Scenario, Thing,
                                           WorldConfig, WorldState)

_BASE: dict[TableSpec, BaseMotion] = {}


def _base_motion() -> BaseMotion:
    """One base-collision model per process: the table in the world frame of the scenarios."""
    table = TableSpec(height=TABLE_HEIGHT, near_x=TABLE_X, width=2 * TABLE_HALF_WIDTH)
    if table not in _BASE:
        _BASE[table] = BaseMotion(table)
    return _BASE[table]


def item(thing: Thing) -> Item:
    friction = 1.0 if thing.kind != "box" else 0.8
    return Item(depth=thing.depth, width=thing.width, height=thing.height, kind=thing.kind, mass=thing.mass,
                friction=friction)


class DrakeWorld(WorldState):
    def __init__(self, scenario: Scenario, config: WorldConfig, *, ik_rng: np.random.Generator,
                 record: str | Path | None = None, odds: bool = True) -> None:
        super().__init__(scenario, config)
        self.odds = odds
        self.ik_rng = ik_rng
        self.record = Path(record) if record is not None else None
        self.events: list[str] = []  # what the physics said, step by step
        self._step = 0

    def table(self) -> TableSpec:
        """The table in the robot's frame (1 cm steps, so IK models are shared between nearby poses)."""
        return TableSpec(height=TABLE_HEIGHT, near_x=round(TABLE_X - self.rx, 2))

    def _picture(self, what: str) -> Path | None:
        self._step += 1
        if self.record is None:
            return None
        self.record.mkdir(parents=True, exist_ok=True)
        return self.record / f"step{self._step:02d}_{what}.png"

    def move_base(self, dx: float, dy: float, rng: np.random.Generator) -> str:
        motion = self.plan_motion(dx, dy, rng)
        if motion is None:
            return "failed"
        result = _base_motion().follow((self.rx, self.ry, 0.0), (motion[0], motion[1], 0.0))
        self.shift_robot(result.pose[0], result.pose[1])
        self.events.append(f"move_base: {result.reason}")
        if result.outcome == "collided":
            self.collisions += 1
        return result.outcome

    def reachable(self, mode: str, name: str, bx: float, by: float, rng: np.random.Generator) -> bool:
        thing = self.things[name]
        return query(mode, bx, by, table=self.table(), rng=self.ik_rng,
                     obj=ObjectSpec(depth=thing.depth, width=thing.width, height=thing.height))

    def push(self, name: str, aim: tuple[float, float], distance: float, rng: np.random.Generator) -> str:
        if self.held is not None or not self.lucky(self.config.p_push, rng):
            return "failed"
        bx, by = self.in_base(name)
        result = simulate_push(bx, by, aim=aim, distance=distance, table=self.table(), obj=item(self.things[name]),
                               record=self._picture("push"))
        self.events.append(f"push at ({bx:.3f}, {by:.3f}), table {self.table().near_x:.2f}: {result.reason}")
        if result.outcome == "unreachable":
            return "failed"
        x, y = self.pos[name]
        self.pos[name] = (x + result.moved, y + result.lateral)
        if not result.on_table:
            self.fallen.add(name)
        if result.outcome == "succeeded":
            self.pushed = True
        return result.outcome

    def grasp(self, name: str, aim: tuple[float, float], rng: np.random.Generator) -> str:
        if not self.grasp_allowed(name, rng):
            return "failed"
        result = simulate_grasp_and_place(self.in_base(name), None, top=item(self.things[name]), table=self.table(),
                                          aim_pick=aim, record=self._picture("grasp"))
        self.events.append(f"grasp: {result.reason}")
        if result.top_xy is not None:
            self.pos[name] = (result.top_xy[0] + self.rx, result.top_xy[1] + self.ry)
        if result.outcome != "succeeded":
            return "failed"
        self.take(name)
        return "succeeded"

    def place(self, name: str, aim: tuple[float, float], rng: np.random.Generator) -> str:
        top = self.held
        if not self.place_allowed(name, rng):
            return "failed"
        result = simulate_place(self.in_base(top), self.in_base(name), top=item(self.things[top]),
                                bottom=item(self.things[name]), table=self.table(), aim_place=aim,
                                record=self._picture("place"))
        self.events.append(f"place: {result.reason}")
        if result.outcome == "unreachable":
            return "failed"
        self.held = None
        for key, xy in ((top, result.top_xy), (name, result.bottom_xy)):
            if xy is not None:
                self.pos[key] = (xy[0] + self.rx, xy[1] + self.ry)
        if result.outcome != "succeeded":
            if result.top_z < TABLE_HEIGHT:
                self.fallen.add(top)
            return "failed"
        self.stacked = (top, name)
        return "succeeded"
