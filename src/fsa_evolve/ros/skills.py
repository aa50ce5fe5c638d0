"""The skill server node: a task's skills as actionlib servers, ``/skills/<name>`` (Skill.action).

Backends: ``symbolic`` (the offline world) or ``drake`` (the Drake-backed world of
``fsa-evolve validate``): the same skill functions and specs, so the whole robot loop runs
on a machine without a robot. ``ros``: the manipulation skills on a robot, through its
standard interfaces only (``fsa_evolve.ros.robot``; ``fsa_evolve.drake.robot_skills`` plans
and decides): ``~robot`` holds the interfaces' names and tolerances over those of
``config/robots/pr2.yaml``. The simulated PR2 (``sim_robot.launch``) provides them all.

Each skill is served with ``fsa_evolve.ros.serve_skill`` (see its contract): its spec on the
parameter server at ``/skills/<name>``, which is how the executive checks an FSA against
what is actually served. ``~reset`` (ResetWorld) draws a new scenario (symbolic, drake) or
forgets what the robot has seen and holds (ros); ``~events`` (std_msgs/String) tells what
the ros backend's skills did and saw, one line each.

Parameters: ``~task`` (reach; ``package.module:factory`` for a task of one's own, looked for
in ``~base_dir`` too), ``~backend`` (symbolic), ``~seed`` (1: scenario (seed, 12, 0),
skill noise (seed, 12, 1); the ros backend's IK restarts (seed, 6, trial, 2)), ``~delay``
(0 s: extra time each skill takes, as a real one would), ``~skills`` (default:
``Task.served_skills``: every skill of the task's world but ``fsa:`` ones, which the
executive runs itself, plus the skills those call), ``~robot`` (ros).
"""

from __future__ import annotations

import sys
import threading
import time
from typing import Any, Callable

import rospy
from std_msgs.msg import String

from fsa_evolve.errors import FsaEvolveError, InputError
from fsa_evolve.ros.serve import ServedFunction, SkillContext, serve_skill, spin
from fsa_evolve.skills import Skill
from fsa_evolve.streams import Stream, make_rng
from fsa_evolve.srv import ResetWorld, ResetWorldResponse
from fsa_evolve.tasks import DEFAULT_TASK, get_task
from fsa_evolve.tasks.manipulation import SKILLS

SERVE_STREAM = Stream.SKILL_SERVER
ROBOT_SKILLS = SKILLS  # the skills the ros backend drives a robot with (select only writes the blackboard)
BACKENDS = ("symbolic", "drake", "ros")


class SkillServer:
    def __init__(self, get_param: Callable[..., Any]) -> None:
        # A task of one's own (package.module:factory) is also looked for in ~base_dir, the
        # directory the launch file was started from (a node runs in ROS_HOME).
        self.task = get_task(str(get_param("~task", DEFAULT_TASK)), source="~task",
                             where=str(get_param("~base_dir", "")) or None)
        self.backend = str(get_param("~backend", "symbolic"))
        if self.backend not in BACKENDS:
            raise InputError("~backend", f"{self.backend!r} is not one of {', '.join(BACKENDS)}")
        self.delay = float(get_param("~delay", 0.0))
        wanted = get_param("~skills", None)
        self.robot = None
        if self.backend == "ros":
            from fsa_evolve.robots import robot_params
            from fsa_evolve.ros.robot import RosRobot

            self.robot = RosRobot(robot_params(get_param("~robot", {})))
            self.events = rospy.Publisher("~events", String, queue_size=100)
        served = list(self.task.served_skills.skills.values())
        if self.backend == "ros":
            unknown = sorted({s.name for s in served} - set(ROBOT_SKILLS))
            if unknown:
                raise InputError("~task", f"the ros backend has no robot skill {unknown[0]!r}; it has "
                                 + ", ".join(ROBOT_SKILLS))
        if wanted:
            unknown = sorted(set(wanted) - {s.name for s in served})
            if unknown:
                raise InputError("~skills", f"task '{self.task.name}' has no skill {unknown[0]!r}; it has "
                                 + ", ".join(s.name for s in served))
            served = [s for s in served if s.name in wanted]
        self.skills = {s.name: s for s in served}
        self.lock = threading.Lock()  # one skill acts on the world at a time
        self.reset(int(get_param("~seed", 1)), int(get_param("~trial", 0)))
        for skill in self.skills.values():
            serve_skill(skill.spec, self._function(skill), backend=self.backend, lock=self.lock)
        rospy.Service("~reset", ResetWorld,
                      lambda req: ResetWorldResponse(scenario=self.reset(req.seed, req.trial)))

    def reset(self, seed: int, trial: int = 0) -> str:
        make = self.task.make_world
        with self.lock:
            if self.backend == "ros":
                from fsa_evolve.drake.robot_skills import RobotWorld
                from fsa_evolve.drake.validate import factory

                names = [t.name for t in factory(self.task, "~task").make_scenario(make_rng(seed, SERVE_STREAM, 0)).things]
                self.world = RobotWorld(self.robot, names, make_rng(seed, Stream.VALIDATE, trial, 2),
                                        effort=float(self.robot.p["gripper_effort"]))
                self.rng = make_rng(seed, SERVE_STREAM, 1)
                return f"the robot, seed {seed}, trial {trial}: objects {', '.join(names)}"
            if self.backend == "drake":
                from fsa_evolve.drake.validate import factory
                from fsa_evolve.drake.world import DrakeWorld

                make = factory(self.task, "~task")
                scenario = make.make_scenario(make_rng(seed, SERVE_STREAM, 0))
                self.world = DrakeWorld(scenario, make.config, ik_rng=make_rng(seed, SERVE_STREAM, 2))
            else:
                self.world = make(make_rng(seed, SERVE_STREAM, 0))
            self.rng = make_rng(seed, SERVE_STREAM, 1)
        scenario = getattr(self.world, "scenario", None)
        text = f"seed {seed}: {scenario}" if scenario is not None else f"seed {seed}"
        rospy.loginfo("skill server (%s, %s): new world, %s", self.task.name, self.backend, text)
        return text[:500]

    def _function(self, skill: Skill) -> ServedFunction:
        """The skill as a served function: ``~delay`` first (preemptible), then one call."""
        def run(values: tuple[float, ...], board: dict, context: SkillContext) -> str:
            if self.delay:
                context.sleep(self.delay)
            if self.robot is None:
                return skill.run(values, self.world, board, self.rng)
            self.robot.check = context.check
            world = self.world
            seen, before, started = len(world.events), dict(world.seconds), time.perf_counter()
            try:
                return skill.run(values, world, board, self.rng)
            finally:
                for line in world.events[seen:]:
                    self.events.publish(String(data=line))
                spent = {k: v - before.get(k, 0.0) for k, v in world.seconds.items() if v - before.get(k, 0.0) > 0}
                self.events.publish(String(data=f"{skill.name} took {time.perf_counter() - started:.3f} s: " + ", ".join(
                    f"{k} {v:.3f} s" for k, v in sorted(spent.items()))))

        return run


def main() -> int:
    # A unique name unless a launch file gives one, so several servers (one per group of
    # skills) can run side by side; a server restarted under a fixed name works as well.
    rospy.init_node("skill_server", anonymous=True)
    try:
        server = SkillServer(rospy.get_param)
    except FsaEvolveError as exc:
        print(f"skill_server: error: {exc}", file=sys.stderr)
        return 2
    rospy.loginfo("skill server: %s", ", ".join(server.skills))
    spin()
    return 0
