"""The calibrated symbolic world: its file, the rules of what outlives a skill, and the
calibration measured in the continuous Drake world (real Drake, real subprocesses)."""

from __future__ import annotations

import json
from functools import partial
from pathlib import Path

import numpy as np
import pytest
import yaml

from conftest import ROOT, assert_one_line_error, cli
from fsa_evolve.calibration import (SKILLS, Calibration, Rate, from_records, held_out, load_calibration,
                                    parse_calibration)
from fsa_evolve.errors import InputError
from fsa_evolve.tasks import get_task
from fsa_evolve.tasks import manipulation as m

SURE = m.WorldConfig(p_move=1.0, p_grasp=1.0, p_place=1.0, p_push=1.0, p_detect=1.0, detect_noise=0.0,
                     move_noise=0.0)


EVERYWHERE = ((-5.0, 5.0), (-5.0, 5.0))


def certain(push: dict | None = None, grasp: dict | None = None, place: dict | None = None,
            spread=EVERYWHERE) -> Calibration:
    """A calibration whose odds are 0 or 1: ``{name: 1}`` for those that always happen."""
    def rate(p: int) -> Rate:
        return Rate(p * 10, 10)

    return Calibration(
        "test",
        {name: (rate((push or {}).get(name, 0)),) * 4 for name in SKILLS["push"]} if push is not None
        else {name: (Rate(0, 0),) * 4 for name in SKILLS["push"]},
        {name: rate((grasp or {}).get(name, 0)) if grasp is not None else Rate(0, 0) for name in SKILLS["grasp"]},
        {name: rate((place or {}).get(name, 0)) if place is not None else Rate(0, 0) for name in SKILLS["place"]},
        spread=spread)


def world(calibration: Calibration, *things: m.Thing, robot=(0.0, 0.0)) -> m.CalibratedWorld:
    return m.CalibratedWorld(m.Scenario(robot, things), SURE, get_task("reach").make_world.rmap, calibration)


def test_a_failed_push_that_knocks_the_object_over_leaves_it_down_seen_but_never_grasped() -> None:
    w = world(certain(push={"topple": 1}, grasp={"success_met": 1, "success_unmet": 1}), m.box("object", 0.60, -0.20))
    rng = np.random.default_rng(0)
    assert w.push("object", (0.20, -0.20), 0.10, rng) == "failed"
    assert w.toppled == {"object"} and w.pos["object"][0] == pytest.approx(0.70)  # carried forward as it fell
    assert "object" in w.observe(rng)  # still on the table, seen where it lies
    assert w.grasp("object", w.in_base("object"), rng) == "failed"  # even with a sure grasp
    assert w.push("object", w.in_base("object"), 0.10, rng) == "failed" and not w.pushed


def test_a_failed_place_that_lets_go_drops_and_may_knock_either_object_over() -> None:
    cal = certain(grasp={"success_met": 1}, place={"let_go": 1, "topple_top": 1, "topple_bottom": 1})
    w = world(cal, m.box("small", 0.60, -0.20, (0.05, 0.05, 0.08)), m.box("large", 0.60, -0.45, (0.10, 0.10, 0.06)))
    rng = np.random.default_rng(0)
    assert w.grasp("small", w.in_base("small"), rng) == "succeeded" and w.held == "small"
    assert w.place("large", w.in_base("large"), rng) == "failed"
    assert w.held is None and w.toppled == {"small", "large"} and w.stacked is None
    w2 = world(certain(grasp={"success_met": 1}, place={"let_go": 0}),
               m.box("small", 0.60, -0.20, (0.05, 0.05, 0.08)), m.box("large", 0.60, -0.45, (0.10, 0.10, 0.06)))
    w2.grasp("small", w2.in_base("small"), rng)
    assert w2.place("large", w2.in_base("large"), rng) == "failed" and w2.held == "small"  # the arm never got there


def test_a_retry_in_the_same_state_draws_the_retry_odds_and_a_move_gives_a_fresh_attempt() -> None:
    cal = certain(push={"success_met": 1, "success_retry": 0})
    w = world(cal, m.box("object", 0.60, -0.20))
    rng = np.random.default_rng(0)
    w.failed["push"] = w._key("object")  # as if a push had just failed here
    assert w.push("object", w.in_base("object"), 0.10, rng) == "failed"  # the retry's odds: 0
    assert w.push("object", w.in_base("object"), 0.10, rng) == "failed"  # and again
    w.shift_robot(w.rx + 0.01, w.ry)  # the robot moved: a first attempt again
    assert w.push("object", w.in_base("object"), 0.10, rng) == "succeeded" and "push" not in w.failed


def test_an_attempt_missing_the_checks_where_nothing_was_measured_fails() -> None:
    cal = certain(push={"success_met": 1, "success_short": 1, "success_unmet": 1}, spread=((0.3, 0.9), (-0.6, 0.2)))
    rng = np.random.default_rng(0)
    near = world(cal, m.box("object", 0.60, -0.20))
    assert near.push("object", (0.0, 0.0), 0.10, rng) == "succeeded"  # missed the checks, but measured there
    far = world(cal, m.box("object", 1.50, -0.20))  # 1.5 m ahead: outside the spread
    assert far.push("object", far.in_base("object"), 0.10, rng) == "failed" and far.pos["object"] == (1.50, -0.20)
    cal = certain(push={"success_retry": 1}, spread=((0.3, 0.9), (-0.6, 0.2)))
    far = world(cal, m.box("object", 1.50, -0.20))
    assert [far.push("object", far.in_base("object"), 0.10, rng) for _ in range(3)] == ["failed"] * 3  # no retry odds


def test_an_attempt_off_aim_with_its_path_in_the_map_draws_its_own_odds() -> None:
    cal = certain(push={"success_met": 0, "success_off_aim": 1})
    w = world(cal, m.box("object", 0.60, -0.20))
    bx, by = w.in_base("object")
    rng = np.random.default_rng(0)
    assert w.push("object", (bx, by), 0.10, rng) == "failed"  # on aim: the met odds, 0
    w.failed.clear()
    assert w.push("object", (bx + 0.03, by), 0.10, rng) == "succeeded"  # 3 cm off: the off-aim odds, 1


def test_an_object_nearer_than_the_maps_reach_is_short_of_it_not_beyond() -> None:
    cal = certain(push={"success_short": 1, "success_unmet": 0}, spread=((0.0, 2.0), (-1.0, 1.0)))
    rng = np.random.default_rng(0)
    near = world(cal, m.box("object", 0.45, -0.20), robot=(0.30, 0.0))  # 15 cm ahead: the map reaches farther out
    assert near.checks("object", near.in_base("object"), partial(near.push_path_reachable, distance=0.1)) == "short"
    assert near.push("object", near.in_base("object"), 0.10, rng) == "succeeded"
    far = world(cal, m.box("object", 1.20, -0.20))  # beyond the arm
    assert far.checks("object", far.in_base("object"), partial(far.push_path_reachable, distance=0.1)) == "unmet"
    assert far.push("object", far.in_base("object"), 0.10, rng) == "failed"


def test_carrying_an_object_into_one_taller_than_its_clearance_knocks_that_one_over() -> None:
    """Held, the small box rides with its bottom 8.5 cm above the table: a base motion that
    sweeps it through a 10 cm bag knocks the bag over; over a 6 cm box, or beside the bag, not."""
    assert m.CARRY_CLEARANCE == pytest.approx(0.085)
    for other, left, knocked in ((("bag", (0.14, 0.14, 0.10)), 0.40, True), (("box", (0.10, 0.10, 0.06)), 0.40, False),
                                 (("bag", (0.14, 0.14, 0.10)), 0.10, False)):
        kind, size = other
        w = world(certain(), m.box("small", 0.60, 0.0, (0.05, 0.05, 0.08)),
                  m.box("large", 0.60, 0.20, size, kind=kind))
        w.held = "small"
        assert w.move_base(0.0, left, np.random.default_rng(0)) == "succeeded"
        assert w.pos["small"] == pytest.approx((0.60, left))  # carried
        assert (w.toppled == {"large"}) == knocked and (not w.upright("large")) == knocked, (kind, left)
    # the same sweep in the uncalibrated world knocks nothing over
    s = m.SymbolicWorld(m.Scenario((0.0, 0.0), (m.box("small", 0.60, 0.0, (0.05, 0.05, 0.08)),
                                                m.box("large", 0.60, 0.20, (0.14, 0.14, 0.10), kind="bag"))),
                        SURE, get_task("reach").make_world.rmap)
    s.held = "small"
    s.move_base(0.0, 0.40, np.random.default_rng(0))
    assert s.toppled == set()


def test_nothing_rests_on_an_object_knocked_over() -> None:
    cal = certain(grasp={"success_met": 1}, place={"success_met": 1, "success_unmet": 0})
    w = world(cal, m.box("small", 0.60, -0.20, (0.05, 0.05, 0.08)), m.box("large", 0.60, -0.45, (0.10, 0.10, 0.06)))
    rng = np.random.default_rng(0)
    w.toppled.add("large")
    w.grasp("small", w.in_base("small"), rng)
    assert w.place("large", w.in_base("large"), rng) == "failed" and w.stacked is None
    w.toppled.clear()
    w.held, w.pos["small"] = "small", w.pos["small"]
    assert w.place("large", w.in_base("large"), rng) == "succeeded" and w.stacked == ("small", "large")


def test_a_skill_the_calibration_did_not_measure_keeps_the_uncalibrated_rule_and_its_draws() -> None:
    cal = certain(push={"success_met": 1})  # grasp and place unmeasured
    things = (m.box("small", 0.60, -0.20, (0.05, 0.05, 0.08)), m.box("large", 0.60, -0.45, (0.10, 0.10, 0.06)))
    config = m.WorldConfig()
    rmap = get_task("reach").make_world.rmap
    outcomes = []
    for w in (m.CalibratedWorld(m.Scenario((0.0, 0.0), things), config, rmap, cal),
              m.SymbolicWorld(m.Scenario((0.0, 0.0), things), config, rmap)):
        rng = np.random.default_rng(3)
        seq = [w.grasp("small", w.in_base("small"), rng) for _ in range(5)]
        outcomes.append((seq, rng.random()))
    assert outcomes[0] == outcomes[1]
    assert not cal.calibrated("grasp") and cal.calibrated("push")


def test_a_task_without_a_calibration_is_the_uncalibrated_world() -> None:
    factory = m.WorldFactory(get_task("reach").make_world.make_scenario)
    w = factory(np.random.default_rng(0))
    assert type(w) is m.SymbolicWorld and factory.odds is None
    assert factory.describe() == "symbolic, uncalibrated (the config's odds)"


def _document() -> dict:
    return certain(push={"success_met": 1}, grasp={"success_met": 1}).as_document()


def test_a_calibration_file_round_trips(tmp_path: Path) -> None:
    cal = certain(push={"success_met": 1, "topple": 1}, grasp={"success_met": 1}, place={"success_met": 1})
    cal.save(tmp_path / "c.yaml", "# a header\n")
    back = load_calibration(tmp_path / "c.yaml")
    assert back == cal and back.odds("push", "topple", 0.19) == 1.0 and back.odds("place", "let_go") == 0.0


@pytest.mark.parametrize("edit, message", [
    (lambda d: d.update(format="x"), "format: 'x' is not 'fsa_evolve/calibration'"),
    (lambda d: d.update(version=9), "version: version 9 is unknown"),
    (lambda d: d["push"].update(distance_bins=[0.2, 0.1]), "push.distance_bins: at least two finite distances"),
    (lambda d: d["push"]["success_met"].pop(), "push.success_met: one rate per distance bin (4)"),
    (lambda d: d["grasp"]["success_met"].update(successes=11), "grasp.success_met: successes 11 of trials 10"),
    (lambda d: d["grasp"]["success_met"].update(trials=-1), "grasp.success_met: successes"),
    (lambda d: d["grasp"].update(success_met={"successes": 0, "trials": 0}),
     "grasp.success_met: no trials: calibrate with more samples"),
    (lambda d: d["place"].pop("let_go"), "place.let_go: missing"),
    (lambda d: d.update(surprise=1), "surprise: unknown key"),
    (lambda d: d.update(spread={"x": [1.0, 0.0], "y": [0.0, 1.0]}), "spread: a mapping x: [lo, hi]"),
    (lambda d: d.pop("spread"), "spread: a mapping x: [lo, hi]"),
])
def test_a_bad_calibration_file_is_one_error_naming_the_file_and_the_place(tmp_path: Path, edit, message) -> None:
    doc = _document()
    edit(doc)
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(doc))
    with pytest.raises(InputError) as info:
        load_calibration(path)
    assert str(info.value).startswith(f"{path}: ") and message in str(info.value), str(info.value)


def test_records_are_counted_by_region_bin_and_what_a_failure_left() -> None:
    attempts = [
        {"skill": "push", "object": "o", "region": "met", "distance": 0.07, "outcome": "succeeded", "after": {"o": "upright"}},
        {"skill": "push", "object": "o", "region": "met", "distance": 0.18, "outcome": "failed", "after": {"o": "toppled"}},
        {"skill": "push", "object": "o", "region": "unmet", "distance": 0.18, "outcome": "failed", "after": {"o": "upright"},
         "at": [0.4, -0.3]},
        {"skill": "push", "object": "o", "region": "unmet", "retry": True, "distance": 0.18, "outcome": "succeeded",
         "after": {"o": "upright"}, "at": [0.7, 0.1]},
        {"skill": "push", "object": "o", "region": "off_aim", "distance": 0.07, "outcome": "succeeded",
         "after": {"o": "upright"}},
        {"skill": "place", "object": "b", "top": "t", "region": "unmet", "outcome": "failed", "let_go": True,
         "after": {"t": "toppled", "b": "upright"}},
        {"skill": "place", "object": "b", "top": "t", "region": "met", "outcome": "failed", "let_go": False,
         "after": {"t": "held", "b": "upright"}},
    ]
    cal = from_records("t", [{"attempts": attempts}])
    assert cal.push["success_met"][0] == Rate(1, 1) and cal.push["success_met"][3] == Rate(0, 1)
    assert cal.push["topple"][3] == Rate(1, 2) and cal.push["success_unmet"][3] == Rate(0, 1)
    assert cal.place["let_go"] == Rate(1, 2) and cal.place["topple_top"] == Rate(1, 1)
    assert cal.place["topple_bottom"] == Rate(0, 1) and not cal.calibrated("grasp")
    assert cal.push["success_retry"][3] == Rate(1, 1) and cal.push["success_unmet"][3] == Rate(0, 1)  # apart
    assert cal.push["success_off_aim"][0] == Rate(1, 1) and cal.push["success_unmet"][0] == Rate(0, 0)
    assert cal.spread == ((0.4, 0.7), (-0.3, 0.1))


def test_calibrate_refuses_what_it_cannot_measure_in_one_line(tmp_path: Path, solution_file: Path) -> None:
    assert_one_line_error(cli("calibrate", "--task", "grasp", "--out", str(tmp_path / "c.yaml")),
                          "task 'grasp' has no Drake backend")
    assert_one_line_error(cli("calibrate", "--task", "reach", "--out", str(tmp_path / "c.txt")),
                          "--out", "written as .yaml")
    assert_one_line_error(cli("calibrate", "--task", "reach", "--skills", "wave", "--samples", "1",
                              "--out", str(tmp_path / "c.yaml")), "--skills", "'wave'")
    # files it could not write are refused before the run, not after it
    (tmp_path / "taken").write_text("")
    assert_one_line_error(cli("calibrate", "--task", "reach", "--samples", "1",
                              "--out", str(tmp_path / "taken" / "c.yaml")), "--out", "cannot make its folder")
    assert_one_line_error(cli("calibrate", "--task", "reach", "--samples", "1", "--out", str(tmp_path / "c.yaml"),
                              "--records", str(tmp_path)), "--records", "is a folder, not a file")
    assert not (tmp_path / "c.yaml").exists()


def _without_timing(document: dict) -> dict:
    provenance = document["provenance"]
    for key in ("wall_seconds", "workers", "date", "machine"):
        provenance.pop(key)
    provenance.get("held_out", {}).pop("wall_seconds", None)
    return document


def test_calibrate_measures_in_drake_and_writes_the_same_file_serial_or_parallel(tmp_path: Path) -> None:
    args = ("calibrate", "--task", "stack_approach", "--samples", "4", "--check", "2", "--seed", "1")
    cli(*args, "--out", str(tmp_path / "serial.yaml"), check=True, timeout=600)
    done = cli(*args, "--workers", "2", "--out", str(tmp_path / "parallel.yaml"), check=True, timeout=600)
    assert "wrote " in done.stdout and "held out, grasp: physics" in done.stdout
    serial = yaml.safe_load((tmp_path / "serial.yaml").read_text())
    parallel = yaml.safe_load((tmp_path / "parallel.yaml").read_text())
    assert _without_timing(serial) == _without_timing(parallel)
    cal = load_calibration(tmp_path / "serial.yaml")
    assert sum(r.trials for r in cal.push["success_met"] + cal.push["success_unmet"]) == 4
    assert cal.grasp["success_met"].trials + cal.grasp["success_unmet"].trials == 4
    assert serial["provenance"]["command"] == "fsa-evolve calibrate --task stack_approach --samples 4 --seed 1 " \
                                              "--check 2"
    assert set(serial["provenance"]["held_out"]) >= {"push", "grasp", "samples"}


def test_the_exact_mcnemar_test_counts_the_split_trials_only() -> None:
    from scipy.stats import binomtest

    from fsa_evolve.evaluation import mcnemar_exact

    a = [True] * 50 + [True] * 9 + [False] * 1 + [False] * 40
    b = [True] * 50 + [False] * 9 + [True] * 1 + [False] * 40
    test = mcnemar_exact(a, b)
    assert (test["only_a"], test["only_b"]) == (9, 1)
    assert test["p"] == pytest.approx(binomtest(9, 10, 0.5).pvalue) and test["p"] < 0.05
    assert mcnemar_exact(a, a) == {"only_a": 0, "only_b": 0, "p": 1.0}
    with pytest.raises(ValueError):
        mcnemar_exact(a, b[:-1])


@pytest.mark.parametrize("name", ["reach", "stack"])
def test_a_shipped_calibration_reproduces_the_physics_on_its_held_out_states(name: str) -> None:
    """The held-out check the shipped file records: on states no calibration sample drew, the
    physics' success rate lies within the calibration's own interval for those states, and the
    calibrated symbolic world's rate within the physics' 95 % interval."""
    path = ROOT / "config" / "calibration" / f"{name}.yaml"
    cal = load_calibration(path)
    held = cal.provenance["held_out"]
    for skill in ("push",) if name == "reach" else ("push", "grasp", "place"):
        assert cal.calibrated(skill), skill
        row = held[skill]
        low, high = row["calibration_ci95"]
        assert low <= row["physics"]["rate"] <= high, (skill, row)
        assert row["physics"]["ci95"][0] <= row["symbolic"] <= row["physics"]["ci95"][1], (skill, row)
    users = ("reach",) if name == "reach" else ("stack", "stack_approach", "stack_flat", "stack_approach_flat")
    assert all(Path(get_task(task).make_world.calibration) == path for task in users)
