"""Drake-backed skills and validation: the same FSA file on the symbolic and the Drake backend."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

pytest.importorskip("pydrake")
import numpy as np  # noqa: E402

from conftest import ROOT, assert_one_line_error, cli  # noqa: E402
from fsa_evolve.drake.physics import BaseMotion  # noqa: E402
from fsa_evolve.drake.pr2 import TableSpec  # noqa: E402
from fsa_evolve.drake.world import DrakeWorld  # noqa: E402
from fsa_evolve.reachability import load_map  # noqa: E402
from fsa_evolve.tasks import manipulation as m  # noqa: E402

REACH_FSA = ROOT / "config" / "fsa" / "reach.yaml"
SURE = m.WorldConfig(p_move=1.0, p_grasp=1.0, p_place=1.0, p_push=1.0, p_detect=1.0, detect_noise=0.0,
                     move_noise=0.0)


def drake_world(*things: m.Thing, robot=(0.0, 0.0)) -> DrakeWorld:
    return DrakeWorld(m.Scenario(robot, things), SURE, ik_rng=np.random.default_rng(0))


def act(skill: str, params, world, bb) -> str:
    return m.RUN[skill](m.SPECS[skill].values(params), world, bb, np.random.default_rng(0))


def test_the_symbolic_base_clearance_is_the_models() -> None:
    base = BaseMotion(TableSpec(near_x=m.TABLE_X, width=2 * m.TABLE_HALF_WIDTH))
    assert base.base_hits_table((m.TABLE_X - m.BASE_CLEARANCE + 0.01, 0.0, 0.0))
    assert not base.base_hits_table((m.TABLE_X - m.BASE_CLEARANCE - 0.01, 0.0, 0.0))


def test_drake_base_motion_stops_at_the_table() -> None:
    w = drake_world(m.box("object", 0.9, 0.0), robot=(0.0, 0.0))
    assert act("move_base", (1.0, 0.5), w, {}) == "collided"
    assert m.TABLE_X - m.BASE_CLEARANCE - 0.03 < w.rx < m.TABLE_X - m.BASE_CLEARANCE + 0.01
    assert w.collisions == 1


def test_the_arm_still_works_with_the_base_stopped_at_the_table() -> None:
    # Driven into the table, the base stops with its torso column 0 to 2 cm from the edge; IK
    # once kept 5 mm clearance from the column too, and then reached nothing at all from there.
    w = drake_world(m.box("object", 0.92, -0.20), robot=(0.008, 0.0))  # checked every 2 cm: stops at 0.348
    bb: dict = {}
    assert act("move_base", (1.0, 0.5), w, bb) == "collided"
    assert w.table().near_x == pytest.approx(0.05)
    assert act("detect", (), w, bb) == "succeeded"
    assert act("push", (0.5,), w, bb) == "succeeded", w.events


def test_a_drake_push_in_reach_moves_the_object_and_a_missed_aim_does_not() -> None:
    w = drake_world(m.box("object", 0.60, -0.20))  # the robot at the origin: the table 0.40 m ahead
    bb: dict = {}
    assert act("detect", (), w, bb) == "succeeded"
    assert act("push", (0.5,), w, bb) == "succeeded", w.events
    assert w.pushed and w.pos["object"][0] > 0.65
    missed = drake_world(m.box("object", 0.60, -0.20))
    bb = {"objects": {"object": (0.60, -0.30)}}  # 10 cm to the right of the object: no contact
    assert act("push", (0.5,), missed, bb) == "failed"
    assert not missed.pushed and missed.pos["object"][0] == pytest.approx(0.60, abs=0.01)


def robot_world(robot: tuple[float, float], *things: m.Thing):
    """The continuous world of a validation trial: the simulated PR2 driven in-process."""
    from fsa_evolve.drake.robot_sim import RobotSim
    from fsa_evolve.drake.robot_skills import DirectRobot, RobotWorld

    sim = RobotSim(m.Scenario(robot, things), SURE, np.random.default_rng(0))
    direct = DirectRobot(sim)
    return sim, RobotWorld(direct, [t.name for t in things], np.random.default_rng(0),
                           effort=float(direct.p["gripper_effort"]))


def test_a_box_on_the_table_stands_on_its_four_bottom_corners() -> None:
    """Drake's point contact between two boxes is one point that jumps from corner to corner
    (a pushed box pivots on it, jams and topples); an item's corner spheres give a box at rest
    four contacts with the table, one under each bottom corner."""
    sim, _ = robot_world((0.0, 0.0), m.box("object", 0.6, -0.2))
    sim.command_gripper(0.0)
    sim.advance(0.5)
    plant = sim.plant
    results = plant.get_contact_results_output_port().Eval(sim.plant_context)
    under = [results.point_pair_contact_info(i).contact_point() for i in range(results.num_point_pair_contacts())
             if "object" in {plant.get_body(results.point_pair_contact_info(i).bodyA_index()).name(),
                             plant.get_body(results.point_pair_contact_info(i).bodyB_index()).name()}]
    corners = sorted((round(x - 0.6, 2), round(y + 0.2, 2)) for x, y, _ in under)
    assert corners == [(-0.03, -0.03), (-0.03, 0.03), (0.03, -0.03), (0.03, 0.03)], under


def test_a_robot_push_far_right_strokes_its_whole_length_and_the_box_slides_upright() -> None:
    """A push of a validation trial (robot and box in the world frame, the aim as detected, in
    the robot's) whose stroke used to end 6 cm early: the palm, 5 mm over the table, met it
    under the push's load. The box now goes the stroke's length, upright."""
    aim = (0.627, -0.672)
    sim, world = robot_world((-0.161, -0.460), m.box("object", 0.466, -1.142))
    bb: dict = {}
    assert m.RUN["detect"]((), world, bb, np.random.default_rng(0)) == "succeeded"
    bb["objects"]["object"] = aim
    before = sim.poses["object"].translation()[0]
    distance = m.SPECS["push"].values((0.331,))[0]
    assert m.RUN["push"]((distance,), world, bb, np.random.default_rng(0)) == "succeeded", world.events
    moved = sim.poses["object"].translation()[0] - before
    assert moved == pytest.approx(distance, abs=0.015), world.events
    assert sim.referee()["tilt_degrees"]["object"] < 5


def test_a_grasp_turns_the_wrist_so_the_fingers_close_square_on_a_box_s_faces() -> None:
    """Along the approach alone, IK leaves the fingers' direction free: on a box it was 35
    degrees off its faces, so the fingers closed across its corners (a 6.3 cm gap on a 5 cm
    box) and the box tilted in the hand. The grasp rolls the wrist onto the nearest face."""
    import math

    from fsa_evolve.drake.reachability import kinematics
    from fsa_evolve.drake.robot_skills import Seen, _rolled, _square

    kin = kinematics(TableSpec(height=m.TABLE_HEIGHT))
    q = kin.ik([0.6, -0.2, 0.9], x_axis_B=[0.0, 0.0, -1.0], angle_tolerance=0.05).q
    for yaw in (0.0, 0.3, 0.7, -1.2):
        box = Seen("box", (0.05, 0.05, 0.08), (0.6, -0.2, 0.79), m_rotation(yaw))
        turned = kin.fk(_rolled(q, _square(kin, q, box)), frame="base_footprint")
        fingers = turned.rotation().matrix()[:, 1]
        off = (math.atan2(fingers[1], fingers[0]) - yaw + math.pi / 4) % (math.pi / 2) - math.pi / 4
        assert abs(off) < 0.002, (yaw, off)
        assert np.allclose(turned.translation(), kin.fk(q, frame="base_footprint").translation(), atol=1e-9)
    narrow = Seen("box", (0.05, 0.12, 0.08), (0.6, -0.2, 0.79), m_rotation(0.3))  # too wide along its y axis
    fingers = kin.fk(_rolled(q, _square(kin, q, narrow)), frame="base_footprint").rotation().matrix()[:, 1]
    assert abs(abs(fingers[:2] @ [math.cos(0.3), math.sin(0.3)]) - 1.0) < 1e-3  # along its x axis


def m_rotation(yaw: float) -> np.ndarray:
    from fsa_evolve.drake.pr2 import RotationMatrix

    return RotationMatrix.MakeZRotation(yaw).matrix()


def test_an_arm_left_low_by_a_push_rises_straight_up_before_a_grasp_or_a_base_motion() -> None:
    """After a push the tool is beside its object, 19 cm over the table: a joint motion from
    there swung the fingers through a bottle's top and knocked it over. The tool first rises,
    its orientation kept, to 10 cm over the tallest object seen, then the joint motion runs."""
    from fsa_evolve.drake.reachability import kinematics
    from fsa_evolve.drake.robot_skills import RETREAT_ABOVE

    sim, world = robot_world((0.0, 0.0), m.box("bottle", 0.55, -0.4, (0.06, 0.06, 0.18), kind="bottle", mass=0.2))
    bb: dict = {}
    rng = np.random.default_rng(0)
    assert m.RUN["detect"]((), world, bb, rng) == "succeeded"
    assert m.RUN["push"]((0.08,), world, bb, rng) == "succeeded", world.events
    followed = []
    follow = world.robot.follow
    world.robot.follow = lambda times, points: followed.append(np.array(points)) or follow(times, points)
    kin = kinematics(world.table())
    safe = world.table().height + 0.18 + RETREAT_ABOVE

    def tool(q):
        return kin.fk(q, frame="base_footprint")

    def rises_first(points) -> None:
        start = tool(points[0])
        up = [tool(q) for q in points[: next(i for i, q in enumerate(points) if tool(q).translation()[2] >= safe - 0.005) + 1]]
        assert len(up) > 2 and start.translation()[2] < safe - 0.05
        for X in up:
            assert np.allclose(X.translation()[:2], start.translation()[:2], atol=0.01)
            assert X.rotation().col(0) @ start.rotation().col(0) > 0.98
        assert np.all(np.diff([X.translation()[2] for X in up]) > -0.005)

    assert m.RUN["detect"]((), world, bb, rng) == "succeeded"
    assert m.RUN["grasp"]((), world, bb, rng) == "succeeded", world.events
    rises_first(followed[0])
    assert sim.referee()["tilt_degrees"]["bottle"] < 10 and world.held == "bottle"

    sim, world = robot_world((0.0, 0.0), m.box("bottle", 0.55, -0.4, (0.06, 0.06, 0.18), kind="bottle", mass=0.2))
    assert m.RUN["detect"]((), world, bb, rng) == "succeeded"
    assert m.RUN["push"]((0.08,), world, bb, rng) == "succeeded", world.events
    followed.clear()
    follow = world.robot.follow
    world.robot.follow = lambda times, points: followed.append(np.array(points)) or follow(times, points)
    assert world.move_base(-0.1, 0.0, rng) == "succeeded"
    rises_first(followed[0])
    assert tool(world.robot.arm_joints()).translation()[2] >= safe - 0.01


def test_drake_grasp_and_place_stack() -> None:
    w = drake_world(m.box("cube", 0.6, -0.25, (0.05, 0.05, 0.08), mass=0.2),
                    m.box("base", 0.6, -0.05, (0.09, 0.09, 0.06), mass=1.5))
    bb: dict = {}
    act("select", (0.0,), w, bb)
    act("detect", (), w, bb)
    assert act("grasp", (), w, bb) == "succeeded", w.events
    act("select", (0.9,), w, bb)
    act("detect", (), w, bb)
    assert act("place", (), w, bb) == "succeeded", w.events
    assert w.stacked == ("cube", "base")


def test_a_place_the_arm_cannot_carry_out_fails_on_both_backends_and_one_it_can_succeeds_on_both() -> None:
    """Held where the arm carries a small box over a bag but not a bottle (10 cm higher): the
    cases behind most stack failures in Drake before the symbolic place knew heights."""
    results = {}
    for kind, size in (("box", (0.05, 0.05, 0.08)), ("bottle", (0.06, 0.06, 0.18))):
        top = m.box("top", 0.7, -0.575, size, kind=kind, mass=0.2)
        bag = m.box("bag", 0.55, -0.3, (0.14, 0.14, 0.10), kind="bag", mass=0.4)
        symbolic = m.SymbolicWorld(m.Scenario((0.0, 0.0), (top, bag)), SURE, load_map())
        drake = drake_world(top, bag)
        for w in (symbolic, drake):
            w.held = "top"
            bb = {"target": "bag", "objects": {"bag": (0.55, -0.3)}, "holding": "top"}
            results[kind, type(w).__name__] = act("place", (), w, bb)
        if kind == "bottle":
            assert drake.events == ["place: no collision-free IK path for the place"] and drake.held == "top"
    assert results == {("box", "SymbolicWorld"): "succeeded", ("box", "DrakeWorld"): "succeeded",
                       ("bottle", "SymbolicWorld"): "failed", ("bottle", "DrakeWorld"): "failed"}


def _report(done) -> dict:
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout)
    for key in ("wall_seconds", "trial_wall_seconds", "workers"):
        report.pop(key)
    return report


def test_validation_reports_both_backends_and_is_the_same_for_the_same_seed(tmp_path: Path) -> None:
    args = ("validate", str(REACH_FSA), "--trials", "3", "--seed", "5", "--json")
    serial = _report(cli(*args, timeout=600))
    parallel = _report(cli(*args, "--workers", "2", timeout=600))
    assert serial == parallel
    for key in ("success_rate", "successes", "trials", "symbolic_success_rate", "outcomes", "disagreements"):
        assert key in serial
    assert serial["trials"] == 3 and 0 <= serial["successes"] <= 3
    assert serial["successes"] == sum(t["drake"] for t in serial["per_trial"])
    assert len({tuple(t["robot"]) for t in serial["per_trial"]}) == 3  # three different scenarios
    assert serial["world"] == "continuous" and "odds" not in serial
    # the episodic world, with and without the coin: the symbolic column is the same run
    coin = _report(cli(*args, "--world", "episodic", timeout=600))
    alone = _report(cli(*args, "--world", "episodic", "--odds", "none", timeout=600))
    assert coin["odds"] == "symbolic" and alone["odds"] == "none" and alone["world"] == "episodic"
    symbolic = {k: v for k, v in serial.items() if k.startswith("symbolic_")}
    assert {k: v for k, v in alone.items() if k.startswith("symbolic_")} == symbolic
    assert {k: v for k, v in coin.items() if k.startswith("symbolic_")} == symbolic


def test_odds_belong_to_the_episodic_world_alone() -> None:
    assert_one_line_error(cli("validate", str(REACH_FSA), "--odds", "none"), "--odds: only with --world episodic")


def test_validate_records_pictures(tmp_path: Path) -> None:
    out = tmp_path / "rec"
    done = cli("validate", str(REACH_FSA), "--trials", "1", "--record", str(out), timeout=600)
    assert done.returncode == 0, done.stderr
    assert list((out / "trial000").glob("*.png"))
    assert json.loads((out / "validation.json").read_text())["trials"] == 1


def test_validate_refuses_a_task_without_drake_physics(solution_file: Path) -> None:
    assert_one_line_error(cli("validate", str(solution_file)), "task 'grasp' has no Drake backend")
