"""Skills declared in YAML as calls of existing actions and services: their files checked
against the message types, and served to the executive on a real roscore beside the
simulated PR2 (move_base, and its reset service)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from fsa_evolve.errors import FsaEvolveError, InputError
from fsa_evolve.ros.call_skill import load_call_skill, parse_call_skill
from fsa_evolve.ros.processes import roscore, rosrun

ROOT = Path(__file__).resolve().parents[1]
DRIVE_BY = ROOT / "config" / "skills" / "drive_by.yaml"
NEW_SCENE = ROOT / "config" / "skills" / "new_scene.yaml"
BASE = yaml.safe_load(DRIVE_BY.read_text())


def test_the_shipped_files_declare_their_skills_with_units_and_outcomes() -> None:
    drive = load_call_skill(DRIVE_BY)
    assert (drive.spec.name, drive.spec.outcomes, drive.kind, drive.server) == \
        ("drive_by", ("moved", "blocked"), "action", "/move_base")
    assert [(p.name, p.lo, p.hi, p.unit) for p in drive.spec.params] == [("dx", -0.3, 0.3, "m"), ("dy", -0.3, 0.3, "m")]
    goal = drive.request((0.15, -0.05), {})
    assert (goal.target_pose.header.frame_id, goal.target_pose.pose.position.x, goal.target_pose.pose.position.y,
            goal.target_pose.pose.orientation.w) == ("base_link", 0.15, -0.05, 1.0)
    assert drive.outcome("succeeded", None) == "moved" and drive.outcome("aborted", None) == "blocked"
    scene = load_call_skill(NEW_SCENE)
    assert (scene.kind, scene.spec.outcomes, scene.request((3.4,), {}).trial) == ("service", ("done", "failed"), 3)


def test_a_goal_field_can_come_from_the_blackboard_and_a_result_field_decides() -> None:
    skill = parse_call_skill({**BASE, "read": {"target_pose.pose.position.x": "ahead"}}, "mine.yaml")
    assert skill.request((0.0, 0.1), {"ahead": 0.25}).target_pose.pose.position.x == 0.25
    with pytest.raises(FsaEvolveError, match=r"^skill 'drive_by': the blackboard has no 'ahead' for "
                                             r"target_pose\.pose\.position\.x$"):
        skill.request((0.0, 0.1), {})
    with pytest.raises(FsaEvolveError, match=r"^skill 'drive_by': the blackboard's 'ahead' is 'far', which does "
                                             r"not fit target_pose\.pose\.position\.x$"):
        skill.request((0.0, 0.1), {"ahead": "far"})
    data = {**yaml.safe_load(NEW_SCENE.read_text()),
            "outcomes": [{"field": "scenario", "equals": "", "outcome": "empty"}, {"otherwise": "done"}]}
    scene = parse_call_skill(data, "mine.yaml")
    response = scene.classes[0]._response_class
    assert scene.spec.outcomes == ("empty", "done")
    assert [scene.outcome("succeeded", response(scenario=s)) for s in ("", "small box")] == ["empty", "done"]
    assert scene.written("succeeded", response(scenario="small box")) == {"scene": "small box"}


@pytest.mark.parametrize("change, message", [
    ({"colour": 1}, "mine.yaml: colour: unknown key; the keys are format, version, skill, doc, action, service, "
                    "server, timeout, params, goal, read, outcomes, write"),
    ({"action": "move_base_msgs/MoveBass"}, "mine.yaml: action: no action type 'move_base_msgs/MoveBass' on this "
                                            "machine (is its package installed and sourced?)"),
    ({"service": "fsa_evolve/ResetWorld"}, "mine.yaml: action: one of action or service"),
    ({"goal": {"target_pose.pose.positon.x": 1.0}}, "mine.yaml: goal.target_pose.pose.positon.x: "
                                                    "'target_pose.pose.positon.x' is not a field of "
                                                    "move_base_msgs/MoveBaseGoal"),
    ({"goal": {"target_pose.header.frame_id": 3}}, "mine.yaml: goal.target_pose.header.frame_id: 3 does not fit "
                                                   "'target_pose.header.frame_id', a str"),
    ({"goal": {"target_pose.pose": 1.0}}, "mine.yaml: goal.target_pose.pose: 'target_pose.pose' is a Pose, not a "
                                          "number, bool or string"),
    ({"params": [{"name": "dx", "lo": 1, "hi": 0, "field": "target_pose.pose.position.x"}]},
     "mine.yaml: params[0]: lo 1 is not below hi 0"),
    ({"outcomes": [{"state": "succeeded", "outcome": "moved"}]},
     "mine.yaml: outcomes[0]: the last rule is {otherwise: OUTCOME}"),
    ({"outcomes": [{"state": "done", "outcome": "moved"}, {"otherwise": "blocked"}]},
     "mine.yaml: outcomes[0].state: 'done' is not how an action ends (succeeded, aborted, preempted, "
     "rejected, timeout)"),
    ({"write": {"x": "no_such_field"}}, "mine.yaml: write.x: 'no_such_field' is not a field of the result"),
    ({"timeout": 0}, "mine.yaml: timeout: 0 is not above 0"),
], ids=["unknown key", "unknown type", "both kinds", "no such field", "wrong kind", "not a leaf", "bounds",
        "no otherwise", "no such state", "no result field", "timeout"])
def test_a_bad_file_is_one_line_naming_the_file_and_the_key(change: dict, message: str) -> None:
    with pytest.raises(InputError) as caught:
        parse_call_skill({**BASE, **change}, "mine.yaml")
    assert str(caught.value) == message


@pytest.mark.ros
def test_call_skills_py_exits_2_with_one_line_for_a_bad_file(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text(DRIVE_BY.read_text().replace("server: /move_base", "server: ''"))
    done = subprocess.run(["rosrun", "fsa_evolve", "call_skills.py", str(bad)], capture_output=True, text=True,
                          timeout=60, start_new_session=True)
    assert (done.returncode, done.stderr.strip()) == (2, f"call_skills: error: {bad}: server: '' is not the name "
                                                         "of the action's server"), done


ONE = """\
format: fsa_evolve/skill_fsa
version: 1
task: call_skills
start: {state}
outcomes: [succeeded, failed]
states:
  {state}: {{skill: {skill}, params: {params}, transitions: {transitions}}}
"""


def _run(env: dict, path: Path) -> tuple[str, dict]:
    done = subprocess.run(["rosrun", "fsa_evolve", "run_fsa.py", str(path)], env=env, capture_output=True, text=True,
                          timeout=180, start_new_session=True)
    said = subprocess.run(["rostopic", "echo", "-n", "1", "/executive/status/blackboard"], env=env,
                          capture_output=True, text=True, timeout=30, start_new_session=True).stdout
    return done.stdout + done.stderr, json.loads(yaml.safe_load(said.split("\n---")[0]))


def _robot(env: dict) -> list[float]:
    said = subprocess.run(["rosservice", "call", "/sim_robot/referee"], env=env, capture_output=True, text=True,
                          timeout=30, check=True).stdout
    return json.loads(yaml.safe_load(said)["report"])["robot"]


@pytest.mark.ros
@pytest.mark.slow
def test_yaml_skills_drive_the_simulated_pr2_through_move_base_and_reset_it_through_its_service(
        tmp_path: Path) -> None:
    scene, drive = tmp_path / "scene.yaml", tmp_path / "drive.yaml"
    scene.write_text(ONE.format(state="new_scene_1", skill="new_scene", params="[0.0303]",
                                transitions="{done: succeeded, failed: failed}"))
    drive.write_text(ONE.format(state="drive_by_1", skill="drive_by", params="[0.75, 0.5]",
                                transitions="{moved: succeeded, blocked: failed}"))  # 0.15 m ahead
    with roscore(tmp_path / "ros") as env, \
            rosrun(env, tmp_path / "sim.log", "drake_robot.py", "__name:=sim_robot", "_task:=reach", "_rate:=4"), \
            rosrun(env, tmp_path / "calls.log", "call_skills.py", str(DRIVE_BY), str(NEW_SCENE)), \
            rosrun(env, tmp_path / "executive.log", "executive.py"):
        said, board = _run(env, scene)
        assert "run_fsa: scene.yaml: succeeded after 1 step(s)" in said, said
        assert set(board) == {"scene"} and board["scene"], board  # the service's response, on the blackboard
        start = _robot(env)
        said, board = _run(env, drive)
        assert "run_fsa: drive.yaml: succeeded after 1 step(s)" in said, said
        assert board == {"drive_by": "succeeded"}
        end = _robot(env)
    assert abs(end[0] - start[0] - 0.15) < 0.03 and abs(end[1] - start[1]) < 0.03, (start, end)
    assert "call_skills: serving drive_by, new_scene" in (tmp_path / "calls.log").read_text()
