"""The one interpreter of skill FSAs, wherever they run: the GA's symbolic episodes, Drake
validation, FSAs used as skills, and the executive on the robot.

A ``Machine`` is an FSA bound to its skills. It owns stepping, the step budget, FSAs run as
skills (states whose skill is ``fsa:<file>``), the trace, and the error for an outcome a
skill does not declare. Two hooks are all a caller supplies: how to call a skill (a
``SkillFunction`` per skill name: in-process functions offline, an actionlib goal on the
robot) and, optionally, an ``Observer`` that sees each step begin and end.

The budget rule, the same everywhere: a machine takes at most ``budget`` steps and then ends
``timeout``. A state whose skill is ``fsa:<file>`` is one step of its machine; it runs the
file's machine to its end under the same rule with a budget of its own, ``SUB_BUDGET``
steps, and takes that machine's outcome (or ``timeout``) as its own. Such machines nest:
a file may name ``fsa:`` skills again, at most ``MAX_DEPTH`` files deep; a cycle of files is
refused with the chain named.

Files: ``fsa:<path>`` is looked up beside the file that names it (a relative path, as an
include is); a bare name not found there is looked up in the package's ``config/fsa/``. An
FSA that comes from the parameter server has no file, so its names are looked up in
``config/fsa/`` (or are absolute). A ``fsa:`` skill may be used whenever every skill its
file needs is at hand: the specs a task offers, or the skills a robot serves.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping

import numpy as np

from fsa_evolve.errors import InputError, SkillError
from fsa_evolve.fsa import TIMEOUT, Episode, SkillFsa
from fsa_evolve.fsa_io import check_fsa_document, parse_fsa, read_fsa_document
from fsa_evolve.paths import config_dir
from fsa_evolve.skills import Blackboard, Outcome, Skill, SkillFunction, SkillLibrary, SkillSpec

PREFIX = "fsa:"
# Beside the package's source tree (see reachability.SHIPPED on why not importlib.resources).
SHIPPED_FSAS = config_dir("fsa")  # the shipped FSAs: in the checkout or the install space
SUB_BUDGET = 30  # steps the machine of an fsa: state may take per call
MAX_DEPTH = 8  # files an fsa: chain may go through, the top file included


class UndeclaredOutcome(SkillError):
    """A skill returned an outcome its spec does not declare."""


@dataclass(frozen=True)
class Step:
    """A step of a machine at any depth, as an ``Observer`` sees it.

    ``path`` names the ``fsa:`` states that lead to the machine, outermost first (empty for the
    top machine); ``number`` counts the steps of that machine, from 1. ``outcome`` and
    ``target`` are empty while the step runs."""

    path: tuple[str, ...]
    source: str
    state: str
    skill: str
    number: int
    outcome: Outcome = ""
    target: str = ""

    @property
    def where(self) -> str:
        """The state with its path: ``stack_1/fsa_reach_1/detect_1``."""
        return "/".join((*self.path, self.state))


class Observer:
    """Hooks called around each step; the defaults do nothing."""

    def entering(self, step: Step) -> None:
        pass

    def stepped(self, step: Step) -> None:
        pass


class TraceRecorder(Observer):
    """Every finished step, at every depth, in the order they happened."""

    def __init__(self) -> None:
        self.steps: list[Step] = []

    def stepped(self, step: Step) -> None:
        self.steps.append(step)


# --- plans: an FSA with the files its fsa: states run, checked before anything runs ---------


@dataclass(frozen=True)
class Plan:
    """An FSA checked against the skills at hand, with the plans of the files its ``fsa:``
    states run (``subs``, by skill name). ``specs`` holds every skill its states name, the
    ``fsa:`` ones included. Plain data: it pickles to worker processes."""

    fsa: SkillFsa
    source: str
    subs: Mapping[str, "Plan"] = field(default_factory=dict)
    specs: Mapping[str, SkillSpec] = field(default_factory=dict)

    def skills(self) -> set[str]:
        """The skills this plan calls at any depth, ``fsa:`` states excluded."""
        names = {s.skill for s in self.fsa.states if s.skill not in self.subs}
        for sub in self.subs.values():
            names |= sub.skills()
        return names


def resolve(name: str, base: Path | None) -> Path:
    """The file of the skill ``fsa:<path>`` named in a file in folder ``base``."""
    path = Path(name[len(PREFIX):])
    if path.is_absolute():
        return path
    if base is not None and (base / path).exists():
        return base / path
    if len(path.parts) == 1:
        return SHIPPED_FSAS / path
    return (base or Path.cwd()) / path


def fsa_names(document: Mapping[str, Any]) -> set[str]:
    """The skill names the states of an FSA document give (unchecked)."""
    states = document.get("states")
    if not isinstance(states, dict):
        return set()
    return {b["skill"] for b in states.values() if isinstance(b, dict) and isinstance(b.get("skill"), str)}


def wanted_skills(document: Mapping[str, Any], base: Path | None) -> set[str]:
    """The skills a document needs at any depth, as far as its files can be read: what to
    wait for before checking it (a skill server may still be starting)."""
    wanted: set[str] = set()
    seen: set[Path] = set()
    todo = [(document, base)]
    while todo:
        doc, folder = todo.pop()
        for name in fsa_names(doc):
            if not name.startswith(PREFIX):
                wanted.add(name)
                continue
            path = resolve(name, folder).resolve()
            if path in seen or not path.is_file():
                continue
            seen.add(path)
            try:
                todo.append((read_fsa_document(path), path.parent))
            except InputError:
                continue
    return wanted


def load_plan(document: dict[str, Any], specs: Mapping[str, SkillSpec], *, source: str,
              base: Path | None = None) -> Plan:
    """The plan of an FSA document: its ``fsa:`` states that ``specs`` does not already offer
    are loaded from their files (see the module's rules), recursively, each checked against
    ``specs`` too. ``base`` is the folder of the document's file (None: it has none)."""
    return _load(check_fsa_document(document, source), specs, source, base, (), 1, {})


def read_plan(path: str | Path, specs: Mapping[str, SkillSpec]) -> Plan:
    """The plan of the FSA file ``path``."""
    key = Path(path).resolve()
    return _load(read_fsa_document(path), specs, str(path), key.parent, (key,), 1, {})


def _load(document: dict[str, Any], specs: Mapping[str, SkillSpec], source: str, base: Path | None,
          chain: tuple[Path, ...], depth: int, cache: dict[tuple[Path, int], Plan]) -> Plan:
    """``chain``: the files that lead here, this one included if it is a file; ``depth``: the
    files (or parameters) on the way, this one included."""
    own = dict(specs)
    subs: dict[str, Plan] = {}
    states = document.get("states") if isinstance(document.get("states"), dict) else {}
    for state, body in states.items():
        name = body.get("skill") if isinstance(body, dict) else None
        if not isinstance(name, str) or not name.startswith(PREFIX) or name in specs or name in subs:
            continue
        where = f"states.{state}.skill"
        path = resolve(name, base)
        if not path.is_file():
            raise InputError(source, f"{name}: no FSA file {path}", where)
        key = path.resolve()
        if key in chain:
            names = " -> ".join(p.name for p in (*chain, key))
            raise InputError(source, f"{name}: FSA files may not run themselves (a cycle: {names})", where)
        if depth + 1 > MAX_DEPTH:
            raise InputError(source, f"{name}: FSA files nest at most {MAX_DEPTH} deep "
                             f"({' -> '.join(p.name for p in (*chain, key))})", where)
        if (key, depth) not in cache:
            inner = read_fsa_document(path)
            cache[key, depth] = _load(inner, specs, str(path), key.parent, (*chain, key), depth + 1, cache)
        sub = cache[key, depth]
        subs[name] = sub
        own[name] = SkillSpec(name, (*sub.fsa.outcomes, TIMEOUT),
                              doc=f"run the FSA {path.name} ({len(sub.fsa)} states) to its end")
    fsa = parse_fsa(document, own, source=source)
    used = {s.skill for s in fsa.states}
    return Plan(fsa, source, subs, {n: s for n, s in own.items() if n in used})


# --- machines: plans bound to skill functions, and the interpreter ------------------------------


class Machine:
    """An FSA bound to its skills, with parameters already mapped to their units: the hot loop."""

    __slots__ = ("fsa", "source", "_states", "_start")

    def __init__(self, fsa: SkillFsa, specs: Mapping[str, SkillSpec], call: Callable[[str], SkillFunction],
                 subs: Mapping[str, "Machine"], source: str = "") -> None:
        index = {state.name: i for i, state in enumerate(fsa.states)}
        table = []
        for state in fsa.states:
            transitions = {outcome: (index[target] if target in index else target)
                           for outcome, target in state.transitions}
            sub = subs.get(state.skill)
            run = None if sub is not None else call(state.skill)
            if isinstance(run, FsaCall):  # a library's fsa: skill: run as a machine, seen by observers
                run, sub = None, run.machine
            values = specs[state.skill].values(state.params)
            table.append((state.name, state.skill, run, sub, values, transitions))
        self.fsa = fsa
        self.source = source
        self._states = table
        self._start = index[fsa.start]

    def run(self, world: Any, *, rng: np.random.Generator | None, budget: int, blackboard: Blackboard | None = None,
            record: bool = True, observer: Observer | None = None) -> Episode:
        """Run the machine once against ``world``; skills draw from ``rng`` in step order (None:
        skills that draw their own, as a robot's do)."""
        board: Blackboard = {} if blackboard is None else blackboard
        return self._run(world, board, rng, budget, record, observer, ())

    def _run(self, world: Any, board: Blackboard, rng: np.random.Generator, budget: int, record: bool,
             observer: Observer | None, path: tuple[str, ...]) -> Episode:
        trace: list[tuple[str, Outcome]] = []
        states = self._states
        i = self._start
        steps = 0
        while steps < budget:
            name, skill, run, sub, values, transitions = states[i]
            if observer is not None:
                observer.entering(Step(path, self.source, name, skill, steps + 1))
            if sub is None:
                try:
                    outcome = run(values, world, board, rng)
                except Exception as exc:  # named for whoever reports it: the state and its skill
                    if not getattr(exc, "__notes__", None):
                        exc.add_note(f"skill '{skill}' (state '{name}')")
                    raise
            else:
                outcome = sub._run(world, board, rng, SUB_BUDGET, False, observer, (*path, name)).outcome
            steps += 1
            if record:
                trace.append((name, outcome))
            try:
                target = transitions[outcome]
            except KeyError:
                raise UndeclaredOutcome(
                    f"skill '{skill}' of state '{name}' returned '{outcome}', which it does not declare "
                    f"(declared: {', '.join(transitions)})") from None
            if observer is not None:
                observer.stepped(Step(path, self.source, name, skill, steps, outcome,
                                      target if target.__class__ is str else states[target][0]))
            if target.__class__ is str:
                return Episode(target, steps, tuple(trace), board)
            i = target
        return Episode(TIMEOUT, steps, tuple(trace), board)


class FsaCall:
    """The run function of a library's ``fsa:`` skill: its machine, with ``SUB_BUDGET`` steps.
    ``library`` holds the skills that machine calls (a skill server serves those too)."""

    def __init__(self, machine: Machine, library: SkillLibrary) -> None:
        self.machine, self.library = machine, library

    def __call__(self, values: tuple[float, ...], world: Any, bb: Blackboard, rng: np.random.Generator) -> str:
        return self.machine._run(world, bb, rng, SUB_BUDGET, False, None, ()).outcome


def library_call(library: SkillLibrary) -> Callable[[str], SkillFunction]:
    """The hook that calls a skill of ``library`` in-process."""
    return lambda name: library[name].run


def compile_plan(plan: Plan, call: Callable[[str], SkillFunction]) -> Machine:
    """A plan bound to skill functions (``call(name)``), its files' machines too."""
    subs = {name: compile_plan(sub, call) for name, sub in plan.subs.items()}
    return Machine(plan.fsa, plan.specs, call, subs, plan.source)


def compile_fsa(fsa: SkillFsa | Plan, library: SkillLibrary) -> Machine:
    """An FSA (or a plan) bound to the in-process skills of ``library``."""
    if isinstance(fsa, Plan):
        return compile_plan(fsa, library_call(library))
    return Machine(fsa, library.specs, library_call(library), {})


def run_fsa(fsa: SkillFsa | Plan, library: SkillLibrary, world: Any, *, rng: np.random.Generator, budget: int,
            blackboard: Blackboard | None = None, record: bool = True, observer: Observer | None = None
            ) -> Episode:
    """Run ``fsa`` once against ``world`` with the skills of ``library``."""
    return compile_fsa(fsa, library).run(world, rng=rng, budget=budget, blackboard=blackboard, record=record,
                                         observer=observer)


def fsa_skill(name: str, library: SkillLibrary, *, base: Path | None = None) -> Skill:
    """The skill ``name`` (``fsa:<file>``) for a library: the file's machine, running the skills
    of ``library`` (its own ``fsa:`` states too, loaded from their files)."""
    if not name.startswith(PREFIX):
        raise ValueError(f"{name!r} is not an FSA skill name (they start with '{PREFIX}')")
    path = resolve(name, base)
    document, key = read_fsa_document(path), path.resolve()
    plan = _load(document, library.specs, str(path), key.parent, (key,), 1, {})
    spec = SkillSpec(name, (*plan.fsa.outcomes, TIMEOUT),
                     doc=f"run the evolved FSA {path.name} ({len(plan.fsa)} states, task "
                         f"'{document.get('task')}') to its end")
    return Skill(spec, FsaCall(compile_plan(plan, library_call(library)), library))
