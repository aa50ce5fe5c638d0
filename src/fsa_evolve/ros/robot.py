"""A robot through its standard ROS interfaces: the ``Robot`` the manipulation skills drive
(``fsa_evolve.drake.robot_skills``) on a PR2, or on the simulated one (``drake_robot.py``).

What it uses, all named by parameters (``config/robots/pr2.yaml`` holds the PR2's):

- ``joint_states`` (sensor_msgs/JointState): where the joints are; no message for
  ``state_timeout`` seconds means the robot is gone (``RobotLost``: the skill aborts);
- ``arm_command`` and ``torso_command`` (trajectory_msgs/JointTrajectory) for ``arm_joints``
  and ``torso_joint``, sent with one stamp. A trajectory has ``reached`` when every joint is
  within ``goal_tolerance`` of its last point and slower than ``still_velocity``; it has
  ``stalled`` when the joints, having moved, stay that slow for ``stall_time`` seconds
  elsewhere, or when ``time_factor`` times its duration (plus 5 s) has passed;
- ``gripper_command`` (a one-point JointTrajectory: the gap, the effort) and ``gripper_joint``
  in the joint states: a grip ends when the gap, having moved (or being there), stops changing
  for ``grip_settle`` seconds, or after ``grip_timeout``;
- ``detections`` (visualization_msgs/MarkerArray: ``ns`` the object's name, ``text`` its
  kind, the marker's scale its size) requested with ``detection_request`` (std_msgs/Empty):
  the first array after a request, within ``detection_timeout``, is transformed with tf2 into
  ``base_frame``; an empty one, or none while the joint states still come, is a miss;
- ``move_base_action`` (move_base_msgs/MoveBaseAction), the goal in ``goal_frame``: succeeded
  is succeeded; otherwise ``collided`` if the base moved at least ``collided_min_motion``
  toward the goal (``odom_frame`` -> ``base_frame`` on /tf), else failed.
"""

from __future__ import annotations

import threading
import time
from typing import Any, Callable, Sequence

import numpy as np
import rospy
import tf2_ros
from sensor_msgs.msg import JointState
from std_msgs.msg import Empty
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint
from visualization_msgs.msg import MarkerArray

from fsa_evolve.drake.robot_skills import RobotLost, Seen
from fsa_evolve.ros.goals import ENDED, GoalClient


def _matrix(q: Any) -> np.ndarray:
    """The rotation matrix of a geometry_msgs quaternion (normalised)."""
    w, x, y, z = q.w, q.x, q.y, q.z
    n = np.sqrt(w * w + x * x + y * y + z * z) or 1.0
    w, x, y, z = w / n, x / n, y / n, z / n
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


class RosRobot:
    """``Robot`` over ROS topics, an action and tf2 (see the module's docstring)."""

    def __init__(self, params: dict[str, Any]) -> None:
        p = self.p = params
        self.arm = [str(p["torso_joint"]), *map(str, p["arm_joints"])]
        self.check: Callable[[], None] = lambda: None  # the running goal's check (preempted, timed out)
        self._lock = threading.Lock()
        self._joints: dict[str, tuple[float, float]] = {}
        self._joints_at = -np.inf
        self._detections: tuple[float, MarkerArray] | None = None
        self.tf = tf2_ros.Buffer(rospy.Duration(30.0))
        self._listener = tf2_ros.TransformListener(self.tf)
        rospy.Subscriber(p["joint_states"], JointState, self._on_joints, queue_size=10)
        rospy.Subscriber(p["detections"], MarkerArray, self._on_detections, queue_size=10)
        self.arm_pub = rospy.Publisher(p["arm_command"], JointTrajectory, queue_size=10)
        self.torso_pub = rospy.Publisher(p["torso_command"], JointTrajectory, queue_size=10)
        self.gripper_pub = rospy.Publisher(p["gripper_command"], JointTrajectory, queue_size=10)
        self.request_pub = rospy.Publisher(p["detection_request"], Empty, queue_size=10)
        self.move_base_client: GoalClient | None = None

    def _on_joints(self, msg: JointState) -> None:
        with self._lock:
            for i, name in enumerate(msg.name):
                self._joints[name] = (msg.position[i], msg.velocity[i] if i < len(msg.velocity) else 0.0)
            self._joints_at = time.monotonic()

    def _on_detections(self, msg: MarkerArray) -> None:
        with self._lock:
            self._detections = (time.monotonic(), msg)

    def _state(self, names: Sequence[str]) -> tuple[np.ndarray, np.ndarray]:
        """The latest positions and velocities of ``names``; ``RobotLost`` if none are fresh."""
        deadline = time.monotonic() + float(self.p["state_timeout"])
        while True:
            with self._lock:
                fresh = time.monotonic() - self._joints_at <= float(self.p["state_timeout"])
                if fresh and all(n in self._joints for n in names):
                    values = [self._joints[n] for n in names]
                    return np.array([v[0] for v in values]), np.array([v[1] for v in values])
            if time.monotonic() > deadline:
                raise RobotLost(f"no {self.p['joint_states']} with {', '.join(names)} for "
                                f"{self.p['state_timeout']} s: is the robot up?")
            self.check()
            time.sleep(0.01)

    def arm_joints(self) -> np.ndarray:
        return self._state(self.arm)[0]

    def follow(self, times: Sequence[float], points: np.ndarray) -> str:
        points = np.asarray(points, dtype=float)
        stamp = rospy.Time.now()
        for pub, names, columns in ((self.torso_pub, self.arm[:1], slice(0, 1)),
                                    (self.arm_pub, self.arm[1:], slice(1, None))):
            msg = JointTrajectory()
            msg.header.stamp = stamp
            msg.joint_names = list(names)
            for t, q in zip(times, points):
                msg.points.append(JointTrajectoryPoint(positions=[float(v) for v in q[columns]],
                                                       time_from_start=rospy.Duration.from_sec(float(t))))
            pub.publish(msg)
        goal = points[-1]
        tolerance, still = float(self.p["goal_tolerance"]), float(self.p["still_velocity"])
        started = time.monotonic()
        limit = started + float(self.p["time_factor"]) * float(times[-1]) + 5.0
        still_since: float | None = None
        moved = False  # stalled means stopped after moving; a robot that never starts has the time limit
        while True:
            self.check()
            q, v = self._state(self.arm)
            now = time.monotonic()
            slow = bool(np.all(np.abs(v) <= still))
            moved = moved or not slow
            if slow and np.all(np.abs(q - goal) <= tolerance):
                return "reached"
            still_since = (still_since or now) if slow and moved else None
            if still_since is not None and now - still_since >= float(self.p["stall_time"]):
                return "stalled"
            if now > limit:
                return "stalled"
            time.sleep(0.01)

    def grip(self, gap: float, effort: float) -> float:
        msg = JointTrajectory()
        msg.header.stamp = rospy.Time.now()
        msg.joint_names = [self.p["gripper_joint"]]
        msg.points.append(JointTrajectoryPoint(positions=[float(gap)], effort=[float(effort)],
                                               time_from_start=rospy.Duration(0)))
        self.gripper_pub.publish(msg)
        name = str(self.p["gripper_joint"])
        started = time.monotonic()
        last, last_change = self._state([name])[0][0], started
        moved = abs(last - gap) < 0.002  # already there: nothing will change
        while True:
            self.check()
            now = time.monotonic()
            current = self._state([name])[0][0]
            if abs(current - last) > 1e-4:
                last, last_change, moved = current, now, True
            if moved and now - last_change >= float(self.p["grip_settle"]):
                return float(current)
            if now - started > float(self.p["grip_timeout"]):
                return float(current)
            time.sleep(0.01)

    def gripper_gap(self) -> float:
        return float(self._state([str(self.p["gripper_joint"])])[0][0])

    def detect(self) -> dict[str, Seen] | None:
        asked = time.monotonic()
        self.request_pub.publish(Empty())
        deadline = asked + float(self.p["detection_timeout"])
        while True:
            self.check()
            with self._lock:
                got = self._detections
            if got is not None and got[0] >= asked:
                return self._seen(got[1])
            if time.monotonic() > deadline:
                self._state(self.arm)  # no detections: a miss if the robot still answers, else RobotLost
                return None
            time.sleep(0.01)

    def _seen(self, msg: MarkerArray) -> dict[str, Seen] | None:
        seen = {}
        base = str(self.p["base_frame"])
        for m in msg.markers:
            try:
                tf = self.tf.lookup_transform(base, m.header.frame_id, rospy.Time(0), rospy.Duration(1.0))
            except (tf2_ros.LookupException, tf2_ros.ConnectivityException, tf2_ros.ExtrapolationException) as exc:
                rospy.logwarn("detections: no transform %s -> %s: %s", m.header.frame_id, base, exc)
                continue
            R = _matrix(tf.transform.rotation)
            t = tf.transform.translation
            p = R @ [m.pose.position.x, m.pose.position.y, m.pose.position.z] + [t.x, t.y, t.z]
            seen[m.ns] = Seen(m.text or "box", (m.scale.x, m.scale.y, m.scale.z), tuple(float(v) for v in p),
                              R @ _matrix(m.pose.orientation))
        return seen or None

    def _base(self) -> np.ndarray:
        tf = self.tf.lookup_transform(str(self.p["odom_frame"]), str(self.p["base_frame"]), rospy.Time(0),
                                      rospy.Duration(float(self.p["state_timeout"])))
        return np.array([tf.transform.translation.x, tf.transform.translation.y])

    def odometry(self) -> tuple[float, float]:
        try:
            x, y = self._base()
        except tf2_ros.TransformException as exc:
            raise RobotLost(f"no {self.p['odom_frame']} -> {self.p['base_frame']} on /tf: {exc}") from None
        return float(x), float(y)

    def move_base(self, dx: float, dy: float) -> str:
        from actionlib_msgs.msg import GoalStatus
        from move_base_msgs.msg import MoveBaseAction, MoveBaseGoal

        action = str(self.p["move_base_action"])
        if self.move_base_client is None:
            self.move_base_client = GoalClient(action, MoveBaseAction, silence=None)
        client = self.move_base_client
        if not client.wait_for_server(float(self.p["state_timeout"])):
            raise RobotLost(f"move_base: no action server at '{action}' (is move_base running?)")
        try:
            before = self._base()
        except tf2_ros.TransformException as exc:
            raise RobotLost(f"move_base: no {self.p['odom_frame']} -> {self.p['base_frame']} on /tf: {exc}")
        goal = MoveBaseGoal()
        goal.target_pose.header.frame_id = str(self.p["goal_frame"])
        goal.target_pose.header.stamp = rospy.Time.now()
        goal.target_pose.pose.position.x, goal.target_pose.pose.position.y = dx, dy
        goal.target_pose.pose.orientation.w = 1.0
        handle = client.send(goal)
        deadline = time.monotonic() + float(self.p["move_base_timeout"])
        while client.wait(handle, 0.02) != ENDED:
            try:
                self.check()
                self._state(self.arm)  # the robot still answers
            except BaseException:
                handle.cancel()
                raise
            if time.monotonic() > deadline:
                handle.cancel()
                return "failed"
        if client.outcome(handle)[0] == GoalStatus.SUCCEEDED:
            return "succeeded"
        ended = rospy.Time.now()
        try:  # where the base stopped: a transform newer than the result
            self.tf.can_transform(str(self.p["odom_frame"]), str(self.p["base_frame"]), ended, rospy.Duration(1.0))
            after = self._base()
        except tf2_ros.TransformException:
            return "failed"
        moved = float(np.dot(after - before, np.array([dx, dy]) / max(np.hypot(dx, dy), 1e-9)))
        return "collided" if moved >= float(self.p["collided_min_motion"]) else "failed"

