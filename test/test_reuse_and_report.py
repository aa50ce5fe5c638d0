"""Hierarchical reuse (fsa:<file> skills), component replacement, and the report of many runs."""

from __future__ import annotations

import hashlib
import json
from functools import partial
from pathlib import Path

import numpy as np
import pytest

from conftest import ROOT, assert_one_line_error, cli
from fsa_evolve.errors import InputError
from fsa_evolve.streams import make_rng
from fsa_evolve.fsa_io import load_fsa
from fsa_evolve.runtime import compile_fsa, fsa_skill
from fsa_evolve.skills import Skill
from fsa_evolve.tasks import get_task
from fsa_evolve.tasks import manipulation as m

REACH_FSA = ROOT / "config" / "fsa" / "reach.yaml"


def test_an_evolved_fsa_runs_as_one_skill_with_its_own_outcomes() -> None:
    reach = get_task("reach")
    skill = fsa_skill("fsa:reach.yaml", reach.library)
    assert skill.spec.outcomes == ("succeeded", "failed", "timeout")
    direct = compile_fsa(load_fsa(REACH_FSA, reach.library.specs), reach.library)
    for k in range(20):
        a, b = reach.make_world(make_rng(4, k)), reach.make_world(make_rng(4, k))
        outcome = skill.run((), a, {}, make_rng(5, k))
        episode = direct.run(b, rng=make_rng(5, k), budget=30)
        assert outcome == episode.outcome
        assert (a.rx, a.ry, a.pushed) == (b.rx, b.ry, b.pushed)


def test_the_stack_task_offers_the_move_to_grasp_fsa_and_the_flat_one_does_not() -> None:
    assert set(get_task("stack").library.names) - set(get_task("stack_flat").library.names) \
        == {"fsa:move_to_grasp.yaml"}
    assert set(get_task("stack_approach_flat").library.names) - set(get_task("stack_flat").library.names) \
        == {"approach"}
    assert set(get_task("stack_approach").library.names) - set(get_task("stack_approach_flat").library.names) \
        == {"fsa:reach.yaml"}


def test_with_approach_a_hand_made_fsa_stacks_almost_always() -> None:
    """The ceiling of stack_approach's skills: the 8-state FSA of bench/stack_by_hand.yaml.
    It fails only on long runs of bad luck (all timeouts); any FSA is held to its score."""
    task = get_task("stack_approach")
    compiled = compile_fsa(load_fsa(ROOT / "bench" / "stack_by_hand.yaml", task.library.specs), task.library)
    outcomes = []
    for k in range(200):
        world = task.make_world(make_rng(12, k))
        episode = compiled.run(world, rng=make_rng(12, k, 1), budget=40)
        outcomes.append((task.score(world, episode)[1], episode.outcome))
    assert sum(ok for ok, _ in outcomes) >= 196
    assert {outcome for ok, outcome in outcomes if not ok} <= {"timeout"}


def test_a_better_push_replaces_the_old_one_without_touching_the_fsa_file() -> None:
    """The paper's component replacement: swap an implementation, keep the evolved file."""
    before = hashlib.sha256(REACH_FSA.read_bytes()).hexdigest()
    reach = get_task("reach")
    fsa = load_fsa(REACH_FSA, reach.library.specs)

    def careful_push(values, world, bb, rng):  # never slips: wherever the world gives a push a chance, it works
        estimate = bb.get("objects", {}).get("object")
        if estimate is None or world.checks("object", estimate, partial(world.push_path_reachable,
                                                                        distance=values[0])) == "unmet":
            return "failed"
        x, y = world.pos["object"]
        world.pos["object"] = (x + values[0], y)
        world.pushed = True
        return "succeeded"

    better = reach.library.replace(Skill(m.SPECS["push"], careful_push, backend="symbolic-v2"))
    rates = []
    for library in (reach.library, better):
        compiled = compile_fsa(fsa, library)
        wins = 0
        for k in range(200):
            world = reach.make_world(make_rng(9, k))
            episode = compiled.run(world, rng=make_rng(9, k, 1), budget=30)
            wins += reach.score(world, episode)[1]
        rates.append(wins / 200)
    assert rates[1] >= rates[0] - 0.02 and rates[1] >= 0.9
    assert hashlib.sha256(REACH_FSA.read_bytes()).hexdigest() == before


def _tiny_run(tmp_path: Path, seed: int) -> Path:
    out = tmp_path / f"reach-s{seed}"
    done = cli("evolve", "--task", "reach", "--seed", str(seed), "--population", "12", "--generations", "4",
               "--out", str(out))
    assert done.returncode in (0, 1) and (out / "summary.json").is_file(), done.stderr  # 1: ran, found no solver
    return out


def test_report_draws_and_tabulates_runs_of_several_seeds(tmp_path: Path) -> None:
    runs = [_tiny_run(tmp_path, s) for s in (1, 2)]
    # A Drake validation left in the first run's folder joins the report.
    cli("validate", str(runs[0] / "best.yaml"), "--trials", "2", "--record", str(runs[0]), check=True, timeout=600)
    out = tmp_path / "report"
    done = cli("report", *map(str, runs), "--out", str(out), "--trials", "50")
    assert done.returncode == 0, done.stderr
    for name in ("summary.md", "report.json", "fitness_reach.png", "best_reach.yaml", "backends_reach.png"):
        assert (out / name).is_file(), name
    report = json.loads((out / "report.json").read_text())
    rows = report["tasks"]["reach"]["runs"]
    assert [row["seed"] for row in rows] == [1, 2]
    assert all(row["symbolic"]["trials"] == 50 and row["generations"] == 4 for row in rows)
    assert rows[0]["drake"]["trials"] == 2 and rows[1]["drake"] is None
    summary = (out / "summary.md").read_text()
    assert "| 1 | 4 |" in summary and "| 2 | 4 |" in summary


def test_report_refuses_a_folder_that_is_not_a_run(tmp_path: Path) -> None:
    assert_one_line_error(cli("report", str(tmp_path), "--out", str(tmp_path / "r")), "not a run directory")


def test_nn_weights_start_small() -> None:
    from fsa_evolve.genome import random_params

    params = np.array([random_params(m.SPECS["nn_move"], rng=np.random.default_rng(s)) for s in range(50)])
    assert np.all(np.abs(params - 0.5) <= m.NN_INIT / 2 + 1e-12)
    assert params.std() > 0.01


# stack_approach's recorded run (seed 1, 300 generations) takes 5 to 8 minutes on 2 cores, beyond
# what the suite can spend on one test: its file is checked by replaying its end-of-run re-test.
@pytest.mark.parametrize("name", ["reach", "move_to_grasp", "stack"])
def test_a_shipped_fsa_is_what_its_recorded_run_evolves(tmp_path: Path, name: str) -> None:
    """Provenance you can check: the seed in the shipped file's provenance evolves that very FSA."""
    import yaml

    shipped = yaml.safe_load((ROOT / "config" / "fsa" / f"{name}.yaml").read_text())
    assert shipped["task"] == name
    seed = shipped["provenance"]["seed"]
    out = tmp_path / "again"
    done = cli("evolve", "--task", name, "--seed", str(seed), "--workers", "2", "--out", str(out), check=True,
               timeout=900)  # two workers: the same result, and the suite stays within its time
    again = yaml.safe_load((out / "best.yaml").read_text())
    assert again["states"] == shipped["states"] and again["start"] == shipped["start"]
    if name == "reach":  # the lines the README shows of make evolve
        readme = (ROOT / "README.md").read_text()
        for line in ("evolved an FSA for task 'reach': 108 generations (stopped: target), 10800 evaluations,",
                     "confirmed on 100 fresh scenarios: 99% success (95 % CI 95% to 100%), 3 states",
                     "stop test: 2912/3000 fresh scenarios; an FSA at 95% success or worse does this well with a "
                     "chance of 1.4e-08 (passing needed 3.38e-05)"):
            assert line in done.stdout and line in readme


@pytest.mark.parametrize("name, reused", [("stack", "fsa:move_to_grasp.yaml"), ("stack_approach", "fsa:reach.yaml")])
def test_a_shipped_stack_fsa_reuses_an_evolved_fsa_and_stacks_as_its_provenance_says(name: str, reused: str) -> None:
    """Its run's end-of-run re-test (the scenarios of its seed, the task's budget) gives the
    success rate its provenance records, with the shipped FSA it calls."""
    import yaml
    from fsa_evolve.config import make_config
    from fsa_evolve.evaluation import TrialBatch
    from fsa_evolve.streams import Stream

    path = ROOT / "config" / "fsa" / f"{name}.yaml"
    task = get_task(name)
    fsa = load_fsa(path, task.library.specs)
    assert reused in fsa.skills_used
    provenance = yaml.safe_load(path.read_text())["provenance"]
    assert provenance["task"] == name
    budget = make_config(task.defaults, source=name).budget
    trials = TrialBatch(name, fsa, provenance["seed"], budget, (Stream.FINAL,))((0, provenance["confirmed_trials"]))
    assert sum(t.success for t in trials) == round(provenance["confirmed_success_rate"] * len(trials))


def test_a_perfect_or_null_score_has_its_interval_end_at_the_rate_and_plots(tmp_path: Path) -> None:
    """50 of 50 in Drake once crashed the report's bar chart after 15 minutes of validation:
    the Wilson bound came out 0.9999999999999999, so the error bar was negative."""
    from fsa_evolve.evaluation import wilson_interval
    from fsa_evolve.analysis import plot_backends

    for n in (1, 7, 50, 200, 395):
        assert wilson_interval(n, n)[1] == 1.0 and wilson_interval(0, n)[0] == 0.0
    group = [{"seed": 1, "symbolic": {"successes": 395, "trials": 395}, "validation": {"successes": 50, "trials": 50}},
             {"seed": 2, "symbolic": {"successes": 0, "trials": 395}, "validation": None}]
    out = plot_backends(group, tmp_path / "backends.png", title="all or nothing")
    assert out.stat().st_size > 1000
