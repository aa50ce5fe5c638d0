"""The simulated PR2 and the skills that drive a robot through its ROS interfaces.

In-process: the simulation itself (a robot's reports, the referee). Through ROS (a real
roscore, simulation.launch, the executive): faults a robot can show end the skill with its
declared failure or the run aborted with a reason, and ``validate --backend ros`` runs the
shipped FSAs on the simulated robot beside in-process Drake.
"""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path
from typing import Iterator

import numpy as np
import psutil
import pytest
import yaml

from fsa_evolve.ros.processes import roscore, stop_group

from fsa_evolve.drake.robot_sim import GRIPPER_MAX_GAP, RobotSim
from fsa_evolve.streams import Stream, make_rng
from fsa_evolve.tasks import get_task
from fsa_evolve.tasks.manipulation import BASE_CLEARANCE, TABLE_X, Scenario, WorldConfig, box

ROOT = Path(__file__).resolve().parents[1]
CHECK = ROOT / "test" / "rostest" / "executive_check.py"
CERTAIN = WorldConfig(p_move=1.0, p_detect=1.0, detect_noise=0.0, move_noise=0.0)


def _sim(things: tuple, robot: tuple[float, float] = (0.0, 0.0)) -> RobotSim:
    return RobotSim(Scenario(robot=robot, things=things), CERTAIN, np.random.default_rng(0))


def test_the_simulation_rests_until_commanded_and_the_fingers_stop_on_what_they_hold() -> None:
    sim = _sim((box("object", 0.60, -0.20),))
    sim.advance(2.0)  # settling after the start
    rested = sim.time
    sim.advance(5.0)
    assert sim.time == rested and not sim.moving
    sim.command_gripper(0.0, 50.0)  # nothing between the fingers: they close
    sim.advance(3.0)
    assert sim.gap() < 0.002 and not sim.moving
    sim.command_gripper(GRIPPER_MAX_GAP)
    sim.advance(3.0)
    assert abs(sim.gap() - GRIPPER_MAX_GAP) < 0.002


def test_a_base_motion_stops_at_the_table_and_the_referee_counts_it() -> None:
    sim = _sim((box("object", 0.60, -0.20),), robot=(TABLE_X - 0.5, 0.0))
    result = sim.move_base(1.0, 0.0)  # a metre forward: the table is 50 cm ahead
    assert result.outcome == "collided" and 0.4 < result.motion[0] < 0.5, result
    assert sim.referee()["collisions"] == 1
    assert TABLE_X - sim.truth.rx == pytest.approx(BASE_CLEARANCE, abs=0.02)
    seen = {d.name: d for d in sim.detect()}  # the object stays where it is in the world
    assert seen["object"].position[0] == pytest.approx(0.60 - sim.truth.rx, abs=1e-6)


def test_a_base_motion_inside_an_activity_is_no_push_and_in_process_the_robot_rests_before_it_drives() -> None:
    """The referee compares an activity's start with its rest in one frame: the base driving
    back 10 cm while the fingers still move does not make the object 10 cm "pushed". And the
    in-process robot lets the simulation rest before a base motion, as it does through ROS in
    the time a skill plans, so what the last motion did is judged before the base moves."""
    from fsa_evolve.drake.robot_skills import DirectRobot

    sim = _sim((box("object", 0.60, -0.20),), robot=(TABLE_X - 0.5, 0.0))
    sim.advance(2.0)
    sim.command_gripper(0.0, 50.0)  # an activity begins
    assert sim.move_base(-0.10, 0.0).outcome == "succeeded" and sim.moving
    sim.advance(60.0)
    assert not sim.moving and sim.referee()["pushed"] is False
    sim.command_gripper(GRIPPER_MAX_GAP)
    commanded = sim.time
    assert sim.moving
    assert DirectRobot(sim).move_base(0.05, 0.0) == "succeeded"
    assert sim.time > commanded and not sim.moving  # it rested before the base moved
    assert sim.referee()["pushed"] is False


def test_a_push_then_a_base_motion_then_a_push_is_judged_push_by_push_in_process_as_through_ros() -> None:
    """Trial 103 of seed 2027 with an evolved reach FSA (test/data/reach_three_states.yaml): a
    first push moves its object 4.7 cm (a failure), the base drives, a second push moves it
    7 cm. The simulation rests between them in-process as through ROS, so the second push
    counts as a push in both."""
    from fsa_evolve.cli import _load
    from fsa_evolve.config import make_config
    from fsa_evolve.drake.validate import ValidationTrial
    from fsa_evolve.tasks import task_ref

    task, plan = _load(str(ROOT / "test" / "data" / "reach_three_states.yaml"), None)
    budget = make_config(task.defaults, source="reach").budget  # the budget fsa-evolve validate gives
    drake = ValidationTrial(task_ref(task), plan, 2027, budget)(103)["drake"]
    assert drake["trace"] == ["detect_1:succeeded", "nn_move_1:succeeded", "push_1:failed", "detect_1:succeeded",
                              "nn_move_1:succeeded", "push_1:succeeded"], drake["trace"]
    assert drake["referee"]["pushed"] is True and drake["success"], drake["referee"]


def test_the_table_stays_where_it_is_in_the_world_when_the_base_drives_sideways() -> None:
    # 1.9 m to the robot's right, on the 4 m table; after 1.2 m to the left, 3.1 m to the right
    # of the base and still on the table (a table centred on the base would have dropped it)
    sim = _sim((box("far", 0.60, -1.90),), robot=(0.0, 0.0))
    assert sim.move_base(0.0, 1.2).outcome == "succeeded"
    sim.advance(5.0)
    assert sim.table().centre_y == pytest.approx(-1.2)
    assert sim.poses["far"].translation()[1] == pytest.approx(-3.1, abs=1e-6)
    assert sim.poses["far"].translation()[2] > 0.75 and sim.referee()["fallen"] == []
    seen = next(d for d in sim.detect() if d.name == "far")
    assert seen.position[1] == pytest.approx(-3.1, abs=1e-6)


def test_what_the_fingers_closed_on_moves_with_the_base_and_what_an_open_hand_left_does_not() -> None:
    """The fingers' gap reads wider than what they squeeze (5.6 cm on a 5 cm cylinder, up to
    6.6 cm across a 5 cm box's corners): an object off every support between fingers closed
    on something is in the hand, and a base motion carries it; beside an open hand it is not."""
    for kind, gap, held in (("cylinder", 0.056, True), ("box", 0.066, True), ("box", GRIPPER_MAX_GAP, False)):
        sim = _sim((box("thing", 0.60, -0.20, size=(0.05, 0.05, 0.08), kind=kind),))
        tool = sim.plant.CalcRelativeTransform(sim.plant_context, sim.plant.world_frame(), sim.tool).translation()
        sim.poses["thing"] = type(sim.poses["thing"])(tool)  # in the air, between the fingers
        sim.fingers[:] = gap / 2
        assert (sim._in_air() == "thing") == held, (kind, gap)
        sim.move_base(0.0, 0.3)
        moved = sim.poses["thing"].translation()[1] - tool[1]
        assert moved == pytest.approx(0.0 if held else -0.3, abs=1e-6), (kind, gap)


def test_perception_reports_the_world_s_misses_and_noise_with_its_draws() -> None:
    """The simulated robot draws a detection as the symbolic world does (miss, then noise per object)."""
    task = get_task("stack")
    scenario = task.make_world.make_scenario(make_rng(1, Stream.VALIDATE, 0, 0))
    from fsa_evolve.tasks.manipulation import WorldState

    symbolic = WorldState(scenario, task.make_world.config)
    sim = RobotSim(scenario, task.make_world.config, make_rng(3, Stream.VALIDATE, 0, 1))
    rng = make_rng(3, Stream.VALIDATE, 0, 1)
    misses = 0
    for _ in range(40):
        expected = symbolic.observe(rng)
        seen = sim.detect()
        if expected is None:
            misses += 1
            assert seen == []
        else:
            assert [d.name for d in seen] == list(expected)
            assert np.allclose([d.position[:2] for d in seen], list(expected.values()), atol=1e-9)
    assert 0 < misses < 40


# --- through ROS ---------------------------------------------------------------------------

DETECT_ONLY = """\
format: fsa_evolve/skill_fsa
version: 1
task: reach
start: detect_1
outcomes: [succeeded, failed]
states:
  detect_1: {skill: detect, params: [], transitions: {succeeded: succeeded, failed: failed}}
"""
MOVE_ONLY = DETECT_ONLY.replace("start: detect_1", "start: move_base_1").replace(
    "detect_1: {skill: detect, params: []", "move_base_1: {skill: move_base, params: [0.4, 0.5]").replace(
    "failed: failed}}", "failed: failed, collided: failed}}")
# Detect, drive the object to an easy spot (0.65 m ahead, 0.15 m right: the shaping target),
# detect again, push it 13 cm.
PUSH = """\
format: fsa_evolve/skill_fsa
version: 1
task: reach
start: detect_1
outcomes: [succeeded, failed]
states:
  detect_1: {skill: detect, params: [], transitions: {succeeded: approach_1, failed: detect_1}}
  approach_1: {skill: approach, params: [0.5, 0.464], transitions: {succeeded: detect_2, failed: approach_1,
    collided: detect_2}}
  detect_2: {skill: detect, params: [], transitions: {succeeded: push_1, failed: detect_2}}
  push_1: {skill: push, params: [0.5], transitions: {succeeded: succeeded, failed: failed}}
"""


@pytest.fixture(scope="module")
def robot(tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[dict, Path]]:
    """A roscore and simulation.launch (reach, rate 4) for the tests below, in file order."""
    home = tmp_path_factory.mktemp("sim_robot")
    with roscore(home / "ros") as env, open(home / "launch.out", "wb") as out:
        launch = subprocess.Popen(["roslaunch", "fsa_evolve", "simulation.launch", "task:=reach", "rate:=4",
                                   "skill_timeout:=60"], env=env, stdout=out, stderr=subprocess.STDOUT,
                                  start_new_session=True)
        try:
            yield env, home
        finally:
            stop_group(launch)


def _run(env: dict, home: Path, fsa: str, name: str, timeout: float = 120, faults: str = "[]", trial: int = 0) -> dict:
    """Run ``fsa`` on scenario (1, ``trial``) with ``faults``: what the executive's action said."""
    path = home / f"{name}.yaml"
    path.write_text(fsa)
    subprocess.run(["rosparam", "set", "/sim_robot/faults", faults], env=env, check=True, timeout=30)
    subprocess.run(["rosservice", "call", "--wait", "/sim_robot/reset", "1", str(trial)], env=env, check=True, timeout=120,
                   capture_output=True)
    done = subprocess.run([sys.executable, str(CHECK), "run", str(path), str(timeout)], env=env, capture_output=True,
                          text=True, timeout=timeout + 60, start_new_session=True)
    lines = [ln for ln in done.stdout.splitlines() if ln.startswith("{")]
    assert lines, (done.stdout, done.stderr[-2000:])
    return json.loads(lines[-1])


@pytest.mark.ros
def test_detections_that_stop_end_detect_as_failed(robot: tuple[dict, Path]) -> None:
    env, home = robot
    started = time.monotonic()
    seen = _run(env, home, DETECT_ONLY, "detect", faults="[detections_stop]")
    assert seen["outcome"] == "failed" and seen["trace"] == ["detect_1:failed"], seen
    assert time.monotonic() - started < 60


@pytest.mark.ros
def test_a_move_base_that_aborts_ends_the_motion_as_failed(robot: tuple[dict, Path]) -> None:
    env, home = robot
    # 0.1 m back: no table there, and the first motion of scenario (1, 0) is not aborted
    assert _run(env, home, MOVE_ONLY, "move")["trace"] == ["move_base_1:succeeded"]
    seen = _run(env, home, MOVE_ONLY, "move", faults="[move_base_abort]")
    assert seen["outcome"] == "failed" and seen["trace"] == ["move_base_1:failed"], seen


def _events(env: dict, home: Path) -> subprocess.Popen:
    with open(home / "events.out", "wb") as out:  # the child keeps its own descriptor
        return subprocess.Popen(["rostopic", "echo", "/skill_server/events"], env=env, stdout=out,
                                stderr=subprocess.DEVNULL, start_new_session=True)


@pytest.mark.ros
def test_a_push_drives_the_arm_and_a_stalled_trajectory_fails_it(robot: tuple[dict, Path]) -> None:
    env, home = robot
    seen = _run(env, home, PUSH, "push", trial=1)  # in-process, this push succeeds on scenario (1, 1)
    assert seen["outcome"] == "succeeded" and seen["trace"][-1] == "push_1:succeeded", seen
    said = subprocess.run(["rosservice", "call", "/sim_robot/referee"], env=env, capture_output=True, text=True,
                          timeout=30, check=True).stdout
    referee = json.loads(yaml.safe_load(said)["report"])
    assert referee["pushed"] is True, referee
    events = _events(env, home)
    try:
        seen = _run(env, home, PUSH, "push", faults="[arm_stall]", trial=1)
    finally:
        stop_group(events)
    assert seen["outcome"] == "failed" and seen["trace"][-1] == "push_1:failed", seen
    assert "push: the arm stalled" in (home / "events.out").read_text()


@pytest.mark.ros
def test_the_simulated_robot_killed_mid_run_aborts_the_run_with_a_reason(robot: tuple[dict, Path]) -> None:
    env, home = robot
    path = home / "kill.yaml"
    path.write_text(PUSH)
    subprocess.run(["rosparam", "set", "/sim_robot/faults", "[]"], env=env, check=True, timeout=30)
    proc = subprocess.Popen([sys.executable, str(CHECK), "run", str(path), "120"], env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.DEVNULL, text=True, start_new_session=True)
    try:
        for line in proc.stdout:  # after the first step, the approach is under way
            if line.startswith("STEP 1"):
                break
        marker = f"__log:={env['ROS_LOG_DIR']}/"
        (sim,) = [p for p in psutil.process_iter(["cmdline"])
                  if any("drake_robot.py" in a for a in p.info["cmdline"] or ())
                  and any(a.startswith(marker) for a in p.info["cmdline"] or ())]
        sim.kill()
        out, _ = proc.communicate(timeout=120)
    finally:
        stop_group(proc)
    seen = json.loads([ln for ln in out.splitlines() if ln.startswith("{")][-1])
    assert seen["outcome"] == "aborted" and "joint_states" in seen["reason"], seen


@pytest.mark.ros
@pytest.mark.parametrize("fsa, workers", [("reach", 2), ("stack_approach", 2)])
def test_validate_through_ros_runs_the_shipped_fsa_on_the_simulated_robot(tmp_path: Path, fsa: str,
                                                                          workers: int) -> None:
    from conftest import cli

    done = cli("validate", str(ROOT / "config" / "fsa" / f"{fsa}.yaml"), "--backend", "ros", "--trials", "2",
               "--workers", str(workers), "--compare", "drake", "--json", cwd=tmp_path, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    report = json.loads(done.stdout)
    start = yaml.safe_load((ROOT / "config" / "fsa" / f"{fsa}.yaml").read_text())["start"]
    assert report["backend"] == "ros" and report["trials"] == 2 and report["workers"] == workers
    assert [t["trial"] for t in report["per_trial"]] == [0, 1]
    for trial in report["per_trial"]:
        assert trial["trace"] and trial["trace"][0].startswith(f"{start}:"), trial
        assert trial["referee"]["trial"] == trial["trial"] and not trial["referee"]["moving"]
        assert any(" took " in e for e in trial["events"])
    if fsa == "reach":  # trial 0 of seed 1 succeeds on both
        assert report["per_trial"][0]["success"], report["per_trial"][0]
    assert report["drake_world"] == "continuous"
    assert abs(report["successes"] - report["drake_successes"]) <= len(report["disagreements"])
    for d in report["disagreements"]:
        assert d["ros"] != d["drake"] and d["ros_trace"] and d["drake_trace"], d


@pytest.mark.parametrize("args, message", [
    (("--backend", "ros", "--workers", "local:2"), "--workers: with --backend ros: a number of robot loops"),
    (("--compare", "drake"), "--compare: only with --backend ros"),
    (("--backend", "ros", "--rate", "0"), "argument --rate: 0.0 is not a number above 0"),
    (("--rate", "4"), "--rate: only with --backend ros"),
])
def test_validate_through_ros_refuses_what_it_cannot_do_in_one_line(tmp_path: Path, args: tuple, message: str) -> None:
    from conftest import cli

    done = cli("validate", str(ROOT / "config" / "fsa" / "reach.yaml"), *args, cwd=tmp_path)
    assert done.returncode == 2 and message in done.stderr and len(done.stderr.strip().splitlines()) == 1, done.stderr
