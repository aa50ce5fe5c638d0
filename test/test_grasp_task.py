"""The first task: a hand-written solution works, a naive FSA does not, and evolution from the
default settings finds an FSA that holds up on fresh scenarios."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from conftest import cli
from fsa_evolve.streams import make_rng
from fsa_evolve.fsa import SkillFsa, State
from fsa_evolve.runtime import compile_fsa
from fsa_evolve.fsa_io import load_fsa
from fsa_evolve.tasks import get_task

TASK = get_task("grasp")


def success_rate(fsa: SkillFsa, trials: int = 400, budget: int = 30) -> float:
    compiled = compile_fsa(fsa, TASK.library)
    wins = 0
    for k in range(trials):
        rng = make_rng(99, k)
        world = TASK.make_world(rng)
        wins += TASK.score(world, compiled.run(world, rng=rng, budget=budget))[1]
    return wins / trials


def test_a_hand_written_solution_with_loops_and_a_branch_succeeds(solution_file: Path) -> None:
    assert success_rate(load_fsa(solution_file, TASK.library.specs)) >= 0.9


def test_grasping_blindly_rarely_works() -> None:
    blind = SkillFsa("grasp_1", (
        State("grasp_1", "grasp", (0.6,), (("succeeded", "succeeded"), ("failed", "failed"))),))
    assert success_rate(blind) < 0.05


def test_a_false_claim_of_success_scores_worse_than_an_honest_failure() -> None:
    world = TASK.make_world(np.random.default_rng(0))
    from fsa_evolve.fsa import Episode

    claim = TASK.score(world, Episode("succeeded", 1, (), {}))[0]
    honest = TASK.score(world, Episode("failed", 1, (), {}))[0]
    assert claim > honest > 0


@pytest.mark.slow
def test_evolution_from_the_defaults_solves_the_task_on_fresh_scenarios(tmp_path: Path) -> None:
    out = tmp_path / "run"
    done = cli("evolve", "--task", "grasp", "--out", str(out), "--workers", "2", check=True)
    assert "evolved an FSA for task 'grasp'" in done.stdout
    summary = json.loads((out / "summary.json").read_text())
    assert summary["stop_reason"] == "target"
    report = json.loads(cli("evaluate", str(out / "best.yaml"), "--trials", "400", "--seed", "77",
                            "--json", check=True).stdout)
    assert report["trials"] == 400
    assert report["success_rate"] >= 0.9, report
    assert set(report) >= {"success_rate", "successes", "trials", "outcomes", "success_rate_ci95"}


def test_evaluate_is_reproducible_and_independent_of_workers(solution_file: Path) -> None:
    runs = [json.loads(cli("evaluate", str(solution_file), "--trials", "60", "--workers", w, "--json",
                           check=True).stdout) for w in ("1", "2", "1")]
    for run in runs:
        run.pop("fsa")
    assert runs[0] == runs[1] == runs[2]
    other = json.loads(cli("evaluate", str(solution_file), "--trials", "60", "--seed", "2", "--json",
                           check=True).stdout)
    assert other["successes"] != runs[0]["successes"] or other["mean_fitness"] != runs[0]["mean_fitness"]


def test_tasks_lists_skills_with_outcomes_and_parameter_ranges() -> None:
    done = cli("tasks", check=True)
    assert "grasp: find an object" in done.stdout
    assert "grasp: outcomes succeeded, failed; params aperture 0.02..0.14 m" in done.stdout
