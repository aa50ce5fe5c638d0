"""``rosrun fsa_evolve run_fsa.py FILE``: run one FSA on a running executive through its action.

Prints each step as it goes, then the outcome, steps and trace; exits 0 when the FSA
``succeeded``, 1 for any other outcome (failed, timeout, preempted), 2 when the FSA cannot be
run: a bad file, no executive, a run the executive aborted (an unknown skill, a value out of
range, a skill server gone), an executive that stops answering during the run (``--wait``
seconds without its status). Errors go to stderr, in one line. A relative path is the
caller's; ``--text`` sends the file's YAML instead of its path (an executive on another
machine; ``fsa:`` states are then found in its ``config/fsa``). Ctrl-C cancels the run.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import NoReturn, Sequence

import rospy
from actionlib_msgs.msg import GoalStatus

from fsa_evolve.errors import FsaEvolveError
from fsa_evolve.fsa_io import check_fsa_document
from fsa_evolve.inputs import parse_yaml, read_text
from fsa_evolve.msg import RunFsaAction, RunFsaGoal
from fsa_evolve.ros.goals import SHUTDOWN, SILENT, GoalClient


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:  # one line and status 2, as every command here
        self.exit(2, f"{self.prog}: error: {message} (see --help)\n")


def _at_least(minimum: float, kind: type):
    def parse(text: str) -> float:
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a {'whole ' if kind is int else ''}number") from None
        if not value >= minimum:  # NaN too
            raise argparse.ArgumentTypeError(f"{text} is below {minimum:g}")
        return value

    return parse


def _parser() -> argparse.ArgumentParser:
    p = _Parser(prog="run_fsa.py", description="Run an FSA file on the executive; exit 0 on succeeded.")
    p.add_argument("fsa", help="FSA parameter file (YAML)")
    p.add_argument("--executive", default="/executive", help="the executive's name; default /executive")
    p.add_argument("--budget", type=_at_least(1, int), default=0,
                   help="steps before timeout; default the executive's ~budget")
    p.add_argument("--text", action="store_true", help="send the file's YAML text, not its path")
    p.add_argument("--wait", type=_at_least(0.1, float), default=10.0,
                   help="seconds to wait for the executive, at the start and whenever it goes silent "
                   "during the run; default 10")
    return p


def main(argv: Sequence[str] | None = None) -> int:
    args = _parser().parse_args(rospy.myargv(sys.argv)[1:] if argv is None else argv)
    path = Path(args.fsa).expanduser().resolve()
    try:  # a file that is not an FSA is refused here, in one line
        text = read_text(path, what="FSA file")
        check_fsa_document(parse_yaml(text, str(path)), str(path))
    except FsaEvolveError as exc:
        print(f"run_fsa: error: {exc}", file=sys.stderr)
        return 2
    rospy.init_node("run_fsa", anonymous=True, disable_signals=True)
    client = GoalClient(f"{args.executive}/run", RunFsaAction, silence=args.wait)
    if not client.wait_for_server(args.wait):
        print(f"run_fsa: error: no executive answers at {args.executive}/run within {args.wait:g} s "
              "(roslaunch fsa_evolve robot.launch)", file=sys.stderr)
        return 2

    def feedback(fb) -> None:
        print(f"  step {fb.step + 1}: {fb.state} [{fb.skill}]", flush=True)

    goal = client.send(RunFsaGoal(fsa_path="" if args.text else str(path), fsa_yaml=text if args.text else "",
                                  budget=args.budget), feedback)
    try:
        waited = client.wait(goal)
    except KeyboardInterrupt:
        waited = "cancelled" if client.cancel(goal, 5.0) else "interrupted"
    if waited in (SILENT, SHUTDOWN, "interrupted"):
        print(f"run_fsa: error: {path.name}: the executive at {args.executive} stopped answering during the run "
              f"(no status for {args.wait:g} s: it died or hangs)" if waited == SILENT else
              f"run_fsa: error: {path.name}: interrupted before the executive answered", file=sys.stderr)
        return 2
    state, result = client.outcome(goal)
    if result is None:
        print(f"run_fsa: error: {path.name}: no result ({GoalStatus.to_string(state).lower()})", file=sys.stderr)
        return 2
    said = f"{path.name}: {result.outcome} after {result.steps} step(s)" + (f": {result.reason}" if result.reason else "")
    if result.outcome == "aborted":  # the executive could not run it: unknown skill, bad value, server gone
        print(f"run_fsa: error: {said}", file=sys.stderr)
        return 2
    print(f"run_fsa: {said}")
    if result.trace:
        print("  trace: " + " ".join(result.trace))
    return 0 if result.outcome == "succeeded" else 1
