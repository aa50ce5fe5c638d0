"""The skill server node: a task's skills as actionlib servers, ``/skills/<name>`` (Skill.action).

Backends: ``symbolic`` (the offline world) or ``drake`` (the Drake-backed world of
``fsa-evolve validate``): the same skill functions and specs, so the whole robot loop runs
on a machine without a robot. ``pr2``: the real robot's adapters, and only the skills that
have one (``PR2_SKILLS``): ``move_base`` sends a MoveBaseGoal (the relative motion, in
``~base_frame``, default base_link) to the standard ``move_base`` action (``~move_base_action``)
and maps SUCCEEDED to succeeded, ABORTED or REJECTED to failed. A skill without an adapter is
not served, so the executive refuses an FSA that needs it before anything moves.

Each skill is served with ``fsa_evolve.ros.serve_skill`` (see its contract): its spec on the
parameter server at ``/skills/<name>``, which is how the executive checks an FSA against
what is actually served. ``~reset`` (ResetWorld) draws a new scenario.

Parameters: ``~task`` (reach; ``package.module:factory`` for a task of one's own, looked for
in ``~base_dir`` too), ``~backend`` (symbolic), ``~seed`` (1: scenario (seed, 12, 0),
skill noise (seed, 12, 1)), ``~delay`` (0 s: extra time each skill takes, as a real one would),
``~skills`` (default: every skill of the task's world, ``Task.all_skills``, but ``fsa:`` ones,
which the executive runs itself, plus the skills those call).
"""

from __future__ import annotations

import sys
import threading
import time
from typing import Any, Callable

import actionlib
import rospy

from fsa_evolve.errors import FsaEvolveError, InputError
from fsa_evolve.ros.serve import ServedFunction, SkillContext, serve_skill, spin
from fsa_evolve.skills import Skill, SkillLibrary
from fsa_evolve.streams import Stream, make_rng
from fsa_evolve.srv import ResetWorld, ResetWorldResponse
from fsa_evolve.runtime import PREFIX
from fsa_evolve.tasks import DEFAULT_TASK, get_task

SERVE_STREAM = Stream.SKILL_SERVER
BACKENDS = ("symbolic", "drake", "pr2")
PR2_SKILLS = ("move_base",)  # the skills with an adapter on the real robot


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
        if self.backend == "pr2":
            self.move_base = Pr2MoveBase(str(get_param("~move_base_action", "move_base")),
                                         str(get_param("~base_frame", "base_link")),
                                         float(get_param("~move_base_timeout", 60.0)))
        # Every skill of the task's world but fsa: ones (the executive runs those itself), and
        # what the task's fsa: skills call.
        served = {s.name: s for s in self.task.all_skills.skills.values() if not s.name.startswith(PREFIX)}
        for skill in self.task.library.skills.values():
            inner = getattr(skill.run, "library", None)
            if isinstance(inner, SkillLibrary):
                served.update({s.name: s for s in inner.skills.values() if s.name not in served})
        served = list(served.values())
        if self.backend == "pr2":
            missing = sorted(set(wanted or ()) - set(PR2_SKILLS))
            if missing:
                raise InputError("~skills", f"the pr2 backend has no adapter for {missing[0]!r}; it serves "
                                 + ", ".join(PR2_SKILLS))
            served = [s for s in served if s.name in PR2_SKILLS]
        if wanted:
            unknown = sorted(set(wanted) - {s.name for s in served})
            if unknown:
                raise InputError("~skills", f"task '{self.task.name}' has no skill {unknown[0]!r}; it has "
                                 + ", ".join(s.name for s in served))
            served = [s for s in served if s.name in wanted]
        self.skills = {s.name: s for s in served}
        self.lock = threading.Lock()  # one skill acts on the world at a time
        self.reset(int(get_param("~seed", 1)))
        for skill in self.skills.values():
            serve_skill(skill.spec, self._function(skill), backend=self.backend, lock=self.lock)
        rospy.Service("~reset", ResetWorld, lambda req: ResetWorldResponse(scenario=self.reset(req.seed)))

    def reset(self, seed: int) -> str:
        make = self.task.make_world
        with self.lock:
            if self.backend == "pr2":
                self.world, self.rng = None, make_rng(seed, SERVE_STREAM, 1)
                return "the real robot: no scenario to draw"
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
            if self.backend == "pr2":
                return self.move_base(values, context)
            return skill.run(values, self.world, board, self.rng)

        return run


class Pr2MoveBase:
    """The pr2 backend's move_base skill: a relative motion as a MoveBaseGoal."""

    def __init__(self, action: str, frame: str, timeout: float) -> None:
        from move_base_msgs.msg import MoveBaseAction

        self.client = actionlib.SimpleActionClient(action, MoveBaseAction)
        self.action, self.frame, self.timeout = action, frame, timeout

    def __call__(self, values: tuple[float, ...], context: SkillContext) -> str:
        from actionlib_msgs.msg import GoalStatus
        from move_base_msgs.msg import MoveBaseGoal

        if not self.client.wait_for_server(rospy.Duration(5.0)):
            raise SkillNotConfigured(f"move_base: no action server at '{self.action}' (is move_base running?)")
        goal = MoveBaseGoal()
        goal.target_pose.header.frame_id = self.frame
        goal.target_pose.header.stamp = rospy.Time.now()
        goal.target_pose.pose.position.x, goal.target_pose.pose.position.y = values
        goal.target_pose.pose.orientation.w = 1.0
        self.client.send_goal(goal)
        deadline = time.monotonic() + self.timeout
        while not self.client.wait_for_result(rospy.Duration(0.05)):
            if context.preempted() or time.monotonic() > deadline:
                self.client.cancel_goal()
                return "failed"
        return "succeeded" if self.client.get_state() == GoalStatus.SUCCEEDED else "failed"


class SkillNotConfigured(FsaEvolveError):
    pass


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
