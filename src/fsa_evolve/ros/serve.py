"""Serving a skill to the executive: a spec and a Python function become ``/skills/<name>``.

    import rospy
    from fsa_evolve.ros import serve_skill, spin

    def open_gripper(values, blackboard, context):    # values in the skill's units
        (width,) = values
        ...                                           # drive the robot; call context.check() often
        return "succeeded"                            # one of the spec's outcomes

    rospy.init_node("my_skills", anonymous=True)
    serve_skill(SkillSpec("open_gripper", ("succeeded", "failed"), (ParamSpec("width", 0, 0.09, "m"),)),
                open_gripper)
    spin()

A task's skills, ``run(values, world, blackboard, rng)`` as evolution runs them, are served
as they are by ``serve_task(task, world)``; such a skill reaches its goal through
``current_context()`` (None when evolution or validation runs it), so one function serves
offline and on the robot.

The contract the executive relies on:

- The action is ``fsa_evolve/Skill`` at ``/skills/<name>``: goal ``skill``, ``params`` (the
  state's values mapped to the skill's units: ``lo + (hi - lo) * p``), ``blackboard`` (JSON);
  result ``outcome``, ``reason``, ``blackboard`` (JSON, the blackboard after the skill).
- **Every outcome is a succeeded goal** carrying the outcome, ``failed`` included. An aborted
  goal means the skill could not run (a wrong number of parameters, an outcome it does not
  declare, an exception, its ``timeout``): the executive ends the whole run ``aborted`` with
  the result's ``reason``. A preempted goal (the executive cancelled it) ends it ``preempted``.
- The spec is on the parameter server at ``/skills/<name>``, put there again after a roscore
  restart: ``{outcomes: [..], doc: "..", backend: "..", params: [{name, lo, hi, unit}, ..]}``.
  The executive checks an FSA against these specs before anything moves.
- The function runs in the action server's thread, one goal at a time per skill (pass one
  ``lock`` to several skills that must not act at once). It changes ``blackboard`` in place;
  ``context.feedback(phase)`` publishes feedback; ``context.check()`` raises when the goal
  was cancelled or its ``timeout`` passed, and ``context.sleep(seconds)`` waits checking.
"""

from __future__ import annotations

import json
import threading
import time
from typing import TYPE_CHECKING, Any, Callable, Sequence

import actionlib
import rospy

from fsa_evolve.errors import FsaEvolveError, user_code_error
from fsa_evolve.msg import SkillAction, SkillFeedback, SkillResult
from fsa_evolve.ros.master import MasterWatch, master_pid
from fsa_evolve.skills import Blackboard, Skill, SkillSpec
from fsa_evolve.streams import Stream, make_rng

if TYPE_CHECKING:
    from fsa_evolve.tasks import Task


class Preempted(Exception):
    """The executive cancelled the goal (or the node shuts down)."""


class TimedOut(Exception):
    """The skill ran past its ``timeout``."""


class SkillContext:
    """What a served skill's function may ask of its goal while it runs."""

    def __init__(self, server: actionlib.SimpleActionServer, timeout: float | None) -> None:
        self._server = server
        self.timeout = timeout
        self.started = time.monotonic()

    def preempted(self) -> bool:
        """Whether the executive cancelled the goal (or the node shuts down)."""
        return self._server.is_preempt_requested() or rospy.is_shutdown()

    def check(self) -> None:
        """Raise ``Preempted`` if the goal was cancelled, ``TimedOut`` past the timeout."""
        if self.preempted():
            raise Preempted()
        if self.timeout is not None and time.monotonic() - self.started > self.timeout:
            raise TimedOut()

    def sleep(self, seconds: float) -> None:
        """Wait ``seconds``, checking every 10 ms."""
        deadline = time.monotonic() + seconds
        while True:
            self.check()
            left = deadline - time.monotonic()
            if left <= 0:
                return
            time.sleep(min(0.01, left))

    def feedback(self, phase: str) -> None:
        """Publish ``phase`` as the goal's feedback (``fsa_evolve/Skill`` feedback)."""
        self._server.publish_feedback(SkillFeedback(phase=phase))


# fn(values in the skill's units, blackboard, context) -> outcome
ServedFunction = Callable[[tuple[float, ...], Blackboard, SkillContext], str]

_RUNNING = threading.local()  # the context of the goal a served skill runs in this thread


def current_context() -> SkillContext | None:
    """The ``SkillContext`` of the goal the calling thread's skill serves; None outside a
    served skill (a skill run by evolution, evaluation or validation)."""
    return getattr(_RUNNING, "context", None)


def spec_to_param(spec: SkillSpec, backend: str) -> dict[str, Any]:
    """A spec as the parameter server holds it at ``/skills/<name>``."""
    return {"outcomes": list(spec.outcomes), "doc": spec.doc, "backend": backend,
            "params": [{"name": p.name, "lo": p.lo, "hi": p.hi, "unit": p.unit} for p in spec.params]}


_SERVED: dict[str, "ServedSkill"] = {}  # this node's skills, for the specs after a master restart
_UNSEEN = -1  # no pid is negative
_SINCE: int | None = _UNSEEN  # the master's pid before the first skill registered (for spin's watch)


class ServedSkill:
    """One skill's action server; see the module's contract."""

    def __init__(self, spec: SkillSpec, fn: ServedFunction, *, timeout: float | None = None,
                 backend: str = "python", lock: threading.Lock | None = None) -> None:
        self.spec, self.fn, self.timeout, self.backend = spec, fn, timeout, backend
        self.lock = lock if lock is not None else threading.Lock()
        self.server = actionlib.SimpleActionServer(f"/skills/{spec.name}", SkillAction, execute_cb=self._execute,
                                                   auto_start=False)
        self.server.start()
        self.publish_spec()

    def publish_spec(self) -> None:
        rospy.set_param(f"/skills/{self.spec.name}", spec_to_param(self.spec, self.backend))

    def _abort(self, reason: str, board: str) -> None:
        self.server.set_aborted(SkillResult(outcome="", reason=reason, blackboard=board))

    def _execute(self, goal: Any) -> None:
        spec = self.spec
        if len(goal.params) != spec.n_params:
            self._abort(f"{len(goal.params)} parameters; the skill takes {spec.n_params}", goal.blackboard)
            return
        try:
            board = json.loads(goal.blackboard) if goal.blackboard else {}
        except ValueError as exc:
            self._abort(f"the blackboard is not JSON ({exc})", goal.blackboard)
            return
        if not isinstance(board, dict):
            self._abort("the blackboard is not a JSON object", goal.blackboard)
            return
        context = SkillContext(self.server, self.timeout)
        context.feedback("running")
        try:
            with self.lock:
                context.check()
                _RUNNING.context = context
                try:
                    outcome = self.fn(tuple(goal.params), board, context)
                finally:
                    _RUNNING.context = None
            context.check()
        except Preempted:
            self.server.set_preempted(SkillResult(outcome="", reason="preempted", blackboard=goal.blackboard))
            return
        except TimedOut:
            self._abort(f"did not finish within its timeout of {self.timeout:g} s", goal.blackboard)
            return
        except Exception as exc:  # the skill broke: the run ends aborted with the reason
            rospy.logerr("skill %s: %s: %s", spec.name, type(exc).__name__, exc)
            self._abort(str(exc) if isinstance(exc, FsaEvolveError) else f"{type(exc).__name__}: {exc}",
                        goal.blackboard)
            return
        if outcome not in spec.outcomes:
            self._abort(f"returned {outcome!r}, which it does not declare ({', '.join(spec.outcomes)})",
                        goal.blackboard)
            return
        try:
            text = json.dumps(board)
        except (TypeError, ValueError) as exc:
            self._abort(f"left a blackboard that is not JSON ({exc})", goal.blackboard)
            return
        self.server.set_succeeded(SkillResult(outcome=outcome, reason="", blackboard=text))


def serve_skill(spec: SkillSpec, fn: ServedFunction, *, timeout: float | None = None, backend: str = "python",
                lock: threading.Lock | None = None) -> ServedSkill:
    """Serve ``fn`` as the skill ``spec`` at ``/skills/<spec.name>`` (after ``rospy.init_node``)."""
    if spec.name in _SERVED:
        raise ValueError(f"skill {spec.name!r} is served twice by this node")
    global _SINCE
    if _SINCE == _UNSEEN:
        _SINCE = master_pid()
    served = ServedSkill(spec, fn, timeout=timeout, backend=backend, lock=lock)
    _SERVED[spec.name] = served
    return served


def serve_task(task: "Task", world: Any = None, *, seed: int = 1, skills: Sequence[str] | None = None,
               timeout: float | None = None, backend: str = "python") -> dict[str, ServedSkill]:
    """Serve ``task``'s skills (``Task.served_skills``, or those named in ``skills``) as they
    are: each ``run(values, world, blackboard, rng)`` at ``/skills/<name>``, acting on
    ``world`` (default: the task's own world, drawn from the stream ``(seed, SKILL_SERVER,
    0)``) with the random stream ``(seed, SKILL_SERVER, 1)``, one skill at a time (one lock),
    as the skill server node serves a built-in task. After ``rospy.init_node``; then ``spin()``.
    """
    library = task.served_skills
    names = list(library.skills) if skills is None else list(skills)
    unknown = sorted(set(names) - set(library.skills))
    if unknown:
        raise FsaEvolveError(f"serve_task: task '{task.name}' has no skill {unknown[0]!r} to serve; it has "
                             + ", ".join(library.skills))
    if world is None:
        try:
            world = task.make_world(make_rng(seed, Stream.SKILL_SERVER, 0))
        except Exception as exc:  # a user's world generator: one line, as any user code
            raise user_code_error(task.name, "make_world", exc) from None
    rng, lock = make_rng(seed, Stream.SKILL_SERVER, 1), threading.Lock()

    def served(skill: Skill) -> ServedFunction:
        return lambda values, board, context: skill.run(values, world, board, rng)

    return {name: serve_skill(library.skills[name].spec, served(library.skills[name]), timeout=timeout,
                              backend=backend, lock=lock) for name in names}


def republish_specs() -> None:
    """Every served skill's spec on the parameter server again (after a roscore restart)."""
    for served in _SERVED.values():
        served.publish_spec()


def spin(on_restart: Callable[[], None] | None = None) -> None:
    """``rospy.spin()``, putting the specs back when the roscore restarts (and calling ``on_restart``)."""
    def restarted() -> None:
        republish_specs()
        if on_restart is not None:
            on_restart()

    MasterWatch(master_pid() if _SINCE == _UNSEEN else _SINCE, on_restart=restarted)
    rospy.spin()
