"""Errors cross process boundaries: every error class of the package pickles whole, and one
raised in a pool or Dask worker arrives as the same error with the same one line."""

from __future__ import annotations

import importlib
import inspect
import pickle

import pytest

from conftest import ROOT
from fsa_evolve.errors import FsaEvolveError, InputError
from fsa_evolve.evaluation import TrialBatch
from fsa_evolve.fsa import SkillFsa, State


def package_errors() -> list[type[BaseException]]:
    found = {}
    for path in sorted((ROOT / "src" / "fsa_evolve").rglob("*.py")):
        if path.name == "__main__.py":  # importing it runs the command line
            continue
        parts = path.relative_to(ROOT / "src").with_suffix("").parts
        module = importlib.import_module(".".join(parts[:-1] if parts[-1] == "__init__" else parts))
        for _, cls in inspect.getmembers(module, inspect.isclass):
            if issubclass(cls, BaseException) and cls.__module__.startswith("fsa_evolve"):
                found[f"{cls.__module__}.{cls.__qualname__}"] = cls
    return [found[k] for k in sorted(found)]


def example(cls: type[BaseException]) -> BaseException:
    """An instance made through the class's own constructor, with made-up arguments."""
    args = []
    for name, param in inspect.signature(cls.__init__).parameters.items():
        if name == "self" or param.kind in (param.VAR_POSITIONAL, param.VAR_KEYWORD):
            continue
        args.append(7 if param.annotation in (int, "int") else f"{name}-text")
    return cls(*args)


ERRORS = package_errors()


def test_the_package_has_the_errors_this_file_checks() -> None:
    names = {cls.__name__ for cls in ERRORS}
    assert {"InputError", "SkillError", "FsaError", "PhenomeError", "UndeclaredOutcome", "SwarmError"} <= names


@pytest.mark.parametrize("cls", ERRORS, ids=[cls.__name__ for cls in ERRORS])
def test_every_error_pickles_with_its_message_and_fields(cls: type[BaseException]) -> None:
    error = example(cls)
    again = pickle.loads(pickle.dumps(error))
    assert type(again) is cls
    assert str(again) == str(error) and again.args == error.args and vars(again) == vars(error)


def _batch() -> TrialBatch:
    fsa = SkillFsa("a", (State("a", "detect", (), (("succeeded", "succeeded"), ("failed", "failed"))),))
    return TrialBatch("no_such_task", fsa, seed=1, budget=5)  # the worker looks the task up: InputError


def test_an_input_error_in_a_pool_worker_arrives_as_itself() -> None:
    from fsa_evolve.executors import ProcessPoolExecutor

    with ProcessPoolExecutor(2) as executor, pytest.raises(InputError) as caught:
        executor.map(_batch(), [(0, 1), (1, 1)])
    assert str(caught.value).startswith("--task: unknown task 'no_such_task'; tasks: grasp, reach")


def test_an_input_error_in_a_dask_worker_arrives_as_itself() -> None:
    from fsa_evolve.executors import DaskExecutor

    with DaskExecutor(local_workers=1) as executor, pytest.raises(FsaEvolveError) as caught:
        executor.map(_batch(), [(0, 1)])
    assert type(caught.value) is InputError
    assert caught.value.source == "--task" and "unknown task 'no_such_task'" in caught.value.what
