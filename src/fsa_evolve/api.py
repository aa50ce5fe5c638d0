"""The public API: what a package of one's own imports to declare skills, build a task, and
evolve, evaluate, draw and run FSAs of it. These names are kept stable; the rest of
``fsa_evolve`` is the implementation and may change (``docs/api.md`` lists the names,
``CHANGELOG.md`` their changes). ``fsa_evolve.ros.serve_task`` serves a task's skills to the
executive.

    from fsa_evolve.api import ParamSpec, Skill, SkillLibrary, SkillSpec, Task, evolve

    task = Task("door", "open a door", SkillLibrary.of([...]), make_world, score)
    result = evolve(task, seed=1, workers=2, out="runs/door")   # a run directory, as the CLI writes

Every function takes the task as a ``Task`` or as a name ``get_task`` knows (a built-in, or
``package.module:factory``). A ``Task`` object works with every executor: jobs name a task
``get_task`` can find again by its name, and carry any other by value (cloudpickle), so a
task built in a script evolves on a process pool or a Dask cluster with the result of the
serial run. A script that uses a pool needs the ``if __name__ == "__main__":`` guard.

Skill functions are ``run(values, world, blackboard, rng) -> outcome``: ``values`` are the
state's parameters in the skill's units (``ParamSpec.lo .. hi``), ``world`` what
``Task.make_world(rng)`` made, ``blackboard`` a dict the states share, ``rng`` the episode's
numpy Generator (the only source of randomness, so a seed decides everything). ``score(world,
episode) -> (fitness, success)`` is minimised: 0 is a clean success.

An evolved FSA becomes one skill of a new task (the paper's reuse): ``fsa_skill(path,
skills)`` reads the file now and returns the skill ``fsa:<file name>``, whose outcomes are the
file's machine outcomes and ``timeout``; put it in the new task's library beside the skills
the file's states run (``skills``). An FSA evolved with it names the file by its name only:
where it runs outside the task (the executive), the file is looked up beside the FSA that
names it, then in the package's ``config/fsa/``.

Operators of one's own are registered by name and then named in a config like the built-in
ones (``mutation: mine``): ``register_mutation(name, fn)`` with ``fn(genome, *, rng, config,
specs) -> Genome``, ``register_crossover(name, fn)`` with ``fn(a, b, *, rng, config, specs) ->
(Genome, Genome)`` (the first child is used), ``register_selection(name, fn)`` with
``fn(fitness, *, rng, size) -> index`` (fitness minimised). A ``Genome`` is a networkx
MultiDiGraph of states (``genome.graph``, ``genome.start``); an operator copies it
(``genome.copy()``) and keeps every state's one edge per outcome, its parameters in 0 .. 1,
and every state reachable from the start (``fsa_evolve.genome.prune``). Register in the
module that defines the task, so that every worker which imports it registers them too; with
a ``Task`` built in a script, the registered operators travel to the workers with it.
"""

from __future__ import annotations

import contextlib
import time
from pathlib import Path
from typing import Any, Mapping, Sequence

from fsa_evolve import rundir
from fsa_evolve.config import EvolutionConfig, make_config
from fsa_evolve.engine import Engine, Reporter, RunResult
from fsa_evolve.errors import FsaEvolveError, InputError, SkillError
from fsa_evolve.evaluation import evaluate_fsa
from fsa_evolve.executors import make_executor
from fsa_evolve.fsa import DEFAULT_OUTCOMES, TIMEOUT, Episode, SkillFsa, State
from fsa_evolve.fsa_io import dump_fsa, read_fsa_document, save_fsa
from fsa_evolve.genome import Genome
from fsa_evolve.operators import register
from fsa_evolve.runtime import PREFIX, Plan, load_plan
from fsa_evolve.runtime import fsa_skill as _fsa_skill
from fsa_evolve.runtime import run_fsa as _run_fsa
from fsa_evolve.skills import Blackboard, ParamSpec, Skill, SkillFunction, SkillLibrary, SkillSpec
from fsa_evolve.streams import Stream, make_rng
from fsa_evolve.tasks import Task, TaskRef, as_task, file_task, get_task, task_ref

__all__ = [
    # declaring skills and tasks
    "ParamSpec", "SkillSpec", "Skill", "SkillFunction", "SkillLibrary", "Blackboard", "Task", "Episode",
    "DEFAULT_OUTCOMES", "TIMEOUT", "get_task",
    # FSAs and their files
    "SkillFsa", "State", "Plan", "load", "save_fsa", "dump_fsa",
    # an evolved FSA as a skill of a new task
    "fsa_skill",
    # evolving, evaluating, drawing, running
    "EvolutionConfig", "RunResult", "Reporter", "evolve", "evaluate", "draw", "run",
    # errors
    "FsaEvolveError", "InputError", "SkillError",
    # operators of one's own
    "Genome", "register_mutation", "register_crossover", "register_selection",
]


def _config(task: Task, config: EvolutionConfig | Mapping[str, Any] | None) -> EvolutionConfig:
    """The task's defaults, then ``config`` (an EvolutionConfig is taken whole)."""
    if isinstance(config, EvolutionConfig):
        return config
    base = make_config(task.defaults, source=f"task '{task.name}' defaults")
    return make_config(config or {}, source="config", base=base)


def evolve(task: TaskRef, *, seed: int = 1, config: EvolutionConfig | Mapping[str, Any] | None = None,
           workers: int | str = 1, scheduler: str | None = None, out: str | Path | None = None,
           progress: bool = False, reporters: Sequence[Reporter] = ()) -> RunResult:
    """Evolve an FSA for ``task``; the same seed gives the same result on any ``workers``.

    ``config``: settings over the task's defaults (a mapping of EvolutionConfig fields, checked
    as a config file is), or a whole EvolutionConfig. ``workers``: 1 (serial), N (a process
    pool), ``"local:N"`` (a Dask LocalCluster); ``scheduler``: an existing Dask cluster.
    ``out``: a new run directory, written as ``fsa-evolve evolve --out`` writes one (its
    ``best.yaml`` is the champion's file). ``progress``: a progress bar on stderr.
    """
    task = as_task(task)
    settings = _config(task, config)
    target = None if out is None else Path(out)
    with contextlib.ExitStack() as stack:
        if target is not None:
            rundir.prepare(target, resume=False, hint="give another out")
            stack.enter_context(rundir.claimed(target, flag="out"))
            rundir.prepare(target, resume=False, hint="give another out")
        with make_executor(workers, scheduler) as executor:
            engine = Engine(task, settings, seed=seed, executor=executor, reporters=reporters)
            if target is not None:
                rundir.attach(engine, target, progress=progress)
            elif progress:
                from fsa_evolve.reporters import ProgressReporter

                engine.reporters.insert(0, ProgressReporter(settings.generations))
            started = time.perf_counter()
            result = engine.run()
            seconds = time.perf_counter() - started
        if target is not None:
            rundir.finish(target, task, result, seconds, resumed=False)
    return result


def load(path: str | Path, task: TaskRef | None = None) -> Plan:
    """An FSA file checked against the skills of ``task`` (default: the task the file names),
    with the files its ``fsa:`` states run. ``Plan.fsa`` is the file's FSA."""
    document = read_fsa_document(path)
    specs = file_task(document, path, task, source="a task").all_skills.specs
    return load_plan(document, specs, source=str(path), base=Path(path).resolve().parent)


def _fsa(fsa: SkillFsa | Plan | str | Path, task: Task) -> SkillFsa | Plan:
    return load(fsa, task) if isinstance(fsa, (str, Path)) else fsa


def evaluate(task: TaskRef, fsa: SkillFsa | Plan | str | Path, *, trials: int = 200, seed: int = 1,
             budget: int | None = None, workers: int | str = 1, scheduler: str | None = None) -> dict[str, Any]:
    """``fsa`` (an FSA, a plan or a file) on ``trials`` fresh scenarios of ``task``: trials,
    successes, success_rate, success_rate_ci95 (Wilson), mean_fitness, mean_steps, outcomes;
    the numbers ``fsa-evolve evaluate`` prints for the same seed."""
    task = as_task(task)
    with make_executor(workers, scheduler) as executor:
        return evaluate_fsa(task_ref(task), _fsa(fsa, task), trials=trials, seed=seed,
                            budget=budget or _config(task, None).budget, executor=executor)


def run(task: TaskRef, fsa: SkillFsa | Plan | str | Path, *, seed: int = 1, budget: int | None = None,
        world: Any = None) -> tuple[Any, Episode]:
    """One episode of ``fsa`` in a world of ``task`` (``world``, or a new one drawn with ``seed``):
    the world afterwards and the Episode (outcome, steps, trace, blackboard). With the same
    seed it is the first scenario of ``evaluate``."""
    task = as_task(task)
    rng = make_rng(seed, Stream.EVALUATE, 0)
    world = task.make_world(rng) if world is None else world
    episode = _run_fsa(_fsa(fsa, task), task.all_skills, world, rng=rng, budget=budget or _config(task, None).budget)
    return world, episode


def fsa_skill(path: str | Path, skills: SkillLibrary) -> Skill:
    """The evolved FSA in the file ``path`` as one skill, ``fsa:<file name>``, running the
    skills of ``skills`` (those its states name; its own ``fsa:`` states are loaded from their
    files). Its outcomes are the FSA's machine outcomes and ``timeout``; a call runs it to its
    end with a budget of its own (30 steps) and is one step of the FSA that calls it. A file
    that cannot be read or names a skill ``skills`` lacks raises ``InputError``."""
    path = Path(path)
    if not path.is_file():
        raise InputError(str(path), "no such FSA file")
    return _fsa_skill(f"{PREFIX}{path.name}", skills, base=path.parent)


def register_mutation(name: str, fn: Any) -> None:
    """Make ``fn(genome, *, rng, config, specs) -> Genome`` the mutation a config calls ``name``."""
    register("mutation", name, fn)


def register_crossover(name: str, fn: Any) -> None:
    """Make ``fn(a, b, *, rng, config, specs) -> (Genome, Genome)`` the crossover a config calls ``name``."""
    register("crossover", name, fn)


def register_selection(name: str, fn: Any) -> None:
    """Make ``fn(fitness, *, rng, size) -> index`` the selection a config calls ``name``."""
    register("selection", name, fn)


def draw(fsa: SkillFsa | Plan | str | Path, task: TaskRef, path: str | Path, *, title: str = "") -> Path:
    """A picture of ``fsa`` (PNG, or SVG by the suffix), parameters in their units; needs Graphviz."""
    from fsa_evolve.draw import render, to_dot

    task = as_task(task)
    loaded = _fsa(fsa, task)
    plain = loaded.fsa if isinstance(loaded, Plan) else loaded
    return render(to_dot(plain, task.all_skills.specs, title=title), path)

