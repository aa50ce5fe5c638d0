"""The FSA executive node: runs an FSA parameter file on the robot by calling skill actions.

It loads the FSA (a path, or ``~fsa`` after ``rosparam load``), checks it against the skills
that are actually served (their specs on the parameter server at ``/skills/<name>``, their
action servers answering) before anything moves, then runs it: each state is one Skill goal
to ``/skills/<name>`` with the state's parameter values and the blackboard (JSON), whose
result gives the outcome and the new blackboard. A state whose skill is ``fsa:<file>`` runs
that FSA (its steps call the same skill servers) and takes its terminal outcome. The step
budget, a per-skill timeout and preemption are enforced; a skill server that dies or stops
answering ends the run ``aborted`` with the reason, and after an outcome no goal is sent.

Interfaces: the action ``~run`` (RunFsa: start, cancel to preempt, start again), the topics
``~status`` (ExecutiveStatus, every step), ``~transitions`` (FsaTransition, one per step) and
``~structure`` (FsaStructure, latched, for drawing). With ``~run_once`` the node runs ``~fsa``
(or ``~fsa_path``) once at start and exits with 0 if it ``succeeded``, 1 otherwise, 2 if the
FSA could not be run. Parameters: ``~budget`` (50), ``~skill_timeout`` (30 s), ``~connect_timeout`` (10 s).
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path
from typing import Any, Callable

import actionlib
import rosgraph
import rospy
from actionlib_msgs.msg import GoalStatus
from std_msgs.msg import Header

from fsa_evolve.errors import FsaEvolveError, InputError
from fsa_evolve.fsa import SkillFsa
from fsa_evolve.fsa_io import check_fsa_document, parse_fsa, read_fsa_document
from fsa_evolve.hierarchy import PREFIX, SUB_BUDGET, resolve
from fsa_evolve.msg import ExecutiveStatus, FsaStateInfo, FsaStructure, FsaTransition, RunFsaAction, RunFsaFeedback, \
    RunFsaResult, SkillAction, SkillGoal
from fsa_evolve.ros.master import MasterWatch
from fsa_evolve.skills import ParamSpec, SkillSpec

TIMEOUT = "timeout"


class RunAborted(FsaEvolveError):
    """A skill server failed, vanished or did not answer: the run cannot go on."""


class RunPreempted(FsaEvolveError):
    pass


def served_specs(get_param: Callable[..., Any]) -> dict[str, SkillSpec]:
    """The specs the skill servers put on the parameter server."""
    raw = get_param("/skills", {}) or {}
    specs = {}
    for name, d in raw.items():
        if not isinstance(d, dict) or "outcomes" not in d:
            continue
        params = tuple(ParamSpec(p["name"], float(p["lo"]), float(p["hi"]), p.get("unit", ""))
                       for p in d.get("params", []))
        specs[name] = SkillSpec(name, tuple(d["outcomes"]), params, d.get("doc", ""))
    return specs


class Plan:
    """A validated FSA with its sub-FSAs (``fsa:`` states), against the served specs."""

    def __init__(self, document: dict[str, Any], source: str, specs: dict[str, SkillSpec]) -> None:
        self.source = source
        self.specs = dict(specs)
        self.subs: dict[str, SkillFsa] = {}
        for name, body in (document.get("states") or {}).items():
            skill = body.get("skill") if isinstance(body, dict) else None
            if isinstance(skill, str) and skill.startswith(PREFIX) and skill not in self.subs:
                path = resolve(skill)
                if not path.is_file():
                    raise InputError(source, f"{skill}: no FSA file {path}", f"states.{name}.skill")
                inner_doc = read_fsa_document(path)
                inner = parse_fsa(inner_doc, specs, source=str(path))
                if any(s.skill.startswith(PREFIX) for s in inner.states):
                    raise InputError(str(path), "an FSA used as a skill may not itself call FSA skills", "states")
                self.subs[skill] = inner
                self.specs[skill] = SkillSpec(skill, (*inner.outcomes, TIMEOUT))
        try:
            self.fsa = parse_fsa(document, self.specs, source=source)
        except InputError as exc:
            if "unknown skill" in str(exc):
                served = ", ".join(sorted(specs)) or "none (is a skill server running?)"
                raise InputError(exc.source, f"{exc.what}; skills served now: {served}", exc.where) from None
            raise

    def skills(self) -> set[str]:
        names = {s.skill for s in self.fsa.states if not s.skill.startswith(PREFIX)}
        for inner in self.subs.values():
            names |= {s.skill for s in inner.states}
        return names


def master_unreachable(exc: OSError) -> str:
    return f"the ROS master at {rosgraph.get_master_uri()} did not answer ({exc.strerror or exc})"


class Executive:
    def __init__(self, get_param: Callable[..., Any]) -> None:
        self.get_param = get_param
        self.budget = int(get_param("~budget", 50))
        self.skill_timeout = float(get_param("~skill_timeout", 30.0))
        self.connect_timeout = float(get_param("~connect_timeout", 10.0))
        self.clients: dict[str, actionlib.SimpleActionClient] = {}
        self.status_pub = rospy.Publisher("~status", ExecutiveStatus, queue_size=20, latch=True)
        self.transition_pub = rospy.Publisher("~transitions", FsaTransition, queue_size=100)
        self.structure_pub = rospy.Publisher("~structure", FsaStructure, queue_size=1, latch=True)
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

    def load(self, fsa_path: str = "") -> Plan:
        if fsa_path:
            document, source = read_fsa_document(fsa_path), fsa_path
        else:
            data = self.get_param("~fsa", None)
            self._own = self._private()
            source = rospy.resolve_name("~fsa")
            if data is None:
                raise InputError(source, "no FSA: give a file (fsa_path) or 'rosparam load FILE " + source + "'")
            document = check_fsa_document(data, source)
        plan = Plan(document, source, self._wait_for_specs(document))
        for name in sorted(plan.skills()):
            self._client(name)
        self.structure_pub.publish(self._structure(plan))
        return plan

    def _wait_for_specs(self, document: dict[str, Any]) -> dict[str, SkillSpec]:
        """The served specs, once every skill the FSA (and its fsa: files) names is among them
        or ``connect_timeout`` has passed (skill servers may still be starting)."""
        wanted = set()
        for body in (document.get("states") or {}).values():
            skill = body.get("skill") if isinstance(body, dict) else None
            if not isinstance(skill, str):
                continue
            if skill.startswith(PREFIX):
                path = resolve(skill)
                if path.is_file():
                    inner = read_fsa_document(path).get("states") or {}
                    wanted |= {b.get("skill") for b in inner.values() if isinstance(b, dict)}
            else:
                wanted.add(skill)
        deadline = time.monotonic() + self.connect_timeout
        while True:
            specs = served_specs(self.get_param)
            if wanted <= set(specs) or time.monotonic() > deadline or rospy.is_shutdown():
                return specs
            time.sleep(0.1)

    def _client(self, name: str) -> actionlib.SimpleActionClient:
        """The skill's client, connected now (a server may have been restarted since the last run)."""
        if name not in self.clients:
            self.clients[name] = actionlib.SimpleActionClient(f"/skills/{name}", SkillAction)
        if not self.clients[name].wait_for_server(rospy.Duration(self.connect_timeout)):
            raise InputError(f"/skills/{name}", f"no skill server answers within {self.connect_timeout:g} s")
        return self.clients[name]

    def _structure(self, plan: Plan) -> FsaStructure:
        states = [FsaStateInfo(name=s.name, skill=s.skill, params=list(s.params),
                               outcomes=[o for o, _ in s.transitions], targets=[t for _, t in s.transitions])
                  for s in plan.fsa.states]
        return FsaStructure(header=Header(stamp=rospy.Time.now()), fsa=plan.source, start=plan.fsa.start,
                            outcomes=list(plan.fsa.outcomes), states=states)

    # --- running ---

    def _call(self, skill: str, values: tuple[float, ...], board: dict) -> str:
        if self._preempt():
            raise RunPreempted("preempted")
        client = self.clients[skill]
        client.send_goal(SkillGoal(skill=skill, params=list(values), blackboard=json.dumps(board)))
        deadline = time.monotonic() + self.skill_timeout
        while not client.wait_for_result(rospy.Duration(0.05)):
            if self._preempt():
                client.cancel_goal()
                client.wait_for_result(rospy.Duration(2.0))
                raise RunPreempted("preempted")
            if time.monotonic() > deadline or rospy.is_shutdown():
                client.cancel_goal()
                raise RunAborted(f"skill '{skill}' did not finish within {self.skill_timeout:g} s "
                                 "(its server may have died)")
        state, result = client.get_state(), client.get_result()
        if state == GoalStatus.LOST:
            raise RunAborted(f"skill '{skill}': its server lost the goal (it died or restarted)")
        if state != GoalStatus.SUCCEEDED or result is None:
            reason = result.reason if result is not None and result.reason else GoalStatus.to_string(state)
            raise RunAborted(f"skill '{skill}' ended {GoalStatus.to_string(state).lower()}: {reason}")
        board.clear()
        board.update(json.loads(result.blackboard or "{}"))
        return result.outcome

    def run(self, plan: Plan, budget: int = 0, feedback: Callable[[str, str, int], None] | None = None
            ) -> tuple[str, int, str, list[str]]:
        """(outcome, steps, reason, trace); outcome 'aborted' or 'preempted' when it could not end."""
        budget = budget or self.budget
        fsa, board = plan.fsa, {}
        states = {s.name: s for s in fsa.states}
        name, steps, trace = fsa.start, 0, []
        t0 = time.monotonic()
        outcome, last = "", ""
        try:
            while steps < budget:
                state = states[name]
                self._status(plan, state.name, state.skill, last, steps, budget, t0, True)
                if feedback is not None:
                    feedback(state.name, state.skill, steps)
                if state.skill.startswith(PREFIX):
                    result = self._run_sub(plan, plan.subs[state.skill], board)
                else:
                    result = self._call(state.skill, plan.specs[state.skill].values(state.params), board)
                steps += 1
                trace.append(f"{state.name}:{result}")
                targets = dict(state.transitions)
                if result not in targets:
                    raise RunAborted(f"skill '{state.skill}' returned '{result}', which it does not declare")
                target, last = targets[result], result
                self.transition_pub.publish(FsaTransition(header=Header(stamp=rospy.Time.now()), from_state=state.name,
                                                          outcome=result, to=target, step=steps))
                if target not in states:
                    outcome = target
                    break
                name = target
            else:
                outcome = TIMEOUT
            reason = ""
        except RunPreempted:
            outcome, reason = "preempted", "preempted"
        except RunAborted as exc:
            outcome, reason = "aborted", str(exc)
        self._status(plan, "", "", last, steps, budget, t0, False, outcome)
        return outcome, steps, reason, trace

    def _run_sub(self, plan: Plan, inner: SkillFsa, board: dict) -> str:
        """An ``fsa:`` state: the inner FSA to its end (or SUB_BUDGET steps), on the same servers."""
        states = {s.name: s for s in inner.states}
        name = inner.start
        for _ in range(SUB_BUDGET):
            state = states[name]
            result = self._call(state.skill, plan.specs[state.skill].values(state.params), board)
            target = dict(state.transitions).get(result)
            if target is None:
                raise RunAborted(f"skill '{state.skill}' returned '{result}', which it does not declare")
            if target not in states:
                return target
            name = target
        return TIMEOUT

    def _status(self, plan: Plan, state: str, skill: str, last: str, step: int, budget: int, t0: float,
                running: bool, outcome: str = "") -> None:
        self.status_pub.publish(ExecutiveStatus(
            header=Header(stamp=rospy.Time.now()), fsa=plan.source, state=state, skill=skill, last_outcome=last,
            step=step, budget=budget, elapsed=time.monotonic() - t0, running=running, outcome=outcome))

    def _execute(self, goal: Any) -> None:
        try:
            plan = self.load(goal.fsa_path)
        except FsaEvolveError as exc:
            self.server.set_aborted(RunFsaResult(outcome="aborted", steps=0, reason=str(exc)))
            return
        except OSError as exc:  # the parameter server did not answer
            self.server.set_aborted(RunFsaResult(outcome="aborted", steps=0, reason=master_unreachable(exc)))
            return
        self._preempt = self.server.is_preempt_requested

        def feedback(state: str, skill: str, step: int) -> None:
            self.server.publish_feedback(RunFsaFeedback(state=state, skill=skill, step=step))

        outcome, steps, reason, trace = self.run(plan, goal.budget, feedback)
        self._preempt = lambda: False
        result = RunFsaResult(outcome=outcome, steps=steps, reason=reason, trace=trace)
        if outcome == "preempted":
            self.server.set_preempted(result)
        elif outcome == "aborted":
            self.server.set_aborted(result)
        else:
            self.server.set_succeeded(result)


def main() -> int:
    rospy.init_node("executive")
    executive = Executive(rospy.get_param)
    MasterWatch(on_restart=executive.restore_parameters)
    if not rospy.get_param("~run_once", False):
        rospy.spin()
        return 0
    try:
        plan = executive.load(str(rospy.get_param("~fsa_path", "")))
    except (FsaEvolveError, OSError) as exc:
        print(f"executive: error: {master_unreachable(exc) if isinstance(exc, OSError) else exc}", file=sys.stderr)
        rospy.signal_shutdown("bad FSA")  # actionlib's threads would keep the process alive
        return 2
    outcome, steps, reason, trace = executive.run(plan)
    line = f"executive: {Path(plan.source).name}: {outcome} after {steps} step(s)" + (f": {reason}" if reason else "")
    print(line, flush=True)
    rospy.loginfo(line)
    rospy.signal_shutdown("ran the FSA once")
    return 0 if outcome == "succeeded" else 1
