"""The one FSA runtime: fsa: states to any depth, files resolved beside the file that names
them, cycles and too deep chains refused with the chain named, one budget rule, observers."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from conftest import ROOT, assert_one_line_error, cli
from fsa_evolve.errors import InputError
from fsa_evolve.streams import make_rng
from fsa_evolve.fsa_io import load_fsa
from fsa_evolve.runtime import MAX_DEPTH, SUB_BUDGET, TraceRecorder, UndeclaredOutcome, compile_fsa, read_plan
from fsa_evolve.skills import Skill, SkillLibrary, SkillSpec
from fsa_evolve.tasks import get_task

HEADER = "format: fsa_evolve/skill_fsa\nversion: 1\ntask: {task}\nstart: {start}\noutcomes: [succeeded, failed]\n"


def fsa_file(path: Path, skill: str, *, task: str = "stack", transitions: str = "") -> Path:
    """A one-state FSA running ``skill``."""
    timeout = ", timeout: failed" if skill.startswith("fsa:") else ""
    transitions = transitions or "{succeeded: succeeded, failed: failed" + timeout + "}"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(HEADER.format(task=task, start="run") +
                    f"states:\n  run:\n    skill: '{skill}'\n    params: []\n    transitions: {transitions}\n")
    return path


def nested_top(tmp_path: Path) -> Path:
    """An FSA whose one state runs the shipped stack.yaml, which runs move_to_grasp.yaml: three levels."""
    return fsa_file(tmp_path / "top.yaml", "fsa:stack.yaml")


def offline_trace(path: Path, seed: int, trial: int) -> tuple[str, list[tuple[str, str, str]]]:
    task = get_task("stack")
    plan = read_plan(path, task.all_skills.specs)
    recorder = TraceRecorder()
    world = task.make_world(make_rng(seed, trial, 0))
    episode = compile_fsa(plan, task.all_skills).run(world, rng=make_rng(seed, trial, 1), budget=40,
                                                       observer=recorder)
    return episode.outcome, [(s.where, s.outcome, s.target) for s in recorder.steps]


def test_an_fsa_state_runs_an_fsa_that_runs_an_fsa(tmp_path: Path) -> None:
    top = nested_top(tmp_path)
    depths, outcomes = set(), set()
    for k in range(30):
        outcome, steps = offline_trace(top, 3, k)
        outcomes.add(outcome)
        depths |= {where.count("/") for where, _, _ in steps}
        assert steps[-1][0] == "run" and steps[-1][2] == outcome  # the top step ends the run
    assert depths == {0, 1, 2}  # top, stack.yaml and move_to_grasp.yaml inside it
    assert "succeeded" in outcomes


def test_the_nested_run_is_the_stack_fsa_run_directly(tmp_path: Path) -> None:
    """One level more changes nothing but the path: the same steps, the same world."""
    task = get_task("stack")
    stack = compile_fsa(load_fsa(ROOT / "config" / "fsa" / "stack.yaml", task.library.specs), task.library)
    for k in range(10):
        direct = TraceRecorder()
        world = task.make_world(make_rng(3, k, 0))
        episode = stack.run(world, rng=make_rng(3, k, 1), budget=SUB_BUDGET, observer=direct)
        outcome, nested = offline_trace(nested_top(tmp_path), 3, k)
        expected = {"succeeded": "succeeded", "failed": "failed", "timeout": "failed"}[episode.outcome]
        assert outcome == expected
        assert [("run/" + s.where, s.outcome, s.target) for s in direct.steps] == nested[:-1]


def test_fsa_files_are_found_beside_the_file_that_names_them(tmp_path: Path, monkeypatch) -> None:
    top = fsa_file(tmp_path / "a" / "top.yaml", "fsa:sub/inner.yaml", task="reach")
    fsa_file(tmp_path / "a" / "sub" / "inner.yaml", "fsa:leaf.yaml", task="reach")
    fsa_file(tmp_path / "a" / "sub" / "leaf.yaml", "detect", task="reach")
    monkeypatch.chdir(tmp_path)
    plan = read_plan(top, get_task("reach").all_skills.specs)
    inner = plan.subs["fsa:sub/inner.yaml"]
    assert Path(inner.source) == tmp_path / "a" / "sub" / "inner.yaml"
    assert Path(inner.subs["fsa:leaf.yaml"].source) == tmp_path / "a" / "sub" / "leaf.yaml"
    assert plan.skills() == {"detect"}


def test_a_cycle_of_fsa_files_is_refused_with_the_chain_named(tmp_path: Path) -> None:
    a = fsa_file(tmp_path / "a.yaml", "fsa:b.yaml")
    fsa_file(tmp_path / "b.yaml", "fsa:a.yaml")
    with pytest.raises(InputError) as caught:
        read_plan(a, get_task("stack").all_skills.specs)
    assert str(caught.value) == (f"{tmp_path / 'b.yaml'}: states.run.skill: fsa:a.yaml: FSA files may not run "
                                 "themselves (a cycle: a.yaml -> b.yaml -> a.yaml)")


def test_fsa_files_nest_up_to_the_bound_and_no_deeper(tmp_path: Path) -> None:
    def chain(folder: Path, files: int) -> Path:
        for i in range(files - 1):
            fsa_file(folder / f"f{i}.yaml", f"fsa:f{i + 1}.yaml", task="reach")
        fsa_file(folder / f"f{files - 1}.yaml", "detect", task="reach")
        return folder / "f0.yaml"

    specs = get_task("reach").all_skills.specs
    plan = read_plan(chain(tmp_path / "ok", MAX_DEPTH), specs)
    assert plan.skills() == {"detect"}
    with pytest.raises(InputError, match=f"FSA files nest at most {MAX_DEPTH} deep"):
        read_plan(chain(tmp_path / "deep", MAX_DEPTH + 1), specs)


def _counting_library() -> tuple[SkillLibrary, list[int]]:
    calls: list[int] = []

    def tick(values, world, bb, rng):
        calls.append(1)
        return "failed"

    return SkillLibrary.of([Skill(SkillSpec("tick", ("succeeded", "failed")), tick)]), calls


def test_the_budget_rule_an_fsa_state_is_one_step_with_a_budget_of_its_own(tmp_path: Path) -> None:
    library, calls = _counting_library()
    fsa_file(tmp_path / "loop.yaml", "tick", task="reach", transitions="{succeeded: succeeded, failed: run}")
    top = fsa_file(tmp_path / "top.yaml", "fsa:loop.yaml", task="reach",
                   transitions="{succeeded: succeeded, failed: failed, timeout: run}")
    plan = read_plan(top, library.specs)
    recorder = TraceRecorder()
    episode = compile_fsa(plan, library).run(None, rng=np.random.default_rng(0), budget=3, observer=recorder)
    assert episode.outcome == "timeout" and episode.steps == 3
    assert len(calls) == 3 * SUB_BUDGET
    assert [s.outcome for s in recorder.steps if not s.path] == ["timeout"] * 3
    assert [s.number for s in recorder.steps if s.path][:SUB_BUDGET] == list(range(1, SUB_BUDGET + 1))


def test_an_undeclared_outcome_is_an_error_naming_the_skill_and_state(tmp_path: Path) -> None:
    library = SkillLibrary.of([Skill(SkillSpec("odd", ("succeeded",)), lambda v, w, bb, rng: "maybe")])
    plan = read_plan(fsa_file(tmp_path / "odd.yaml", "odd", task="reach",
                              transitions="{succeeded: succeeded}"), library.specs)
    with pytest.raises(UndeclaredOutcome, match="skill 'odd' of state 'run' returned 'maybe'"):
        compile_fsa(plan, library).run(None, rng=np.random.default_rng(0), budget=3)


def test_show_and_evaluate_take_a_file_naming_an_fsa_the_task_does_not_offer(tmp_path: Path) -> None:
    top = nested_top(tmp_path)
    shown = cli("show", str(top))
    assert shown.returncode == 0 and "fsa:stack.yaml" in shown.stdout, shown.stderr
    done = cli("evaluate", str(top), "--trials", "20", "--json")
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout)
    assert report["trials"] == 20 and report["successes"] > 0  # three levels ran, and some stacked


def test_a_missing_fsa_file_is_a_one_line_error(tmp_path: Path) -> None:
    top = fsa_file(tmp_path / "top.yaml", "fsa:nowhere.yaml")
    done = cli("evaluate", str(top))
    assert_one_line_error(done, f"{top}: states.run.skill: fsa:nowhere.yaml: no FSA file")


def test_validate_runs_an_fsa_state_in_drake_as_the_file_runs_alone(tmp_path: Path) -> None:
    """One state running reach.yaml (not offered by the reach task) validates in Drake with the
    same scenarios, physics and result as reach.yaml itself: the sub-budget is the task's."""
    top = fsa_file(tmp_path / "top.yaml", "fsa:reach.yaml", task="reach")
    reports = []
    for path in (top, ROOT / "config" / "fsa" / "reach.yaml"):
        done = cli("validate", str(path), "--trials", "2", "--seed", "3", "--json")
        assert done.returncode == 0, done.stderr
        reports.append(json.loads(done.stdout))
    nested, alone = reports
    from fsa_evolve.config import make_config

    assert make_config(get_task("reach").defaults, source="reach").budget == SUB_BUDGET
    assert nested["mean_steps"] == 1.0 and alone["mean_steps"] > 1.0
    assert [t["drake"] for t in nested["per_trial"]] == [t["drake"] for t in alone["per_trial"]]
    assert [t["symbolic"] for t in nested["per_trial"]] == [t["symbolic"] for t in alone["per_trial"]]


def test_the_documents_state_the_runtime_bounds() -> None:
    readme = (ROOT / "README.md").read_text()
    design = (ROOT / "docs" / "design.md").read_text()
    assert (MAX_DEPTH, SUB_BUDGET) == (8, 30)
    assert "up to 8 files deep" in readme and "a budget of its own, 30 steps" in readme
    assert "(`SUB_BUDGET`, 30 steps)" in design and "`MAX_DEPTH` (8)" in design
