"""Drake physics: pushes, grasps and places, the base meeting the table, objects standing near its edge."""

from __future__ import annotations

import pytest

pytest.importorskip("pydrake")
import numpy as np  # noqa: E402

from fsa_evolve.drake.physics import (BaseMotion, Item, simulate_grasp_and_place, simulate_place,  # noqa: E402
                                      simulate_push)
from fsa_evolve.drake.pr2 import TableSpec  # noqa: E402


def test_a_push_in_reach_moves_the_box_forward_upright() -> None:
    result = simulate_push(0.6, -0.2, distance=0.10)
    assert result.outcome == "succeeded", result
    assert 0.07 <= result.moved <= 0.12
    assert abs(result.lateral) < 0.03
    assert result.tilt < 0.1 and result.on_table


def test_a_box_out_of_reach_is_not_pushed() -> None:
    result = simulate_push(1.05, -0.2)
    assert result.outcome == "unreachable"
    assert result.moved == 0.0


class CountedIk:
    """The kinematics of the physics, with its IK queries counted by whether collisions count."""

    def __init__(self, kin) -> None:
        self.kin, self.calls = kin, {True: 0, False: 0}

    def __getattr__(self, name):
        return getattr(self.kin, name)

    def ik(self, *args, **kwargs):
        self.calls[kwargs.get("check_collisions", True)] += 1
        return self.kin.ik(*args, **kwargs)


def test_a_path_to_a_corner_beyond_the_arm_is_refused_by_the_quick_check_alone() -> None:
    """A push 1.05 m ahead: IK without collisions reaches its start but not its end, so not one
    collision-checked query runs; a push in reach passes the check and gets its path."""
    from fsa_evolve.drake.physics import cartesian_path, tool_target
    from fsa_evolve.drake.reachability import kinematics

    kin = CountedIk(kinematics(TableSpec()))
    far, axis = tool_target("push", 1.05, -0.2, TableSpec(), Item())
    assert cartesian_path(kin, [np.array(far) - [0.05, 0, 0], np.array(far) + [0.11, 0, 0]], axis) is None
    assert kin.calls == {True: 0, False: 2}
    near, axis = tool_target("push", 0.6, -0.2, TableSpec(), Item())
    path = cartesian_path(kin, [np.array(near) - [0.05, 0, 0], np.array(near) + [0.11, 0, 0]], axis)
    assert path is not None and kin.calls[False] == 4 and kin.calls[True] > 1


def test_a_push_path_keeps_the_arm_on_one_configuration_and_the_tool_on_its_line() -> None:
    """A stroke 24 cm left of the base with the table kept 2 cm from the arm: IK from one
    waypoint to the next once jumped half a radian (the arm's configuration changed between
    them) and the joints' straight way swung the tool off the line. Every step is now small and
    every joint midpoint puts the tool on the line."""
    from fsa_evolve.drake.physics import PUSH_CLEARANCE, cartesian_path
    from fsa_evolve.drake.reachability import kinematics

    kin = kinematics(TableSpec(near_x=0.47))
    a, b = np.array([0.46, 0.239, 0.79]), np.array([0.616, 0.239, 0.79])
    path = cartesian_path(kin, [a, b], [1.0, 0.0, 0.0], clearance=PUSH_CLEARANCE)
    flat = [q for segment in path for q in segment]
    assert max(float(np.max(np.abs(qb - qa))) for qa, qb in zip(flat, flat[1:])) <= 0.2  # radians
    for qa, qb in zip(flat, flat[1:]):
        p = kin.fk((qa + qb) / 2, frame="base_footprint").translation()
        along = np.dot(p - a, b - a) / np.dot(b - a, b - a)
        assert np.linalg.norm(p - (a + along * (b - a))) <= 0.005


def test_a_short_push_fails_the_distance_rule() -> None:
    result = simulate_push(0.6, -0.2, distance=0.02, min_move=0.05)
    assert result.outcome == "failed" and "less than 5 cm" in result.reason


def test_the_simulation_is_deterministic() -> None:
    a, b = simulate_push(0.62, -0.15), simulate_push(0.62, -0.15)
    assert (a.outcome, a.moved, a.lateral, a.tilt) == (b.outcome, b.moved, b.lateral, b.tilt)


def test_a_grasp_and_place_stacks_one_box_on_the_other() -> None:
    result = simulate_grasp_and_place((0.6, -0.25), (0.6, -0.05))
    assert result.outcome == "succeeded", result
    assert result.lifted and result.stacked
    assert result.offset < 0.04 and result.tilt < 0.1


def test_a_box_carried_a_metre_with_the_tool_leaning_stays_upright_and_stacks() -> None:
    # A validation trial: the tool leans 11 degrees at the start; a box put in the hand square
    # to the world there was twisted 42 degrees by the fingers and fell off the other box.
    small = Item(depth=0.05, width=0.05, height=0.08, mass=0.2, friction=0.8)
    large = Item(depth=0.10, width=0.10, height=0.06, mass=1.5, friction=0.8)
    result = simulate_place((0.546, 0.244), (0.429, -0.757), top=small, bottom=large, table=TableSpec(near_x=0.26),
                            aim_place=(0.427, -0.756))
    assert result.outcome == "succeeded", result
    assert result.tilt < 0.1 and result.offset < 0.02


def test_a_box_wider_than_the_open_gripper_is_not_lifted() -> None:
    wide = Item(depth=0.05, width=0.10, height=0.08, mass=0.2, friction=1.0)
    result = simulate_grasp_and_place((0.6, -0.25), (0.6, -0.05), top=wide)
    assert result.outcome == "failed" and not result.lifted and not result.stacked


def test_a_pick_out_of_reach_is_refused_before_simulating() -> None:
    result = simulate_grasp_and_place((1.05, -0.25), (0.6, -0.05))
    assert result.outcome == "unreachable" and result.sim_seconds == 0.0


@pytest.fixture(scope="module")
def base() -> BaseMotion:
    return BaseMotion()


def test_the_base_moves_as_commanded_without_noise(base) -> None:
    result = base.move((0.0, 0.0, 0.0), (0.0, 0.3, 0.5), rng=np.random.default_rng(0), noise=(0.0, 0.0))
    assert result.outcome == "succeeded"
    assert result.pose == pytest.approx((0.0, 0.3, 0.5))


def test_base_noise_is_seeded_and_proportional(base) -> None:
    runs = [base.move((0.0, 0.0, 0.0), (0.0, 0.4, 0.0), rng=np.random.default_rng(s)) for s in (1, 1, 2)]
    assert runs[0] == runs[1] and runs[0] != runs[2]
    assert abs(runs[2].pose[1] - 0.4) < 0.05


def test_driving_into_the_table_stops_at_its_edge_and_says_so(base) -> None:
    result = base.move((0.0, 0.0, 0.0), (0.6, 0.0, 0.0), rng=np.random.default_rng(0), noise=(0.0, 0.0))
    assert result.outcome == "collided" and "met the table" in result.reason
    assert 0.3 < result.pose[0] < 0.4 and 0.5 < result.stopped_at < 0.7
    assert not base.base_hits_table(result.pose)


def test_a_trial_can_be_recorded_as_a_png_strip(tmp_path) -> None:
    out = tmp_path / "push.png"
    result = simulate_push(0.6, -0.2, record=out)
    assert result.outcome == "succeeded"
    data = out.read_bytes()
    assert data.startswith(b"\x89PNG") and len(data) > 20_000


def test_a_bottle_goes_into_a_bag_as_in_the_paper() -> None:
    bottle = Item(kind="bottle", depth=0.06, width=0.06, height=0.16, mass=0.3, friction=1.0)
    bag = Item(kind="bag", depth=0.18, width=0.18, height=0.10, mass=0.6, friction=0.8)
    result = simulate_grasp_and_place((0.62, -0.3), (0.62, -0.02), top=bottle, bottom=bag)
    assert result.outcome == "succeeded" and "in the bag" in result.reason, result


def test_a_cylinder_can_be_pushed() -> None:
    result = simulate_push(0.6, -0.2, obj=Item(kind="cylinder", depth=0.07, width=0.07, height=0.12))
    assert result.outcome == "succeeded" and result.tilt < 0.1


def test_an_unknown_item_kind_is_refused() -> None:
    with pytest.raises(ValueError, match="unknown item kind 'sphere'; kinds: box, cylinder, bottle, bag"):
        Item(kind="sphere")


@pytest.mark.parametrize("kind, size", [("cylinder", (0.11, 0.11, 0.06)), ("box", (0.10, 0.10, 0.06)),
                                        ("bag", (0.14, 0.14, 0.10))])
def test_an_object_standing_near_the_table_edge_stays_there(kind: str, size: tuple) -> None:
    """With SAP contact a cylinder whose rim stood 1.5 cm from the table's edge crept to it and
    fell off within 2 s, the robot standing still: most of the stack FSAs' Drake failures."""
    from pydrake.math import RigidTransform

    from fsa_evolve.drake.physics import Scene, kinematics

    table = TableSpec(near_x=0.39)
    still = np.zeros(len(kinematics(table).joints))
    schedule = [(0.0, still, 0.04), (3.0, still, 0.04)]
    things = {"top": Item(0.05, 0.05, 0.08, kind="box", mass=0.2), "bottom": Item(*size, kind=kind, mass=1.5)}
    scene = Scene.build(table, things, schedule, kinematics(table).joints, 0.001)
    start = [0.39 + size[0] / 2 + 0.015, 0.44, table.height + size[2] / 2]
    poses = {"top": RigidTransform([0.65, -0.5, table.height + 0.04]), "bottom": RigidTransform(start)}
    end = scene.run(schedule, poses, [3.0])[0]["bottom"].translation()
    assert np.linalg.norm(end[:2] - start[:2]) < 0.005 and abs(end[2] - start[2]) < 0.01, end
