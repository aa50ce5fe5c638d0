"""A simulated PR2 that runs on: the Drake world of validation as a robot, not as skills.

``DrakeWorld`` simulates one skill at a time and decides its outcome. ``RobotSim`` knows
nothing of skills: it holds one continuous contact simulation (the same PR2 model, table,
objects, PD gains and contact model as the skills' scenes) and takes what a robot's
drivers take: an arm trajectory (joint positions at times), a gripper command (the gap
between the fingers), a base motion, a request to detect the objects. What it reports is
what a robot reports: joint positions and velocities, the tool's pose, detections with the
world's noise and misses, where a base motion ended. The ROS node ``fsa_evolve.ros.drake_robot``
puts these behind standard ROS interfaces.

The simulation advances while something moves: during an arm trajectory or a gripper
motion and ``SETTLE`` simulated seconds after it. Then it rests (nothing is left to move:
the arm holds its pose, the objects lie still), and a command that arrives while it rests
starts from exactly where it stopped.

The base is kinematic, as in ``DrakeWorld``: a motion is drawn (aborted with the world's
odds, noise per metre), followed with the base-and-torso collision check, which stops it at
the table, and the contact scene is then built again around the robot's new pose (about
20 ms). A held object stays in the hand; the table and the other objects stay where they are
in the world. The base does not sweep the arm or what it holds through anything on the way:
a motion is checked against the table alone.

The referee's state (``truth``: pushed, stacked, fallen, held, collisions, the robot's and
the objects' positions) is updated from the physics each time the simulation comes to rest,
with the criteria of the Drake skills: an object pushed is one the arm moved at least
``MIN_PUSH`` forward without holding it, upright and on the table; stacked is one resting
on (in) the other; held, one off every support near the tool with the fingers closed on something;
fallen, one below the table top.
It judges a run; the robot's skills never see it.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np

from fsa_evolve.drake.physics import CONTACT_APPROXIMATION, GAINS, TIPPED, Item, _tilt
from fsa_evolve.drake.pr2 import (ARM, FINGERS, TORSO, RigidTransform, TableSpec, add_pr2, add_table,
                                  filter_self_collisions)
from fsa_evolve.drake.world import _base_motion, item
from fsa_evolve.tasks.manipulation import (TABLE_HALF_WIDTH, TABLE_HEIGHT, TABLE_X, Scenario, WorldConfig,
                                           WorldState)

from pydrake.geometry import Box  # noqa: E402
from pydrake.multibody.plant import AddMultibodyPlant, CoulombFriction, MultibodyPlantConfig  # noqa: E402
from pydrake.multibody.tree import JointActuatorIndex, PdControllerGains  # noqa: E402
from pydrake.systems.analysis import Simulator  # noqa: E402
from pydrake.systems.framework import DiagramBuilder  # noqa: E402

ARM_JOINTS = (TORSO, *ARM)
GRIPPER_JOINT = "r_gripper_joint"  # the gap between the fingertips, as the PR2 reports it
JOINTS = (*ARM_JOINTS, *FINGERS, GRIPPER_JOINT)
GRIPPER_MAX_GAP = 0.08
HELD_GAP = 0.005  # metres between the fingers that mean they closed on something (the grasp skill's test)
# The arm's pose at start: the tool 30 cm ahead and 25 cm right of the base, 1.05 m high,
# pointing down; over anything on the table as the base drives up to it.
READY = (0.308, -0.978, -0.524, -1.503, -2.166, -0.898, -1.271, 0.0)
CHUNK = 0.01  # simulated seconds between two updates of the controllers' set points
SETTLE = 0.5  # simulated seconds the simulation runs on after the last motion ends
FINGER_SPEED = 0.07  # metres per second per finger
MIN_PUSH = 0.05  # metres forward that make a push (as simulate_push's min_move)
TIME_STEP = 0.001


@dataclass(frozen=True)
class Detection:
    """An object seen on the table: its name, kind, size (depth, width, height) and pose in the
    base frame (``base_footprint``): the position with the world's detection noise."""

    name: str
    kind: str
    size: tuple[float, float, float]
    position: tuple[float, float, float]
    rotation: np.ndarray  # 3 x 3


@dataclass(frozen=True)
class BaseResult:
    outcome: str  # succeeded | aborted | collided
    reason: str
    motion: tuple[float, float]  # what the base did, in its start frame


class JointTrajectory:
    """Set points for some of ``ARM_JOINTS`` at times (from its start), held linearly in between,
    as a joint trajectory controller does; ``stall``: the simulated time from its start at which
    the controller locks up (a fault), if any."""

    def __init__(self, joints: Sequence[int], start: float, times: Sequence[float], points: np.ndarray,
                 stall: float | None = None) -> None:
        self.joints = list(joints)
        self.start = start
        self.times = np.asarray(times, dtype=float)
        self.points = np.asarray(points, dtype=float)  # (len(times), len(joints))
        self.end = start + float(self.times[-1])
        self.stall = stall

    def at(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """The set point (positions, velocities) at simulated time ``t``."""
        s = t - self.start
        if self.stall is not None and s >= self.stall:
            s, moving = self.stall, False
        else:
            moving = True
        zero = np.zeros(self.points.shape[1])
        if s >= self.times[-1]:
            return self.points[-1], zero
        k = int(np.searchsorted(self.times, s, side="right"))
        if k == 0:
            return self.points[0], zero
        t0, t1 = self.times[k - 1], self.times[k]
        q0, q1 = self.points[k - 1], self.points[k]
        return q0 + (s - t0) / (t1 - t0) * (q1 - q0), ((q1 - q0) / (t1 - t0) if moving else zero)


class RobotSim:
    """The PR2, a table and the scenario's objects, simulated on (see the module's docstring)."""

    def __init__(self, scenario: Scenario, config: WorldConfig, rng: np.random.Generator, *,
                 arm: Sequence[float] = READY, time_step: float = TIME_STEP) -> None:
        self.truth = WorldState(scenario, config)
        self.config = config
        self.rng = rng
        self.time_step = time_step
        self.items = {t.name: item(t) for t in scenario.things}
        self.q = np.asarray(arm, dtype=float)
        self.v = np.zeros(len(ARM_JOINTS))
        self.fingers = np.array([GRIPPER_MAX_GAP / 2, GRIPPER_MAX_GAP / 2])  # per finger, open
        self.finger_v = np.zeros(2)
        self.finger_goal = GRIPPER_MAX_GAP / 2
        self.finger_set = GRIPPER_MAX_GAP / 2  # the set point, ramping to the goal
        self.effort = 0.0
        self.poses = {t.name: RigidTransform([t.x - self.truth.rx, t.y - self.truth.ry,
                                              TABLE_HEIGHT + t.height / 2]) for t in scenario.things}
        self.time = 0.0
        self.setpoint = self.q.copy()  # where the controllers hold each joint of ARM_JOINTS
        self.trajectories: list[JointTrajectory] = []  # at most one per joint
        self.last_motion = -np.inf  # simulated time at which something last moved
        self._activity_start: dict[str, RigidTransform] | None = None
        self._held_at_start: str | None = None
        self.recorder: SimRecorder | None = None
        self._build()

    # --- the contact scene -------------------------------------------------------------------
    def table(self) -> TableSpec:
        """The scenario's table in the base frame: it stays where it is in the world as the base moves."""
        return TableSpec(height=TABLE_HEIGHT, near_x=TABLE_X - self.truth.rx, width=2 * TABLE_HALF_WIDTH,
                         centre_y=-self.truth.ry)

    def _build(self) -> None:
        builder = DiagramBuilder()
        plant, scene_graph = AddMultibodyPlant(
            MultibodyPlantConfig(time_step=self.time_step, discrete_contact_approximation=CONTACT_APPROXIMATION),
            builder)
        model = add_pr2(plant, X_WB=RigidTransform())
        add_table(plant, self.table())
        plant.RegisterCollisionGeometry(plant.world_body(), RigidTransform([0.0, 0.0, -0.05]),
                                        Box(20.0, 20.0, 0.1), "floor", CoulombFriction(0.8, 0.6))
        self.bodies = {}
        for name, thing in self.items.items():
            body = plant.AddRigidBody(name, plant.AddModelInstance(name), thing.inertia())
            thing.register(plant, body, name, visual=False)
            self.bodies[name] = body
        plant.set_gravity_enabled(model, False)
        for i in range(plant.num_actuators()):
            actuator = plant.get_mutable_joint_actuator(JointActuatorIndex(i))
            kp, kd = GAINS[actuator.joint().name()]
            actuator.set_controller_gains(PdControllerGains(p=kp, d=kd))
        plant.Finalize()
        filter_self_collisions(plant, scene_graph, model)
        self.plant, self.model = plant, model
        self.actuated = [plant.get_joint_actuator(i).joint().name() for i in plant.GetJointActuatorIndices(model)]
        self.simulator = Simulator(builder.Build())
        context = self.simulator.get_mutable_context()
        context.SetTime(self.time)
        self.plant_context = plant.GetMyMutableContextFromRoot(context)
        plant.get_actuation_input_port(model).FixValue(self.plant_context, np.zeros(plant.num_actuated_dofs(model)))
        self._q_at = [plant.GetJointByName(n, model).position_start() for n in (*ARM_JOINTS, *FINGERS)]
        self._v_at = [plant.GetJointByName(n, model).velocity_start() for n in (*ARM_JOINTS, *FINGERS)]
        q = plant.GetPositions(self.plant_context)
        q[self._q_at] = [*self.q, *self.fingers]
        plant.SetPositions(self.plant_context, q)
        for name, X in self.poses.items():
            plant.SetFreeBodyPose(self.plant_context, self.bodies[name], X)
        self.tool = plant.GetFrameByName("r_gripper_tool_frame", model)
        self.base_link = plant.GetFrameByName("base_link", model)
        self._desired(self.time)
        if self.recorder is not None:
            self.recorder.new_scene(self)

    def _desired(self, t: float) -> None:
        q, v = self.setpoint.copy(), np.zeros(len(ARM_JOINTS))
        for trajectory in self.trajectories:
            q[trajectory.joints], v[trajectory.joints] = trajectory.at(t)
        positions, velocities = [], []
        for name in self.actuated:
            if name in FINGERS:
                positions.append(self.finger_set)
                velocities.append(0.0)
            else:
                i = ARM_JOINTS.index(name)
                positions.append(q[i])
                velocities.append(v[i])
        self.plant.get_desired_state_input_port(self.model).FixValue(self.plant_context,
                                                                    np.array(positions + velocities))

    # --- commands ----------------------------------------------------------------------------
    def command_joints(self, names: Sequence[str], times: Sequence[float], points: np.ndarray, *,
                       start: float | None = None, stall: float | None = None) -> None:
        """Follow positions ``points`` (one row per time) of the joints ``names`` (any of
        ``ARM_JOINTS``) from ``start`` (simulated time; default now). A trajectory replaces what
        was being followed on its joints; a first time above 0 starts from their set points."""
        unknown = sorted(set(names) - set(ARM_JOINTS))
        if unknown:
            raise ValueError(f"no joint {unknown[0]!r}; the arm's joints are {', '.join(ARM_JOINTS)}")
        joints = [ARM_JOINTS.index(n) for n in names]
        self._hold(self.time)
        times, points = list(times), np.asarray(points, dtype=float).reshape(len(times), len(joints))
        if times[0] > 0.0:
            times, points = [0.0, *times], np.vstack([self.setpoint[joints], points])
        self.trajectories = [t for t in self.trajectories if not set(t.joints) & set(joints)]
        self.trajectories.append(JointTrajectory(joints, self.time if start is None else start, times, points, stall))
        self._start_activity()

    def command_arm(self, times: Sequence[float], points: np.ndarray, stall: float | None = None) -> None:
        """``command_joints`` for all of ``ARM_JOINTS`` (torso and arm)."""
        self.command_joints(ARM_JOINTS, times, points, stall=stall)

    def _hold(self, t: float) -> None:
        """Fold the trajectories' set points at ``t`` into ``setpoint``."""
        for trajectory in self.trajectories:
            self.setpoint[trajectory.joints] = trajectory.at(t)[0]

    def command_gripper(self, gap: float, effort: float = 0.0) -> None:
        """Open (close) the fingers to ``gap`` metres between them (0 to ``GRIPPER_MAX_GAP``)."""
        self.finger_goal = float(np.clip(gap, 0.0, GRIPPER_MAX_GAP)) / 2
        self.effort = float(effort)
        self._start_activity()

    def _start_activity(self) -> None:
        if self._activity_start is None:
            self._activity_start = dict(self.poses)
            self._held_at_start = self._in_air()
        self.last_motion = self.time

    @property
    def moving(self) -> bool:
        """Whether anything is moving, or settling: the simulation has work to do."""
        return self.time < self.last_motion + SETTLE or self._commanded()

    def _commanded(self) -> bool:
        return any(self.time < t.end for t in self.trajectories) or abs(self.finger_set - self.finger_goal) > 1e-9

    def advance(self, seconds: float) -> None:
        """Simulate ``seconds`` (whole chunks) while anything moves; at rest, nothing happens."""
        end = self.time + seconds
        while self.time < end - 1e-9 and self.moving:
            step = FINGER_SPEED * CHUNK
            self.finger_set += float(np.clip(self.finger_goal - self.finger_set, -step, step))
            self._desired(self.time + CHUNK)
            self.simulator.AdvanceTo(self.time + CHUNK)
            self.time = self.simulator.get_context().get_time()
            if self._commanded():
                self.last_motion = self.time
            self._read()
            if self.recorder is not None:
                self.recorder.sample(self)
            if not self.moving:
                self._came_to_rest()

    def record(self, recorder: "SimRecorder") -> None:
        """Sample the simulation into ``recorder`` from now on."""
        self.recorder = recorder
        recorder.new_scene(self)

    def _read(self) -> None:
        plant, ctx = self.plant, self.plant_context
        q, v = plant.GetPositions(ctx), plant.GetVelocities(ctx)
        n = len(ARM_JOINTS)
        self.q, self.fingers = q[self._q_at][:n], q[self._q_at][n:]
        self.v, self.finger_v = v[self._v_at][:n], v[self._v_at][n:]
        self.poses = {name: plant.EvalBodyPoseInWorld(ctx, body) for name, body in self.bodies.items()}

    def move_base(self, dx: float, dy: float) -> BaseResult:
        """Drive the base by (dx, dy) in its frame: aborted with the world's odds, else the motion
        with its noise, stopped at the table. The scene is built again around the new pose."""
        motion = self.truth.plan_motion(dx, dy, self.rng)  # the world's draws, in its order
        if motion is None:
            return BaseResult("aborted", "the base motion was aborted", (0.0, 0.0))
        result = _base_motion().follow((self.truth.rx, self.truth.ry, 0.0), (motion[0], motion[1], 0.0))
        done = (result.pose[0] - self.truth.rx, result.pose[1] - self.truth.ry)
        held = self._in_air()
        self.truth.shift_robot(result.pose[0], result.pose[1])
        shift = RigidTransform([-done[0], -done[1], 0.0])
        self.poses = {name: X if name == held else shift @ X for name, X in self.poses.items()}
        if self._activity_start is not None:  # an activity that spans the motion: its start in the new frame too
            self._activity_start = {name: X if name == held else shift @ X for name, X in self._activity_start.items()}
        self.setpoint, self.trajectories = self.q.copy(), []  # the arm holds where it is
        self._build()
        if result.outcome == "collided":
            self.truth.collisions += 1
            return BaseResult("collided", f"stopped at contact with the table ({result.reason})", done)
        return BaseResult("succeeded", "moved", done)

    # --- what the robot reports --------------------------------------------------------------
    def gap(self) -> float:
        return float(self.fingers.sum())

    def tool_in_base_link(self) -> RigidTransform:
        return self.plant.CalcRelativeTransform(self.plant_context, self.base_link, self.tool)

    def _supported(self, name: str) -> bool:
        """Resting on the table, on (in) another object, or fallen below the table top."""
        X = self.poses[name]
        thing = self.items[name]
        bottom = X.translation()[2] - _half_height(thing, X)
        if bottom < TABLE_HEIGHT + 0.01:
            return True
        for other, Y in self.poses.items():
            if other != name and self.items[other].holds(Y, thing, X):
                return True
        return False

    def _in_air(self) -> str | None:
        """The object held in the hand: off every support, near the tool, and the fingers
        closed on something (their gap, which reads wider than what they squeeze and
        widest across a box's corners, above ``HELD_GAP`` and short of open). What is off
        every support at rest is in the hand: an object leaning on something beside an open
        hand is not held."""
        tool = self.plant.CalcRelativeTransform(self.plant_context, self.plant.world_frame(), self.tool).translation()
        gap = self.gap()
        if not HELD_GAP < gap < GRIPPER_MAX_GAP - 0.005:
            return None
        for name, X in self.poses.items():
            if not self._supported(name) and np.linalg.norm(X.translation() - tool) < 0.15:
                return name
        return None

    def _on_table(self, X: RigidTransform) -> bool:
        p = X.translation()
        table = self.table()
        return bool(p[2] > TABLE_HEIGHT and table.near_x <= p[0] <= table.near_x + table.depth
                    and abs(p[1] - table.centre_y) <= table.width / 2)

    def detect(self) -> list[Detection]:
        """What perception sees: nothing on a miss (the world's odds), else every object standing
        on the table (or on another object), with the world's noise on its position."""
        config = self.config
        if self.rng.random() >= config.p_detect:
            return []
        held = self._in_air()
        seen = []
        for name, X in self.poses.items():  # scenario order, as WorldState.observe draws
            if name == held or not self._on_table(X):
                continue
            p = X.translation()
            noisy = (p[0] + config.detect_noise * self.rng.normal(), p[1] + config.detect_noise * self.rng.normal(),
                     float(p[2]))
            thing = self.items[name]
            seen.append(Detection(name, thing.kind, (thing.depth, thing.width, thing.height), noisy,
                                  X.rotation().matrix()))
        return seen

    # --- the referee -------------------------------------------------------------------------
    def _came_to_rest(self) -> None:
        truth = self.truth
        held = self._in_air()
        start, self._activity_start = self._activity_start or {}, None
        for name, X in self.poses.items():
            p = X.translation()
            truth.pos[name] = (float(p[0]) + truth.rx, float(p[1]) + truth.ry)
            if p[2] < TABLE_HEIGHT:
                truth.fallen.add(name)
            before = start.get(name)
            if (before is not None and name not in (held, self._held_at_start) and self._on_table(X)
                    and _tilt(X) <= TIPPED and p[0] - before.translation()[0] >= MIN_PUSH):
                truth.pushed = True
        truth.held = held
        truth.stacked = None
        for top, X in self.poses.items():
            for bottom, Y in self.poses.items():
                if top not in (bottom, held) and self.items[bottom].holds(Y, self.items[top], X):
                    truth.stacked = (top, bottom)

    def referee(self) -> dict:
        """The referee's state as plain data (what ``truth_world`` reads back)."""
        t = self.truth
        return {"robot": [t.rx, t.ry], "pos": {k: list(v) for k, v in t.pos.items()}, "held": t.held,
                "pushed": t.pushed, "stacked": list(t.stacked) if t.stacked else None,
                "fallen": sorted(t.fallen), "collisions": t.collisions, "sim_seconds": round(self.time, 3),
                "tilt_degrees": {k: round(float(np.degrees(_tilt(X))), 1) for k, X in self.poses.items()}}


class SimRecorder:
    """The frames of a ``RobotSim`` for 3-D replays and PNG strips (``fsa_evolve.drake.replay``).

    Every ``1 / FPS`` simulated seconds, the pose of each illustration geometry, the tool's and
    the objects'. ``cut`` ends a clip (a skill's share of the run) and writes it, if the
    simulation ran during it: one clip file per contact scene it spans (a base motion builds
    the scene again) and one PNG strip. A skill that only looks or drives the base leaves no clip.
    """

    def __init__(self, strip_frames: int = 8) -> None:
        from fsa_evolve.drake.replay import FPS

        self.period = 1.0 / FPS
        self.strip_frames = strip_frames
        self.segments: list[dict] = []  # closed scenes of the current clip
        self.segment: dict | None = None
        self.next_time = -np.inf

    def new_scene(self, sim: RobotSim) -> None:
        from fsa_evolve.drake.replay import scene_geometry

        self._close()
        ids, specs, colours = scene_geometry(sim.plant, sim.plant_context)
        self.segment = {"ids": ids, "specs": specs, "colours": colours, "times": [], "poses": [], "strip": [],
                        "table": sim.table()}
        self._frame(sim)

    def _close(self) -> None:
        if self.segment is not None and self.segment["times"]:
            self.segments.append(self.segment)
        self.segment = None

    def _frame(self, sim: RobotSim) -> None:
        from fsa_evolve.drake.replay import geometry_poses

        seg = self.segment
        seg["times"].append(sim.time)
        seg["poses"].append(geometry_poses(sim.plant, sim.plant_context, seg["ids"]))
        tool = sim.plant.CalcRelativeTransform(sim.plant_context, sim.plant.world_frame(), sim.tool)
        seg["strip"].append({"t": sim.time, "tool": tool.translation(), "tool_axis": tool.rotation().col(0),
                             "boxes": {name: (X.translation(), (o.depth, o.width, o.height), _tilt(X))
                                       for name, X in sim.poses.items() for o in (sim.items[name],)}})
        self.next_time = sim.time + self.period

    def sample(self, sim: RobotSim) -> None:
        if self.segment is not None and sim.time >= self.next_time - 1e-9:
            self._frame(sim)

    def cut(self, sim: RobotSim, stem: str | Path, title: str) -> list[Path]:
        """End the clip here (with a last frame now) and write ``stem.clip.npz`` (more scenes:
        ``stem_part2.clip.npz`` ...) and ``stem.png``; return the clip files."""
        from fsa_evolve.drake.replay import CLIP_SUFFIX, save_clip
        from fsa_evolve.plots import draw_strip

        if self.segment is not None and (not self.segment["times"] or self.segment["times"][-1] < sim.time):
            self._frame(sim)
        self._close()
        segments, self.segments = [seg for seg in self.segments if len(seg["times"]) > 1], []
        stem = Path(stem)
        written = []
        for i, seg in enumerate(segments):
            path = stem.with_name(stem.name + ("" if i == 0 else f"_part{i + 1}") + CLIP_SUFFIX)
            save_clip(path, title, seg["specs"], seg["colours"], np.array(seg["times"]) - seg["times"][0],
                      np.array(seg["poses"]))
            written.append(path)
        if segments:
            strip = [frame for seg in segments for frame in seg["strip"]]
            picks = np.unique(np.linspace(0, len(strip) - 1, self.strip_frames).round().astype(int))
            table = segments[-1]["table"]
            draw_strip([strip[k] for k in picks], stem.with_suffix(".png"), table_height=table.height,
                       table_near_x=table.near_x, title=title)
        self.segment = None
        self.new_scene(sim)
        return written


def table_seen(sim: RobotSim) -> Detection:
    """The table as perception reports it: a box, its top's centre and size, in the base frame."""
    table = sim.table()
    return Detection("table", "table", (table.depth, table.width, table.thickness),
                     (table.near_x + table.depth / 2, table.centre_y, table.height - table.thickness / 2), np.eye(3))


def _half_height(thing: Item, X: RigidTransform) -> float:
    """Half the vertical extent of the object's box at its pose."""
    R = np.abs(X.rotation().matrix())
    return float(R[2] @ np.array([thing.depth, thing.width, thing.height]) / 2)


def truth_world(scenario: Scenario, config: WorldConfig, referee: dict) -> WorldState:
    """A ``WorldState`` holding a referee's report, for a task's score (an object tilted past
    ``TIPPED`` on the table counts as knocked over)."""
    world = WorldState(scenario, config)
    world.rx, world.ry = referee["robot"]
    world.pos = {k: tuple(v) for k, v in referee["pos"].items()}
    world.held = referee["held"]
    world.pushed = referee["pushed"]
    world.stacked = tuple(referee["stacked"]) if referee["stacked"] else None
    world.fallen = set(referee["fallen"])
    world.toppled = {name for name, degrees in referee.get("tilt_degrees", {}).items()
                     if name not in world.fallen and name != world.held and np.radians(degrees) > TIPPED}
    world.collisions = referee["collisions"]
    return world
