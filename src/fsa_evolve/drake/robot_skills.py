"""The manipulation skills on a robot: planned with the PR2's model, decided from what the robot reports.

``RobotWorld`` answers the skills' ``Physics`` questions (``fsa_evolve.tasks.manipulation``)
through a ``Robot``: an arm that follows joint trajectories and says whether it got there,
a gripper, a base, a perception that reports objects. ``fsa_evolve.ros.robot.RosRobot``
is one, through standard ROS interfaces; ``DirectRobot`` drives a ``RobotSim`` in-process.
Nothing here reads a simulator's state: each outcome comes from the robot's reports.

- ``detect``: the objects perception reports (the table among them), in the base frame.
- ``move_base``: the base's own verdict (done, aborted, or stopped short: collided); an
  empty hand first rises out of the way (as before a joint motion, below).
- ``check_reachable``: IK on the robot model for the pose seen, the table where perception
  put it, starting from the arm's current joints (then the same restarts as the Drake skills).
- ``push``: the Drake skill's straight stroke with the fingers closed, a way in from above and a way out;
  succeeded if the arm got there and the object moved ``MIN_PUSH`` forward and stands upright,
  judged from ``LOOKS`` detections averaged before the stroke and as many after it.
- ``grasp``: down onto the object with the hand open, close, lift; succeeded if the arm got
  there and the fingers, after the lift, are still held apart by something.
- ``place``: from where the hand is, over the other object, down, open, up; succeeded if the
  object, seen again, rests on (in) the other one.

A motion to the first point of a path goes in joint space (``JOINT_SPEED``); the paths come
in from above (``CLEARANCE_ABOVE``), and a tool lower than ``RETREAT_ABOVE`` over the tallest
object seen first rises straight up, keeping its orientation, so that joint motion happens over
the objects wherever the last skill left the arm (after a push, beside the object it pushed).
"""

from __future__ import annotations

import math
import time
from collections import Counter
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Iterator, Protocol, Sequence

import numpy as np

from fsa_evolve.drake.physics import PUSH_CLEARANCE, TIPPED, Item, _path_from, _tilt, cartesian_path
from fsa_evolve.drake.pr2 import ARM, CLEARANCE, TORSO, Pr2Kinematics, RigidTransform, RotationMatrix, TableSpec
from fsa_evolve.drake.reachability import APPROACH_TOLERANCE, IK_SEEDS, ObjectSpec, kinematics, tool_target
from fsa_evolve.drake.robot_sim import GRIPPER_MAX_GAP, HELD_GAP, MIN_PUSH, RobotSim, table_seen
from fsa_evolve.errors import FsaEvolveError
from fsa_evolve.tasks.manipulation import (GRASP_APPROACH, GRIPPER_MAX, PUSH_BACKOFF, TABLE_HEIGHT, carry_height,
                                           grip_height, release_height)

JOINT_SPEED = 0.8  # rad/s of the joint that moves furthest, on the way to a path's first point
CLEARANCE_ABOVE = 0.15  # metres above a path's first point from which the arm comes down
SQUARE_KINDS = ("box", "bag")  # objects with corners: the fingers close square on their faces
WRIST_ROLL = (TORSO, *ARM).index("r_wrist_roll_joint")  # in the planned joints: the roll about the approach
RETREAT_ABOVE = 0.10  # metres above the tallest object seen to which the tool rises before a joint motion
PUSH_SPEED = 0.10  # m/s, as the Drake push
PUSH_DWELL = 0.5  # s the tool holds at the end of a stroke, as the Drake push's settling
SPEED = 0.15  # m/s along other paths, as the Drake grasp and place
LOOKS = 5  # detections averaged to judge a push, or tried to see the result of a place


def _line_seconds(length: float, speed: float) -> float:
    """How long a straight line of ``length`` metres takes at ``speed`` m/s (0.3 s at least)."""
    return max(0.3, length / speed)


def _spread(times: list[float], points: list[np.ndarray], line: Sequence[np.ndarray], seconds: float) -> None:
    """Append ``line``'s joint points to a trajectory, evenly over ``seconds`` after its last time."""
    t0 = times[-1]
    for k, q in enumerate(line, start=1):
        times.append(t0 + seconds * k / len(line))
        points.append(q)


def _square(kin: Pr2Kinematics, q: np.ndarray, box: Seen) -> float:
    """The wrist roll (radians) that turns the fingers' closing direction (the tool's y axis)
    at joints ``q`` onto the nearest of the box's horizontal axes the gripper spans."""
    fingers = kin.fk(q, frame="base_footprint").rotation().matrix()
    pointing = math.atan2(fingers[1, 1], fingers[0, 1])
    R = np.asarray(box.rotation)
    turns = []
    for axis, size in ((R[:, 0], box.size[0]), (R[:, 1], box.size[1])):
        if size <= GRIPPER_MAX:
            turn = math.atan2(axis[1], axis[0]) - pointing
            turns.append((turn + math.pi / 2) % math.pi - math.pi / 2)  # the closing direction has no sign
    if not turns:
        return 0.0
    turn = min(turns, key=abs)
    down = fingers[2, 0] < 0  # the approach points down: a roll of +a turns the fingers by -a about z
    return -turn if down else turn


def _rolled(q: np.ndarray, roll: float) -> np.ndarray:
    rolled = np.array(q, dtype=float)
    rolled[WRIST_ROLL] += roll
    return rolled


class RobotLost(FsaEvolveError):
    """The robot stopped answering (no joint states): the skill cannot go on."""


@dataclass(frozen=True)
class Seen:
    """An object as perception reported it, in the base frame (``base_footprint``)."""

    kind: str
    size: tuple[float, float, float]
    position: tuple[float, float, float]
    rotation: np.ndarray

    def pose(self) -> RigidTransform:
        return RigidTransform(RotationMatrix(self.rotation), list(self.position))


class Robot(Protocol):
    """What the skills need of a robot. Joint order: ``ARM_JOINTS`` (torso, then the arm)."""

    def arm_joints(self) -> np.ndarray: ...
    def follow(self, times: Sequence[float], points: np.ndarray) -> str: ...  # reached | stalled
    def grip(self, gap: float, effort: float) -> float: ...  # the gap once the fingers stop
    def gripper_gap(self) -> float: ...  # the gap now
    def detect(self) -> dict[str, Seen] | None: ...  # None: nothing reported
    def move_base(self, dx: float, dy: float) -> str: ...  # succeeded | failed | collided
    def odometry(self) -> tuple[float, float]: ...  # where the base is in its odometry frame


class RobotWorld:
    """``Physics`` through a ``Robot`` (see the module's docstring)."""

    def __init__(self, robot: Robot, names: Sequence[str], ik_rng: np.random.Generator, *,
                 effort: float = 50.0) -> None:
        self.robot = robot
        self._names = tuple(names)
        self.ik_rng = ik_rng
        self.effort = effort
        self.held: str | None = None
        self.seen: dict[str, Seen] = {}  # the last report of each object, the table among them
        self.seen_from: dict[str, tuple[float, float]] = {}  # the base's odometry at each report
        self.scenario = None  # a robot has no scenario: it has what it sees
        self.events: list[str] = []
        self.seconds: Counter[str] = Counter()  # wall time spent planning and waiting on the robot, by kind

    def names(self) -> tuple[str, ...]:
        return self._names

    @contextmanager
    def _timed(self, kind: str) -> Iterator[None]:
        started = time.perf_counter()
        try:
            yield
        finally:
            self.seconds[kind] += time.perf_counter() - started

    # --- perception --------------------------------------------------------------------------
    def _follow(self, times: Sequence[float], points: np.ndarray) -> str:
        with self._timed("arm"):
            return self.robot.follow(times, points)

    def _grip(self, gap: float, effort: float) -> float:
        with self._timed("gripper"):
            return self.robot.grip(gap, effort)

    def _look(self) -> dict[str, Seen] | None:
        with self._timed("detect"):
            seen = self.robot.detect()
        if seen:
            self.seen.update(seen)
            where = self.robot.odometry()
            self.seen_from.update({name: where for name in seen})
        return seen

    def observe(self, rng: np.random.Generator) -> dict[str, tuple[float, float]] | None:
        seen = self._look()
        if not seen:
            return None
        return {name: (s.position[0], s.position[1]) for name, s in seen.items() if name in self._names}

    def table(self) -> TableSpec:
        """The table as last seen, moved by what the base did since (odometry), in 1 cm steps
        (so IK models are shared); the task's default if never seen."""
        table = self.seen.get("table")
        if table is None:
            return TableSpec(height=TABLE_HEIGHT)
        then, now = self.seen_from["table"], self.robot.odometry()
        near = table.position[0] - table.size[0] / 2 - (now[0] - then[0])
        return TableSpec(height=round(table.position[2] + table.size[2] / 2, 3), near_x=round(near, 2))

    def _item(self, name: str) -> Item:
        s = self.seen.get(name)
        if s is None:
            return Item()
        return Item(depth=s.size[0], width=s.size[1], height=s.size[2], kind=s.kind)

    # --- base --------------------------------------------------------------------------------
    def move_base(self, dx: float, dy: float, rng: np.random.Generator) -> str:
        if self.held is None:  # an empty hand gets out of the way first; a full one stays at its carry height
            now = self.robot.arm_joints()
            with self._timed("plan"):
                rise = self._retreat(kinematics(self.table()), now, CLEARANCE)
            if rise is not None:
                times, points = [0.0], [now]
                _spread(times, points, rise[1], _line_seconds(rise[0], SPEED))
                self._follow(times, np.array(points))
        with self._timed("base"):
            return self.robot.move_base(dx, dy)

    # --- arm ---------------------------------------------------------------------------------
    def reachable(self, mode: str, name: str, bx: float, by: float, rng: np.random.Generator) -> bool:
        table = self.table()
        thing = self._item(name)
        p_BT, axis = tool_target(mode, bx, by, table,
                                 ObjectSpec(depth=thing.depth, width=thing.width, height=thing.height))
        kin = kinematics(table)
        now = self.robot.arm_joints()
        with self._timed("plan"):
            return kin.ik(p_BT, x_axis_B=axis, angle_tolerance=APPROACH_TOLERANCE, initial_guess=now,
                          seeds=kin.random_seeds(IK_SEEDS, rng=self.ik_rng)).reachable

    def _path(self, corners: list[list[float]], axis: list[float], speeds: Sequence[float],
              after: Sequence[Sequence[float]] = (), way_in: bool = True, dwell: float = 0.0,
              clearance: float = CLEARANCE, from_here: bool = False, square_to: Seen | None = None
              ) -> tuple[list[float], np.ndarray, list[float]] | None:
        """A trajectory (times, joint points) from the arm's joints along ``corners`` and then
        ``after``, and the time each of ``corners`` is reached; None if IK finds no path.

        ``corners`` are planned as the Drake skills plan them (the same IK path); the way in
        comes down onto the first from ``CLEARANCE_ABOVE`` higher (unless not ``way_in``), planned
        back up from it, and the arm goes there in joint space (``JOINT_SPEED``); ``after``
        continues from the last.
        Straight lines run at ``speeds[i]`` into corner ``i + 1`` (of ``corners``, then ``after``).
        Every waypoint keeps ``clearance`` metres between the arm and the table.
        With ``from_here`` the tool first goes in a straight line from where it is to the first
        corner, from the arm's joints as they are (what it holds then never swings through
        what lies below in a joint motion); where that line has no path, as without.
        With ``square_to`` (a box, seen), the wrist rolls about the approach so that the
        fingers close square on the box's faces, not across its corners (see ``_square``).
        """
        now = self.robot.arm_joints()
        with self._timed("plan"):
            kin = kinematics(self.table())
            path, skip = None, 0
            if from_here:
                here = [float(v) for v in kin.fk(now, frame="base_footprint").translation()]
                path = _path_from(kin, now, [here, *corners], axis, 0.025, clearance)
                if path is not None:
                    corners, speeds, skip = [here, *corners], (speeds[0], *speeds), 1
            if path is None:
                path = cartesian_path(kin, corners, axis, clearance=clearance)
            if path is None:
                return None
            above = [corners[0][0], corners[0][1], corners[0][2] + CLEARANCE_ABOVE]
            way_in = _path_from(kin, path[0][0], [corners[0], above], axis, 0.025, clearance) if way_in else None
            if after:
                way_out = _path_from(kin, path[-1][-1], [corners[-1], *after], axis, 0.025, clearance)
                if way_out is not None:
                    path = path + way_out[1:]
            rise = self._retreat(kin, now, clearance) if not skip else None  # a joint motion follows
            if square_to is not None:
                roll = _square(kin, path[0][0], square_to)
                path = [[_rolled(q, roll) for q in segment] for segment in path]
                way_in = [[_rolled(q, roll) for q in segment] for segment in way_in] if way_in is not None else None
        down = [q for segment in way_in for q in segment][::-1][:-1] if way_in is not None else []
        first = down[0] if down else path[0][0]
        times, points = [0.0], [now]
        if rise is not None:  # straight up first, at SPEED
            _spread(times, points, rise[1], _line_seconds(rise[0], SPEED))
        times.append(times[-1] + max(0.5, float(np.max(np.abs(first - points[-1]))) / JOINT_SPEED))
        points.append(first)
        if down:  # the first point of the way down is the joint motion's end
            _spread(times, points, [*down[1:], path[0][0]], _line_seconds(CLEARANCE_ABOVE, SPEED))
        at = [times[-1]]
        all_corners = [*corners, *after][: len(path)]
        for i, segment in enumerate(path[1:], start=1):
            length = float(np.linalg.norm(np.subtract(all_corners[i], all_corners[i - 1])))
            if i == len(corners) and dwell > 0:  # the first line of ``after``: hold the last corner first
                times.append(times[-1] + dwell)
                points.append(points[-1])
            _spread(times, points, segment, _line_seconds(length, speeds[i - 1]))
            at.append(times[-1])
        return times, np.array(points), at[skip:]

    def _retreat(self, kin: Pr2Kinematics, now: np.ndarray, clearance: float) -> tuple[float, list[np.ndarray]] | None:
        """(length, joint points) of a straight rise of the tool from where it is, its
        orientation kept, to ``RETREAT_ABOVE`` over the tallest object seen; None if the tool
        is that high already or IK finds no such line."""
        X = kin.fk(now, frame="base_footprint")
        here = X.translation()
        tallest = max((s.size[2] for n, s in self.seen.items() if n in self._names), default=0.0)
        safe = self.table().height + tallest + RETREAT_ABOVE
        if here[2] >= safe:
            return None
        axis = [float(v) for v in X.rotation().matrix()[:, 0]]
        line = _path_from(kin, now, [[float(v) for v in here], [float(here[0]), float(here[1]), safe]],
                          axis, 0.025, clearance)
        if line is None:
            return None
        return safe - float(here[2]), [q for segment in line[1:] for q in segment]

    def push(self, name: str, aim: tuple[float, float], distance: float, rng: np.random.Generator) -> str:
        if self.held is not None:
            return "failed"
        table, thing = self.table(), self._item(name)
        contact, axis = tool_target("push", *aim, table, thing)
        start = np.subtract(contact, [PUSH_BACKOFF, 0.0, 0.0])
        end = np.add(contact, [distance + 0.01, 0.0, 0.0])
        back = end - [0.05, 0.0, 0.0]
        plan = self._path([list(start), list(end)], axis, (PUSH_SPEED, SPEED, SPEED),
                          after=[list(back), list(back + [0, 0, CLEARANCE_ABOVE])], dwell=PUSH_DWELL,
                          clearance=PUSH_CLEARANCE)
        if plan is None:
            self.events.append("push: no collision-free IK path")
            return "failed"
        self._grip(0.0, self.effort)  # the fingers closed, as the Drake push has them: open, one would meet the table
        before = self._average(name)  # where it stands now, looked at LOOKS times
        outcome = self._follow(*plan[:2])
        self.events.append(f"push: the arm {outcome}")
        if outcome != "reached":
            return "failed"
        after = self._average(name)
        if after is None or before is None:
            self.events.append(f"push: {name} not seen {'after' if before is not None else 'before'} the push")
            return "failed"
        moved = after.position[0] - before.position[0]
        tilt = _tilt(after.pose())
        self.events.append(f"push: {name} moved {moved * 100:.1f} cm from x {before.position[0]:.3f} m (aimed at "
                           f"{aim[0]:.3f}, {aim[1]:.3f} m), tilted {np.degrees(tilt):.0f} degrees")
        return "succeeded" if moved >= MIN_PUSH and tilt <= TIPPED else "failed"

    def _look_for(self, name: str) -> Seen | None:
        for _ in range(LOOKS):
            seen = self._look()
            if seen and name in seen:
                return seen[name]
        return None

    def _average(self, name: str) -> Seen | None:
        """``name`` as seen in ``LOOKS`` detections, its position averaged (None if never seen)."""
        sightings = [seen[name] for seen in (self._look() for _ in range(LOOKS)) if seen and name in seen]
        if not sightings:
            return None
        last = sightings[-1]
        return Seen(last.kind, last.size, tuple(np.mean([s.position for s in sightings], axis=0)), last.rotation)

    def grasp(self, name: str, aim: tuple[float, float], rng: np.random.Generator) -> str:
        thing = self._item(name)
        if self.held is not None or thing.width > GRIPPER_MAX:
            return "failed"
        grip_z = grip_height(thing.height, self.table().height)
        carry_z = carry_height(thing.height, 0.0, self.table().height)
        above = grip_z + GRASP_APPROACH
        corners = [[*aim, above], [*aim, grip_z], [*aim, carry_z]]
        seen = self.seen.get(name)
        square = seen if seen is not None and seen.kind in SQUARE_KINDS else None
        plan = self._path(corners, [0.0, 0.0, -1.0], (SPEED, SPEED), square_to=square)
        if plan is None:
            self.events.append("grasp: no collision-free IK path")
            return "failed"
        times, points, at = plan
        self._grip(GRIPPER_MAX_GAP, self.effort)
        stop = times.index(at[1]) + 1
        if self._follow(times[:stop], points[:stop]) != "reached":
            self.events.append("grasp: the arm did not reach the grip")
            return "failed"
        squeezed = self._grip(0.0, self.effort)
        lift = [t - times[stop - 1] for t in times[stop - 1:]]
        if self._follow(lift, points[stop - 1:]) != "reached":
            self.events.append("grasp: the arm did not reach the lift")
            return "failed"
        gap = self.robot.gripper_gap()
        self.events.append(f"grasp: fingers {squeezed * 100:.1f} cm apart on the squeeze, {gap * 100:.1f} cm lifted")
        if gap <= HELD_GAP:
            return "failed"
        self.held = name
        return "succeeded"

    def place(self, name: str, aim: tuple[float, float], rng: np.random.Generator) -> str:
        top = self.held
        if top is None or top == name:
            return "failed"
        t, b = self._item(top), self._item(name)
        table = self.table()
        carry_z = carry_height(t.height, b.height, table.height)
        release_z = release_height(t.height, b.kind, b.height, table.height, b.wall)
        hand = kinematics(table).fk(self.robot.arm_joints(), frame="base_footprint").translation()
        corners = [[hand[0], hand[1], carry_z], [*aim, carry_z], [*aim, release_z], [*aim, release_z + GRASP_APPROACH]]
        plan = self._path(corners, [0.0, 0.0, -1.0], (SPEED,) * 4,
                          after=[[*aim, release_z + GRASP_APPROACH + CLEARANCE_ABOVE]], way_in=False, from_here=True)
        if plan is None:
            self.events.append("place: no collision-free IK path")
            return "failed"
        times, points, at = plan
        stop = times.index(at[2]) + 1
        reached = self._follow(times[:stop], points[:stop])
        self._grip(GRIPPER_MAX_GAP, self.effort)  # let go, there or where the arm stopped
        self.held = None
        if reached != "reached":
            self.events.append("place: the arm did not reach the release")
            return "failed"
        self._follow([t - times[stop - 1] for t in times[stop - 1:]], points[stop - 1:])
        upper, lower = self._look_for(top), self._look_for(name)
        if upper is None or lower is None:
            self.events.append("place: the objects were not both seen after the place")
            return "failed"
        ok = b.holds(lower.pose(), t, upper.pose())
        self.events.append(f"place: {top} {'rests on' if ok else 'is not on'} {name}")
        return "succeeded" if ok else "failed"

    def release(self) -> None:
        self._grip(GRIPPER_MAX_GAP, self.effort)
        self.held = None


class DirectRobot:
    """A ``Robot`` that drives a ``RobotSim`` in this process: the decisions the ROS robot
    (``fsa_evolve.ros.robot.RosRobot``) takes from its topics, with the same parameters
    (``fsa_evolve.robots.robot_params``), taken from the simulation's reports every ``POLL``
    simulated seconds. Where the ROS robot waits in wall time, this one waits in simulated
    time; a simulation at rest has nothing more to report, so a wait ends there."""

    POLL = 0.01  # simulated seconds between two looks at the simulation (one control chunk)

    def __init__(self, sim: RobotSim, params: dict | None = None) -> None:
        from fsa_evolve.robots import robot_params

        self.sim = sim
        self.p = robot_params(params)

    def arm_joints(self) -> np.ndarray:
        return self.sim.q.copy()

    def follow(self, times: Sequence[float], points: np.ndarray) -> str:
        """``reached`` once every joint is within ``goal_tolerance`` of the last point and slower
        than ``still_velocity``; ``stalled`` when, having moved, the joints stay that slow for
        ``stall_time`` elsewhere, when ``time_factor`` times the duration (plus 5 s) has passed,
        or when the simulation comes to rest short of the goal."""
        sim, p = self.sim, self.p
        goal = np.asarray(points, dtype=float)[-1]
        sim.command_arm(times, points)
        tolerance, still, stall_time = float(p["goal_tolerance"]), float(p["still_velocity"]), float(p["stall_time"])
        limit = sim.time + float(p["time_factor"]) * float(times[-1]) + 5.0
        moved, still_since = False, None
        while True:
            slow = bool(np.all(np.abs(sim.v) <= still))
            moved = moved or not slow
            if slow and np.all(np.abs(sim.q - goal) <= tolerance):
                return "reached"
            still_since = (sim.time if still_since is None else still_since) if slow and moved else None
            if (still_since is not None and sim.time - still_since >= stall_time) or sim.time > limit \
                    or not sim.moving:
                return "stalled"
            sim.advance(self.POLL)

    def grip(self, gap: float, effort: float) -> float:
        """The gap once it has stopped changing for ``grip_settle`` (or was there already), at
        most ``grip_timeout`` after the command."""
        sim, p = self.sim, self.p
        sim.command_gripper(gap, effort)
        started = sim.time
        last, last_change = sim.gap(), started
        moved = abs(last - gap) < 0.002
        while True:
            current = sim.gap()
            if abs(current - last) > 1e-4:
                last, last_change, moved = current, sim.time, True
            if (moved and sim.time - last_change >= float(p["grip_settle"])) \
                    or sim.time - started > float(p["grip_timeout"]) or not sim.moving:
                return float(current)
            sim.advance(self.POLL)

    def gripper_gap(self) -> float:
        return self.sim.gap()

    def detect(self) -> dict[str, Seen] | None:
        seen = self.sim.detect()
        return {d.name: Seen(d.kind, d.size, d.position, d.rotation) for d in seen + [table_seen(self.sim)]} \
            if seen else None

    def move_base(self, dx: float, dy: float) -> str:
        """Succeeded, or, for a motion the base ended early, collided if it went at least
        ``collided_min_motion`` toward the goal, else failed. The simulation first comes to
        rest, as the simulated robot's does through ROS in the wall time a skill takes to
        plan before it drives (what the last motion did is judged before the base moves)."""
        self.settle()
        result = self.sim.move_base(dx, dy)
        if result.outcome == "succeeded":
            return "succeeded"
        toward = float(np.dot(result.motion, np.array([dx, dy]) / max(float(np.hypot(dx, dy)), 1e-9)))
        return "collided" if result.outcome == "collided" and toward >= float(self.p["collided_min_motion"]) \
            else "failed"

    def odometry(self) -> tuple[float, float]:
        return self.sim.truth.rx, self.sim.truth.ry  # the simulated base's odometry is exact

    def settle(self, seconds: float = 60.0) -> None:
        """Let the simulation come to rest (as a validation's driver waits before the referee)."""
        self.sim.advance(seconds)
