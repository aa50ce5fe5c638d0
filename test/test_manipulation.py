"""The symbolic manipulation world, its skills and the recurrent network (pure Python, no Drake)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fsa_evolve.tasks import get_task
from fsa_evolve.tasks import manipulation as m
from fsa_evolve.tasks.reach import make_scenario

SURE = m.WorldConfig(p_move=1.0, p_grasp=1.0, p_place=1.0, p_push=1.0, p_detect=1.0, detect_noise=0.0,
                     move_noise=0.0)


def world(things, robot=(0.0, 0.0), config=SURE) -> m.SymbolicWorld:
    return m.SymbolicWorld(m.Scenario(robot, tuple(things)), config, get_task("reach").make_world.rmap)


def run(skill: str, params, w, bb, seed: int = 0) -> str:
    spec = m.SPECS[skill]
    return m.RUN[skill](spec.values(params), w, bb, np.random.default_rng(seed))


@settings(max_examples=25, deadline=None)
@given(st.lists(st.floats(0.0, 1.0), min_size=m.NN_PARAMS, max_size=m.NN_PARAMS),
       st.lists(st.tuples(st.floats(0.0, 1.0), st.floats(0.0, 1.0)), min_size=1, max_size=8))
def test_the_network_is_vectorised_and_bounded(params, inputs) -> None:
    weights = m.SPECS["nn_move"].values(params)
    batch = m.nn_outputs(weights, np.array(inputs))
    one_by_one = np.array([m.nn_outputs(weights, np.array(x)) for x in inputs])
    assert batch.shape == (len(inputs), m.NN_OUTPUTS)
    np.testing.assert_allclose(batch, one_by_one, rtol=0, atol=1e-12)
    assert np.all((batch >= 0) & (batch <= 1))


def _sigmoid_reference(weights, x) -> np.ndarray:
    """The net as the skills paper describes it: every non-input unit reads every unit through a sigmoid."""
    w = np.asarray(weights)
    matrix, bias = w[:m.NN_WEIGHTS].reshape(m.NN_UNITS - m.NN_INPUTS, m.NN_UNITS), w[m.NN_WEIGHTS:]
    units = np.zeros(m.NN_UNITS)
    units[:m.NN_INPUTS] = x
    for _ in range(m.NN_ITERATIONS):
        units[m.NN_INPUTS:] = 1.0 / (1.0 + np.exp(-(matrix @ units + bias)))
    return units[-m.NN_OUTPUTS:]


@settings(max_examples=50, deadline=None)
@given(st.lists(st.floats(0.0, 1.0), min_size=m.NN_PARAMS, max_size=m.NN_PARAMS),
       st.floats(0.0, 1.0), st.floats(0.0, 1.0))
def test_the_fast_network_is_the_sigmoid_network(params, x0, x1) -> None:
    weights = m.SPECS["nn_move"].values(params)
    reference = _sigmoid_reference(weights, [x0, x1])
    np.testing.assert_allclose(m.nn_step(weights, x0, x1), reference, rtol=0, atol=1e-12)
    np.testing.assert_allclose(m.nn_outputs(weights, np.array([x0, x1])), reference, rtol=0, atol=1e-12)


def _python_step(values, x0, x1):
    """The net's iterations written out in plain Python floats: the arithmetic evolution was
    measured with, which the compiled step must repeat to the last bit."""
    import math

    w_in, c0, mat = (a.tolist() for a in m.net._split(values))
    c = [ci + r[0] * x0 + r[1] * x1 for r, ci in zip(w_in, c0)]
    v = [-1.0] * 5
    for _ in range(m.NN_ITERATIONS):
        v = [math.tanh(c[i] + mat[i][0] * v[0] + mat[i][1] * v[1] + mat[i][2] * v[2] + mat[i][3] * v[3]
                       + mat[i][4] * v[4]) for i in range(5)]
    return (v[3] + 1.0) / 2.0, (v[4] + 1.0) / 2.0


@settings(max_examples=300, deadline=None)
@given(st.lists(st.floats(0.0, 1.0), min_size=m.NN_PARAMS, max_size=m.NN_PARAMS),
       st.floats(-1.5, 1.5), st.floats(-0.5, 1.5))
def test_the_compiled_network_gives_the_floats_of_plain_python(params, x0, x1) -> None:
    weights = m.SPECS["nn_move"].values(params)
    assert m.nn_step(weights, x0, x1) == _python_step(weights, x0, x1)


def test_the_network_reads_its_input() -> None:
    weights = np.zeros(m.NN_PARAMS)
    # One weight from input 0 to the first output unit: that output rises with the input.
    out0 = m.NN_UNITS - m.NN_OUTPUTS - m.NN_INPUTS  # row of the first output among non-input units
    weights[out0 * m.NN_UNITS + 0] = 5.0
    low, high = m.nn_outputs(weights, np.array([[0.1, 0.5], [0.9, 0.5]]))[:, 0]
    assert high > low + 0.3


def test_detect_writes_robot_frame_estimates_and_motion_updates_them() -> None:
    w = world([m.box("object", 0.9, 0.3)], robot=(-0.1, 0.0))
    bb: dict = {}
    assert run("detect", (), w, bb) == "succeeded"
    assert bb["objects"]["object"] == pytest.approx((1.0, 0.3))
    assert run("move_base", (0.75, 0.25), w, bb) == "succeeded"  # forward 0.3 m, right 0.3 m
    assert (w.rx, w.ry) == pytest.approx((0.2, -0.3))
    assert bb["objects"]["object"] == pytest.approx((0.7, 0.6))  # dead reckoning


def test_the_base_stops_at_the_table_and_says_so() -> None:
    w = world([m.box("object", 0.9, 0.0)], robot=(0.0, 0.0))
    assert run("move_base", (1.0, 0.5), w, {}) == "collided"
    assert w.rx == pytest.approx(m.TABLE_X - m.BASE_CLEARANCE)
    assert w.collisions == 1


def test_an_aborted_motion_leaves_the_robot_and_draws_as_much_as_a_done_one() -> None:
    aborting = world([m.box("object", 0.9, 0.0)], config=m.WorldConfig(p_move=0.0))
    moving = world([m.box("object", 0.9, 0.0)], config=m.WorldConfig(p_move=1.0))
    a, b = np.random.default_rng(3), np.random.default_rng(3)
    assert aborting.move_base(0.2, 0.1, a) == "failed" and (aborting.rx, aborting.ry) == (0.0, 0.0)
    assert moving.move_base(0.2, 0.1, b) == "succeeded"
    assert a.random() == b.random()  # both backends stay in step whatever happened


def test_a_push_in_reach_moves_the_object_and_one_out_of_reach_fails() -> None:
    near = world([m.box("object", 0.65, -0.2)])
    far = world([m.box("object", 1.3, 0.9)])
    for w, expected in ((near, "succeeded"), (far, "failed")):
        bb: dict = {}
        run("detect", (), w, bb)
        assert run("push", (0.5,), w, bb) == expected
    assert near.pushed and near.pos["object"][0] == pytest.approx(0.65 + 0.13)
    assert not far.pushed and far.pos["object"] == (1.3, 0.9)


def test_a_push_aimed_at_a_stale_estimate_misses() -> None:
    w = world([m.box("object", 0.65, -0.2)])
    bb = {"objects": {"object": (0.65, -0.1)}}  # 10 cm off
    assert run("push", (0.5,), w, bb) == "failed" and not w.pushed


def test_grasp_and_place_stack_and_a_bottle_cannot_carry_anything() -> None:
    w = world([m.box("cube", 0.6, -0.3, (0.05, 0.05, 0.08)), m.box("base", 0.6, -0.05, (0.09, 0.09, 0.06))])
    bb: dict = {}
    assert run("select", (0.0,), w, bb) == "succeeded" and bb["target"] == "cube"
    run("detect", (), w, bb)
    assert run("grasp", (), w, bb) == "succeeded" and w.held == "cube"
    run("select", (0.9,), w, bb)
    run("detect", (), w, bb)
    assert run("place", (), w, bb) == "succeeded"
    assert w.stacked == ("cube", "base") and w.held is None
    bottle = world([m.box("cube", 0.6, -0.3, (0.05, 0.05, 0.08)),
                    m.box("bottle", 0.6, -0.05, (0.07, 0.07, 0.2), kind="bottle")])
    bb = {}
    run("detect", (), bottle, bb)
    run("grasp", (), bottle, bb)
    run("select", (0.9,), bottle, bb)
    run("detect", (), bottle, bb)
    assert run("place", (), bottle, bb) == "failed" and bottle.stacked is None


def holding(top: m.Thing, bottom: m.Thing) -> tuple[m.SymbolicWorld, dict]:
    """A world whose hand holds ``top`` where it stands, with ``bottom`` seen and targeted."""
    w = world([top, bottom])
    w.held = top.name
    return w, {"target": bottom.name, "objects": {bottom.name: (bottom.x, bottom.y)}, "holding": top.name}


def test_a_place_the_arm_cannot_carry_out_fails_and_keeps_the_object() -> None:
    """A bottle is carried 10 cm higher than a small box: held where the arm reaches a box's
    carrying height but not the bottle's, only the box is placed (Drake agrees: test_drake_world)."""
    bag = m.box("bag", 0.55, -0.3, (0.14, 0.14, 0.10), kind="bag")
    w, bb = holding(m.box("cube", 0.7, -0.575, (0.05, 0.05, 0.08)), bag)
    assert run("place", (), w, bb) == "succeeded" and w.stacked == ("cube", "bag")
    w, bb = holding(m.box("bottle", 0.7, -0.575, (0.06, 0.06, 0.18), kind="bottle"), bag)
    assert run("place", (), w, bb) == "failed"
    assert w.held == "bottle" and bb["holding"] == "bottle" and w.pos["bottle"] == (0.7, -0.575)


def test_a_place_aimed_beside_the_other_object_lets_go_on_the_table() -> None:
    w, bb = holding(m.box("cube", 0.6, -0.3, (0.05, 0.05, 0.08)), m.box("base", 0.6, -0.05, (0.09, 0.09, 0.06)))
    bb["objects"]["base"] = (0.6, 0.05)  # a stale estimate, 10 cm off
    assert run("place", (), w, bb) == "failed"
    assert w.held is None and "holding" not in bb and w.stacked is None
    assert w.pos["cube"] == (0.6, 0.05) and "cube" not in w.fallen


def test_a_tall_object_is_graspable_in_fewer_places_than_a_short_one() -> None:
    rmap = get_task("reach").make_world.rmap
    spots = [(x, y) for x in rmap.xs for y in rmap.ys]
    w = world([m.box("cube", 0.6, -0.3, (0.05, 0.05, 0.08)), m.box("bottle", 0.6, 0.3, (0.06, 0.06, 0.18))])
    cube = sum(w.grasp_path_reachable(s, 0.08) for s in spots)
    bottle = sum(w.grasp_path_reachable(s, 0.18) for s in spots)
    assert 0 < bottle < cube


def test_open_gripper_drops_what_it_holds() -> None:
    w = world([m.box("cube", 0.6, -0.3, (0.05, 0.05, 0.08))])
    bb: dict = {}
    run("detect", (), w, bb)
    run("grasp", (), w, bb)
    assert run("open_gripper", (), w, bb) == "succeeded" and w.held is None and "holding" not in bb


def test_reach_scenarios_keep_the_object_on_the_table_within_range_and_in_front() -> None:
    rng = np.random.default_rng(0)
    for _ in range(500):
        s = make_scenario(rng)
        (thing,) = s.things
        bx, by = thing.x - s.robot[0], thing.y - s.robot[1]
        assert bx > 0 and np.hypot(bx, by) <= 1.5 + 1e-9
        assert m.TABLE_X < thing.x < m.TABLE_X + m.TABLE_DEPTH and abs(thing.y) < m.TABLE_HALF_WIDTH


def test_with_the_odds_off_the_coin_is_drawn_and_ignored():
    """Drake's "--odds none": the same draws are consumed (later random events stay the same),
    and every attempt goes ahead."""
    import numpy as np

    from fsa_evolve.tasks import get_task
    from fsa_evolve.tasks.manipulation import WorldState

    make = get_task("reach").make_world
    world = WorldState(make.make_scenario(np.random.default_rng(1)), make.config)
    on_rng, off_rng = np.random.default_rng(3), np.random.default_rng(3)
    on = [world.lucky(0.6, on_rng) for _ in range(500)]
    world.odds = False
    off = [world.lucky(0.6, off_rng) for _ in range(500)]
    assert all(off) and sum(on) == sum(np.random.default_rng(3).random(500) < 0.6) < 500
    assert on_rng.random() == off_rng.random()
