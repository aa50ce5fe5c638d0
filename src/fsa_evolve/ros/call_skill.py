"""A skill declared in YAML as a call of an existing ROS action or service: no Python.

A robot's own servers (``move_base``, a grasp server, a controller's action) become skills
the executive runs and evolution tunes. A file declares one skill::

    format: fsa_evolve/call_skill
    version: 1
    skill: drive_by                      # served at /skills/drive_by
    doc: Drive the base by (dx, dy) in its own frame.
    action: move_base_msgs/MoveBase      # or  service: package/Service
    server: /move_base
    timeout: 60                          # seconds for an action's result; then it is cancelled (end state 'timeout')
    params:                              # the evolved parameters: each fills one goal field
      - {name: dx, lo: -0.6, hi: 0.6, unit: m, field: target_pose.pose.position.x}
      - {name: dy, lo: -0.6, hi: 0.6, unit: m, field: target_pose.pose.position.y, scale: 1.0}
    goal:                                # fixed goal (service: request) fields
      target_pose.header.frame_id: base_link
      target_pose.pose.orientation.w: 1.0
    read: {}                             # goal field: blackboard key (its value at the call)
    outcomes:                            # rules in order, the first that holds gives the outcome
      - {state: succeeded, outcome: moved}
      - {field: some_result_field, equals: 0, outcome: moved}
      - {otherwise: blocked}
    write:                               # blackboard key: result field ('$state': the end state)
      last_drive: $state

A parameter's value in its unit (``lo`` to ``hi``) times ``scale`` (default 1) fills its field.
An action's end state is one of ``succeeded``, ``aborted``, ``preempted`` (the server gave
up), ``rejected``, ``timeout`` (no result within ``timeout``: the goal is cancelled); a
service's is ``succeeded`` (it answered) or ``failed`` (it raised). The rules
see the end state and the result's fields; the last rule is ``otherwise``. The skill's
outcomes are the rules' outcomes, in order. A server that is not there, a blackboard key
that is missing and a cancel from the executive end the goal as any served skill's do (the
contract in ``fsa_evolve.ros.serve``).

``load_call_skill(path)`` reads and checks a file (one-line errors naming the file and the
key) against the message types themselves; ``serve_call_skill`` serves it;
``rosrun fsa_evolve call_skills.py FILE...`` serves files as a node.
"""

from __future__ import annotations

import math
import sys
import threading
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping, Sequence

import actionlib
import genpy
import roslib.message
import rospy
from actionlib_msgs.msg import GoalStatus

from fsa_evolve.errors import FsaEvolveError, InputError
from fsa_evolve.inputs import read_yaml
from fsa_evolve.ros.goals import ENDED, TIMEOUT, GoalClient
from fsa_evolve.ros.serve import Preempted, ServedSkill, SkillContext, serve_skill, spin
from fsa_evolve.skills import Blackboard, ParamSpec, SkillSpec

FORMAT, VERSION = "fsa_evolve/call_skill", 1
_KEYS = ("format", "version", "skill", "doc", "action", "service", "server", "timeout", "params", "goal", "read",
         "outcomes", "write")
ACTION_STATES = {GoalStatus.SUCCEEDED: "succeeded", GoalStatus.ABORTED: "aborted", GoalStatus.PREEMPTED: "preempted",
                 GoalStatus.REJECTED: "rejected", GoalStatus.RECALLED: "preempted", GoalStatus.LOST: "aborted"}
STATES = {"action": ("succeeded", "aborted", "preempted", "rejected", "timeout"),
          "service": ("succeeded", "failed")}
ARTICLE = {"action": "an action", "service": "a service"}
CONNECT = 10.0  # seconds to wait for the server at the first call


@dataclass(frozen=True)
class Param:
    spec: ParamSpec
    field: str
    scale: float = 1.0


@dataclass(frozen=True)
class Rule:
    outcome: str
    state: str | None = None
    field: str | None = None
    equals: Any = None

    def holds(self, state: str, result: Any) -> bool:
        if self.state is not None:
            return state == self.state
        if self.field is not None:
            return result is not None and _get(result, self.field) == self.equals
        return True  # otherwise


@dataclass(frozen=True)
class CallSkill:
    """A checked call-skill file (see the module's docstring)."""

    source: str
    spec: SkillSpec
    kind: str  # "action" or "service"
    type_name: str
    server: str
    timeout: float
    params: tuple[Param, ...]
    goal: Mapping[str, Any]
    read: Mapping[str, str]
    rules: tuple[Rule, ...]
    write: Mapping[str, str]
    classes: tuple[Any, ...] = field(default=(), compare=False)  # action: (Action, Goal); service: (Srv, Request)

    def request(self, values: Sequence[float], board: Blackboard) -> Any:
        """The goal (or service request) for parameter ``values`` and the blackboard now."""
        message = self.classes[1]()
        for name, value in self.goal.items():
            _set(message, name, value)
        for param, value in zip(self.params, values):
            _set(message, param.field, value * param.scale)
        for name, key in self.read.items():
            if key not in board:
                raise FsaEvolveError(f"skill '{self.spec.name}': the blackboard has no '{key}' for {name}")
            try:
                _set(message, name, board[key])
            except (TypeError, ValueError):
                raise FsaEvolveError(f"skill '{self.spec.name}': the blackboard's '{key}' is {board[key]!r}, "
                                     f"which does not fit {name}") from None
        return message

    def outcome(self, state: str, result: Any) -> str:
        return next(rule.outcome for rule in self.rules if rule.holds(state, result))

    def written(self, state: str, result: Any) -> dict[str, Any]:
        return {key: state if name == "$state" else _plain(_get(result, name)) if result is not None else None
                for key, name in self.write.items()}


# --- messages -------------------------------------------------------------------------------


def _walk(message: Any, path: str) -> tuple[Any, str]:
    """The message holding the last part of the dotted ``path``, and that part."""
    *parents, last = path.split(".")
    for part in parents:
        message = getattr(message, part)
    return message, last


def _get(message: Any, path: str) -> Any:
    holder, last = _walk(message, path)
    return getattr(holder, last)


def _set(message: Any, path: str, value: Any) -> None:
    holder, last = _walk(message, path)
    current = getattr(holder, last)
    if isinstance(current, bool):
        value = bool(value)
    elif isinstance(current, int):
        value = int(round(value))
    elif isinstance(current, float):
        value = float(value)
    elif isinstance(current, str):
        value = str(value)
    setattr(holder, last, value)


def _plain(value: Any) -> Any:
    """A message field as JSON can hold it."""
    if isinstance(value, genpy.Message):
        return {name: _plain(getattr(value, name)) for name in value.__slots__}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, bytes):
        return list(value)
    if isinstance(value, genpy.TVal):
        return value.to_sec()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def _check_field(message: Any, path: str, source: str, where: str, value: Any = None) -> None:
    """That ``path`` names a field of ``message`` a number, bool or string can fill (``value``
    when given, checked against the field's kind)."""
    try:
        holder, last = _walk(message, path)
        current = getattr(holder, last)
    except AttributeError:
        raise InputError(source, f"{path!r} is not a field of {type(message)._type}", where) from None
    if isinstance(current, genpy.Message) or isinstance(current, (list, tuple, bytes)):
        raise InputError(source, f"{path!r} is a {type(current).__name__}, not a number, bool or string", where)
    if value is None:
        return
    number = isinstance(value, (int, float)) and not isinstance(value, bool)
    fits = (isinstance(current, bool) and isinstance(value, bool)) or \
        (isinstance(current, (int, float)) and not isinstance(current, bool) and number) or \
        (isinstance(current, str) and isinstance(value, str))
    if not fits:
        raise InputError(source, f"{value!r} does not fit {path!r}, a {type(current).__name__}", where)


def _classes(kind: str, name: Any, source: str) -> tuple[Any, ...]:
    if not isinstance(name, str) or name.count("/") != 1:
        raise InputError(source, f"{name!r} is not a type package/Name", kind)
    try:
        if kind == "action":
            action, goal = roslib.message.get_message_class(name + "Action"), roslib.message.get_message_class(
                name + "Goal")
            found = (action, goal) if action is not None and goal is not None else None
        else:
            srv = roslib.message.get_service_class(name)
            found = (srv, srv._request_class) if srv is not None else None
    except (ImportError, ValueError):
        found = None
    if found is None:
        raise InputError(source, f"no {kind} type {name!r} on this machine (is its package installed and sourced?)",
                         kind)
    return found


# --- the file -------------------------------------------------------------------------------


def _mapping(value: Any, source: str, where: str) -> dict[str, Any]:
    if value is None:
        return {}
    if not isinstance(value, dict) or not all(isinstance(k, str) for k in value):
        raise InputError(source, "a mapping with text keys", where)
    return value


def _number(value: Any, source: str, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise InputError(source, f"{value!r} is not a number", where)
    return float(value)


def parse_call_skill(data: Any, source: str) -> CallSkill:
    """A call-skill document, checked (``InputError`` naming ``source`` and the place)."""
    data = _mapping(data, source, "top level")
    unknown = sorted(set(data) - set(_KEYS))
    if unknown:
        raise InputError(source, f"unknown key; the keys are {', '.join(_KEYS)}", unknown[0])
    if data.get("format") != FORMAT:
        raise InputError(source, f"{data.get('format')!r} is not '{FORMAT}'", "format")
    if data.get("version") != VERSION:
        raise InputError(source, f"version {data.get('version')!r} is unknown; this fsa_evolve reads {VERSION}",
                         "version")
    name = data.get("skill")
    if not isinstance(name, str) or not name or name.startswith("fsa:") or "/" in name:
        raise InputError(source, f"{name!r} is not a skill name", "skill")
    kinds = [k for k in ("action", "service") if k in data]
    if len(kinds) != 1:
        raise InputError(source, "one of action or service", "action")
    kind = kinds[0]
    classes = _classes(kind, data[kind], source)
    server = data.get("server")
    if not isinstance(server, str) or not server:
        raise InputError(source, f"{server!r} is not the name of the {kind}'s server", "server")
    timeout = _number(data.get("timeout", 30.0), source, "timeout")
    if timeout <= 0:
        raise InputError(source, f"{timeout:g} is not above 0", "timeout")
    probe = classes[1]()
    params = []
    raw_params = data.get("params") or []
    if not isinstance(raw_params, list):
        raise InputError(source, "a list of {name, lo, hi, unit, field}", "params")
    for i, p in enumerate(raw_params):
        where = f"params[{i}]"
        p = _mapping(p, source, where)
        extra = sorted(set(p) - {"name", "lo", "hi", "unit", "field", "scale"})
        if extra or not {"name", "lo", "hi", "field"} <= set(p):
            raise InputError(source, "keys name, lo, hi, field (and unit, scale)", where)
        lo, hi = _number(p["lo"], source, where + ".lo"), _number(p["hi"], source, where + ".hi")
        if not lo < hi:
            raise InputError(source, f"lo {lo:g} is not below hi {hi:g}", where)
        _check_field(probe, str(p["field"]), source, where + ".field", 0.0)
        params.append(Param(ParamSpec(str(p["name"]), lo, hi, str(p.get("unit", ""))), str(p["field"]),
                            _number(p.get("scale", 1.0), source, where + ".scale")))
    goal = _mapping(data.get("goal"), source, "goal")
    for path, value in goal.items():
        _check_field(probe, path, source, f"goal.{path}", value)
    read = _mapping(data.get("read"), source, "read")
    for path, key in read.items():
        _check_field(probe, path, source, f"read.{path}")
        if not isinstance(key, str):
            raise InputError(source, f"{key!r} is not a blackboard key", f"read.{path}")
    rules = _rules(data.get("outcomes"), kind, classes, source)
    write = _mapping(data.get("write"), source, "write")
    result = _result(kind, classes)
    for key, path in write.items():
        if path != "$state":
            if not isinstance(path, str):
                raise InputError(source, f"{path!r} is not a result field or $state", f"write.{key}")
            try:
                _get(result, path)
            except AttributeError:
                raise InputError(source, f"{path!r} is not a field of the result", f"write.{key}") from None
    outcomes = tuple(dict.fromkeys(rule.outcome for rule in rules))
    doc = data.get("doc", "")
    spec = SkillSpec(name, outcomes, tuple(p.spec for p in params),
                     doc=str(doc or f"{kind} {data[kind]} at {server}"))
    return CallSkill(source, spec, kind, data[kind], server, timeout, tuple(params), goal, read, rules, write,
                     classes)


def _result(kind: str, classes: tuple[Any, ...]) -> Any:
    if kind == "service":
        return classes[0]._response_class()
    return classes[0]().action_result.result


def _rules(raw: Any, kind: str, classes: tuple[Any, ...], source: str) -> tuple[Rule, ...]:
    if not isinstance(raw, list) or not raw:
        raise InputError(source, "a list of rules ending with {otherwise: OUTCOME}", "outcomes")
    result = _result(kind, classes)
    rules = []
    for i, r in enumerate(raw):
        where = f"outcomes[{i}]"
        r = _mapping(r, source, where)
        if set(r) == {"otherwise"}:
            rule = Rule(r["otherwise"])
        elif set(r) == {"state", "outcome"}:
            if r["state"] not in STATES[kind]:
                raise InputError(source, f"{r['state']!r} is not how {ARTICLE[kind]} ends ({', '.join(STATES[kind])})",
                                 where + ".state")
            rule = Rule(r["outcome"], state=r["state"])
        elif set(r) == {"field", "equals", "outcome"}:
            try:
                _get(result, str(r["field"]))
            except AttributeError:
                raise InputError(source, f"{r['field']!r} is not a field of the result", where + ".field") from None
            rule = Rule(r["outcome"], field=str(r["field"]), equals=r["equals"])
        else:
            raise InputError(source, "{state, outcome}, {field, equals, outcome} or {otherwise}", where)
        if not isinstance(rule.outcome, str) or not rule.outcome:
            raise InputError(source, f"{rule.outcome!r} is not an outcome", where)
        rules.append(rule)
    if rules[-1].state is not None or rules[-1].field is not None:
        raise InputError(source, "the last rule is {otherwise: OUTCOME}", f"outcomes[{len(rules) - 1}]")
    if any(r.state is None and r.field is None for r in rules[:-1]):
        raise InputError(source, "only the last rule is otherwise", "outcomes")
    return tuple(rules)


def load_call_skill(path: str | Path) -> CallSkill:
    """The call skill a file declares, checked against the message types on this machine."""
    return parse_call_skill(read_yaml(path, what="skill file"), str(path))


# --- serving --------------------------------------------------------------------------------


class _Caller:
    """The served function of a call skill: one call per goal, cancelled with the goal."""

    def __init__(self, skill: CallSkill) -> None:
        self.skill = skill
        self._client: Any = None
        self._lock = threading.Lock()

    def _connect(self) -> Any:
        with self._lock:
            if self._client is None:
                skill = self.skill
                if skill.kind == "action":
                    client = GoalClient(skill.server, skill.classes[0])
                    if not client.wait_for_server(CONNECT):
                        client.close()
                        raise FsaEvolveError(f"skill '{skill.spec.name}': no action server at {skill.server}")
                else:
                    try:
                        rospy.wait_for_service(skill.server, CONNECT)
                    except rospy.ROSException:
                        raise FsaEvolveError(f"skill '{skill.spec.name}': no service at {skill.server}") from None
                    client = rospy.ServiceProxy(skill.server, skill.classes[0])
                self._client = client
            return self._client

    def __call__(self, values: tuple[float, ...], board: Blackboard, context: SkillContext) -> str:
        skill = self.skill
        request = skill.request(values, board)
        client = self._connect()
        state, result = self._action(client, request, context) if skill.kind == "action" else \
            self._service(client, request)
        board.update(skill.written(state, result))
        return skill.outcome(state, result)

    def _action(self, client: GoalClient, goal: Any, context: SkillContext) -> tuple[str, Any]:
        handle = client.send(goal)
        waited = client.wait(handle, self.skill.timeout, stop=context.preempted)
        if waited != ENDED:
            client.cancel(handle)
            if context.preempted():
                raise Preempted()
            if waited != TIMEOUT:
                raise FsaEvolveError(f"skill '{self.skill.spec.name}': the action server at {self.skill.server} "
                                     f"went away ({waited})")
            return "timeout", None
        terminal, result = client.outcome(handle)
        return ACTION_STATES.get(terminal, "aborted"), result

    def _service(self, proxy: Any, request: Any) -> tuple[str, Any]:
        try:
            # rospy's calls have no timeout: a service that never answers holds the skill until
            # the executive's skill timeout ends the run aborted
            return "succeeded", proxy.call(request)
        except rospy.ServiceException:
            return "failed", None


def serve_call_skill(skill: CallSkill | str | Path, *, timeout: float | None = None) -> ServedSkill:
    """Serve a call skill (a file, or one loaded) at ``/skills/<skill>``, after
    ``rospy.init_node``. ``timeout``: the served skill's own limit (default the call's
    ``timeout`` plus 5 s)."""
    if not isinstance(skill, CallSkill):
        skill = load_call_skill(skill)
    return serve_skill(skill.spec, _Caller(skill), timeout=timeout if timeout is not None else skill.timeout + 5.0,
                       backend=f"{skill.kind}:{skill.type_name}")


def main(argv: Sequence[str] | None = None) -> int:
    """``rosrun fsa_evolve call_skills.py FILE...``: serve each file's skill until shut down."""
    files = [a for a in rospy.myargv(sys.argv if argv is None else ["call_skills.py", *argv])[1:]]
    if not files:
        print("call_skills: usage: call_skills.py SKILL.yaml...", file=sys.stderr)
        return 2
    try:
        skills = [load_call_skill(f) for f in files]
    except FsaEvolveError as exc:
        print(f"call_skills: error: {exc}", file=sys.stderr)
        return 2
    names = [s.spec.name for s in skills]
    if len(set(names)) != len(names):
        twice = next(n for n in names if names.count(n) > 1)
        print(f"call_skills: error: skill '{twice}' is declared twice", file=sys.stderr)
        return 2
    rospy.init_node("call_skills", anonymous=True)
    for skill in skills:
        serve_call_skill(skill)
    rospy.loginfo("call_skills: serving %s", ", ".join(names))
    print(f"call_skills: serving {', '.join(names)}", flush=True)
    spin()
    return 0
