"""Evolution that can be relied on: the staged stop rule's statistics, the held-out re-tests of
the best so far, islands and restarts."""

from __future__ import annotations

import json
import math
import re
import statistics
from pathlib import Path

import numpy as np
import pytest

from conftest import assert_one_line_error, cli
from fsa_evolve import stopping
from fsa_evolve.config import make_config
from fsa_evolve.engine import Engine
from fsa_evolve.errors import InputError
from fsa_evolve.executors import SerialExecutor
from fsa_evolve.fsa_io import load_fsa
from fsa_evolve.streams import Stream
from fsa_evolve.tasks import get_task

ROOT = Path(__file__).resolve().parents[1]
SMALL = {"population": 20, "generations": 8, "trials": 3}


def _run(settings: dict, seed: int = 3):
    config = make_config({**SMALL, **settings}, source="test")
    return Engine(get_task("grasp"), config, seed=seed, executor=SerialExecutor()).run()


@pytest.mark.parametrize("target", [0.95, 0.98])
def test_an_fsa_two_points_below_the_target_passes_a_run_with_a_chance_under_5_percent(target):
    floor = target - stopping.MARGIN
    # the first 200 tests of a run, and a bound on all later ones (each at most its level x 4 stages)
    run = sum(stopping.pass_probability(floor, floor, j) for j in range(1, 201))
    later = sum(stopping.level(j) * len(stopping.STAGES) for j in range(201, 100_000)) + 1e-6
    assert 0.01 < run + later <= stopping.ALPHA  # the bound holds, and is not vacuous
    assert stopping.pass_probability(floor - 0.02, floor) < stopping.pass_probability(floor, floor)
    # a level of 5 % for every test (not shared out over the run) lets a bad FSA through
    each = stopping.pass_probability(floor, floor, 1, alpha=stopping.ALPHA * math.pi ** 2 / 6)  # 5 % a test
    assert each <= stopping.ALPHA and 1 - (1 - each) ** 20 > 0.2  # over a run of 20 tests: far above 5 %


def test_the_staged_rules_chances_are_the_ones_the_design_states():
    def chances(target: float, attempt: int) -> list[float]:
        floor = target - stopping.MARGIN
        return [round(100 * stopping.pass_probability(rate, floor, attempt), 1) for rate in (floor, target, target + 0.01)]

    assert chances(0.95, 1) == [1.9, 84.0, 95.0]
    assert chances(0.95, 40) == [0.0, 46.7, 94.8]
    assert chances(0.98, 1) == [1.6, 94.5, 99.7]

    def strict(target: float, attempt: int) -> list[float]:  # no margin: the floor is the target
        return [round(100 * stopping.pass_probability(rate, target, attempt, give_up=target - stopping.MARGIN), 1)
                for rate in (target, target + 0.01, target + 0.02)]

    assert strict(0.95, 1) == [2.2, 56.9, 98.9]
    assert strict(0.95, 40) == [0.0, 2.6, 83.9]
    assert strict(0.98, 1) == [1.2, 97.7, 100.0]
    design = " ".join((ROOT / "docs" / "design.md").read_text().split())
    for text in ("at a 95 % target, an FSA at the floor passes the first test with 1.9 %, one at the target with "
                 "84.0 %, one a point above with 95.0 %; at the 40th test 0.0 %, 46.7 % and 94.8 %; at a 98 % "
                 "target the first test passes 1.6 %, 94.5 % and 99.7 %",
                 "at 95 % an FSA at the target passes the first test with 2.2 %, one a point above with 56.9 %, two "
                 "points above with 98.9 % (at the 40th test 0.0 %, 2.6 %, 83.9 %); at 98 % the first test passes "
                 "1.2 %, 97.7 % and 100.0 %"):
        assert text in design


def test_the_exact_chance_is_what_testing_simulated_fsas_with_the_verdicts_gives():
    rng = np.random.default_rng(4)
    floor, rate, runs = 0.93, 0.945, 4000
    at = stopping.level(1)
    passed = 0
    for _ in range(runs):
        k = done = 0
        for n in stopping.STAGES:
            k += int(rng.binomial(n - done, rate))
            done = n
            v = stopping.verdict(k, n, floor, at)
            if v != "more":
                passed += v == "pass"
                break
    exact = stopping.pass_probability(rate, floor)
    assert abs(passed / runs - exact) < 4 * math.sqrt(exact * (1 - exact) / runs)


def test_the_staged_verdict_passes_fails_or_asks_for_more():
    assert stopping.verdict(100, 100, 0.93, 0.05 / 3) == "pass"
    assert stopping.verdict(90, 100, 0.93, 0.05 / 3) == "fail"
    assert stopping.verdict(95, 100, 0.93, 0.05 / 3) == "more"
    from math import comb

    assert stopping.p_value(95, 100, 0.93) == pytest.approx(sum(comb(100, k) * 0.93**k * 0.07**(100 - k)
                                                                for k in range(95, 101)), rel=1e-9)


def test_the_staged_rule_passes_the_shipped_reach_fsa_and_stops_early_on_a_target_it_misses():
    task = get_task("reach")
    fsa = load_fsa(ROOT / "config" / "fsa" / "reach.yaml", task.all_skills.specs)
    engine = Engine(task, make_config({**task.defaults, "target_success": 0.80}, source="test"), seed=1,
                    executor=SerialExecutor())
    test = engine.judge.staged_test(fsa, len(fsa), 7)
    assert test["passed"] and test["trials"] == 100 and test["p_value"] <= test["level"] == stopping.level(1)
    # its first stage is the plain rule's 100 scenarios of (CONFIRM, 7)
    plain = engine.judge.confirm(fsa, 100, (Stream.CONFIRM, 7))
    assert test["successes"] == plain["successes"]
    # against a floor of 98 % the same FSA given 10 steps (43 of those 100 scenarios) is given up
    # on at the first stage, on the same stream
    strict = Engine(task, make_config({**task.defaults, "target_success": 1.0, "target_margin": 0.02, "budget": 10},
                                      source="t"),
                    seed=1, executor=SerialExecutor()).judge.staged_test(fsa, len(fsa), 7, attempt=3)
    assert strict["successes"] == 43
    assert strict["trials"] == stopping.STAGES[0] and not strict["passed"]
    assert strict["level"] == stopping.level(3) and strict["attempt"] == 3
    assert strict["passed"] == (stopping.verdict(strict["successes"], strict["trials"], 0.98, strict["level"]) == "pass")
    assert strict["p_value"] == stopping.p_value(strict["successes"], strict["trials"], 0.98)


def test_held_out_re_tests_do_not_change_the_evolution_and_follow_the_best_so_far():
    on, off = _run({}), _run({"holdout_every": None})
    assert on.best == off.best
    strip = [{k: v for k, v in row.items() if k != "holdout"} for row in on.history]
    assert strip == off.history and all("holdout" not in row for row in off.history)
    held = {row["generation"]: row["holdout"] for row in on.history if "holdout" in row}
    assert sorted(held) == [0, 7]  # every 10 generations, and the last
    last = on.history[-1]
    assert held[7]["trials"] == 100 and 0 <= held[7]["of_generation"] <= 7
    assert on.holdout is not None and off.holdout is None
    assert held[7]["success_rate"] == held[7]["successes"] / 100 and last["best_so_far"] == on.best_fitness


def _state_after(settings: dict, generations: int, seed: int = 5):
    config = make_config({**SMALL, "generations": generations, **settings}, source="test")
    engine = Engine(get_task("grasp"), config, seed=seed, executor=SerialExecutor())
    state = engine.initial_state()
    for _ in range(generations):
        state = engine._generation(state)
    return engine, state


def test_islands_breed_from_their_own_slots_and_pass_their_best_on():
    engine, state = _state_after({"islands": 2, "migration_every": 2, "elitism": 1}, 3)
    rng = np.random.default_rng(0)
    jobs = engine._jobs(state, rng)  # generation 3: no migration
    slots = [[id(d) for d in state.population[:10]], [id(d) for d in state.population[10:]]]
    for job in jobs:
        assert all(id(p) in slots[job.index >= 10] for p in job.parents), job
    assert all(j.index in (0, 10) for j in jobs if j.elite)
    state.generation = 3  # the next is generation 4: migration
    fitness = engine.fitness(state.scores)
    jobs = engine._jobs(state, rng)
    migrants = [j for j in jobs if j.elite and j.index not in (0, 10)]
    assert [j.index for j in migrants] == [1, 11]
    assert migrants[0].parents[0] is state.population[10 + int(np.argmin(fitness[10:]))]  # island 1's best to 0
    assert migrants[1].parents[0] is state.population[int(np.argmin(fitness[:10]))]


def test_a_stalled_population_restarts_from_the_best_so_far():
    engine, state = _state_after({"restart_after": 2}, 2)
    state.stall = 4
    jobs = engine._jobs(state, np.random.default_rng(0))
    assert jobs[0].elite and jobs[0].parents == (state.best.genome,)
    assert all(j.parents == (state.best.genome,) and not j.elite for j in jobs[1:10])
    assert all(j.parents == () for j in jobs[10:]) and len(jobs) == 20
    state.stall = 3
    assert not all(j.parents == () for j in engine._jobs(state, np.random.default_rng(0))[10:])


def test_islands_and_restarts_are_reproducible_and_differ_from_one_population():
    plain = _run({"generations": 12})
    for settings in ({"generations": 12, "islands": 2, "migration_every": 3}, {"generations": 12, "restart_after": 2}):
        a, b = _run(settings), _run(settings)
        assert a.history == b.history and a.best == b.best
        assert a.history != plain.history


@pytest.mark.parametrize("settings, fragment", [
    ({"islands": 8}, "islands: 8 islands of a population of 20 leave fewer than elitism + 2"),
    ({"islands": 2, "restart_after": 5}, "restart_after: islands and restart_after are two ways out of a stall"),
    ({"target_success": 1.5}, "target_success: 1.5 is not a probability"),
])
def test_settings_that_cannot_work_are_refused(settings, fragment):
    with pytest.raises(InputError, match=re.escape(fragment)):
        make_config({**SMALL, **settings}, source="test")


def test_a_staged_run_says_how_sure_it_is_and_draws_its_held_out_curve(tmp_path):
    config = tmp_path / "staged.yaml"
    config.write_text("target_success: 0.5\ntarget_fitness: 0.7\nholdout_every: 2\n")
    out = tmp_path / "run"
    done = cli("evolve", "--task", "grasp", "--seed", "2", "--generations", "40", "--population", "30",
               "--trials", "4", "--config", str(config), "--out", str(out))
    assert done.returncode == 0, done.stderr
    summary = json.loads((out / "summary.json").read_text())
    test = summary["stop_test"]
    assert summary["stop_reason"] == "target" and test["passed"] and test["floor"] == pytest.approx(0.5)  # no margin
    assert f"stop test: {test['successes']}/{test['trials']} fresh scenarios" in done.stdout
    assert summary["holdout"]["trials"] == 100
    rows = [json.loads(line) for line in (out / "stats.jsonl").read_text().splitlines()]
    assert rows[-1]["holdout"]["of_generation"] == rows[-1]["generation"]  # the FSA that passed
    assert (out / "fitness.png").stat().st_size > 10_000


def test_a_bad_staged_setting_on_the_command_line_is_one_line(tmp_path):
    config = tmp_path / "bad.yaml"
    config.write_text("islands: 0\n")
    assert_one_line_error(cli("evolve", "--task", "grasp", "--config", str(config), "--out", str(tmp_path / "r")),
                          str(config), "islands", "below the minimum 1")


def test_a_finalist_drops_out_only_when_it_succeeds_significantly_less_often_on_the_same_scenarios():
    leader = [True] * 90 + [False] * 10
    assert not stopping.worse(leader, leader)
    assert not stopping.worse(leader, [True] * 88 + [False] * 12)  # two more failures: chance
    assert stopping.worse(leader, [True] * 70 + [False] * 30)
    assert not stopping.worse([True] * 70 + [False] * 30, leader)  # one-sided


def test_a_staged_run_that_misses_its_target_races_its_finalists():
    run = _run({"generations": 6, "target_success": 0.99, "target_fitness": 0.0}, seed=4)
    assert run.stop_reason == "generations" and run.race is not None and len(run.race) == 5
    champion = [r for r in run.race if r["champion"]]
    assert len(champion) == 1 and champion[0]["dropped_after"] is None
    assert run.confirmation["trials"] == champion[0]["trials"] == max(r["trials"] for r in run.race)
    for r in run.race:  # a finalist that dropped out ran no more scenarios than the set it dropped after
        assert r["trials"] == (r["dropped_after"] or r["trials"]) and r["trials"] in stopping.RACE_STAGES
    plain = _run({"generations": 6, "target_fitness": 0.0}, seed=4)
    assert plain.race is None and plain.history == [{k: v for k, v in row.items() if k != "stop_test"}
                                                    for row in run.history]


def test_a_stop_test_without_a_margin_passes_an_fsa_at_the_target_with_a_chance_under_5_percent():
    target = 0.95
    give_up = target - stopping.MARGIN
    at = sum(stopping.pass_probability(target, target, j, give_up=give_up) for j in range(1, 201))
    assert 0.005 < at <= stopping.ALPHA  # the bound holds for the target itself, and is not vacuous
    assert stopping.pass_probability(0.97, target, 1, give_up=give_up) > 0.9  # two points above: nearly always
    # giving up lower keeps an FSA a little above the target in the test longer, never shorter
    assert stopping.pass_probability(0.96, target, 1, give_up=give_up) > stopping.pass_probability(0.96, target, 1)
    assert stopping.verdict(93, 100, 0.95, 0.01, give_up=0.93) == "more"
    assert stopping.verdict(92, 100, 0.95, 0.01, give_up=0.93) == "fail"


def test_the_staged_test_without_a_margin_asks_for_the_target_and_gives_up_two_points_below():
    task = get_task("reach")
    fsa = load_fsa(ROOT / "config" / "fsa" / "reach.yaml", task.library.specs)
    engine = Engine(task, make_config({**task.defaults, "target_success": 0.95, "target_margin": 0.0}, source="t"),
                    seed=1, executor=SerialExecutor())
    test = engine.judge.staged_test(fsa, len(fsa), 7)
    assert test["floor"] == 0.95 and test["p_value"] == stopping.p_value(test["successes"], test["trials"], 0.95)
    assert test["passed"] == (stopping.verdict(test["successes"], test["trials"], 0.95, test["level"], 0.93) == "pass")


def test_a_staged_run_tests_no_fsa_twice_and_keeps_the_surest_failure_as_a_finalist():
    run = _run({"generations": 10, "target_success": 0.99, "target_fitness": 1.0}, seed=4)
    tests = [row["stop_test"] for row in run.history if "stop_test" in row]
    assert len(tests) >= 3 and len({t["genome"] for t in tests}) == len(tests)
    assert run.stop_reason != "target" and run.race is not None
    # the finalists: the best so far, the failed test with the highest lower bound, the last generation's best
    assert max(t["success_rate_ci95"][0] for t in tests) > 0
    surest = max(tests, key=lambda t: t["success_rate_ci95"][0])
    engine, state = _state_after({"generations": 10, "target_success": 0.99, "target_fitness": 1.0}, 10, seed=4)
    assert state.contender is not None and engine._finish(state).race == run.race
    from fsa_evolve.judge import digest
    assert digest(state.contender) == surest["genome"]


def test_resampled_elites_keep_their_trials_and_the_genome_that_leads_on_them_is_the_best_so_far():
    engine, state = _state_after({"resample": True}, 6)
    trials = [s.trials for s in state.scores]
    assert all(n % 3 == 0 for n in trials) and max(trials) > 3 and sorted(trials)[-4] == 3  # at most the leader and 2 elites
    lead = engine.leader(state.scores)
    assert state.best.genome == state.population[lead] and state.scores[lead].trials > 3
    jobs = engine._jobs(state, np.random.default_rng(0))
    elites = [j for j in jobs if j.elite]
    assert elites[0].source == lead and len(elites) in (2, 3)
    new = engine._generation(state)
    for job in elites:  # each elite's score is over its old trials and this generation's
        old, now = state.scores[job.source], new.scores[job.index]
        assert now.trials == old.trials + 3 and now.successes >= old.successes
    # ranking: a mean over many trials beats an equal one over few, and among equals nothing changes
    from fsa_evolve.checkpoint import Score
    shrunk = engine.shrunk([Score(0.1, 9, 0, 1, 30), Score(0.1, 3, 0, 1, 3), Score(0.5, 0, 0, 1, 3)])
    assert shrunk[0] < shrunk[1] < shrunk[2]


def test_a_resampled_run_is_reproducible_serial_parallel_and_resumed(tmp_path):
    from fsa_evolve.checkpoint import load_checkpoint, save_checkpoint
    from fsa_evolve.executors import ProcessPoolExecutor

    settings = {"generations": 10, "resample": True, "restart_after": 3}
    serial = _run(settings)
    config = make_config({**SMALL, **settings}, source="test")
    with ProcessPoolExecutor(2) as pool:
        parallel = Engine(get_task("grasp"), config, seed=3, executor=pool).run()
    assert parallel.history == serial.history and parallel.best == serial.best
    assert serial.history != _run({"generations": 10}).history
    engine, state = _state_after(settings, 4, seed=3)
    save_checkpoint(tmp_path / "c.json", engine.identity, state)
    again = load_checkpoint(tmp_path / "c.json", run=engine.identity, specs=engine.specs)
    assert again.scores == state.scores and max(s.trials for s in again.scores) > 3
    assert engine.run(again).history == serial.history


def test_a_checkpoint_of_four_numbers_a_score_loads_with_the_configs_trials(tmp_path):
    import hashlib
    from fsa_evolve.checkpoint import load_checkpoint, save_checkpoint

    engine, state = _state_after({}, 2)
    path = tmp_path / "c.json"
    save_checkpoint(path, engine.identity, state)
    document = json.loads(path.read_text())
    document["payload"]["scores"] = [row[:4] for row in document["payload"]["scores"]]
    text = json.dumps(document["payload"], sort_keys=True, separators=(",", ":"))
    document["sha256"] = hashlib.sha256(text.encode()).hexdigest()
    path.write_text(json.dumps(document))
    again = load_checkpoint(path, run=engine.identity, specs=engine.specs)
    assert again.scores == state.scores and {s.trials for s in again.scores} == {3}


def test_resample_must_be_true_or_false():
    with pytest.raises(InputError, match=re.escape("resample: 1 is not true or false")):
        make_config({**SMALL, "resample": 1}, source="test")


def test_the_task_defaults_are_the_settings_measured_on_untuned_seeds():
    """The README's share of untuned seeds that reach the target is the one measured with the
    task's defaults as they are (every setting the runs recorded)."""
    readme = " ".join((ROOT / "README.md").read_text().split())
    for task, (name, key, said) in MEASURED_DEFAULTS.items():
        measured = json.loads((ROOT / "bench" / "results" / f"reliability-{name}.json").read_text())
        variant = measured["variants"][key]
        settings = {**get_task(task).defaults, **variant["settings"]}  # the defaults, and what the variant sets
        assert variant["config"] == make_config(settings, source=task).to_dict(), task
        assert measured["target"] == variant["config"]["target_success"]
        generations = statistics.median(r["generations"] for r in variant["rows"])
        assert said.format(reached=variant["reached"], seeds=len(variant["rows"]), generations=f"{generations:g}") \
            in readme, task


MEASURED_DEFAULTS = {  # task: (its result file's name, the variant of today's defaults it ran, the README)
    "reach": ("reach-defaults", "defaults",
              "with them {reached} of {seeds} untuned seeds evolved `reach` FSAs that succeed 95 %"),
    "move_to_grasp": ("move_to_grasp-defaults", "defaults", "`move_to_grasp`: {reached} of {seeds} at 95 %"),
    "stack_approach": ("stack_approach-defaults", "defaults", "`stack_approach`: {reached} of {seeds} at 98 %"),
    "stack": ("stack-budgets", "budget80", "`stack`, reusing the move_to_grasp FSA: {reached} of {seeds} at 95 %, "
              "in a median of {generations} generations"),
    "stack_flat": ("stack_flat-cap100", "cap100", "`stack_flat`, without it, given 100 generations: {reached} of "
                   "{seeds}"),
}


def test_with_islands_a_resampled_leader_is_carried_over_on_its_own_island():
    engine, state = _state_after({"resample": True, "islands": 2, "elitism": 1}, 4)
    lead = engine.leader(state.scores)
    jobs = engine._jobs(state, np.random.default_rng(0))
    carried = [j for j in jobs if j.elite and j.source == lead]
    assert len(carried) == 1 and (carried[0].index >= 10) == (lead >= 10)
