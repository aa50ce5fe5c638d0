"""The skill servers and the FSA executive on a real roscore: the shipped FSAs run to their
outcome (symbolic and Drake), preemption, a skill server killed mid-run, bad and unservable
FSA files."""

from __future__ import annotations

import json
import queue
import re
import shutil
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import ContextManager

import pytest
import yaml

from fsa_evolve.ros.processes import roscore, rosrun, stop_group

ROOT = Path(__file__).resolve().parents[1]
CHECK = ROOT / "test" / "rostest" / "executive_check.py"
REACH = ROOT / "config" / "fsa" / "reach.yaml"
STACK = ROOT / "config" / "fsa" / "stack.yaml"
STACK_APPROACH = ROOT / "config" / "fsa" / "stack_approach.yaml"
pytestmark = pytest.mark.ros


def node(env: dict, *args: str) -> ContextManager[subprocess.Popen]:
    """``rosrun``, its output in a file of the roscore's log folder (an unread pipe would stop
    a talkative node once full)."""
    folder = Path(env["ROS_LOG_DIR"])
    folder.mkdir(parents=True, exist_ok=True)
    return rosrun(env, folder / f"{args[0]}-{time.monotonic_ns()}.out", *args)


def check(env: dict, *args: str, timeout: float = 120) -> dict:
    done = subprocess.run([sys.executable, str(CHECK), *args], env=env, capture_output=True, text=True,
                          timeout=timeout, start_new_session=True)
    lines = [ln for ln in done.stdout.splitlines() if ln.startswith("{")]
    assert lines, (done.stdout, done.stderr[-2000:])
    return json.loads(lines[-1])


def test_executive_launch_runs_the_shipped_reach_fsa_to_succeeded(tmp_path: Path) -> None:
    with roscore(tmp_path / "ros") as env:
        proc = subprocess.Popen(["roslaunch", "fsa_evolve", "executive.launch", f"fsa:={REACH}", "seed:=2"], env=env,
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, start_new_session=True)
        try:
            log, _ = proc.communicate(timeout=120)
        finally:
            stop_group(proc)
    assert "executive: reach.yaml: succeeded after" in log, log[-3000:]
    said = log.index("executive: ran the FSA once; the launch ends with it")
    assert "REQUIRED process [executive" not in log[:said], log[-3000:]  # the end is announced first
    assert "goal handle that we're not tracking" not in log, log[-3000:]


def test_the_action_reports_each_step_and_the_structure(tmp_path: Path) -> None:
    with roscore(tmp_path / "ros") as env, node(env, "skill_server.py", "_task:=reach", "_seed:=2"), \
            node(env, "executive.py"):
        seen = check(env, "run", str(REACH))
        marker = subprocess.run(["rostopic", "echo", "-n", "1", "/executive/state_marker"], env=env,
                                capture_output=True, text=True, timeout=30, start_new_session=True).stdout
    assert seen["outcome"] == "succeeded" and seen["state"] == "SUCCEEDED", seen
    assert seen["transitions"] == seen["steps"] == len(seen["trace"]) > 1
    assert seen["structure_states"] == 3 and seen["last_status"] == {"running": False, "outcome": "succeeded"}
    said = yaml.safe_load(marker.split("\n---")[0])  # the text RViz shows over the robot, at the end
    assert (said["text"], said["header"]["frame_id"], said["type"]) == ("reach.yaml: succeeded", "base_link", 9)


def test_a_run_can_be_preempted_and_started_again(tmp_path: Path) -> None:
    with roscore(tmp_path / "ros") as env, node(env, "skill_server.py", "_task:=reach", "_seed:=2", "_delay:=0.3"), \
            node(env, "executive.py"):
        seen = check(env, "preempt", str(REACH))
    assert seen["first"]["state"] == "PREEMPTED" and seen["first"]["outcome"] == "preempted", seen
    assert seen["first"]["cancel_seconds"] < 3 and seen["first"]["steps"] >= 2
    assert seen["outcome"] == "succeeded", seen


class _Lines:
    """The lines a process prints, read as they come (a thread), so a test can wait for one."""

    def __init__(self, proc: subprocess.Popen) -> None:
        self.lines: queue.Queue = queue.Queue()
        self.seen: list[str] = []
        self.thread = threading.Thread(target=lambda: [self.lines.put(x) for x in proc.stdout], daemon=True)
        self.thread.start()

    def wait_for(self, text: str, timeout: float = 60, *, prefix: bool = False) -> None:
        """Until a line is ``text`` (with ``prefix``: starts with it)."""
        deadline = time.monotonic() + timeout
        while not any(line.startswith(text) if prefix else line == text for line in self.seen):
            left = deadline - time.monotonic()
            assert left > 0, f"no {text!r} within {timeout} s; seen {self.seen[-5:]}"
            try:
                self.seen.append(self.lines.get(timeout=left).strip())
            except queue.Empty:
                pass

    def rest(self, timeout: float = 90) -> str:
        self.thread.join(timeout)
        while not self.lines.empty():
            self.seen.append(self.lines.get_nowait().strip())
        return "\n".join(self.seen)


def test_a_skill_server_killed_mid_run_aborts_the_run_with_a_reason(tmp_path: Path) -> None:
    with roscore(tmp_path / "ros") as env, \
            node(env, "skill_server.py", "_task:=reach", "_seed:=2", "_delay:=1.0") as server, \
            node(env, "executive.py", "_skill_timeout:=60"):
        proc = subprocess.Popen([sys.executable, str(CHECK), "run", str(REACH), "60"], env=env,
                                stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True, start_new_session=True)
        try:
            lines = _Lines(proc)
            lines.wait_for("STEP 1")  # mid-run: the second skill (1 s) is under way
            stop_group(server)
            proc.wait(timeout=60)
            out = lines.rest()
        finally:
            stop_group(proc)
    seen = json.loads([ln for ln in out.splitlines() if ln.startswith("{")][-1])
    assert seen["state"] == "ABORTED" and seen["outcome"] == "aborted", seen
    assert seen["reason"].endswith(": its server died during the run (its node is gone)"), seen["reason"]
    assert seen["goals_after_result"] == 0


def test_a_roscore_restarted_mid_run_the_run_ends_with_its_outcome_and_new_nodes_find_the_old(tmp_path: Path) -> None:
    """The master killed -9 during a run and started again on its port: the run goes on over the
    connections it has and ends with its outcome, no goal after it; the nodes register again, so
    a node started afterwards runs an FSA through them (skill specs put back on the new master)."""
    handle: list = []
    with roscore(tmp_path / "ros", handle=handle) as env, \
            node(env, "skill_server.py", "_task:=reach", "_seed:=2", "_delay:=1.0"), node(env, "executive.py"):
        core = handle[0]
        proc = subprocess.Popen([sys.executable, str(CHECK), "run", str(REACH), "90"], env=env,
                                stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True, start_new_session=True)
        try:
            lines = _Lines(proc)
            lines.wait_for("STEP 1")  # mid-run
            core.kill()
            time.sleep(2)  # the master stays down for 2 s
            core.start()
            restarted = time.monotonic()
            proc.wait(timeout=90)
            out = lines.rest()
        finally:
            stop_group(proc)
        again = check(env, "run", str(REACH))
    reports = [ln for ln in out.splitlines() if ln.startswith("{")]
    assert reports, out[-2000:]
    first = json.loads(reports[-1])
    assert first["finished"] and first["outcome"] == "succeeded", json.dumps(first)
    assert first["ended_at"] > restarted and first["goals_after_result"] == 0, first
    assert again["outcome"] == "succeeded" and again["goals"] == again["steps"] > 1, again


# A node that sets a parameter between taking the master's pid and starting its watch, one
# step at a time on a line from its stdin (the test restarts the master in between).
SETTING_UP = """
import sys
import rospy
from fsa_evolve.ros.master import MasterWatch, master_pid
rospy.init_node("setting_up")
since = master_pid()
print("pid taken", flush=True)
sys.stdin.readline()
rospy.set_param("~mark", 7)
MasterWatch(since, on_restart=lambda: rospy.set_param("~mark", 8))
print("watching", flush=True)
rospy.spin()
"""


def test_a_master_restarted_while_a_node_sets_up_still_gets_its_parameters_back(tmp_path: Path) -> None:
    """The master restarted after the node took its pid and before its watch started, while the
    node set its parameter (on the new master, as rospy's calls wait for one): the watch still
    counts the restart, registers the node with the new master and calls its ``on_restart``
    (which sets 8 where the set-up set 7). A watch that took the pid when it started would see
    no restart, and a parameter set on the dead master would stay lost."""
    import xmlrpc.client

    handle: list = []
    with roscore(tmp_path / "ros", handle=handle) as env:
        core = handle[0]
        proc = subprocess.Popen([sys.executable, "-c", SETTING_UP], env=env, stdin=subprocess.PIPE,
                                stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True, start_new_session=True)
        try:
            lines = _Lines(proc)
            lines.wait_for("pid taken")
            core.kill()
            core.start()  # the pid the node took is the old master's
            master = xmlrpc.client.ServerProxy(env["ROS_MASTER_URI"])
            proc.stdin.write("go\n")
            proc.stdin.flush()
            lines.wait_for("watching")
            deadline = time.monotonic() + 30
            while master.getParam("/test", "/setting_up/mark")[2] != 8:
                assert time.monotonic() < deadline, "the watch never put the node's parameter back"
                assert proc.poll() is None, "the node died"
                time.sleep(0.1)
            code, _, uri = master.lookupNode("/test", "/setting_up")
            assert code == 1, "the watch did not register the node with the new master"
        finally:
            stop_group(proc)


# A task's skill served as it is by serve_task: it says on the blackboard whether it runs
# under a goal (current_context) and on which world.
PROBE_TASK = """
from fsa_evolve.api import Skill, SkillLibrary, SkillSpec, Task
from fsa_evolve.ros import current_context


def probe(values, world, blackboard, rng):
    blackboard["served"] = current_context() is not None
    blackboard["world"] = world["name"]
    return "succeeded"


TASK = Task("probe", "a probe", SkillLibrary.of([Skill(SkillSpec("probe", ("succeeded", "failed")), probe)]),
            lambda rng: {"name": "drawn"}, lambda world, episode: (0.0, True))
"""
PROBE_SERVER = """
import rospy
from fsa_evolve.ros import serve_task, spin
from probe_task import TASK
rospy.init_node("probe_skills", anonymous=True)
print("serving " + ", ".join(serve_task(TASK, {"name": "given"})), flush=True)
spin()
"""
PROBE_CLIENT = """
import json
import rospy
from fsa_evolve.msg import SkillAction, SkillGoal
from fsa_evolve.ros.goals import ENDED, GoalClient
rospy.init_node("probe_client", anonymous=True)
client = GoalClient("/skills/probe", SkillAction)
assert client.wait_for_server(30), "no /skills/probe"
handle = client.send(SkillGoal(skill="probe", params=[], blackboard="{}"))
assert client.wait(handle, 30) == ENDED, "no result"
state, result = client.outcome(handle)
print(json.dumps({"state": state, "outcome": result.outcome, "blackboard": json.loads(result.blackboard)}))
"""


def test_serve_task_serves_a_tasks_skill_as_it_is_on_the_world_given(tmp_path: Path) -> None:
    """A task's skill, ``run(values, world, blackboard, rng)``, served by ``serve_task`` on a
    world of the caller's: a goal runs it on that world with its goal's context; the same
    function run offline sees no context."""
    (tmp_path / "probe_task.py").write_text(PROBE_TASK)
    sys.path.insert(0, str(tmp_path))
    try:
        from probe_task import TASK

        board: dict = {}
        assert TASK.library.skills["probe"].run((), {"name": "offline"}, board, None) == "succeeded"
        assert board == {"served": False, "world": "offline"}
    finally:
        sys.path.remove(str(tmp_path))
        sys.modules.pop("probe_task", None)
    with roscore(tmp_path / "ros") as env:
        env = {**env, "PYTHONPATH": os.pathsep.join([str(tmp_path), env.get("PYTHONPATH", "")])}
        server = subprocess.Popen([sys.executable, "-c", PROBE_SERVER], env=env, stdout=subprocess.PIPE,
                                  stderr=subprocess.STDOUT, text=True, start_new_session=True)
        try:
            _Lines(server).wait_for("serving probe")
            done = subprocess.run([sys.executable, "-c", PROBE_CLIENT], env=env, capture_output=True, text=True,
                                  timeout=90, start_new_session=True)
        finally:
            stop_group(server)
    assert done.returncode == 0, done.stderr[-2000:]
    seen = json.loads(done.stdout.strip().splitlines()[-1])
    assert seen == {"state": 3, "outcome": "succeeded", "blackboard": {"served": True, "world": "given"}}, seen


def test_serve_task_refuses_a_skill_the_task_does_not_have_in_one_line() -> None:
    from fsa_evolve.errors import FsaEvolveError
    from fsa_evolve.ros import serve_task
    from fsa_evolve.tasks import get_task

    with pytest.raises(FsaEvolveError, match=r"^serve_task: task 'grasp' has no skill 'fly' to serve; it has "):
        serve_task(get_task("grasp"), skills=["fly"])


def _pid_of(env: dict, node_name: str) -> int:
    import xmlrpc.client

    code, _, uri = xmlrpc.client.ServerProxy(env["ROS_MASTER_URI"]).lookupNode("/test", node_name)
    assert code == 1, f"{node_name} is not registered"
    return int(xmlrpc.client.ServerProxy(uri).getPid("/test")[2])


def test_a_skill_server_respawned_under_its_name_mid_run_is_used_by_the_next_run(tmp_path: Path) -> None:
    """roslaunch respawns a skill server killed -9 mid-run under the same fixed node name: the
    run ends aborted with the reason, no goal after it, and the next run goes through the new one."""
    with roscore(tmp_path / "ros") as env:
        launch = subprocess.Popen(["roslaunch", str(ROOT / "test" / "rostest" / "respawn.launch")], env=env,
                                  stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
        try:
            proc = subprocess.Popen([sys.executable, str(CHECK), "run", str(REACH), "60"], env=env,
                                    stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True,
                                    start_new_session=True)
            try:
                lines = _Lines(proc)
                lines.wait_for("STEP 1")  # mid-run
                old = _pid_of(env, "/skill_server")
                os.kill(old, signal.SIGKILL)
                proc.wait(timeout=60)
                out = lines.rest()
            finally:
                stop_group(proc)
            deadline = time.monotonic() + 30
            while time.monotonic() < deadline:
                try:
                    if _pid_of(env, "/skill_server") != old:
                        break
                except (AssertionError, OSError):
                    pass
                time.sleep(0.5)
            again = check(env, "run", str(REACH))
        finally:
            stop_group(launch)
    first = json.loads([ln for ln in out.splitlines() if ln.startswith("{")][-1])
    assert first["outcome"] == "aborted" and first["reason"] and first["goals_after_result"] == 0, first
    assert again["outcome"] == "succeeded" and again["goals"] == again["steps"] > 1, again


def test_a_skill_that_takes_too_long_ends_the_run_aborted_and_no_goal_follows(tmp_path: Path) -> None:
    with roscore(tmp_path / "ros") as env, node(env, "executive.py", "_skill_timeout:=2"), \
            node(env, "skill_server.py", "_task:=reach", "_seed:=2", "_delay:=4"):
        slow = check(env, "run", str(REACH))
    assert slow["outcome"] == "aborted" and "did not finish within 2 s" in slow["reason"], slow
    assert slow["goals"] == 1 and slow["goals_after_result"] == 0, slow


def test_after_a_skill_server_is_replaced_the_next_run_succeeds(tmp_path: Path) -> None:
    # The timeout leaves the new server's skills room on a loaded machine (a fresh server's
    # first nn_move loads the compiled net); the slow server's delay is well past it.
    with roscore(tmp_path / "ros") as env, node(env, "executive.py", "_skill_timeout:=10"):
        with node(env, "skill_server.py", "_task:=reach", "_seed:=2", "_delay:=30"):
            slow = check(env, "run", str(REACH))
        with node(env, "skill_server.py", "_task:=reach", "_seed:=2"):
            again = check(env, "run", str(REACH))
    assert slow["outcome"] == "aborted", slow
    assert again["outcome"] == "succeeded" and again["goals"] == again["steps"], again


def test_the_stack_fsa_runs_its_move_to_grasp_fsa_inside_the_executive(tmp_path: Path) -> None:
    with roscore(tmp_path / "ros") as env, node(env, "skill_server.py", "_task:=stack", "_seed:=4"), \
            node(env, "executive.py"):
        seen = check(env, "run", str(STACK))
    assert seen["finished"] and seen["outcome"] in ("succeeded", "failed", "timeout"), seen
    assert any(step.startswith("fsa_move_to_grasp_") for step in seen["trace"])


def test_an_fsa_running_stack_yaml_which_runs_move_to_grasp_yaml_takes_the_offline_runtime_steps(tmp_path: Path) -> None:
    """Three levels of FSAs: on the executive against symbolic skill servers, every step at every
    depth (published on ~transitions) is the step the offline runtime takes on the same world."""
    from fsa_evolve.streams import make_rng
    from fsa_evolve.ros.skills import SERVE_STREAM
    from fsa_evolve.runtime import TraceRecorder, compile_fsa, read_plan
    from fsa_evolve.tasks import get_task

    top = tmp_path / "top.yaml"
    top.write_text("format: fsa_evolve/skill_fsa\nversion: 1\ntask: stack\nstart: run\noutcomes: [succeeded, failed]\n"
                   "states:\n  run:\n    skill: fsa:stack.yaml\n    params: []\n"
                   "    transitions: {succeeded: succeeded, failed: failed, timeout: failed}\n")
    task = get_task("stack")
    recorder = TraceRecorder()
    world = task.make_world(make_rng(4, SERVE_STREAM, 0))
    offline = compile_fsa(read_plan(top, task.all_skills.specs), task.all_skills).run(
        world, rng=make_rng(4, SERVE_STREAM, 1), budget=50, observer=recorder)
    expected = [[s.where, s.outcome, s.target] for s in recorder.steps]
    assert {where.count("/") for where, _, _ in expected} == {0, 1, 2}
    with roscore(tmp_path / "ros") as env, node(env, "skill_server.py", "_task:=stack", "_seed:=4"), \
            node(env, "executive.py"):
        seen = check(env, "run", str(top))
    assert seen["outcome"] != "aborted", seen["reason"]
    assert seen["all_steps"] == expected, seen
    assert seen["outcome"] == offline.outcome and seen["trace"] == [f"run:{expected[-1][1]}"]


def test_the_shipped_stack_approach_fsa_stacks_on_the_executive(tmp_path: Path) -> None:
    """On the first skill-server seed whose world the offline runtime stacks, the executive
    stacks too, step for step."""
    from fsa_evolve.streams import make_rng
    from fsa_evolve.ros.skills import SERVE_STREAM
    from fsa_evolve.runtime import compile_fsa, read_plan
    from fsa_evolve.tasks import get_task

    task = get_task("stack_approach")
    machine = compile_fsa(read_plan(STACK_APPROACH, task.all_skills.specs), task.all_skills)
    for seed in range(1, 21):
        offline = machine.run(task.make_world(make_rng(seed, SERVE_STREAM, 0)), rng=make_rng(seed, SERVE_STREAM, 1),
                              budget=50)
        if offline.outcome == "succeeded":
            break
    assert offline.outcome == "succeeded"
    with roscore(tmp_path / "ros") as env, node(env, "skill_server.py", "_task:=stack_approach", f"_seed:={seed}"), \
            node(env, "executive.py"):
        seen = check(env, "run", str(STACK_APPROACH))
    assert seen["finished"] and seen["outcome"] == "succeeded", seen
    assert seen["trace"] == [f"{state}:{outcome}" for state, outcome in offline.trace], seen
    states = yaml.safe_load(STACK_APPROACH.read_text())["states"]
    skill = [states[step.split(":")[0]]["skill"] for step in seen["trace"]]
    assert skill[-1] == "place" and seen["trace"][-1].endswith(":succeeded") and "grasp" in skill, seen


def _run_once(env: dict, fsa: Path, timeout: float = 60) -> subprocess.CompletedProcess:
    return subprocess.run(["rosrun", "fsa_evolve", "executive.py", f"_fsa_path:={fsa}", "_run_once:=true",
                           "_connect_timeout:=2"], env=env, capture_output=True, text=True, timeout=timeout,
                          start_new_session=True)


def test_a_bad_fsa_file_and_an_unserved_skill_are_one_line_errors_before_anything_moves(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text(REACH.read_text().replace("transitions: {failed: detect_1", "transitions: {failed: nowhere_1", 1))
    fly = tmp_path / "fly.yaml"
    fly.write_text(REACH.read_text().replace("skill: push", "skill: fly", 1))
    assert bad.read_text() != REACH.read_text() and fly.read_text() != REACH.read_text()
    with roscore(tmp_path / "ros") as env, node(env, "skill_server.py", "_task:=reach"):
        done = _run_once(env, bad)
        assert done.returncode == 2 and "nowhere_1" in done.stderr and "Traceback" not in done.stderr, done.stderr
        assert len(done.stderr.strip().splitlines()) == 1
        done = _run_once(env, fly)
        assert done.returncode == 2 and "unknown skill 'fly'" in done.stderr, done.stderr
        served = "approach, check_reachable, detect, grasp, move_base, nn_move, open_gripper, place, push, select"
        assert f"skills served now: {served}" in done.stderr
    with roscore(tmp_path / "ros2") as env, node(env, "skill_server.py", "_task:=reach", "_skills:=[detect, nn_move]"):
        done = _run_once(env, REACH)  # push is not served
        assert done.returncode == 2 and "unknown skill 'push'" in done.stderr, done.stderr
        assert "skills served now: detect, nn_move" in done.stderr


@pytest.mark.slow
def test_the_reach_fsa_runs_against_drake_skill_servers(tmp_path: Path) -> None:
    with roscore(tmp_path / "ros") as env, \
            node(env, "skill_server.py", "_task:=reach", "_backend:=drake", "_seed:=2"), \
            node(env, "executive.py", "_skill_timeout:=120", "_connect_timeout:=120"):
        seen = check(env, "run", str(REACH), "400", timeout=480)
    assert seen["finished"] and seen["outcome"] == "succeeded", seen


def test_robot_launch_runs_an_fsa_loaded_onto_the_parameter_server(tmp_path: Path) -> None:
    with roscore(tmp_path / "ros") as env, node(env, "skill_server.py", "_task:=reach", "_seed:=2"):
        subprocess.run(["rosparam", "load", str(REACH), "/executive/fsa"], env=env, check=True, timeout=30)
        launch = subprocess.Popen(["roslaunch", "fsa_evolve", "robot.launch"], env=env, stdout=subprocess.DEVNULL,
                                  stderr=subprocess.DEVNULL, start_new_session=True)
        try:
            seen = check(env, "run", "")  # an empty fsa_path: the executive's ~fsa parameter
        finally:
            stop_group(launch)
    assert seen["outcome"] == "succeeded" and seen["structure_states"] == 3, seen


def _run_fsa(env: dict, *args: str, cwd: Path | None = None) -> subprocess.CompletedProcess:
    return subprocess.run(["rosrun", "fsa_evolve", "run_fsa.py", *args], env=env, cwd=cwd, capture_output=True,
                          text=True, timeout=120, start_new_session=True)


def test_robot_launch_after_executive_launch_serves_runs_and_run_fsa_reports_their_outcomes(tmp_path: Path) -> None:
    """An executive.launch leaves nothing that makes robot.launch run once and exit; run_fsa.py
    exits 0 on succeeded, 1 on another outcome, 2 when it cannot run; a relative path is the
    caller's; the YAML text goes through the goal; a second rosparam load replaces the first."""
    fails = tmp_path / "work" / "fails.yaml"
    fails.parent.mkdir()
    fails.write_text("format: fsa_evolve/skill_fsa\nversion: 1\ntask: reach\nstart: detect_1\n"
                     "outcomes: [succeeded, failed]\nstates:\n  detect_1:\n    skill: detect\n    params: []\n"
                     "    transitions: {failed: failed, succeeded: failed}\n")
    shutil.copy(REACH, tmp_path / "work" / "reach.yaml")
    with roscore(tmp_path / "ros") as env:
        work = {**env, "PWD": str(tmp_path / "work")}  # as a shell sets it on cd
        once = subprocess.run(["roslaunch", "fsa_evolve", "executive.launch", "fsa:=reach.yaml", "seed:=2"], env=work,
                              cwd=tmp_path / "work", capture_output=True, text=True, timeout=120,
                              start_new_session=True)
        assert "executive: reach.yaml: succeeded after" in once.stdout, once.stdout[-3000:]  # a relative fsa:=
        with node(env, "skill_server.py", "_task:=reach", "_seed:=2"):
            with open(tmp_path / "robot_launch.out", "w") as out:
                launch = subprocess.Popen(["roslaunch", "fsa_evolve", "robot.launch"], env=env, stdout=out,
                                          stderr=subprocess.STDOUT, start_new_session=True)
            try:
                first = _run_fsa(env, "reach.yaml", "--wait", "60", cwd=tmp_path / "work")
                failed = _run_fsa(env, str(fails))
                text = _run_fsa(env, str(REACH), "--text")
                for path in (STACK_APPROACH, REACH):  # the second load replaces the first
                    subprocess.run(f"rosparam delete /executive/fsa; rosparam load {path} /executive/fsa",
                                   shell=True, env=env, capture_output=True, timeout=60)
                # a fresh world of the same seed: the runs before pushed the object on
                services = subprocess.run(["rosservice", "list"], env=env, capture_output=True, text=True,
                                          check=True, timeout=60).stdout.split()
                reset = next(name for name in services if name.startswith("/skill_server") and name.endswith("/reset"))
                subprocess.run(["rosservice", "call", reset, "2", "0"], env=env, check=True, capture_output=True,
                               timeout=60)
                seen = check(env, "run", "")
                assert launch.poll() is None, (tmp_path / "robot_launch.out").read_text()[-3000:]
            finally:
                stop_group(launch)
        missing = _run_fsa(env, str(tmp_path / "nothing.yaml"))
        alone = _run_fsa(env, str(REACH), "--wait", "1")
    assert first.returncode == 0, (first.stdout, first.stderr)
    assert re.search(r"^run_fsa: reach\.yaml: succeeded after \d+ step\(s\)$", first.stdout, re.M), first.stdout
    start = yaml.safe_load(REACH.read_text())["start"]
    assert f"  step 1: {start} [" in first.stdout and f"  trace: {start}:" in first.stdout
    assert failed.returncode == 1 and "run_fsa: fails.yaml: failed after 1 step(s)" in failed.stdout, failed
    assert text.returncode == 0 and "succeeded after" in text.stdout, text
    assert seen["outcome"] == "succeeded" and seen["structure_states"] == 3, seen
    assert missing.returncode == 2 and missing.stderr.count("\n") == 1 and "nothing.yaml" in missing.stderr, missing
    assert alone.returncode == 2 and "no executive answers at /executive/run within 1 s" in alone.stderr, alone


def test_run_fsa_says_in_one_line_when_the_executive_aborts_the_fsa_or_dies_mid_run(tmp_path: Path) -> None:
    """An FSA the executive cannot run (a skill nobody serves) and an executive killed -9 while
    a run is under way: run_fsa.py exits 2 with one line on stderr, the second within its
    ``--wait`` of silence instead of waiting for a result that cannot come."""
    unknown = tmp_path / "unknown.yaml"
    unknown.write_text(REACH.read_text().replace("skill: detect", "skill: teleport"))
    with roscore(tmp_path / "ros") as env, node(env, "skill_server.py", "_task:=reach", "_seed:=2", "_delay:=1.0"), \
            node(env, "executive.py") as executive:
        refused = _run_fsa(env, str(unknown), "--wait", "60")
        with open(tmp_path / "run_fsa.err", "w") as err:
            proc = subprocess.Popen(["rosrun", "fsa_evolve", "run_fsa.py", str(REACH), "--wait", "3"], env=env,
                                    stdout=subprocess.PIPE, stderr=err, text=True, start_new_session=True)
        try:
            lines = _Lines(proc)
            lines.wait_for("step 2: ", prefix=True)  # mid-run: the second skill (1 s) is under way
            os.killpg(executive.pid, signal.SIGKILL)
            status = proc.wait(timeout=60)  # without a look at the executive's silence: forever
            out = lines.rest()
        finally:
            stop_group(proc)
    assert refused.returncode == 2 and refused.stdout == "", refused
    assert refused.stderr.count("\n") == 1 and "run_fsa: error: unknown.yaml: aborted after 0 step(s)" in refused.stderr
    assert "teleport" in refused.stderr, refused.stderr
    said = (tmp_path / "run_fsa.err").read_text()
    assert status == 2 and said.count("\n") == 1, (status, said, out)
    assert "run_fsa: error: reach.yaml: the executive at /executive stopped answering during the run" in said, said


@pytest.mark.parametrize("flag, value, fragment", [("--budget", "-3", "argument --budget: -3 is below 1"),
                                                   ("--wait", "nan", "argument --wait: nan is below 0.1"),
                                                   ("--budget", "many",
                                                    "argument --budget: 'many' is not a whole number")])
def test_run_fsa_refuses_a_bad_flag_in_one_line(flag: str, value: str, fragment: str) -> None:
    done = subprocess.run(["rosrun", "fsa_evolve", "run_fsa.py", str(REACH), flag, value], capture_output=True,
                          text=True, timeout=60)
    assert done.returncode == 2 and done.stderr.count("\n") == 1 and fragment in done.stderr, done


def test_a_skill_whose_server_was_killed_is_refused_at_once_though_its_spec_stayed(tmp_path: Path) -> None:
    """SIGKILL leaves the server's spec on the parameter server and its topics with the master;
    the executive pings the node registered for the skill and, when nothing comes within its
    connect timeout, says that the spec outlived its server."""
    with roscore(tmp_path / "ros") as env, node(env, "executive.py", "_connect_timeout:=2"):
        with node(env, "skill_server.py", "_task:=reach", "_seed:=2") as server:
            assert _run_fsa(env, str(REACH)).returncode == 0
            os.killpg(server.pid, signal.SIGKILL)
            server.wait(timeout=30)
        done = _run_fsa(env, str(REACH), "--wait", "60")
    assert done.returncode == 2 and done.stderr.count("\n") == 1, done
    assert "run_fsa: error: reach.yaml: aborted after 0 step(s): /skills/" in done.stderr, done.stderr
    assert ": no live node serves this skill within 2 s (its spec on the parameter server outlived its skill " \
        "server)" in done.stderr, done.stderr
