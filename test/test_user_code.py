"""A user's task code is a boundary like a file: whatever its module, factory, world, skills or
score raise or return wrongly ends the command in one line naming the task, the function and the
place in the user's file, with status 2, on every executor."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from conftest import ROOT, assert_one_line_error, cli

TASK = "wave_task:make_task"

# Each case: what the user's module gets (appended, or a replacement of one text by another),
# and the fragments its one line must hold.
APPEND, REPLACE = "append", "replace"
CASES = {
    "the module raises as it is imported": (
        APPEND, 'raise RuntimeError("no calibration file here")\n',
        ["task 'wave_task:make_task': importing module 'wave_task' raised RuntimeError: no calibration file here",
         "wave_task.py, line "]),
    "the factory raises": (
        APPEND, 'def make_task():\n    raise KeyError("arm")\n',
        ["task 'wave_task:make_task': factory 'make_task' raised KeyError: 'arm'", "wave_task.py, line "]),
    "a parameter's range is upside down": (
        REPLACE, ('ParamSpec("strength", 0.0, 1.0)', 'ParamSpec("strength", 300.0, 0.0)'),
        ["factory 'make_task' raised ValueError: parameter 'strength': lo 300.0 is not below hi 0.0"]),
    "a parameter's bound is NaN": (
        REPLACE, ('ParamSpec("strength", 0.0, 1.0)', 'ParamSpec("strength", float("nan"), 1.0)'),
        ["parameter 'strength': lo nan is not a finite number"]),
    "a skill declares an outcome twice": (
        REPLACE, ('SkillSpec("look", ("succeeded", "failed")', 'SkillSpec("look", ("succeeded", "succeeded")'),
        ["skill 'look' declares an outcome twice"]),
    "the world raises": (
        APPEND, 'class World:\n    def __init__(self, rng):\n        raise OSError("no table")\n',
        ["task 'wave_task:make_task': make_world raised OSError: no table", "wave_task.py, line "]),
    "a skill raises": (
        APPEND, 'def look(values, world, bb, rng):\n    return 1 / 0\n',
        ["task 'wave_task:make_task': skill 'look' (state 'look_", "raised ZeroDivisionError: division by zero",
         "wave_task.py, line "]),
    "score returns one float": (
        APPEND, '_score = score\n\n\ndef score(world, episode):\n    return _score(world, episode)[0]\n',
        ["task 'wave_task:make_task': score returned ", "(a float), not a pair (fitness, success)"]),
    "score returns NaN": (
        APPEND, 'def score(world, episode):\n    return float("nan"), False\n',
        ["task 'wave_task:make_task': score returned the fitness nan, not a finite number"]),
}


def _user_module(folder: Path, case: str) -> Path:
    kind, change, _ = CASES[case]
    text = (ROOT / "test" / "data" / "wave_task.py").read_text()
    if kind == APPEND:
        text += "\n\n" + change
    else:
        old, new = change
        assert old in text
        text = text.replace(old, new)
    (folder / "wave_task.py").write_text(text)
    return folder


@pytest.mark.parametrize("workers", ["1", "2"])
@pytest.mark.parametrize("case", list(CASES))
def test_user_code_that_fails_ends_evolve_in_one_line(tmp_path, case, workers) -> None:
    here = _user_module(tmp_path, case)
    done = cli("evolve", "--task", TASK, "--generations", "2", "--workers", workers, "--out", "run", cwd=here)
    assert_one_line_error(done, *CASES[case][2])
    assert not (here / "run" / "best.yaml").exists()


def test_a_score_that_fails_on_a_dask_worker_is_the_same_one_line(tmp_path) -> None:
    here = _user_module(tmp_path, "score returns one float")
    done = cli("evolve", "--task", TASK, "--generations", "2", "--workers", "local:2", "--out", "run", cwd=here)
    assert_one_line_error(done, *CASES["score returns one float"][2])


def test_a_score_that_fails_ends_evaluate_in_one_line(tmp_path) -> None:
    here = tmp_path
    shutil.copy(ROOT / "test" / "data" / "wave_task.py", here / "wave_task.py")
    cli("evolve", "--task", TASK, "--generations", "2", "--out", "run", cwd=here)
    assert (here / "run" / "best.yaml").is_file()
    _user_module(here, "score returns one float")
    done = cli("evaluate", "run/best.yaml", "--trials", "20", cwd=here)
    assert_one_line_error(done, *CASES["score returns one float"][2])
