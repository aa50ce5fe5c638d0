"""Tasks: a world generator, the skills that act in it, and a fitness, by name."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable, Mapping

import numpy as np

from fsa_evolve.errors import InputError
from fsa_evolve.fsa import DEFAULT_OUTCOMES, Episode
from fsa_evolve.skills import SkillLibrary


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


def _grasp() -> Task:
    from fsa_evolve.tasks.grasp import make_task

    return make_task()


def _reach() -> Task:
    from fsa_evolve.tasks.reach import make_task

    return make_task()


def _stack() -> Task:
    from fsa_evolve.tasks.stack import make_task

    return make_task(reuse=True)


def _stack_flat() -> Task:
    from fsa_evolve.tasks.stack import make_task

    return make_task(reuse=False)


def _stack_approach() -> Task:
    from fsa_evolve.tasks.stack import make_task

    return make_task(reuse=True, approach=True)


def _stack_approach_flat() -> Task:
    from fsa_evolve.tasks.stack import make_task

    return make_task(reuse=False, approach=True)


_FACTORIES: dict[str, Callable[[], Task]] = {"grasp": _grasp, "reach": _reach, "stack": _stack,
                                             "stack_flat": _stack_flat, "stack_approach": _stack_approach,
                                             "stack_approach_flat": _stack_approach_flat}
_CACHE: dict[str, Task] = {}


def task_names() -> tuple[str, ...]:
    return tuple(_FACTORIES)


def get_task(name: str, *, source: str = "--task") -> Task:
    """The task called ``name``, built once per process."""
    if name not in _FACTORIES:
        raise InputError(source, f"unknown task '{name}'; tasks: {', '.join(task_names())}")
    if name not in _CACHE:
        _CACHE[name] = _FACTORIES[name]()
    return _CACHE[name]
