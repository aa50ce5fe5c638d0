"""Tasks: a world generator, the skills that act in it, and a fitness, by name."""

from __future__ import annotations

import importlib
import os
import sys
from dataclasses import dataclass, field, replace
from functools import cached_property, partial
from typing import TYPE_CHECKING, Any, Callable, Mapping, Union

from fsa_evolve.errors import FsaEvolveError, InputError, user_code_error
from fsa_evolve.fsa import DEFAULT_OUTCOMES, Episode
from fsa_evolve.skills import SkillLibrary

if TYPE_CHECKING:
    import numpy as np


@dataclass(frozen=True)
class Task:
    """What the GA needs of a problem. ``score`` is minimised: 0 is a clean success."""

    name: str
    description: str
    library: SkillLibrary
    make_world: Callable[[np.random.Generator], Any]
    score: Callable[[Any, Episode], tuple[float, bool]]
    outcomes: tuple[str, ...] = DEFAULT_OUTCOMES
    defaults: Mapping[str, Any] = field(default_factory=dict)  # EvolutionConfig overrides
    # Every skill that acts in the task's world, if more than ``library`` (what the GA may use):
    # a hand-written FSA, or one run by an fsa: state, may name any of them.
    world_skills: SkillLibrary | None = None

    @cached_property
    def all_skills(self) -> SkillLibrary:
        """``library`` and ``world_skills``: the skills an FSA file of this task may name."""
        if self.world_skills is None:
            return self.library
        extra = [s for s in self.world_skills.skills.values() if s.name not in self.library]
        return SkillLibrary.of([*self.library.skills.values(), *extra])

    @cached_property
    def served_skills(self) -> SkillLibrary:
        """What a skill server serves for this task: every skill of ``all_skills`` but ``fsa:``
        ones (the executive runs those itself), then the skills those ``fsa:`` skills call."""
        from fsa_evolve.runtime import PREFIX

        served = {s.name: s for s in self.all_skills.skills.values() if not s.name.startswith(PREFIX)}
        for skill in self.library.skills.values():
            inner = getattr(skill.run, "library", None)
            if isinstance(inner, SkillLibrary):
                served.update({s.name: s for s in inner.skills.values() if s.name not in served})
        return SkillLibrary.of(served.values())


def _grasp() -> Task:
    from fsa_evolve.tasks.grasp import make_task

    return make_task()


def _reach() -> Task:
    from fsa_evolve.tasks.reach import make_task

    return make_task()


def _move_to_grasp() -> Task:
    from fsa_evolve.tasks.move_to_grasp import make_task

    return make_task()


def _stack(reuse: bool, approach: bool) -> Task:
    from fsa_evolve.tasks.stack import make_task

    return make_task(reuse=reuse, approach=approach)


_FACTORIES: dict[str, Callable[[], Task]] = {
    "grasp": _grasp, "reach": _reach, "move_to_grasp": _move_to_grasp,
    "stack": partial(_stack, True, False), "stack_flat": partial(_stack, False, False),
    "stack_approach": partial(_stack, True, True), "stack_approach_flat": partial(_stack, False, True)}
_CACHE: dict[str, Task] = {}
DEFAULT_TASK = "reach"  # of evolve, the skill server, make evolve and the launch files


def task_names() -> tuple[str, ...]:
    return tuple(_FACTORIES)


def get_task(name: str, *, source: str = "--task", where: str | None = None) -> Task:
    """The task called ``name``, built once per process: a built-in name, or a task of one's
    own as ``package.module:factory`` (a callable returning a ``Task``; the module is imported
    from the installed packages or the directory ``where``, default the current one). A task
    found by its path is named by its path, so worker processes, checkpoints and FSA files
    find it again the same way."""
    if name not in _CACHE:
        if ":" in name:
            _CACHE[name] = replace(_import_task(name, source, where or os.getcwd()), name=name)
        elif name in _FACTORIES:
            _CACHE[name] = _FACTORIES[name]()
        else:
            raise InputError(source, f"unknown task '{name}'; tasks: {', '.join(task_names())}, or "
                             "package.module:factory for a task of your own")
    return _CACHE[name]


TaskRef = Union[str, Task]  # how a job names its task: a name get_task knows, or the task itself


def task_ref(task: Task) -> TaskRef:
    """How jobs sent to workers name ``task``: its name when ``get_task`` gives this very task
    (a built-in, or one found by its import path), else the task itself, which executors
    ship by value (a task built in a script, a notebook or a test)."""
    try:
        if get_task(task.name) is task:
            return task.name
    except InputError:
        pass
    return task


def as_task(ref: TaskRef) -> Task:
    """The task a job names (see ``task_ref``)."""
    return ref if isinstance(ref, Task) else get_task(ref)


def file_task(document: Mapping[str, Any], path: str | os.PathLike, task: TaskRef | None = None, *,
              source: str = "--task") -> Task:
    """The task of an FSA file: ``task`` if given (a Task, or a name looked up as ``source``),
    else the one the file's ``task`` key names."""
    if isinstance(task, Task):
        return task
    name = task or document.get("task")
    if not isinstance(name, str):
        raise InputError(str(path), f"the file names no task; pass {source}", "task")
    if task or ":" in name or name in _FACTORIES:
        return get_task(name, source=source if task else f"{path}: task")
    # A task built in Python (fsa_evolve.api with a Task object) is known by its name only.
    raise InputError(str(path), f"task '{name}' is not a built-in task ({', '.join(task_names())}); if a task of "
                     f"your own wrote this file, name its factory with {source} package.module:factory", "task")


def _import_task(path: str, source: str, here: str) -> Task:
    module_name, _, attribute = path.partition(":")
    if not module_name or not attribute or not all(part.isidentifier() for part in module_name.split(".")) \
            or not all(part.isidentifier() for part in attribute.split(".")):
        raise InputError(source, f"'{path}' is not package.module:factory")
    if here not in sys.path:  # as python -m does: a module in the current directory is found
        sys.path.insert(0, here)
    try:
        target: Any = importlib.import_module(module_name)
    except ImportError as exc:
        raise InputError(source, f"cannot import '{module_name}' for task '{path}': {exc}") from None
    except SyntaxError as exc:  # the user's module itself: name its file and line
        raise InputError(str(exc.filename), f"{exc.msg} (in the module of task '{path}')",
                         f"line {exc.lineno}") from None
    except FsaEvolveError:
        raise
    except Exception as exc:  # the module's own code raised as it was imported
        raise user_code_error(path, f"importing module '{module_name}'", exc) from None
    for part in attribute.split("."):
        if not hasattr(target, part):
            raise InputError(source, f"module '{module_name}' has no '{attribute}'")
        target = getattr(target, part)
    if not callable(target):
        raise InputError(source, f"'{path}' is not callable; it should return a fsa_evolve.tasks.Task")
    try:
        task = target()
    except FsaEvolveError:
        raise
    except Exception as exc:  # the factory, or a spec it built (a ParamSpec with lo > hi, say)
        raise user_code_error(path, f"factory '{attribute}'", exc) from None
    if not isinstance(task, Task):
        raise InputError(source, f"'{path}' returned a {type(task).__name__}, not a fsa_evolve.tasks.Task")
    return task
