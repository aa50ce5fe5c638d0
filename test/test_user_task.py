"""A task of one's own, named by its import path, in every command and on every executor."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from conftest import ROOT, assert_one_line_error, cli

TASK = "wave_task:make_task"


@pytest.fixture()
def here(tmp_path: Path) -> Path:
    """A working directory holding the user's task module, as a user's project would."""
    shutil.copy(ROOT / "test" / "data" / "wave_task.py", tmp_path / "wave_task.py")
    return tmp_path


def test_a_task_of_ones_own_evolves_the_same_serial_on_a_pool_and_on_dask(here: Path) -> None:
    cli("evolve", "--task", TASK, "--seed", "3", "--out", "one", cwd=here, check=True)
    exe = shutil.which("fsa-evolve")  # the console script: the current directory is not on its path
    done = subprocess.run([exe, "evolve", "--task", TASK, "--seed", "3", "--workers", "2", "--out", "two"], cwd=here,
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert f"evolved an FSA for task '{TASK}'" in done.stdout
    cli("evolve", "--task", TASK, "--seed", "3", "--workers", "local:2", "--out", "dask", cwd=here, check=True)
    one, two, dask = ((here / d / "best.yaml").read_text() for d in ("one", "two", "dask"))
    assert one == two == dask
    document = yaml.safe_load(one)
    assert document["task"] == TASK and {s["skill"] for s in document["states"].values()} <= {"look", "wave"}
    report = json.loads(cli("evaluate", "one/best.yaml", "--trials", "200", "--json", cwd=here, check=True).stdout)
    assert report["task"] == TASK and report["success_rate"] >= 0.8
    shown = cli("show", "one/best.yaml", cwd=here, check=True)
    assert f"task '{TASK}'" in shown.stdout


def test_without_out_the_run_directory_is_named_after_the_path(here: Path) -> None:
    cli("evolve", "--task", TASK, "--generations", "2", cwd=here, check=True)
    assert [p.name for p in (here / "runs").iterdir()] == ["wave_task_make_task-s1-001"]


@pytest.mark.parametrize("task, fragment", [
    ("no_such_module:make", "--task: cannot import 'no_such_module' for task 'no_such_module:make'"),
    ("wave_task:nothing", "--task: module 'wave_task' has no 'nothing'"),
    ("wave_task:NOT_A_TASK", "--task: 'wave_task:NOT_A_TASK' returned a dict, not a fsa_evolve.tasks.Task"),
    ("wave_task:", "--task: 'wave_task:' is not package.module:factory"),
    ("nosuch", "--task: unknown task 'nosuch'; tasks: grasp, reach"),
])
def test_a_task_path_that_does_not_lead_to_a_task_is_a_one_line_error(here: Path, task: str, fragment: str) -> None:
    assert_one_line_error(cli("evolve", "--task", task, "--out", "r", cwd=here), fragment)


def test_show_draws_a_file_whose_task_cannot_be_imported_from_its_own_declarations(here: Path,
                                                                                     tmp_path_factory) -> None:
    cli("evolve", "--task", TASK, "--seed", "3", "--generations", "5", "--out", "run", cwd=here, check=True)
    elsewhere = tmp_path_factory.mktemp("elsewhere")  # no wave_task.py here
    best = str(here / "run" / "best.yaml")
    shown = cli("show", best, cwd=elsewhere)
    assert shown.returncode == 0, shown.stderr
    assert f"task '{TASK}' (not available here)" in shown.stdout
    note = shown.stderr.strip().splitlines()
    assert len(note) == 1 and "cannot import 'wave_task'" in note[0] and "in [0, 1]" in note[0]
    dot = cli("show", best, "--dot", cwd=elsewhere)
    assert dot.returncode == 0 and dot.stdout.startswith("digraph")
    assert_one_line_error(cli("evaluate", best, cwd=elsewhere), "cannot import 'wave_task'")


def test_a_task_module_with_a_syntax_error_is_a_one_line_error_naming_its_file_and_line(here: Path) -> None:
    (here / "broken_task.py").write_text("def make_task(:\n    pass\n")
    assert_one_line_error(cli("evolve", "--task", "broken_task:make_task", "--out", "r", cwd=here),
                          f"{here / 'broken_task.py'}: line 1: ", "(in the module of task 'broken_task:make_task')")


def test_a_task_object_built_in_a_script_evolves_the_same_serial_on_a_pool_and_on_dask(tmp_path: Path) -> None:
    """The plain Python API: a Task whose functions are closures in a script's ``__main__``
    (no worker could import it by name) is carried to pool and Dask workers by value, with the
    mutation the script registered and its config names."""
    script = ROOT / "test" / "data" / "api_script.py"
    outputs = {}
    for workers in ("1", "2", "local:2"):
        out = tmp_path / workers.replace(":", "_")
        done = subprocess.run([sys.executable, str(script), workers, str(out)], cwd=tmp_path, capture_output=True,
                              text=True, timeout=300)
        assert done.returncode == 0, done.stderr[-3000:]
        outputs[workers] = (json.loads(done.stdout.splitlines()[-1]), (out / "best.yaml").read_text())
    (one, one_file), (two, two_file), (dask, dask_file) = outputs.values()
    assert one == two == dask and one_file == two_file == dask_file
    assert yaml.safe_load(one_file)["task"] == "lamp"
    assert one["evaluation"]["trials"] == 60 and len(one["history"]) >= 1
    assert {p.name for p in (tmp_path / "1").iterdir()} >= {"best.yaml", "run.json", "stats.jsonl", "summary.json",
                                                              "checkpoint.json", "fitness.png"}


def test_a_registered_mutation_is_used_by_name_from_a_config_file_on_every_executor(here: Path) -> None:
    """A mutation registered in the task's module and named in a config file: the same run
    serial, on a pool and on Dask (every worker registers it as it imports the module), and not
    the run of the default mutation; every wave of the best FSA is at the mutation's full strength."""
    shutil.copy(ROOT / "test" / "data" / "wave_ops.py", here / "wave_ops.py")
    (here / "mine.yaml").write_text("mutation: strongest\ngenerations: 10\n")
    exe = shutil.which("fsa-evolve")
    for workers, out in (("1", "one"), ("2", "two"), ("local:2", "dask")):
        done = subprocess.run([exe, "evolve", "--task", "wave_ops:make_task", "--config", "mine.yaml", "--seed", "3",
                               "--workers", workers, "--out", out], cwd=here, capture_output=True, text=True,
                              timeout=300)
        assert done.returncode == 0, done.stderr[-3000:]
    cli("evolve", "--task", "wave_ops:make_task", "--generations", "10", "--seed", "3", "--out", "default", cwd=here,
        check=True)
    one, two, dask, default = ((here / d / "best.yaml").read_text() for d in ("one", "two", "dask", "default"))
    assert one == two == dask != default
    waves = [s for s in yaml.safe_load(one)["states"].values() if s["skill"] == "wave"]
    assert waves and all(s["params"] == [1.0] for s in waves), waves


def test_a_registered_operator_that_breaks_is_a_one_line_error_naming_it(here: Path) -> None:
    (here / "broken_ops.py").write_text(
        "from fsa_evolve.api import register_mutation, register_selection\n"
        "from wave_task import make_task\n"
        "def bad(genome, *, rng, config, specs):\n    raise ValueError('no genome today')\n"
        "register_mutation('bad', bad)\n"
        "register_selection('first', lambda fitness, *, rng, size: -1)\n")
    (here / "bad.yaml").write_text("mutation: bad\ngenerations: 2\n")
    (here / "first.yaml").write_text("selection: first\ngenerations: 2\n")
    for config, error in (("bad.yaml", "fsa-evolve: error: task 'broken_ops:make_task': the mutation 'bad' raised "
                                       "ValueError: no genome today ("),
                          ("first.yaml", "fsa-evolve: error: task 'broken_ops:make_task': the selection 'first' "
                                         "returned -1, not an index from 0 to 29")):
        done = cli("evolve", "--task", "broken_ops:make_task", "--config", config, "--out", config[:-5], cwd=here)
        *progress, last = done.stderr.strip().splitlines()  # generation 0 is bred before any operator runs
        assert done.returncode == 2 and last.startswith(error), done.stderr
        assert all(line.startswith("generation 0/2") for line in progress), done.stderr


def test_registering_over_a_built_in_or_another_function_is_refused() -> None:
    from fsa_evolve.api import register_crossover, register_mutation, register_selection

    with pytest.raises(ValueError, match="'pipeline' is a built-in mutation"):
        register_mutation("pipeline", lambda genome, **kw: genome)
    with pytest.raises(ValueError, match="needs a name that is an identifier"):
        register_crossover("two words", lambda a, b, **kw: (a, b))
    with pytest.raises(TypeError, match="not callable"):
        register_selection("nothing", None)


def test_a_name_taken_by_one_lambda_is_refused_to_another_and_kept_for_the_same_code() -> None:
    from fsa_evolve import operators
    from fsa_evolve.api import register_mutation

    def defined(source: str):  # what a module imported once more gives: a new function object
        namespace: dict = {"__name__": "a_users_module"}
        exec(f"made = {source}", namespace)
        return namespace["made"]

    try:
        register_mutation("same_or_not", defined("lambda genome, **kw: genome"))
        register_mutation("same_or_not", defined("lambda genome, **kw: genome"))
        with pytest.raises(ValueError, match="a mutation named 'same_or_not' is registered already"):
            register_mutation("same_or_not", defined("lambda genome, **kw: None"))
    finally:
        operators.REGISTRIES["mutation"].pop("same_or_not", None)


def test_the_api_refuses_to_overwrite_a_run_and_checks_its_settings(tmp_path: Path) -> None:
    from fsa_evolve.api import InputError, evolve, get_task

    task = get_task("grasp")
    evolve(task, seed=1, config={"generations": 1, "population": 4, "trials": 1}, out=tmp_path / "run")
    with pytest.raises(InputError, match="already holds a run; give another out"):
        evolve(task, seed=1, config={"generations": 1}, out=tmp_path / "run")
    with pytest.raises(InputError, match="config: population"):
        evolve(task, config={"population": 0})


def test_an_evolved_fsa_file_is_a_skill_of_a_new_task_through_the_api(tmp_path) -> None:
    """fsa_skill: the file read now, named by its file name, its machine's outcomes and
    timeout, running the skills given; a new task evolves and runs with it; a missing file or
    a skill the file needs and the library lacks is a one-line error naming the file."""
    import re
    from fsa_evolve.api import InputError, Skill, SkillFsa, SkillLibrary, SkillSpec, State, Task, evaluate, evolve, \
        fsa_skill, save_fsa

    inner = SkillLibrary.of([Skill(SkillSpec("flip", ("heads", "tails")), _flip)])
    fsa = SkillFsa("flip_1", (State("flip_1", "flip", (), (("heads", "succeeded"), ("tails", "flip_1"))),))
    path = tmp_path / "coin.yaml"
    save_fsa(path, fsa, task="coin")
    skill = fsa_skill(path, inner)
    assert skill.name == "fsa:coin.yaml" and skill.spec.outcomes == ("succeeded", "failed", "timeout")
    task = Task("twice", "call the coin FSA", SkillLibrary.of([skill]), lambda rng: {"heads": 0}, _twice)
    result = evolve(task, seed=1, config={"population": 10, "generations": 3, "trials": 4})
    assert "fsa:coin.yaml" in {s.skill for s in result.best.states}
    assert evaluate(task, result.best, trials=20)["trials"] == 20
    with pytest.raises(InputError, match=re.escape(f"{tmp_path / 'nothing.yaml'}: no such FSA file")):
        fsa_skill(tmp_path / "nothing.yaml", inner)
    with pytest.raises(InputError, match="coin.yaml") as caught:
        fsa_skill(path, SkillLibrary.of([]))
    assert "\n" not in str(caught.value)


def _flip(values, world, blackboard, rng):
    if rng.random() < 0.5:
        world["heads"] += 1
        return "heads"
    return "tails"


def _twice(world, episode):
    return (0.0, True) if episode.outcome == "succeeded" and world["heads"] >= 1 else (1.0, False)


PUBLIC_API = {
    "fsa_evolve.api": ["ParamSpec", "SkillSpec", "Skill", "SkillFunction", "SkillLibrary", "Blackboard", "Task",
                       "Episode", "DEFAULT_OUTCOMES", "TIMEOUT", "get_task", "SkillFsa", "State", "Plan", "load",
                       "save_fsa", "dump_fsa", "fsa_skill", "EvolutionConfig", "RunResult", "Reporter", "evolve", "evaluate",
                       "draw", "run", "FsaEvolveError", "InputError", "SkillError", "Genome", "register_mutation",
                       "register_crossover", "register_selection"],
    "fsa_evolve.ros": ["serve_skill", "SkillContext", "spin", "Preempted", "TimedOut", "serve_task",
                       "current_context", "serve_call_skill", "load_call_skill"],
}


@pytest.mark.parametrize("module", sorted(PUBLIC_API))
def test_the_public_api_keeps_its_names(module: str) -> None:
    """What a package of one's own imports: a name may be added here, never silently dropped
    (CHANGELOG.md says when one was)."""
    import importlib

    imported = importlib.import_module(module)
    assert imported.__all__ == PUBLIC_API[module]
    assert all(getattr(imported, name, None) is not None for name in imported.__all__)


def test_one_episode_through_the_api_is_the_first_scenario_of_evaluate() -> None:
    from fsa_evolve.api import evaluate, load, run

    plan = load(ROOT / "config" / "fsa" / "reach.yaml")
    world, episode = run("reach", plan, seed=5)
    first = evaluate("reach", plan, trials=1, seed=5)
    assert first["outcomes"] == {episode.outcome: 1} and first["mean_steps"] == episode.steps
    assert episode.trace[0][0] == plan.fsa.start


def test_a_file_the_api_wrote_for_a_task_object_says_how_to_evaluate_it(here: Path) -> None:
    script = ("import sys; sys.path.insert(0, '.'); from wave_task import make_task; from fsa_evolve.api import evolve; "
              "evolve(make_task(), seed=3, config={'generations': 3}, out='api')")
    subprocess.run([sys.executable, "-c", script], cwd=here, check=True, timeout=300)
    assert yaml.safe_load((here / "api" / "best.yaml").read_text())["task"] == "wave"
    assert_one_line_error(cli("evaluate", "api/best.yaml", cwd=here),
                          "api/best.yaml: task: task 'wave' is not a built-in task (grasp, reach,",
                          "if a task of your own wrote this file, name its factory with --task package.module:factory")
    done = cli("evaluate", "api/best.yaml", "--task", TASK, "--trials", "20", cwd=here)
    assert done.returncode == 0 and "success rate" in done.stdout, done.stderr


def test_report_names_the_files_of_a_task_path_without_its_colon(here: Path) -> None:
    cli("evolve", "--task", TASK, "--seed", "3", "--generations", "3", "--out", "run", cwd=here)
    cli("report", "run", "--out", "report", "--trials", "20", cwd=here, check=True)
    names = sorted(p.name for p in (here / "report").iterdir())
    assert "best_wave_task_make_task.yaml" in names and "fitness_wave_task_make_task.png" in names, names
    assert not [n for n in names if ":" in n], names
