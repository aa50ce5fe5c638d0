"""The move_to_grasp task: reach's scenarios, skills that only look, ask and drive, and a
success judged by the grasp's own reachability test where the object really is."""

from __future__ import annotations

import math

from fsa_evolve.fsa import Episode
from fsa_evolve.streams import make_rng
from fsa_evolve.tasks import get_task
from fsa_evolve.tasks import move_to_grasp as mtg
from fsa_evolve.tasks.manipulation import world as w


def _world(k: int = 0):
    return get_task("move_to_grasp").make_world(make_rng(3, k))


def _put(world, bx: float, by: float) -> None:
    """Drive the robot so that the object stands at (bx, by) in the base frame."""
    x, y = world.pos["object"]
    world.shift_robot(x - bx, y - by)


def _episode(outcome: str) -> Episode:
    return Episode(outcome, 1, (("s", outcome),), {})


def test_its_scenarios_are_reachs_and_its_skills_touch_nothing() -> None:
    task = get_task("move_to_grasp")
    assert task.make_world(make_rng(5, 1)).scenario == get_task("reach").make_world(make_rng(5, 1)).scenario
    assert set(task.library.names) == {"detect", "nn_move", "check_reachable"}


def test_a_claim_succeeds_only_where_the_grasp_reaches_the_object_standing_where_it_was() -> None:
    world = _world()
    _put(world, *mtg.SWEET)
    assert mtg.grasp_reachable(world, "object")
    assert mtg.score(world, _episode("succeeded")) == (0.0, True)
    world.collisions = 2
    assert mtg.score(world, _episode("succeeded")) == (0.1, True)
    world.collisions = 0
    assert mtg.score(world, _episode("failed")) == (0.8, False)  # in reach, not claimed

    far = _world()
    _put(far, 1.2, 0.6)
    assert not mtg.grasp_reachable(far, "object")
    assert mtg.score(far, _episode("succeeded")) == (2.0, False)  # a false claim
    fitness, success = mtg.score(far, _episode("failed"))
    expected = 1.0 + min(math.hypot(1.2 - mtg.SWEET[0], 0.6 - mtg.SWEET[1]) / 1.5, 1.0)
    assert not success and math.isclose(fitness, expected)


def test_an_object_pushed_moved_or_knocked_over_fails_the_task_even_in_reach() -> None:
    for spoil in ("pushed", "moved", "toppled", "fallen"):
        world = _world()
        _put(world, *mtg.SWEET)
        if spoil == "pushed":
            world.pushed = True
        elif spoil == "moved":
            x, y = world.pos["object"]
            world.pos["object"] = (x + 0.03, y)  # 3 cm: more than STILL, still in reach
            assert mtg.grasp_reachable(world, "object")
        else:
            getattr(world, spoil).add("object")
        assert mtg.score(world, _episode("succeeded")) == (2.0, False), spoil
    world = _world()
    _put(world, *mtg.SWEET)
    x, y = world.pos["object"]
    world.pos["object"] = (x + 0.5 * mtg.STILL, y)
    assert mtg.score(world, _episode("succeeded")) == (0.0, True)


def test_the_grasp_test_is_the_symbolic_grasps_own_path_check() -> None:
    """Where the symbolic grasp, aimed at the object's true position, passes its path check, the
    task's test passes, and nowhere else (every 5 cm of the base frame's front)."""
    world = _world()
    height = world.things["object"].height
    for i in range(25):
        for j in range(-20, 21):
            bx, by = 0.05 * i, 0.05 * j
            _put(world, bx, by)
            aim = world.in_base("object")
            assert mtg.grasp_reachable(world, "object") == world.grasp_path_reachable(aim, height), (bx, by)


def test_a_referees_tilted_object_counts_as_knocked_over() -> None:
    from fsa_evolve.drake.robot_sim import truth_world

    world = _world()
    referee = {"robot": [world.rx, world.ry], "pos": {"object": list(world.pos["object"])}, "held": None,
               "pushed": False, "stacked": None, "fallen": [], "collisions": 0, "tilt_degrees": {"object": 80.0}}
    truth = truth_world(world.scenario, world.config, referee)
    assert truth.toppled == {"object"} and not mtg.undisturbed(truth, "object")
    referee["tilt_degrees"] = {"object": 2.0}
    assert truth_world(world.scenario, world.config, referee).toppled == set()
    assert w.WorldState(world.scenario, world.config).toppled == set()


def test_the_design_states_the_tasks_bounds() -> None:
    from conftest import ROOT
    from fsa_evolve.drake.physics import TIPPED

    design = " ".join((ROOT / "docs" / "design.md").read_text().split())
    assert mtg.STILL == 0.02 and "standing within 2 cm of where it started" in design
    assert math.isclose(TIPPED, math.radians(30.0)) and "an object tilted past 30° counts as knocked over" in design
