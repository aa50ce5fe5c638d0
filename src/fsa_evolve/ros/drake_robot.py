"""The simulated robot node: a Drake-simulated PR2 (``fsa_evolve.drake.robot_sim``) behind a
PR2's standard ROS interfaces, so skills written for the robot run against it unchanged.

Interfaces (names as on a PR2; message types Debian's ROS packages ship):

- ``/joint_states`` (sensor_msgs/JointState): the torso, the right arm, both fingers and
  ``r_gripper_joint`` (the gap between the fingertips), positions and velocities;
- ``/tf``: ``odom`` -> ``base_footprint`` (the base in the world) -> ``base_link`` (static,
  5.1 cm up) -> ``r_gripper_tool_frame`` (the arm's forward kinematics); with ``~robot_tf``
  false only ``odom`` -> ``base_footprint``, the rest left to ``robot_state_publisher`` from
  ``/joint_states`` and ``/robot_description`` (``urdf/pr2.urdf``, the model simulated), as
  ``sim_robot.launch`` runs it;
- ``r_arm_controller/command`` and ``torso_controller/command`` (trajectory_msgs/JointTrajectory):
  joint trajectories, tracked with the arm's PD control. Two trajectories with the same
  nonzero ``header.stamp`` start together;
- ``r_gripper_controller/command`` (trajectory_msgs/JointTrajectory): one point, ``positions``
  the gap (0 to 0.08 m) and ``effort`` the force (reported, not limiting);
- ``detections`` (visualization_msgs/MarkerArray): each object standing on the table (``ns``
  its name, ``text`` its kind, a CUBE or CYLINDER of its size, its pose in
  ``~detection_frame``) and the table (``ns`` "table"), with the world's detection noise; a
  miss is an empty array. One array for each message on ``detections/request``
  (std_msgs/Empty), and ``~detection_rate`` arrays per second if above 0;
- ``move_base`` (move_base_msgs/MoveBaseAction): a goal in ``base_link``, ``base_footprint``
  or ``odom``, facing the table (this base does not turn). Aborted with the world's odds of
  an aborted motion, or when the base stops at contact with the table (after moving part
  of the way); the base moves at ``~base_speed``;
- ``~reset`` (fsa_evolve/ResetWorld): validation's scenario ``trial`` of ``seed``;
- ``~referee`` (fsa_evolve/Referee): the world's state that judges a run (JSON).

Parameters: ``~task`` (reach), ``~seed`` (1) and ``~trial`` (0) of the first scenario, ``~rate``
(1.0: simulated seconds per second; higher runs faster, as far as the machine keeps up),
``~publish_rate`` (50 Hz), ``~detection_rate`` (0), ``~detection_frame`` (base_link),
``~base_speed`` (0.3 m/s), ``~faults`` (read at each event, for tests of what a skill does
when the robot misbehaves: ``detections_stop`` (no detections at all), ``move_base_abort``
(every base goal aborted), ``arm_stall`` (the arm's controllers lock up 40 % into each
trajectory)).
"""

from __future__ import annotations

import json
import sys
import threading
import time
from typing import Any

import actionlib
import numpy as np
import rospy
import tf2_ros
from geometry_msgs.msg import TransformStamped
from move_base_msgs.msg import MoveBaseAction, MoveBaseResult
from sensor_msgs.msg import JointState
from std_msgs.msg import Empty
from trajectory_msgs.msg import JointTrajectory
from visualization_msgs.msg import Marker, MarkerArray

from fsa_evolve.drake.pr2 import BASE_LINK_HEIGHT, RotationMatrix
from fsa_evolve.drake.robot_sim import ARM_JOINTS, FINGERS, GRIPPER_JOINT, RobotSim, table_seen
from fsa_evolve.drake.validate import factory
from fsa_evolve.errors import FsaEvolveError, InputError
from fsa_evolve.ros.master import MasterWatch, master_pid
from fsa_evolve.srv import Referee, RefereeResponse, ResetWorld, ResetWorldResponse
from fsa_evolve.streams import Stream, make_rng
from fsa_evolve.tasks import DEFAULT_TASK, get_task

FAULTS = ("detections_stop", "move_base_abort", "arm_stall")
FRAMES = ("base_link", "base_footprint", "odom")
STALL_SHARE = 0.4


def _quaternion(R: np.ndarray) -> tuple[float, float, float, float]:
    q = RotationMatrix(R).ToQuaternion()
    return q.x(), q.y(), q.z(), q.w()


class DrakeRobot:
    def __init__(self, get_param: Any) -> None:
        self.get_param = get_param
        task = get_task(str(get_param("~task", DEFAULT_TASK)), source="~task",
                        where=str(get_param("~base_dir", "")) or None)
        self.make = factory(task, "~task")
        self.rate = float(get_param("~rate", 1.0))
        self.publish_rate = float(get_param("~publish_rate", 50.0))
        self.detection_rate = float(get_param("~detection_rate", 0.0))
        self.frame = str(get_param("~detection_frame", "base_link"))
        self.base_speed = float(get_param("~base_speed", 0.3))
        for name, value in (("~rate", self.rate), ("~publish_rate", self.publish_rate),
                            ("~base_speed", self.base_speed)):
            if not value > 0:
                raise InputError(name, f"must be above 0, not {value}")
        if self.frame not in FRAMES:
            raise InputError("~detection_frame", f"{self.frame!r} is not one of {', '.join(FRAMES)}")
        self.faults()  # a wrong fault name is an error at start, too
        self.lock = threading.RLock()
        self.reset(int(get_param("~seed", 1)), int(get_param("~trial", 0)))
        self.stamps: dict[rospy.Time, float] = {}  # trajectory stamps -> simulated start times
        self.joint_pub = rospy.Publisher("/joint_states", JointState, queue_size=10)
        self.detection_pub = rospy.Publisher("detections", MarkerArray, queue_size=10)
        self.tf = tf2_ros.TransformBroadcaster()
        self.own_tf = bool(get_param("~robot_tf", True))  # False beside robot_state_publisher
        if self.own_tf:
            self.static_tf = tf2_ros.StaticTransformBroadcaster()
            self.static_tf.sendTransform(self._transform("base_footprint", "base_link", (0.0, 0.0, BASE_LINK_HEIGHT),
                                                         (0.0, 0.0, 0.0, 1.0)))
        for topic in ("r_arm_controller/command", "torso_controller/command"):
            rospy.Subscriber(topic, JointTrajectory, self._on_arm, queue_size=10)
        rospy.Subscriber("r_gripper_controller/command", JointTrajectory, self._on_gripper, queue_size=10)
        rospy.Subscriber("detections/request", Empty, lambda _: self._publish_detections(), queue_size=10)
        rospy.Service("~reset", ResetWorld, lambda req: ResetWorldResponse(scenario=self.reset(req.seed, req.trial)))
        rospy.Service("~referee", Referee, lambda req: RefereeResponse(report=json.dumps(self.referee())))
        self.move_base = actionlib.SimpleActionServer("move_base", MoveBaseAction, execute_cb=self._on_move_base,
                                                      auto_start=False)
        self.move_base.start()

    def faults(self) -> set[str]:
        wanted = self.get_param("~faults", []) or []
        unknown = sorted(set(wanted) - set(FAULTS))
        if unknown:
            raise InputError("~faults", f"{unknown[0]!r} is not one of {', '.join(FAULTS)}")
        return set(wanted)

    def reset(self, seed: int, trial: int) -> str:
        make = self.make
        scenario = make.make_scenario(make_rng(seed, Stream.VALIDATE, trial, 0))
        with self.lock:
            self.sim = RobotSim(scenario, make.config, make_rng(seed, Stream.VALIDATE, trial, 1))
            self.base = (self.sim.truth.rx, self.sim.truth.ry)  # where /tf shows the base
            self.seed, self.trial = seed, trial
        rospy.loginfo("simulated robot: seed %d, trial %d: %s", seed, trial, scenario)
        return f"seed {seed}, trial {trial}: {scenario}"[:500]

    def referee(self) -> dict:
        with self.lock:
            return {**self.sim.referee(), "moving": self.sim.moving, "seed": self.seed, "trial": self.trial}

    # --- commands ----------------------------------------------------------------------------
    def _on_arm(self, msg: JointTrajectory) -> None:
        if not msg.points:
            return
        names = list(msg.joint_names)
        unknown = sorted(set(names) - set(ARM_JOINTS))
        if unknown:
            rospy.logerr("simulated robot: a trajectory names joint %r, which it does not have", unknown[0])
            return
        times = [p.time_from_start.to_sec() for p in msg.points]
        points = np.array([list(p.positions) for p in msg.points])
        with self.lock:
            start = None
            if not msg.header.stamp.is_zero():
                start = self.stamps.setdefault(msg.header.stamp, self.sim.time)
                if len(self.stamps) > 100:
                    self.stamps.pop(next(iter(self.stamps)))
            stall = STALL_SHARE * times[-1] if "arm_stall" in self.faults() else None
            self.sim.command_joints(names, times, points, start=start, stall=stall)

    def _on_gripper(self, msg: JointTrajectory) -> None:
        if not msg.points or not msg.points[-1].positions:
            return
        point = msg.points[-1]
        with self.lock:
            self.sim.command_gripper(point.positions[0], point.effort[0] if point.effort else 0.0)

    def _on_move_base(self, goal: Any) -> None:
        pose = goal.target_pose.pose
        frame = goal.target_pose.header.frame_id.lstrip("/") or "base_link"
        q = pose.orientation
        yaw = 2 * np.arctan2(q.z, q.w) if (q.x, q.y, q.z, q.w) != (0, 0, 0, 0) else 0.0
        if frame not in FRAMES:
            self.move_base.set_aborted(MoveBaseResult(), f"no frame {frame!r}; goals in {', '.join(FRAMES)}")
            return
        if abs(yaw) > 1e-3:
            self.move_base.set_aborted(MoveBaseResult(), "this simulated base keeps facing the table: no turns")
            return
        if "move_base_abort" in self.faults():
            self.move_base.set_aborted(MoveBaseResult(), "fault: move_base aborts every goal")
            return
        with self.lock:
            start = (self.sim.truth.rx, self.sim.truth.ry)
            dx, dy = pose.position.x, pose.position.y
            if frame == "odom":
                dx, dy = dx - start[0], dy - start[1]
            result = self.sim.move_base(dx, dy)
        # Show the motion on /tf at the base's speed, then report.
        distance = float(np.hypot(*result.motion))
        seconds = distance / self.base_speed / self.rate
        began = time.monotonic()
        while True:
            f = min(1.0, (time.monotonic() - began) / seconds) if seconds > 0 else 1.0
            with self.lock:
                self.base = (start[0] + f * result.motion[0], start[1] + f * result.motion[1])
            if f >= 1.0 or rospy.is_shutdown():
                break
            if self.move_base.is_preempt_requested():  # already moved in the simulation: show where
                with self.lock:
                    self.base = (self.sim.truth.rx, self.sim.truth.ry)
                self.move_base.set_preempted(MoveBaseResult(), "preempted")
                return
            time.sleep(0.02)
        if result.outcome == "succeeded":
            self.move_base.set_succeeded(MoveBaseResult(), result.reason)
        else:
            self.move_base.set_aborted(MoveBaseResult(), result.reason)

    # --- reports -----------------------------------------------------------------------------
    def _transform(self, parent: str, child: str, xyz: tuple, quat: tuple) -> TransformStamped:
        t = TransformStamped()
        t.header.stamp = rospy.Time.now()
        t.header.frame_id, t.child_frame_id = parent, child
        t.transform.translation.x, t.transform.translation.y, t.transform.translation.z = xyz
        (t.transform.rotation.x, t.transform.rotation.y, t.transform.rotation.z,
         t.transform.rotation.w) = quat
        return t

    def _publish_state(self) -> None:
        with self.lock:
            sim = self.sim
            positions = [*sim.q, *sim.fingers, sim.gap()]
            velocities = [*sim.v, *sim.finger_v, float(sim.finger_v.sum())]
            tool = sim.tool_in_base_link() if self.own_tf else None
            base = self.base
        msg = JointState()
        msg.header.stamp = rospy.Time.now()
        msg.name = [*ARM_JOINTS, *FINGERS, GRIPPER_JOINT]
        msg.position = [float(v) for v in positions]
        msg.velocity = [float(v) for v in velocities]
        self.joint_pub.publish(msg)
        transforms = [self._transform("odom", "base_footprint", (base[0], base[1], 0.0), (0.0, 0.0, 0.0, 1.0))]
        if tool is not None:
            transforms.append(self._transform("base_link", "r_gripper_tool_frame", tuple(tool.translation()),
                                              _quaternion(tool.rotation().matrix())))
        self.tf.sendTransform(transforms)

    def _publish_detections(self) -> None:
        if "detections_stop" in self.faults():
            return
        with self.lock:
            seen = self.sim.detect()
            if seen:
                seen.append(table_seen(self.sim))
            base = (self.sim.truth.rx, self.sim.truth.ry)
        msg = MarkerArray()
        stamp = rospy.Time.now()
        for i, d in enumerate(seen):
            m = Marker()
            m.header.stamp, m.header.frame_id = stamp, self.frame
            m.ns, m.id, m.text = d.name, i, d.kind
            m.type = Marker.CYLINDER if d.kind in ("cylinder", "bottle") else Marker.CUBE
            m.action = Marker.ADD
            x, y, z = d.position
            if self.frame == "base_link":
                z -= BASE_LINK_HEIGHT
            elif self.frame == "odom":
                x, y = x + base[0], y + base[1]
            m.pose.position.x, m.pose.position.y, m.pose.position.z = x, y, z
            (m.pose.orientation.x, m.pose.orientation.y, m.pose.orientation.z,
             m.pose.orientation.w) = _quaternion(d.rotation)
            m.scale.x, m.scale.y, m.scale.z = d.size
            m.color.r, m.color.g, m.color.b, m.color.a = (0.55, 0.4, 0.25, 1.0) if d.name == "table" else \
                (0.2, 0.4, 0.8, 1.0)
            msg.markers.append(m)
        self.detection_pub.publish(msg)

    def spin(self) -> None:
        """Simulate and publish at ``~publish_rate`` until shutdown."""
        period = 1.0 / self.publish_rate
        next_detection = time.monotonic()
        tick = time.monotonic()
        while not rospy.is_shutdown():
            with self.lock:
                self.sim.advance(self.rate * period)
            self._publish_state()
            now = time.monotonic()
            if self.detection_rate > 0 and now >= next_detection:
                self._publish_detections()
                next_detection = now + 1.0 / self.detection_rate
            tick += period
            time.sleep(max(0.0, tick - time.monotonic()))
            tick = max(tick, time.monotonic() - period)  # behind: do not run to catch up


def main() -> int:
    rospy.init_node("sim_robot")
    since = master_pid()
    try:
        robot = DrakeRobot(rospy.get_param)
    except FsaEvolveError as exc:
        print(f"drake_robot: error: {exc}", file=sys.stderr)
        return 2
    rospy.loginfo("simulated robot: up (rate %.1f)", robot.rate)
    MasterWatch(since)  # its topics and services registered again after a roscore restart
    robot.spin()
    return 0
