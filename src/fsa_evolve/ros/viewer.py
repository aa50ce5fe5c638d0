"""The viewer node: a live page of the FSA the executive runs and of an evolution, in a browser.

``rosrun fsa_evolve viewer.py`` (or ``viewer:=true`` on the launch files) serves
``http://~host:~port/`` (127.0.0.1:8765 by default; ``~port`` 0 takes a free one, and the
node prints the address and sets it on ``~url``). It reads ``<executive>/structure`` (the
FSA, with each state's parameters in the units of the specs on ``/skills/<name>``),
``<executive>/status`` and ``<executive>/transitions`` (``~executive``, default
``/executive``), and ``<evolve>/status`` with the specs on ``<evolve>/skills`` (``~evolve``,
default ``/evolve``). The page itself is ``fsa_evolve.live``: no assets from the internet,
any number of browsers at once. A run or an evolution whose publisher goes away before its end
is shown stopped, with why, never as live; after a roscore restart the node registers again.
"""

from __future__ import annotations

import json
import sys
from typing import Any

import rospy

from fsa_evolve.errors import FsaEvolveError, InputError
from fsa_evolve.fsa import SkillFsa, State
from fsa_evolve.fsa_io import check_fsa_document, parse_fsa
from fsa_evolve.inputs import parse_yaml
from fsa_evolve.live import LiveServer, LiveView
from fsa_evolve.msg import EvolutionStatus, ExecutiveStatus, FsaStructure, FsaTransition
from fsa_evolve.ros.executive import served_specs
from fsa_evolve.ros.master import MasterWatch, master_pid

WATCH_PERIOD = 1.0  # seconds between the viewer's checks that its feeds' publishers are there


def structure_fsa(msg: Any) -> SkillFsa:
    """The FSA an FsaStructure (or one of its FsaMachine) message describes."""
    states = tuple(State(s.name, s.skill, tuple(s.params), tuple(zip(s.outcomes, s.targets))) for s in msg.states)
    return SkillFsa(msg.start, states, tuple(msg.outcomes))


def _stamp(msg: Any) -> float:
    return msg.header.stamp.to_sec()


def _board(msg: Any, topic: str) -> dict[str, Any] | None:
    """A message's blackboard (JSON text), or None when it has none or it is not a JSON object."""
    if not msg.blackboard:
        return None
    try:
        board = json.loads(msg.blackboard)
    except ValueError as exc:
        rospy.logwarn(f"viewer: {topic}: the blackboard is not JSON: {exc}")
        return None
    if not isinstance(board, dict):
        rospy.logwarn(f"viewer: {topic}: the blackboard is not a JSON object")
        return None
    return board


class Viewer:
    def __init__(self, view: LiveView, executive: str, evolve: str) -> None:
        self.view, self.evolve = view, evolve.rstrip("/")
        executive = executive.rstrip("/")
        rospy.Subscriber(f"{executive}/structure", FsaStructure, self._structure, queue_size=10)
        self.executive_status = rospy.Subscriber(f"{executive}/status", ExecutiveStatus, self._status, queue_size=100)
        rospy.Subscriber(f"{executive}/transitions", FsaTransition, self._transition, queue_size=1000)
        self.evolve_status = rospy.Subscriber(f"{self.evolve}/status", EvolutionStatus, self._evolution,
                                              queue_size=100)
        self.executive = executive
        self._gone: set[str] = set()

    def watch(self, _event: Any = None) -> None:
        """A feed whose publisher is gone (the executive or the evolution died, or its
        connection did) is not shown as live."""
        gone = {feed for feed, sub in (("run", self.executive_status), ("evolution", self.evolve_status))
                if sub.get_num_connections() == 0}
        cut, self._gone = gone & self._gone, gone  # gone at two checks in a row: not a connection still being made
        if "run" in cut:
            self.view.lost(run=f"no word from {self.executive}: the executive stopped before the run ended")
        if "evolution" in cut:
            self.view.lost(evolution=f"no word from {self.evolve} before the evolution finished")

    def _structure(self, msg: FsaStructure) -> None:
        try:
            fsa = structure_fsa(msg)
            machines = {m.skill: (m.fsa, structure_fsa(m)) for m in msg.machines}
        except (FsaEvolveError, ValueError) as exc:
            rospy.logwarn(f"viewer: cannot draw {msg.fsa}: {exc}")
            return
        try:
            specs = served_specs(rospy.get_param)
        except InputError as exc:
            rospy.logwarn(f"viewer: the skills' parameters are drawn as stored: {exc}")
            specs = {}
        self.view.start_run(msg.fsa, fsa, specs, stamp=_stamp(msg), machines=machines)

    def _status(self, msg: ExecutiveStatus) -> None:
        self.view.status(state=msg.state, skill=msg.skill, step=msg.step, elapsed=msg.elapsed, running=msg.running,
                         outcome=msg.outcome, reason=msg.reason, stamp=_stamp(msg),
                         blackboard=_board(msg, f"{self.executive}/status"))

    def _transition(self, msg: FsaTransition) -> None:
        self.view.stepped(path=list(msg.path), state=msg.from_state, outcome=msg.outcome, to=msg.to, step=msg.step,
                          stamp=_stamp(msg), blackboard=_board(msg, f"{self.executive}/transitions"))

    def _evolution(self, msg: EvolutionStatus) -> None:
        champion = None
        if msg.champion:
            source = f"{self.evolve}/status champion"
            try:
                specs = served_specs(rospy.get_param, f"{self.evolve}/skills")
                champion = (parse_fsa(check_fsa_document(parse_yaml(msg.champion, source), source), specs,
                                      source=source), specs)
            except InputError as exc:
                rospy.logwarn(f"viewer: cannot draw the champion: {exc}")
        self.view.evolution_status({
            "task": msg.task, "seed": msg.seed, "generation": msg.generation, "generations": msg.generations,
            "evaluations": msg.evaluations, "best": msg.best_fitness, "mean": msg.mean_fitness,
            "best_so_far": msg.best_so_far, "best_success_rate": msg.best_success_rate, "states": msg.best_states,
            "elapsed": msg.elapsed, "evaluations_per_second": msg.evaluations_per_second,
            "seconds_left": msg.seconds_left, "finished": msg.finished, "stop_reason": msg.stop_reason,
            "holdout": None if msg.holdout_generation < 0 else {
                "generation": msg.holdout_generation, "trials": msg.holdout_trials,
                "successes": msg.holdout_successes, "success_rate": msg.holdout_success_rate,
                "ci95": list(msg.holdout_ci95)},
            "history": list(zip(msg.history_best, msg.history_mean))}, champion)


def main() -> int:
    rospy.init_node("viewer")
    since = master_pid()
    host, port = str(rospy.get_param("~host", "127.0.0.1")), rospy.get_param("~port", 8765)
    view = LiveView()
    try:
        if isinstance(port, bool) or not isinstance(port, int) or not 0 <= port <= 65535:
            raise InputError(rospy.resolve_name("~port"), f"{port!r} is not a port (0 to 65535; 0 takes a free one)")
        server = LiveServer(view, host, port, log=rospy.logdebug).start()
    except FsaEvolveError as exc:
        print(f"viewer: error: {exc}", file=sys.stderr)
        rospy.signal_shutdown("cannot serve")
        return 2
    viewer = Viewer(view, str(rospy.get_param("~executive", "/executive")), str(rospy.get_param("~evolve", "/evolve")))
    MasterWatch(since, on_restart=lambda: rospy.set_param("~url", server.url))  # back in a restarted roscore
    rospy.Timer(rospy.Duration(WATCH_PERIOD), viewer.watch)
    rospy.on_shutdown(server.stop)
    print(f"viewer: serving {server.url}", flush=True)
    rospy.loginfo(f"viewer: serving {server.url}")
    rospy.set_param("~url", server.url)  # last: a client that sees the URL finds the node announced and subscribed
    rospy.spin()
    return 0
