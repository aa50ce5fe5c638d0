"""The FSA executive node: runs an FSA parameter file on the robot by calling skill actions.

It loads the FSA (a path, its YAML text, or ``~fsa`` after ``rosparam load``), checks it against the skills
that are actually served (their specs on the parameter server at ``/skills/<name>``, their
action servers answering) before anything moves, then runs it: each state is one Skill goal
to ``/skills/<name>`` with the state's parameter values and the blackboard (JSON), whose
result gives the outcome and the new blackboard. The FSA runs on ``fsa_evolve.runtime``, the
runtime of every other place an FSA runs: this node supplies only the skill call (a goal)
and what to publish at each step, so a state whose skill is ``fsa:<file>`` runs that file's
FSA (to any depth, its steps calling the same skill servers) under the runtime's budget
rule. A per-skill timeout and preemption are enforced; a skill server that dies or stops
answering ends the run ``aborted`` with the reason, and after an outcome no goal is sent.

Interfaces: the action ``~run`` (RunFsa: start, cancel to preempt, start again), the topics
``~status`` (ExecutiveStatus, every step), ``~transitions`` (FsaTransition, one per step at
any depth; both carry the blackboard as JSON), ``~structure`` (FsaStructure, latched, for
drawing) and ``~state_marker`` (visualization_msgs/Marker: the current state as text over the
robot in ``~marker_frame``, default base_link, for RViz). With ``~run_once`` the node runs
``~fsa_path`` (or ``~fsa``) once at start and exits with 0 if it ``succeeded``, 1 otherwise,
2 if the FSA could not be run; it removes ``~run_once`` and ``~fsa_path`` from the master as
it reads them. A relative path is taken from ``~base_dir`` (the launch files set it to the
caller's directory). Parameters: ``~budget`` (50), ``~skill_timeout`` (30 s),
``~connect_timeout`` (10 s).
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path
from typing import Any, Callable, Mapping

import actionlib
import rosgraph
import rospy
from actionlib_msgs.msg import GoalStatus
from std_msgs.msg import Header
from visualization_msgs.msg import Marker

from fsa_evolve.errors import FsaEvolveError, InputError, SkillError
from fsa_evolve.fsa_io import check_fsa_document, read_fsa_document
from fsa_evolve.inputs import MAX_TEXT, parse_yaml
from fsa_evolve.runtime import Machine, Observer, Plan, Step, compile_plan, load_plan, wanted_skills
from fsa_evolve.msg import ExecutiveStatus, FsaMachine, FsaStateInfo, FsaStructure, FsaTransition, RunFsaAction, \
    RunFsaFeedback, RunFsaResult, SkillAction, SkillGoal
from fsa_evolve.ros.goals import ENDED, STOPPED, GoalClient
from fsa_evolve.ros.master import MasterWatch, live_publishers, master_pid
from fsa_evolve.skills import Blackboard, ParamSpec, SkillFunction, SkillSpec

MARKER_HEIGHT = 1.6  # m above the marker's frame: the state's text floats over the robot


class RunAborted(FsaEvolveError):
    """A skill server failed, vanished or did not answer: the run cannot go on."""


class RunPreempted(FsaEvolveError):
    pass


def served_specs(get_param: Callable[..., Any], key: str = "/skills") -> dict[str, SkillSpec]:
    """The specs the skill servers put on the parameter server (under ``key``)."""
    raw = get_param(key, {}) or {}
    if not isinstance(raw, dict):
        raise InputError(key, f"holds a {type(raw).__name__}, not skill specs by name")
    specs = {}
    for name, d in raw.items():
        if not isinstance(d, dict) or "outcomes" not in d:
            continue
        try:
            params = tuple(ParamSpec(p["name"], float(p["lo"]), float(p["hi"]), p.get("unit", ""))
                           for p in d.get("params", []))
            specs[name] = SkillSpec(name, tuple(d["outcomes"]), params, d.get("doc", ""))
        except (KeyError, TypeError, ValueError) as exc:
            what = f"no {exc}" if isinstance(exc, KeyError) else str(exc)
            raise InputError(f"{key}/{name}", f"not a skill spec: {what}") from None
    return specs


def master_unreachable(exc: OSError) -> str:
    return f"the ROS master at {rosgraph.get_master_uri()} did not answer ({exc.strerror or exc})"


class _Gone:
    """Whether the node serving a skill has gone, asked of the master every ``period`` seconds
    while a goal is under way: gone (its port refuses, or nothing is registered) at every look
    for ``grace`` seconds, longer than a restarted master takes to hear from the nodes again
    (``MasterWatch``). A skill may compute for long without a status message (a simulation may
    hold its interpreter), so silence is not death."""

    def __init__(self, topic: str, period: float = 0.5, grace: float = 5.0) -> None:
        self.topic, self.period, self.grace = topic, period, grace
        self.next = time.monotonic() + period
        self.since: float | None = None  # when it was first seen gone, in the current stretch
        self.seen = False

    def __call__(self) -> bool:
        now = time.monotonic()
        if now >= self.next:
            self.next = now + self.period
            if live_publishers(self.topic) == []:
                self.since = now if self.since is None else self.since
                self.seen = now - self.since >= self.grace
            else:
                self.since = None
        return self.seen


class Executive:
    def __init__(self, get_param: Callable[..., Any]) -> None:
        self.get_param = get_param
        self.budget = int(get_param("~budget", 50))
        self.skill_timeout = float(get_param("~skill_timeout", 30.0))
        self.connect_timeout = float(get_param("~connect_timeout", 10.0))
        self.clients: dict[str, GoalClient] = {}
        self.status_pub = rospy.Publisher("~status", ExecutiveStatus, queue_size=20, latch=True)
        self.transition_pub = rospy.Publisher("~transitions", FsaTransition, queue_size=100)
        self.structure_pub = rospy.Publisher("~structure", FsaStructure, queue_size=1, latch=True)
        self.marker_frame = str(get_param("~marker_frame", "base_link"))
        self.marker_pub = rospy.Publisher("~state_marker", Marker, queue_size=20, latch=True)
        self.server = actionlib.SimpleActionServer("~run", RunFsaAction, execute_cb=self._execute, auto_start=False)
        self.server.start()
        self._preempt: Callable[[], bool] = lambda: False
        self._own = self._private()  # put back after a roscore restart

    def _private(self) -> dict[str, Any]:
        own = self.get_param("~", {})
        return own if isinstance(own, dict) else {}

    def restore_parameters(self) -> None:
        """After a roscore restart: the private parameters as this executive last read them."""
        for key, value in self._own.items():
            rospy.set_param(f"~{key}", value)

    # --- loading and checking ---

    def load(self, fsa_path: str = "", fsa_yaml: str = "") -> tuple[Plan, Machine]:
        """The FSA (a file, its YAML text, or ``~fsa``) and the files its fsa: states run,
        checked against the served skills and bound to them; every skill server it needs answers."""
        if fsa_path:
            path = self._path(fsa_path)
            document, source, base = read_fsa_document(path), str(path), path.parent
        elif fsa_yaml:
            source, base = "the goal's fsa_yaml", None
            if len(fsa_yaml) > MAX_TEXT:
                raise InputError(source, f"{len(fsa_yaml)} characters; an FSA file has at most {MAX_TEXT}")
            document = check_fsa_document(parse_yaml(fsa_yaml, source), source)
        else:
            data = self.get_param("~fsa", None)
            self._own = self._private()
            source, base = rospy.resolve_name("~fsa"), None
            if data is None:
                raise InputError(source, "no FSA: give a file (fsa_path), its text (fsa_yaml) or "
                                 f"'rosparam delete {source}; rosparam load FILE {source}'")
            document = check_fsa_document(data, source)
        specs = self._wait_for_specs(wanted_skills(document, base))
        try:
            plan = load_plan(document, specs, source=source, base=base)
        except InputError as exc:
            if "unknown skill" in exc.what:
                served = ", ".join(sorted(specs)) or "none (is a skill server running?)"
                raise InputError(exc.source, f"{exc.what}; skills served now: {served}", exc.where) from None
            raise
        for name in sorted(plan.skills()):
            self._client(name)
        self.structure_pub.publish(self._structure(plan))
        return plan, compile_plan(plan, self._skill)

    def _path(self, fsa_path: str) -> Path:
        """A relative path is the caller's: taken from ``~base_dir`` (the launch file's caller's
        directory), else from this node's working directory."""
        path = Path(fsa_path).expanduser()
        if not path.is_absolute():
            path = Path(str(self.get_param("~base_dir", "") or ".")) / path
        return path.resolve()

    def _wait_for_specs(self, wanted: set[str]) -> dict[str, SkillSpec]:
        """The served specs, once every skill in ``wanted`` is among them or ``connect_timeout``
        has passed (skill servers may still be starting)."""
        deadline = time.monotonic() + self.connect_timeout
        while True:
            specs = served_specs(self.get_param)
            if wanted <= set(specs) or time.monotonic() > deadline or rospy.is_shutdown():
                return specs
            time.sleep(0.1)

    def _client(self, name: str) -> GoalClient:
        """The skill's client, connected now (a server may have been restarted since the last
        run). A skill may compute for long without a word, so only ``~skill_timeout`` ends a
        wait for it."""
        deadline = time.monotonic() + self.connect_timeout
        while live_publishers(f"/skills/{name}/status") == []:  # a server still starting, or a spec left behind
            if time.monotonic() > deadline or rospy.is_shutdown():
                raise InputError(f"/skills/{name}", f"no live node serves this skill within {self.connect_timeout:g} "
                                 "s (its spec on the parameter server outlived its skill server)")
            time.sleep(0.1)
        if name not in self.clients:
            self.clients[name] = GoalClient(f"/skills/{name}", SkillAction, silence=None)
        if not self.clients[name].wait_for_server(self.connect_timeout):
            raise InputError(f"/skills/{name}", f"no skill server answers within {self.connect_timeout:g} s")
        return self.clients[name]

    def _structure(self, plan: Plan) -> FsaStructure:
        machines: dict[str, FsaMachine] = {}

        def add(subs: Mapping[str, Plan]) -> None:  # depth first, each skill once
            for skill, sub in subs.items():
                if skill not in machines:
                    machines[skill] = FsaMachine(skill=skill, fsa=sub.source, start=sub.fsa.start,
                                                 outcomes=list(sub.fsa.outcomes), states=_states(sub))
                    add(sub.subs)

        add(plan.subs)
        return FsaStructure(header=Header(stamp=rospy.Time.now()), fsa=plan.source, start=plan.fsa.start,
                            outcomes=list(plan.fsa.outcomes), states=_states(plan), machines=list(machines.values()))

    # --- running ---

    def _skill(self, name: str) -> SkillFunction:
        """The runtime's hook for the skill ``name``: a goal to its server (its own world and
        random numbers; the runtime's are unused)."""
        return lambda values, world, board, rng: self._call(name, values, board)

    def _call(self, skill: str, values: tuple[float, ...], board: Blackboard) -> str:
        if self._preempt():
            raise RunPreempted("preempted")
        client = self.clients[skill]
        goal = client.send(SkillGoal(skill=skill, params=list(values), blackboard=json.dumps(board)))
        gone = _Gone(f"/skills/{skill}/status")
        waited = client.wait(goal, self.skill_timeout, stop=lambda: self._preempt() or gone())
        if waited == STOPPED and gone.seen:
            goal.cancel()
            raise RunAborted(f"skill '{skill}': its server died during the run (its node is gone)")
        if waited == STOPPED:
            client.cancel(goal)
            raise RunPreempted("preempted")
        if waited != ENDED:
            goal.cancel()
            raise RunAborted(f"skill '{skill}' did not finish within {self.skill_timeout:g} s "
                             "(its server may have died)")
        state, result = client.outcome(goal)
        if state == GoalStatus.LOST:
            raise RunAborted(f"skill '{skill}': its server lost the goal (it died or restarted)")
        if state != GoalStatus.SUCCEEDED or result is None:
            reason = result.reason if result is not None and result.reason else GoalStatus.to_string(state)
            raise RunAborted(f"skill '{skill}' ended {GoalStatus.to_string(state).lower()}: {reason}")
        board.clear()
        board.update(json.loads(result.blackboard or "{}"))
        return result.outcome

    def run(self, plan: Plan, machine: Machine, budget: int = 0,
            feedback: Callable[[str, str, int], None] | None = None) -> tuple[str, int, str, list[str]]:
        """(outcome, steps, reason, trace); outcome 'aborted' or 'preempted' when it could not end.
        Steps and trace are the top machine's; every step at any depth is published."""
        budget = budget or self.budget
        board: Blackboard = {}
        seen = _Publisher(self, plan, budget, feedback, board)
        try:
            outcome = machine.run(None, rng=None, budget=budget, blackboard=board, record=False, observer=seen).outcome
            reason = ""
        except RunPreempted:
            outcome, reason = "preempted", "preempted"
        except (RunAborted, SkillError) as exc:
            outcome, reason = "aborted", str(exc)
        self._status(plan, "", "", seen.last, seen.steps, budget, seen.t0, False, board, outcome, reason)
        return outcome, seen.steps, reason, seen.trace

    def _status(self, plan: Plan, state: str, skill: str, last: str, step: int, budget: int, t0: float,
                running: bool, board: Blackboard, outcome: str = "", reason: str = "") -> None:
        self.status_pub.publish(ExecutiveStatus(
            header=Header(stamp=rospy.Time.now()), fsa=plan.source, state=state, skill=skill, last_outcome=last,
            step=step, budget=budget, elapsed=time.monotonic() - t0, running=running, outcome=outcome,
            reason=reason, blackboard=json.dumps(board, sort_keys=True)))
        self._marker(f"{state} [{skill}]" if running else f"{Path(plan.source).name}: {outcome or 'stopped'}")

    def _marker(self, text: str) -> None:
        """The current state (or the outcome) as text over the robot, for RViz."""
        marker = Marker(header=Header(stamp=rospy.Time.now(), frame_id=self.marker_frame), ns="fsa_state", id=0,
                        type=Marker.TEXT_VIEW_FACING, action=Marker.ADD, text=text)
        marker.pose.position.z, marker.pose.orientation.w = MARKER_HEIGHT, 1.0
        marker.scale.z = 0.12
        marker.color.r = marker.color.g = marker.color.b = marker.color.a = 1.0
        self.marker_pub.publish(marker)

    def _execute(self, goal: Any) -> None:
        try:
            plan, machine = self.load(goal.fsa_path, goal.fsa_yaml)
        except FsaEvolveError as exc:
            self.server.set_aborted(RunFsaResult(outcome="aborted", steps=0, reason=str(exc)))
            return
        except OSError as exc:  # the parameter server did not answer
            self.server.set_aborted(RunFsaResult(outcome="aborted", steps=0, reason=master_unreachable(exc)))
            return
        self._preempt = self.server.is_preempt_requested

        def feedback(state: str, skill: str, step: int) -> None:
            self.server.publish_feedback(RunFsaFeedback(state=state, skill=skill, step=step))

        outcome, steps, reason, trace = self.run(plan, machine, goal.budget, feedback)
        self._preempt = lambda: False
        result = RunFsaResult(outcome=outcome, steps=steps, reason=reason, trace=trace)
        if outcome == "preempted":
            self.server.set_preempted(result)
        elif outcome == "aborted":
            self.server.set_aborted(result)
        else:
            self.server.set_succeeded(result)


def _states(plan: Plan) -> list[FsaStateInfo]:
    return [FsaStateInfo(name=s.name, skill=s.skill, params=list(s.params),
                         outcomes=[o for o, _ in s.transitions], targets=[t for _, t in s.transitions])
            for s in plan.fsa.states]


class _Publisher(Observer):
    """The executive's observer: status on every step at any depth, a transition message per
    step (each with ``board``, the run's blackboard, as it is then), action feedback and the
    trace for the top machine's steps."""

    def __init__(self, executive: Executive, plan: Plan, budget: int,
                 feedback: Callable[[str, str, int], None] | None, board: Blackboard) -> None:
        self.executive, self.plan, self.budget, self.feedback, self.board = executive, plan, budget, feedback, board
        self.t0 = time.monotonic()
        self.steps, self.last, self.trace = 0, "", []

    def entering(self, step: Step) -> None:
        self.executive._status(self.plan, step.where, step.skill, self.last, self.steps, self.budget, self.t0, True,
                               self.board)
        if self.feedback is not None and not step.path:
            self.feedback(step.state, step.skill, step.number - 1)

    def stepped(self, step: Step) -> None:
        self.executive.transition_pub.publish(FsaTransition(
            header=Header(stamp=rospy.Time.now()), fsa=step.source, path=list(step.path), from_state=step.state,
            outcome=step.outcome, to=step.target, step=step.number,
            blackboard=json.dumps(self.board, sort_keys=True)))
        if not step.path:
            self.steps, self.last = step.number, step.outcome
            self.trace.append(f"{step.state}:{step.outcome}")


def main() -> int:
    rospy.init_node("executive")
    since = master_pid()
    # Run-once settings are taken once and removed, so an executive started later on the same
    # master (robot.launch, rosrun) does not inherit them.
    run_once, fsa_path = bool(rospy.get_param("~run_once", False)), str(rospy.get_param("~fsa_path", ""))
    for key in ("~run_once", "~fsa_path"):
        if rospy.has_param(key):
            rospy.delete_param(key)
    executive = Executive(rospy.get_param)
    MasterWatch(since, on_restart=executive.restore_parameters)
    if not run_once:
        rospy.spin()
        return 0
    try:
        plan, machine = executive.load(fsa_path)
    except (FsaEvolveError, OSError) as exc:
        print(f"executive: error: {master_unreachable(exc) if isinstance(exc, OSError) else exc}", file=sys.stderr)
        rospy.signal_shutdown("bad FSA")  # actionlib's threads would keep the process alive
        return 2
    outcome, steps, reason, trace = executive.run(plan, machine)
    line = f"executive: {Path(plan.source).name}: {outcome} after {steps} step(s)" + (f": {reason}" if reason else "")
    print(line, flush=True)
    rospy.loginfo(line)
    # executive.launch marks this node required, so its end ends the launch, in roslaunch's words
    # "REQUIRED process [executive-N] has died!" whatever the outcome: say so before it does.
    print("executive: ran the FSA once; the launch ends with it (roslaunch reports this as a REQUIRED "
          "process that died)", flush=True)
    rospy.signal_shutdown("ran the FSA once")
    return 0 if outcome == "succeeded" else 1
