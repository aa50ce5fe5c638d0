#!/usr/bin/env python3
"""A ROS node for test_executive.py (not collected by pytest): drives the executive's RunFsa
action and prints one JSON line of what it saw.

    executive_check.py run FSA_PATH [TIMEOUT]      run once, report result and introspection
    executive_check.py preempt FSA_PATH            start, cancel after step 2, start again

While a run goes on it prints "STEP N" after each step, so a test can act mid-run on that
condition instead of after a guessed time.
"""

import json
import sys
import time

import rospy
from actionlib_msgs.msg import GoalStatus

from fsa_evolve.ros.goals import ENDED, GoalClient
from fsa_evolve.msg import ExecutiveStatus, FsaStructure, FsaTransition, RunFsaAction, RunFsaGoal, SkillActionGoal
from fsa_evolve.tasks.manipulation import SKILLS


def main():
    mode, path = sys.argv[1], sys.argv[2]
    timeout = float(sys.argv[3]) if len(sys.argv) > 3 else 60.0
    rospy.init_node("executive_check", anonymous=True, disable_signals=True)
    statuses, transitions, structures = [], [], []
    subscribers = [rospy.Subscriber("/executive/status", ExecutiveStatus, statuses.append),
                   rospy.Subscriber("/executive/transitions", FsaTransition, transitions.append),
                   rospy.Subscriber("/executive/structure", FsaStructure, structures.append)]
    goals = []
    for name in SKILLS:
        rospy.Subscriber(f"/skills/{name}/goal", SkillActionGoal, lambda m: goals.append(time.monotonic()))
    client = GoalClient("/executive/run", RunFsaAction, silence=None)
    if not client.wait_for_server(20):
        print(json.dumps({"error": "no executive"}))
        return
    deadline = time.monotonic() + 20  # the executive publishes these from its start: wait until connected
    while any(s.get_num_connections() == 0 for s in subscribers) and time.monotonic() < deadline:
        time.sleep(0.02)
    out = {}
    if mode == "preempt":
        steps = []
        first = client.send(RunFsaGoal(fsa_path=path), lambda f: steps.append(f.step))
        deadline = time.monotonic() + timeout
        while (not steps or steps[-1] < 2) and time.monotonic() < deadline:
            time.sleep(0.02)
        t0 = time.monotonic()
        client.cancel(first, timeout)
        state, result = client.outcome(first)
        out["first"] = {"state": GoalStatus.to_string(state), "outcome": result.outcome, "steps": result.steps,
                        "cancel_seconds": time.monotonic() - t0}
    goal = client.send(RunFsaGoal(fsa_path=path), lambda f: print(f"STEP {f.step}", flush=True))
    finished = client.wait(goal, timeout) == ENDED
    ended = time.monotonic()
    state, result = client.outcome(goal) if finished else (GoalStatus.ACTIVE, None)
    time.sleep(1.5)
    out.update({"finished": finished, "state": GoalStatus.to_string(state),
                "outcome": result.outcome if result else None, "steps": result.steps if result else None,
                "reason": result.reason if result else None, "trace": list(result.trace) if result else [],
                "transitions": sum(not t.path for t in transitions), "statuses": len(statuses),
                "all_steps": [["/".join([*t.path, t.from_state]), t.outcome, t.to] for t in transitions],
                "last_status": {"running": statuses[-1].running, "outcome": statuses[-1].outcome} if statuses else None,
                "structure_states": len(structures[-1].states) if structures else 0,
                "goals": len(goals), "goals_after_result": sum(t > ended for t in goals), "ended_at": ended})
    print(json.dumps(out))


if __name__ == "__main__":
    main()
