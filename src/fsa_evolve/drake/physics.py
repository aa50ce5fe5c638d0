"""Manipulation physics: the PR2's gripper, driven along IK paths by joint PD control, pushes
a box across the table, or grasps one, lifts it and places it on another, in a discrete
contact simulation (Drake's "lagged" approximation; see CONTACT_APPROXIMATION on why not SAP).

The arm is gravity-compensated (its gravity is off, as on the real PR2's controllers); the
boxes and the table feel gravity and friction. Outcomes come from the boxes' poses: a push
moved the box at least ``min_move`` along the push, not tipped, still on the table; a grasp
lifted it; a place left it resting on the other box.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np

from fsa_evolve.drake.pr2 import (CLEARANCE, FINGERS, Pr2Kinematics, RigidTransform, RotationMatrix, TableSpec, add_pr2,
                                  add_table, filter_self_collisions)
from fsa_evolve.drake.reachability import ObjectSpec, kinematics, tool_target
from fsa_evolve.plots import draw_strip
from fsa_evolve.streams import Fixed, fixed_rng
from fsa_evolve.tasks.manipulation import (BAG_WALL, GRASP_APPROACH, GRIP_DEPTH, KINDS, PUSH_BACKOFF, carry_height,
                                           grip_height, release_height)

from pydrake.geometry import Box, Cylinder, Sphere  # noqa: E402
from pydrake.multibody.plant import (AddMultibodyPlant, AddMultibodyPlantSceneGraph, CoulombFriction,  # noqa: E402
                                     MultibodyPlantConfig)
from pydrake.multibody.tree import JointActuatorIndex, PdControllerGains, SpatialInertia, UnitInertia  # noqa: E402
from pydrake.systems.analysis import Simulator  # noqa: E402
from pydrake.systems.framework import DiagramBuilder  # noqa: E402
from pydrake.systems.primitives import TrajectorySource  # noqa: E402
from pydrake.trajectories import PiecewisePolynomial  # noqa: E402

GAINS = {"torso_lift_joint": (20000.0, 2000.0), "r_shoulder_pan_joint": (2000.0, 150.0),
         "r_shoulder_lift_joint": (2000.0, 150.0), "r_upper_arm_roll_joint": (800.0, 60.0),
         "r_elbow_flex_joint": (800.0, 60.0), "r_forearm_roll_joint": (300.0, 20.0),
         "r_wrist_flex_joint": (300.0, 20.0), "r_wrist_roll_joint": (100.0, 8.0),
         "r_gripper_l_finger_joint": (500.0, 20.0), "r_gripper_r_finger_joint": (500.0, 20.0)}
PUSH_CLEARANCE = 0.02  # metres between the arm and the table along a push: at the IK's usual 5 mm the
# palm, pitched down within the approach's tolerance, rides 5 mm over the table and, deflected by the
# pushed object, meets it and stops the stroke
CORNER_RADIUS = 0.002  # metres, the spheres at an item's corners (see Item.corners)
CORNER_DROP = 0.001  # metres those spheres reach beyond the item's bottom and top
TIPPED = np.radians(30.0)  # the box's up axis further than this from vertical
MAX_JOINT_STEP = 0.5  # radians between consecutive waypoints; more means another IK branch
LINE_TOLERANCE = 0.005  # metres the tool may stray from a path's line between two of its waypoints
BRIDGE_STEP = 0.2  # radians a joint may move between two waypoints of a path (2.5 cm takes under 0.1)
BRIDGE_DEPTH = 3  # halvings of a step between two waypoints tried to keep the tool on the line
PATH_ATTEMPTS = 8  # start poses tried (each with a random restart) before a path is called unreachable
QUICK_SEEDS = 3  # random restarts (after the nominal pose) of the kinematics-only check of a path's corners
TOOL_KEY = "@tool"



@dataclass(frozen=True)
class Item(ObjectSpec):
    """A thing on the table: ``box``; ``cylinder`` (diameter = depth); ``bottle`` (a body and a
    neck half as wide); ``bag`` (an open-topped container, walls ``wall`` thick)."""

    kind: str = "box"
    mass: float = 0.3
    friction: float = 0.5
    wall: float = BAG_WALL

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"unknown item kind {self.kind!r}; kinds: {', '.join(KINDS)}")

    def inertia(self) -> SpatialInertia:
        if self.kind in ("cylinder", "bottle"):
            unit = UnitInertia.SolidCylinder(self.depth / 2, self.height, [0.0, 0.0, 1.0])
        else:
            unit = UnitInertia.SolidBox(self.depth, self.width, self.height)
        return SpatialInertia(self.mass, np.zeros(3), unit)

    def shapes(self) -> list[tuple[RigidTransform, Any]]:
        """Collision and visual shapes in the item's frame (its centre)."""
        d, w, h, t = self.depth, self.width, self.height, self.wall
        if self.kind == "box":
            return [(RigidTransform(), Box(d, w, h))]
        if self.kind == "cylinder":
            return [(RigidTransform(), Cylinder(d / 2, h))]
        if self.kind == "bottle":
            return [(RigidTransform([0, 0, -0.15 * h]), Cylinder(d / 2, 0.7 * h)),
                    (RigidTransform([0, 0, 0.35 * h]), Cylinder(d / 4, 0.3 * h))]
        return [(RigidTransform([0, 0, -h / 2 + t / 2]), Box(d, w, t)),
                (RigidTransform([d / 2 - t / 2, 0, 0]), Box(t, w, h)),
                (RigidTransform([-d / 2 + t / 2, 0, 0]), Box(t, w, h)),
                (RigidTransform([0, w / 2 - t / 2, 0]), Box(d, t, h)),
                (RigidTransform([0, -w / 2 + t / 2, 0]), Box(d, t, h))]

    def corners(self) -> list[np.ndarray]:
        """Centres, in the item's frame, of the ``CORNER_RADIUS`` spheres on which it stands
        (and lies): at a box's (bag's) eight corners, at eight points round each rim of a
        cylinder (a bottle's body), each flush with the item's sides and ``CORNER_DROP`` beyond
        its bottom and top. Drake's point contact between two boxes is one point, the deepest,
        which jumps from corner to corner: a box on the table rocks, and a pushed box pivots on
        one corner, jams and topples. On the spheres it stands on four points, and a gripper's
        fingers still meet its sides, not the spheres."""
        r = CORNER_RADIUS
        d, w, z = self.depth / 2 - r, self.width / 2 - r, self.height / 2 - r + CORNER_DROP
        if self.kind in ("box", "bag"):
            return [np.array([sx * d, sy * w, sz * z]) for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]
        high = 0.2 * self.height + CORNER_DROP - r if self.kind == "bottle" else z
        angles = np.linspace(0.0, 2 * np.pi, 8, endpoint=False)
        return [np.array([d * np.cos(a), d * np.sin(a), height]) for height in (-z, high) for a in angles]

    def register(self, plant: Any, body: Any, name: str, visual: bool) -> None:
        """The item's collision shapes (with ``CORNER_RADIUS`` spheres at its ``corners``) and,
        if ``visual``, its visual shapes, on ``body`` of ``plant``."""
        friction = CoulombFriction(self.friction, self.friction)
        for k, (X_IS, shape) in enumerate(self.shapes()):
            plant.RegisterCollisionGeometry(body, X_IS, shape, f"{name}_{k}", friction)
            if visual:
                plant.RegisterVisualGeometry(body, X_IS, shape, f"{name}_{k}", [0.2, 0.4, 0.8, 1.0])
        for k, p in enumerate(self.corners()):
            plant.RegisterCollisionGeometry(body, RigidTransform(p), Sphere(CORNER_RADIUS), f"{name}_corner{k}",
                                            friction)

    def holds(self, X_WI: RigidTransform, other: "Item", X_WO: RigidTransform) -> bool:
        """Whether ``other`` rests on this item (or, for a bag, inside it), both upright."""
        if _tilt(X_WI) > TIPPED or _tilt(X_WO) > TIPPED:
            return False
        p, q = X_WI.translation(), X_WO.translation()
        gap = np.abs(q[:2] - p[:2])
        if self.kind == "bag":
            inside = np.all(gap < [self.depth / 2 - self.wall, self.width / 2 - self.wall])
            bottom_of_other = q[2] - other.height / 2
            floor = p[2] - self.height / 2 + self.wall
            return bool(inside and floor - 0.01 <= bottom_of_other <= p[2] + self.height / 2)
        on_top = abs(q[2] - (p[2] + self.height / 2 + other.height / 2)) < 0.01
        return bool(on_top and np.all(gap < [self.depth / 2, self.width / 2]))



@dataclass(frozen=True)
class GraspPlaceResult:
    outcome: str  # succeeded (stacked) | failed | unreachable
    reason: str
    lifted: bool = False  # the box rose at least 5 cm with the gripper
    stacked: bool = False  # after release and settling it rests on the other box
    offset: float = 0.0  # horizontal distance between the two boxes' centres at the end
    tilt: float = 0.0
    sim_seconds: float = 0.0
    wall_seconds: float = 0.0
    top_xy: tuple[float, float] | None = None  # where the items ended, base frame
    bottom_xy: tuple[float, float] | None = None
    top_z: float = 0.0


@dataclass(frozen=True)
class PushResult:
    outcome: str  # succeeded | failed | unreachable
    reason: str
    moved: float = 0.0  # metres along the push direction
    lateral: float = 0.0
    tilt: float = 0.0  # radians of the box's up axis from vertical
    on_table: bool = True
    sim_seconds: float = 0.0
    wall_seconds: float = 0.0


def cartesian_path(kin: Pr2Kinematics, corners: Sequence[Sequence[float]], axis: Sequence[float],
                   spacing: float = 0.025, clearance: float = CLEARANCE) -> list[list[np.ndarray]] | None:
    """Joint waypoints for the tool along straight lines through ``corners`` (approach ``axis``).

    Returns one list per corner: the waypoints every ``spacing`` metres from the previous
    corner up to and including this one (the first list holds the first corner alone), or
    ``None`` if the path is unreachable. Following them keeps the tool on the straight lines;
    interpolating joints between distant corners would not.

    Each waypoint's IK starts from the previous solution, prefers joints near it and may move
    no joint further than ``MAX_JOINT_STEP`` from it, so the path stays on one IK branch. The
    local solver sometimes misses a pose between two it solves; such an isolated waypoint is
    dropped (the PD tracking interpolates across it), but corners must be solved and no two
    waypoints in a row may be missing. When the lines cannot be followed from the first
    corner's IK solution, they are followed backwards from the last corner's, then forwards
    again from other restarts: ``PATH_ATTEMPTS`` in all. Every waypoint keeps ``clearance``
    metres between bodies that may collide (see ``PUSH_CLEARANCE``).

    First, each corner is checked with collisions ignored (``corners_reachable``): the same IK
    with fewer constraints, a few milliseconds against seconds for the full search of a path
    that does not exist; a corner out of the arm's reach ends the search there.
    """
    if not corners_reachable(kin, corners, axis):
        return None
    rng = fixed_rng(Fixed.PATH_RESTARTS)
    for attempt in range(PATH_ATTEMPTS):
        backward = attempt % 2 == 1
        order = list(corners[::-1]) if backward else list(corners)
        seeds = kin.random_seeds(4, rng=rng)
        start = kin.ik(order[0], x_axis_B=axis, angle_tolerance=0.2, seeds=seeds[1:],
                       initial_guess=None if attempt == 0 else seeds[0][kin.q_index], clearance=clearance)
        if not start.reachable:
            continue
        path = _path_from(kin, start.q, order, axis, spacing, clearance)
        if path is not None:
            return _reversed(path) if backward else path
    return None


def corners_reachable(kin: Pr2Kinematics, corners: Sequence[Sequence[float]], axis: Sequence[float]) -> bool:
    """Whether every corner has a joint solution when collisions are ignored, from the nominal
    pose or ``QUICK_SEEDS`` restarts (their own stream, so the path's restarts stay the same)."""
    rng = fixed_rng(Fixed.CORNER_RESTARTS)
    return all(kin.ik(corner, x_axis_B=axis, angle_tolerance=0.2, seeds=kin.random_seeds(QUICK_SEEDS, rng=rng),
                      check_collisions=False).reachable for corner in corners)


def _reversed(segments: list[list[np.ndarray]]) -> list[list[np.ndarray]]:
    """A path found from the last corner to the first, as segments from the first to the last."""
    flat = [q for segment in segments for q in segment][::-1]
    ends = np.cumsum([len(segment) for segment in segments])  # flat indices just past each corner, backwards
    corners = sorted(len(flat) - int(end) for end in ends)  # each corner's index in the forward list
    return [flat[: corners[0] + 1]] + [flat[a + 1: b + 1] for a, b in zip(corners, corners[1:])]


def _path_from(kin: Pr2Kinematics, q0: np.ndarray, corners: Sequence[Sequence[float]], axis: Sequence[float],
               spacing: float, clearance: float = CLEARANCE) -> list[list[np.ndarray]] | None:
    segments: list[list[np.ndarray]] = [[q0]]
    previous = q0
    reached = np.asarray(corners[0], dtype=float)  # where the tool is at ``previous``
    missed = 0
    for a, b in zip(corners[:-1], corners[1:]):
        a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
        steps = max(1, int(np.ceil(np.linalg.norm(b - a) / spacing)))
        segment: list[np.ndarray] = []
        for k in range(1, steps + 1):
            is_corner = k == steps
            target = a + (b - a) * k / steps
            result = kin.ik(target, x_axis_B=axis, angle_tolerance=0.2, initial_guess=previous,
                            stay_near=previous, max_step=MAX_JOINT_STEP * (missed + 1), clearance=clearance)
            if not result.reachable:
                missed += 1
                if is_corner or missed > 1:
                    return None
                continue
            between = _bridge(kin, previous, reached, result.q, target, axis, clearance)
            if between is None:
                return None
            missed = 0
            previous, reached = result.q, target
            segment.extend([*between, result.q])
        segments.append(segment)
    return segments


def _bridge(kin: Pr2Kinematics, qa: np.ndarray, pa: np.ndarray, qb: np.ndarray, pb: np.ndarray,
            axis: Sequence[float], clearance: float, depth: int = BRIDGE_DEPTH) -> list[np.ndarray] | None:
    """Waypoints to put between ``qa`` (the tool at ``pa``) and ``qb`` (at ``pb``) so that the
    joints, moving straight from each to the next, keep the tool on the line: none when no
    joint moves more than ``BRIDGE_STEP`` and their midpoint is within ``LINE_TOLERANCE`` of
    the line's; None when no IK solution on the line does within ``depth`` halvings. Two
    solutions of neighbouring poses may lie on either side of a change of the arm's
    configuration: the joints' straight way from one to the other then swings the tool off the
    line, and into the object it pushes."""
    pm = (pa + pb) / 2
    if np.max(np.abs(qb - qa)) <= BRIDGE_STEP and \
            np.linalg.norm(kin.fk((qa + qb) / 2, frame="base_footprint").translation() - pm) <= LINE_TOLERANCE:
        return []
    if depth == 0:
        return None
    middle = kin.ik(pm, x_axis_B=axis, angle_tolerance=0.2, initial_guess=qa, stay_near=qa, max_step=MAX_JOINT_STEP,
                    clearance=clearance)
    if not middle.reachable:
        return None
    left = _bridge(kin, qa, pa, middle.q, pm, axis, clearance, depth - 1)
    right = None if left is None else _bridge(kin, middle.q, pm, qb, pb, axis, clearance, depth - 1)
    return None if right is None else [*left, middle.q, *right]


def _follow(schedule: list[tuple[float, np.ndarray, float]], segment: list[np.ndarray], opening: float,
            seconds: float) -> float:
    """Append knots that sweep ``segment`` evenly over ``seconds``; return the end time."""
    t0 = schedule[-1][0]
    for k, q in enumerate(segment, start=1):
        schedule.append((t0 + seconds * k / len(segment), q, opening))
    return schedule[-1][0]


# Drake's discrete contact solver. With "sap", a cylinder standing on the table with its rim
# within about 2 cm of the edge creeps to the edge and falls off on its own within 2 s (point
# contact, no robot needed; a test shows it stays now); "lagged" keeps it where it stands.
CONTACT_APPROXIMATION = "lagged"


@dataclass
class Scene:
    """The PR2 welded at the origin, a table, and free boxes, ready to follow a schedule."""

    plant: Any
    diagram: Any
    model: Any
    boxes: dict[str, Any]
    joints: tuple[str, ...]

    @classmethod
    def build(cls, table: TableSpec, boxes: dict[str, Item], schedule: list[tuple[float, np.ndarray, float]],
              joints: tuple[str, ...], time_step: float) -> "Scene":
        """``schedule``: (time, joints, finger opening per side) knots, held linearly in between."""
        builder = DiagramBuilder()
        plant, scene_graph = AddMultibodyPlant(
            MultibodyPlantConfig(time_step=time_step, discrete_contact_approximation=CONTACT_APPROXIMATION),
            builder)
        model = add_pr2(plant, X_WB=RigidTransform())
        add_table(plant, table)
        # The floor is a large slab, not a HalfSpace (which Drake warns about on every build).
        plant.RegisterCollisionGeometry(plant.world_body(), RigidTransform([0.0, 0.0, -0.05]),
                                        Box(20.0, 20.0, 0.1), "floor", CoulombFriction(0.8, 0.6))
        bodies = {}
        for name, item in boxes.items():
            body = plant.AddRigidBody(name, plant.AddModelInstance(name), item.inertia())
            item.register(plant, body, name, visual=True)
            bodies[name] = body
        plant.set_gravity_enabled(model, False)
        for i in range(plant.num_actuators()):  # GetJointActuatorIndices(model) is empty before Finalize
            actuator = plant.get_mutable_joint_actuator(JointActuatorIndex(i))
            kp, kd = GAINS[actuator.joint().name()]
            actuator.set_controller_gains(PdControllerGains(p=kp, d=kd))
        plant.Finalize()
        filter_self_collisions(plant, scene_graph, model)
        actuated = [plant.get_joint_actuator(i).joint().name() for i in plant.GetJointActuatorIndices(model)]

        def desired(q: np.ndarray, opening: float) -> list[float]:
            return [opening if n in FINGERS else q[joints.index(n)] for n in actuated]

        times = np.array([t for t, _, _ in schedule])
        knots = np.array([desired(q, w) for _, q, w in schedule]).T
        source = builder.AddSystem(TrajectorySource(PiecewisePolynomial.FirstOrderHold(times, knots),
                                                    output_derivative_order=1))
        builder.Connect(source.get_output_port(), plant.get_desired_state_input_port(model))
        return cls(plant, builder.Build(), model, bodies, joints)

    def run(self, schedule: list[tuple[float, np.ndarray, float]], poses: dict[str, RigidTransform],
            probes: Sequence[float], fingers: float | None = None,
            watch: Callable[[float, Any], None] | None = None) -> list[dict[str, RigidTransform]]:
        """Start at the schedule's first knot (the fingers at ``fingers`` if given: around an
        object already held); return every box's pose, and the tool's (key ``TOOL_KEY``), at
        each probe time (in increasing order). ``watch(t, plant_context)`` is called at each."""
        plant, model = self.plant, self.model
        simulator = Simulator(self.diagram)
        context = simulator.get_mutable_context()
        plant_context = plant.GetMyMutableContextFromRoot(context)
        plant.get_actuation_input_port(model).FixValue(plant_context, np.zeros(plant.num_actuated_dofs(model)))
        q = plant.GetPositions(plant_context)  # position_start() indexes the whole plant's vector
        _, q_start, opening = schedule[0]
        for name, value in zip(self.joints, q_start):
            q[plant.GetJointByName(name, model).position_start()] = value
        for name in FINGERS:
            q[plant.GetJointByName(name, model).position_start()] = opening if fingers is None else fingers
        plant.SetPositions(plant_context, q)
        for name, X_WO in poses.items():
            plant.SetFreeBodyPose(plant_context, self.boxes[name], X_WO)
        tool = plant.GetFrameByName("r_gripper_tool_frame", model)
        seen = []
        for t in probes:
            simulator.AdvanceTo(t)
            if watch is not None:
                watch(t, plant_context)
            frame = {name: plant.EvalBodyPoseInWorld(plant_context, body) for name, body in self.boxes.items()}
            frame[TOOL_KEY] = tool.CalcPoseInWorld(plant_context)
            seen.append(frame)
        return seen


def _record(path: str | Path, scene: Scene, schedule: list, poses: dict, boxes: dict[str, Item],
            table: TableSpec, end_time: float, title: str, frames: int = 8, fingers: float | None = None) -> None:
    """Run the scene again, sampling ``frames`` moments, and draw them as a PNG strip; beside
    it, the clip of the whole simulation for a 3-D replay (``fsa_evolve.drake.replay``)."""
    from fsa_evolve.drake.replay import CLIP_SUFFIX, FPS, geometry_poses, save_clip, scene_geometry

    strip_times = list(np.linspace(0.0, end_time, frames))
    clip_times = list(np.arange(0.0, end_time, 1.0 / FPS)) + [end_time]
    times = sorted(set(strip_times) | set(clip_times))
    watched: dict[str, Any] = {"poses": []}
    wanted = set(clip_times)

    def watch(t: float, plant_context: Any) -> None:
        if "ids" not in watched:
            watched["ids"], watched["specs"], watched["colours"] = scene_geometry(scene.plant, plant_context)
        if t in wanted:
            watched["poses"].append(geometry_poses(scene.plant, plant_context, watched["ids"]))

    snaps = dict(zip(times, scene.run(schedule, poses, times, fingers, watch=watch)))
    strip = [{"t": t, "tool": snaps[t][TOOL_KEY].translation(), "tool_axis": snaps[t][TOOL_KEY].rotation().col(0),
              "boxes": {name: (snaps[t][name].translation(), (o.depth, o.width, o.height), _tilt(snaps[t][name]))
                        for name, o in boxes.items()}} for t in strip_times]
    draw_strip(strip, path, table_height=table.height, table_near_x=table.near_x, title=title)
    save_clip(Path(path).with_suffix(CLIP_SUFFIX), title, watched["specs"], watched["colours"], np.array(clip_times),
              np.array(watched["poses"]))


def _tilt(X_WO: RigidTransform) -> float:
    return float(np.arccos(np.clip(X_WO.rotation().matrix()[2, 2], -1.0, 1.0)))


def simulate_push(
    x: float,
    y: float,
    *,
    distance: float = 0.10,
    min_move: float = 0.05,
    table: TableSpec = TableSpec(),
    obj: Item = Item(),
    time_step: float = 0.002,
    speed: float = 0.10,
    record: str | Path | None = None,
    aim: tuple[float, float] | None = None,
) -> PushResult:
    """Push the box standing at (x, y) in the base frame forward by ``distance``; the gripper
    aims at ``aim`` (where the robot believes the box is; default: where it is)."""
    started = time.perf_counter()
    kin = kinematics(table)
    p_contact, axis = tool_target("push", *(aim or (x, y)), table, obj)
    start = np.array(p_contact) - [PUSH_BACKOFF, 0.0, 0.0]
    end = np.array(p_contact) + [distance + 0.01, 0.0, 0.0]
    path = cartesian_path(kin, [start, end], axis, clearance=PUSH_CLEARANCE)
    if path is None:
        return PushResult("unreachable", "no collision-free IK path for the push",
                          wall_seconds=time.perf_counter() - started)
    settle = 0.2
    schedule = [(0.0, path[0][0], 0.0), (settle, path[0][0], 0.0)]
    _follow(schedule, path[1], 0.0, (distance + 0.05) / speed)
    scene = Scene.build(table, {"box": obj}, schedule, kin.joints, time_step)
    end_time = schedule[-1][0] + 0.5  # let the box settle
    poses = {"box": RigidTransform([x, y, table.height + obj.height / 2])}
    (final,) = scene.run(schedule, poses, [end_time])
    if record is not None:
        _record(record, scene, schedule, poses, {"box": obj}, table, end_time, f"push at ({x:.2f}, {y:.2f})")
    p = final["box"].translation()
    tilt = _tilt(final["box"])
    on_table = bool(p[2] > table.height and table.near_x <= p[0] <= table.near_x + table.depth
                    and abs(p[1]) <= table.width / 2)
    moved, lateral = float(p[0] - x), float(p[1] - y)
    common = dict(moved=moved, lateral=lateral, tilt=tilt, on_table=on_table, sim_seconds=end_time,
                  wall_seconds=time.perf_counter() - started)
    if not on_table:
        return PushResult("failed", "the box fell off the table", **common)
    if tilt > TIPPED:
        return PushResult("failed", f"the box tipped over ({np.degrees(tilt):.0f} degrees)", **common)
    if moved < min_move:
        return PushResult("failed", f"the box moved {moved * 100:.1f} cm, less than {min_move * 100:.0f} cm",
                          **common)
    return PushResult("succeeded", f"pushed {moved * 100:.1f} cm", **common)


def _carry_height(table: TableSpec, top: Item, bottom: Item | None) -> float:
    """Tool height while carrying ``top`` over ``bottom`` (or the table): the symbolic world's."""
    return carry_height(top.height, bottom.height if bottom is not None else 0.0, table.height)


def _release_height(table: TableSpec, top: Item, bottom: Item) -> float:
    """Tool height at which to let go of ``top`` on (in) ``bottom``: the symbolic world's."""
    return release_height(top.height, bottom.kind, bottom.height, table.height, bottom.wall)


def _travel(corners: Sequence[Sequence[float]], i: int, speed: float) -> float:
    """Seconds for the straight line into corner ``i`` at ``speed`` (at least 0.3 s)."""
    return max(0.3, float(np.linalg.norm(np.subtract(corners[i], corners[i - 1]))) / speed)


def _placed(top: Item, bottom: Item, final: dict[str, RigidTransform], *, carried: bool, not_carried: str,
            sim_seconds: float, started: float) -> GraspPlaceResult:
    """The outcome of a place from the items' final poses: carried there, then resting on (in) the other."""
    p_top, p_bottom = final["top"].translation(), final["bottom"].translation()
    offset = float(np.hypot(*(p_top[:2] - p_bottom[:2])))
    stacked = bottom.holds(final["bottom"], top, final["top"])
    common = dict(lifted=carried, stacked=stacked, offset=offset, tilt=_tilt(final["top"]), sim_seconds=sim_seconds,
                  top_xy=(float(p_top[0]), float(p_top[1])), bottom_xy=(float(p_bottom[0]), float(p_bottom[1])),
                  top_z=float(p_top[2]), wall_seconds=time.perf_counter() - started)
    if not carried:
        return GraspPlaceResult("failed", not_carried, **common)
    if not stacked:
        where = "in the bag" if bottom.kind == "bag" else "resting on the other one"
        return GraspPlaceResult("failed", f"the {top.kind} is not {where}", **common)
    done = "in the bag" if bottom.kind == "bag" else "stacked"
    return GraspPlaceResult("succeeded", f"{done}, {offset * 100:.1f} cm off centre", **common)


def simulate_grasp_and_place(
    pick: tuple[float, float],
    place: tuple[float, float] | None,
    *,
    top: Item = Item(depth=0.05, width=0.05, height=0.08, mass=0.2, friction=1.0),
    bottom: Item = Item(depth=0.09, width=0.09, height=0.06, mass=1.5, friction=1.0),
    table: TableSpec = TableSpec(),
    time_step: float = 0.001,
    speed: float = 0.15,
    record: str | Path | None = None,
    aim_pick: tuple[float, float] | None = None,
    aim_place: tuple[float, float] | None = None,
) -> GraspPlaceResult:
    """Grasp ``top`` at ``pick`` from above, lift it, and put it on ``bottom`` at ``place`` (into it,
    if ``bottom`` is a bag). With ``place=None``: grasp and lift only, and no ``bottom``.

    The gripper aims at ``aim_pick`` and ``aim_place`` (where the robot believes the items
    are; default: where they are); the items stand where they are.
    """
    started = time.perf_counter()
    kin = kinematics(table)
    down = [0.0, 0.0, -1.0]
    grip_xy = aim_pick or pick
    grip_z = grip_height(top.height, table.height)  # fingertips 2.5 cm below the top item's top
    carry_z = _carry_height(table, top, bottom if place is not None else None)
    corners = [[*grip_xy, grip_z + GRASP_APPROACH], [*grip_xy, grip_z], [*grip_xy, carry_z]]
    if place is not None:
        drop_xy = aim_place or place
        release_z = _release_height(table, top, bottom)
        corners += [[*drop_xy, carry_z], [*drop_xy, release_z], [*drop_xy, release_z + GRASP_APPROACH]]
    path = cartesian_path(kin, corners, down)
    if path is None:
        return GraspPlaceResult("unreachable", "no collision-free IK path for the grasp"
                                + (" and place" if place is not None else ""),
                                wall_seconds=time.perf_counter() - started)
    open_, closed = 0.04, 0.0
    schedule = [(0.0, path[0][0], open_)]

    def travel(i: int) -> float:
        return _travel(corners, i, speed)

    def hold(opening: float, seconds: float) -> float:
        return _follow(schedule, [schedule[-1][1]], opening, seconds)

    _follow(schedule, path[1], open_, travel(1))  # descend around the box
    grasped = hold(closed, 0.6)  # close the fingers
    _follow(schedule, path[2], closed, travel(2))  # lift
    lifted_at = hold(closed, 0.2)
    items = {"top": top}
    start_poses = {"top": RigidTransform([*pick, table.height + top.height / 2])}
    if place is not None:
        _follow(schedule, path[3], closed, travel(3))  # carry
        _follow(schedule, path[4], closed, travel(4))  # lower onto the bottom box
        hold(open_, 0.5)  # release
        _follow(schedule, path[5], open_, travel(5))  # retreat
        items["bottom"] = bottom
        start_poses["bottom"] = RigidTransform([*place, table.height + bottom.height / 2])
    end_time = schedule[-1][0] + 0.5
    scene = Scene.build(table, items, schedule, kin.joints, time_step)
    at_grasp, at_lift, final = scene.run(schedule, start_poses, [grasped, lifted_at, end_time])
    if record is not None:
        title = f"grasp at ({pick[0]:.2f}, {pick[1]:.2f})"
        if place is not None:
            title += f", place at ({place[0]:.2f}, {place[1]:.2f})"
        _record(record, scene, schedule, start_poses, items, table, end_time, title)
    rise = at_lift["top"].translation()[2] - at_grasp["top"].translation()[2]
    lifted = bool(rise > 0.05)
    p_top = final["top"].translation()
    if place is None:
        return GraspPlaceResult("succeeded" if lifted else "failed",
                                "lifted" if lifted else f"the grasp did not lift the item (rose {rise * 100:.1f} cm)",
                                lifted=lifted, tilt=_tilt(final["top"]), top_xy=(float(p_top[0]), float(p_top[1])),
                                sim_seconds=end_time, wall_seconds=time.perf_counter() - started)
    return _placed(top, bottom, final, carried=lifted,
                   not_carried=f"the grasp did not lift the box (rose {rise * 100:.1f} cm)",
                   sim_seconds=end_time, started=started)


def in_hand(item: Item) -> RigidTransform:
    """The pose of a held item in the tool frame, as a grasp from above leaves it: upright
    along the approach (the tool's x axis, pointing down), its faces square to the fingers
    (which close along the tool's y axis), the fingertips ``GRIP_DEPTH`` below its top.

    Not upright in the world: the tool may lean up to 0.2 rad and turn freely about its
    approach. An item put in the hand square to the world instead met the fingers at that
    lean and turn, and the closing fingers twisted it (a box by 42 degrees in a validation
    trial; it fell off the other one when placed)."""
    R_TI = RotationMatrix(np.array([[0.0, 0.0, -1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]]))
    return RigidTransform(R_TI, [item.height / 2 - GRIP_DEPTH, 0.0, 0.0])


def simulate_place(
    held: tuple[float, float],
    place: tuple[float, float],
    *,
    top: Item,
    bottom: Item,
    table: TableSpec = TableSpec(),
    time_step: float = 0.001,
    speed: float = 0.15,
    record: str | Path | None = None,
    aim_place: tuple[float, float] | None = None,
) -> GraspPlaceResult:
    """Carry ``top``, held in the closed fingers above ``held`` at carrying height, to
    ``aim_place`` (default ``place``), lower it onto ``bottom`` standing at ``place``, let go.

    The simulation starts with the item already in the hand, as a grasp left it (fingertips
    2.5 cm below its top): a place after a grasp and a drive, without re-running the grasp.
    """
    started = time.perf_counter()
    kin = kinematics(table)
    carry_z = _carry_height(table, top, bottom)
    drop_xy = aim_place or place
    release_z = _release_height(table, top, bottom)
    corners = [[*held, carry_z], [*drop_xy, carry_z], [*drop_xy, release_z], [*drop_xy, release_z + GRASP_APPROACH]]
    path = cartesian_path(kin, corners, [0.0, 0.0, -1.0])
    if path is None:
        return GraspPlaceResult("unreachable", "no collision-free IK path for the place",
                                wall_seconds=time.perf_counter() - started)
    open_, closed = 0.04, 0.0
    schedule = [(0.0, path[0][0], closed)]
    settled = _follow(schedule, [schedule[-1][1]], closed, 0.4)  # the grip settles
    _follow(schedule, path[1], closed, _travel(corners, 1, speed))  # carry
    _follow(schedule, path[2], closed, _travel(corners, 2, speed))  # lower
    _follow(schedule, [schedule[-1][1]], open_, 0.5)  # release
    _follow(schedule, path[3], open_, _travel(corners, 3, speed))  # retreat
    end_time = schedule[-1][0] + 0.5
    items = {"top": top, "bottom": bottom}
    scene = Scene.build(table, items, schedule, kin.joints, time_step)
    poses = {"top": kin.fk(path[0][0], frame="base_footprint") @ in_hand(top),
             "bottom": RigidTransform([*place, table.height + bottom.height / 2])}
    grip = min(top.width, top.depth) / 2
    at_start, final = scene.run(schedule, poses, [settled, end_time], fingers=grip)
    if record is not None:
        _record(record, scene, schedule, poses, items, table, end_time,
                f"place at ({place[0]:.2f}, {place[1]:.2f})", fingers=grip)
    held_ok = bool(at_start["top"].translation()[2] > carry_z - top.height / 2 - 0.02)
    return _placed(top, bottom, final, carried=held_ok, not_carried="the item slipped out of the hand",
                   sim_seconds=end_time, started=started)


@dataclass(frozen=True)
class BaseMoveResult:
    outcome: str  # succeeded | collided
    reason: str
    pose: tuple[float, float, float]  # where the base ended (x, y, theta), in the frame of its start
    stopped_at: float = 1.0  # share of the motion done when it stopped


class BaseMotion:
    """The base moving as commanded plus noise, stopped by the first contact with the table.

    Kinematic, not dynamic: the PR2's base is velocity-controlled and slow, so what matters
    is where it ends and whether it meets the table on the way, checked with Drake's geometry
    of the same model every ``check_every`` metres (or 0.05 rad). As on the real PR2, the
    30 cm base itself rolls under a 75 cm table top; the torso column is what stops it at
    the table's edge. The arm is taken to be tucked, so only base and torso count.
    """

    def __init__(self, table: TableSpec = TableSpec(), *, check_every: float = 0.02) -> None:
        builder = DiagramBuilder()
        plant, scene_graph = AddMultibodyPlantSceneGraph(builder, 0.0)
        self.model = add_pr2(plant)  # on its planar joint
        add_table(plant, table)
        plant.Finalize()
        filter_self_collisions(plant, scene_graph, self.model)
        self.plant, self.scene_graph = plant, scene_graph
        self.diagram = builder.Build()
        self.context = self.diagram.CreateDefaultContext()
        self.plant_context = plant.GetMyMutableContextFromRoot(self.context)
        self.sg_context = scene_graph.GetMyContextFromRoot(self.context)
        self.base = plant.GetJointByName("base_planar", self.model)
        self.check_every = check_every
        self.base_geometries = {g for name in ("base_link", "torso_lift_link")
                                for g in plant.GetCollisionGeometriesForBody(plant.GetBodyByName(name, self.model))}

    def base_hits_table(self, pose: Sequence[float]) -> bool:
        self.base.set_pose(self.plant_context, [pose[0], pose[1]], pose[2])
        query = self.scene_graph.get_query_output_port().Eval(self.sg_context)
        for pair in query.ComputePointPairPenetration():
            if pair.id_A in self.base_geometries or pair.id_B in self.base_geometries:
                return True
        return False

    def move(self, start: Sequence[float], command: Sequence[float], *, rng: np.random.Generator,
             noise: tuple[float, float] = (0.02, 0.03)) -> BaseMoveResult:
        """``command`` (forward, left, turn) in the start frame; noise: (m per m, rad per rad) sd."""
        dx, dy, dtheta = command
        distance = float(np.hypot(dx, dy))
        sigma_xy, sigma_theta = noise
        actual = (dx + sigma_xy * distance * rng.normal(), dy + sigma_xy * distance * rng.normal(),
                  dtheta + sigma_theta * abs(dtheta) * rng.normal())
        return self.follow(start, actual)

    def follow(self, start: Sequence[float], motion: Sequence[float]) -> BaseMoveResult:
        """Carry out ``motion`` (forward, left, turn in the start frame) exactly, checking contact."""
        actual = np.asarray(motion, dtype=float)
        distance = float(np.hypot(actual[0], actual[1]))
        dtheta = float(actual[2])
        x0, y0, th0 = start
        c, s = np.cos(th0), np.sin(th0)
        steps = max(1, int(np.ceil(max(distance / self.check_every, abs(dtheta) / 0.05))))
        last = tuple(float(v) for v in start)
        for k in range(1, steps + 1):
            f = k / steps
            ddx, ddy, ddth = actual * f
            pose = (x0 + c * ddx - s * ddy, y0 + s * ddx + c * ddy, th0 + ddth)
            if self.base_hits_table(pose):
                return BaseMoveResult("collided", f"the base met the table after {f:.0%} of the motion",
                                      last, (k - 1) / steps)
            last = tuple(float(v) for v in pose)
        return BaseMoveResult("succeeded", "moved", last, 1.0)
