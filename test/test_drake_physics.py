"""Pushing physics in Drake (SAP): a push in reach moves the box, one out of reach is refused."""

from __future__ import annotations

import pytest

pytest.importorskip("pydrake")
from fsa_evolve.drake.physics import BoxObject, simulate_grasp_and_place, simulate_push  # noqa: E402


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


def test_a_box_wider_than_the_open_gripper_is_not_lifted() -> None:
    wide = BoxObject(depth=0.05, width=0.10, height=0.08, mass=0.2, friction=1.0)
    result = simulate_grasp_and_place((0.6, -0.25), (0.6, -0.05), top=wide)
    assert result.outcome == "failed" and not result.lifted and not result.stacked


def test_a_pick_out_of_reach_is_refused_before_simulating() -> None:
    result = simulate_grasp_and_place((1.05, -0.25), (0.6, -0.05))
    assert result.outcome == "unreachable" and result.sim_seconds == 0.0
