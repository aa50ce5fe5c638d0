"""The skill FSA (A, O, delta, s) with per-state parameters, and its well-formedness rules.

A transition leads to a state or to one of the machine's own outcomes; running out
of the step budget ends the machine with ``timeout``. Skills share a blackboard.
``fsa_evolve.runtime`` interprets it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Mapping

from fsa_evolve.errors import PicklableError
from fsa_evolve.skills import Blackboard, Outcome, SkillSpec

#: The outcome of a machine that used its step budget without reaching one of its own.
TIMEOUT: Outcome = "timeout"
#: The outcomes of a machine unless its task names others.
DEFAULT_OUTCOMES: tuple[Outcome, ...] = ("succeeded", "failed")


class FsaError(PicklableError, ValueError):
    """An FSA is not well formed; ``where`` is the place in it (``states.x.skill``)."""

    def __init__(self, where: str, what: str) -> None:
        self.where = where
        self.what = what
        super().__init__(f"{where}: {what}" if where else what)


@dataclass(frozen=True)
class State:
    """One state: the skill it runs, its parameters (0 .. 1, mapped to the skill's units when it
    runs) and, for each outcome of the skill, the state or machine outcome it leads to."""

    name: str
    skill: str
    params: tuple[float, ...]
    transitions: tuple[tuple[Outcome, str], ...]  # (skill outcome, target state or machine outcome)

    @property
    def targets(self) -> dict[Outcome, str]:
        """Outcome -> the state or machine outcome it leads to."""
        return dict(self.transitions)


@dataclass(frozen=True)
class SkillFsa:
    """An FSA whose states run skills; ``outcomes`` are the machine's own terminal outcomes."""

    start: str
    states: tuple[State, ...]
    outcomes: tuple[Outcome, ...] = DEFAULT_OUTCOMES
    _index: Mapping[str, State] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "_index", {state.name: state for state in self.states})

    def __getitem__(self, name: str) -> State:
        return self._index[name]

    def __contains__(self, name: object) -> bool:
        return name in self._index

    def __len__(self) -> int:
        return len(self.states)

    @property
    def skills_used(self) -> set[str]:
        """The skills its states run."""
        return {state.skill for state in self.states}


def validate_fsa(fsa: SkillFsa, specs: Mapping[str, SkillSpec]) -> None:
    """Raise ``FsaError`` at the first problem; return quietly if ``fsa`` is well formed."""
    if not fsa.states:
        raise FsaError("states", "the FSA has no states")
    for outcome in fsa.outcomes:
        if outcome == TIMEOUT:
            raise FsaError("outcomes", f"'{TIMEOUT}' is reserved for the step budget")
    names = [state.name for state in fsa.states]
    for name in names:
        if names.count(name) > 1:
            raise FsaError(f"states.{name}", "the state name is used twice")
        if name in fsa.outcomes or name == TIMEOUT:
            raise FsaError(f"states.{name}", "a state may not be named like a machine outcome")
    if fsa.start not in fsa:
        raise FsaError("start", f"'{fsa.start}' is not a state; states: {', '.join(names)}")
    for state in fsa.states:
        where = f"states.{state.name}"
        spec = specs.get(state.skill)
        if spec is None:
            raise FsaError(
                f"{where}.skill",
                f"unknown skill '{state.skill}'; known skills: {', '.join(sorted(specs))}",
            )
        if len(state.params) != spec.n_params:
            raise FsaError(
                f"{where}.params",
                f"skill '{spec.name}' takes {spec.n_params} parameters, not {len(state.params)}",
            )
        for i, p in enumerate(state.params):
            if isinstance(p, bool) or not isinstance(p, (int, float)) or not (0.0 <= p <= 1.0):
                raise FsaError(f"{where}.params[{i}]", f"{p!r} is not a number in [0, 1]")
        seen = [outcome for outcome, _ in state.transitions]
        for outcome in seen:
            if outcome not in spec.outcomes:
                raise FsaError(
                    f"{where}.transitions.{outcome}",
                    f"skill '{spec.name}' has no outcome '{outcome}'; "
                    f"its outcomes: {', '.join(spec.outcomes)}",
                )
            if seen.count(outcome) > 1:
                raise FsaError(f"{where}.transitions.{outcome}", "the outcome is bound twice")
        for outcome in spec.outcomes:
            if outcome not in seen:
                raise FsaError(
                    f"{where}.transitions",
                    f"outcome '{outcome}' of skill '{spec.name}' is not bound; bind it to a state "
                    f"or to one of the machine outcomes {', '.join(fsa.outcomes)}",
                )
        for outcome, target in state.transitions:
            if target not in fsa and target not in fsa.outcomes:
                raise FsaError(
                    f"{where}.transitions.{outcome}",
                    f"'{target}' is neither a state nor a machine outcome "
                    f"({', '.join(fsa.outcomes)})",
                )
    unreachable = set(names) - reachable_states(fsa)
    if unreachable:
        raise FsaError(
            f"states.{sorted(unreachable)[0]}",
            f"the state cannot be reached from the start '{fsa.start}'",
        )


def reachable_states(fsa: SkillFsa) -> set[str]:
    seen = {fsa.start}
    frontier = [fsa.start]
    while frontier:
        for _, target in fsa[frontier.pop()].transitions:
            if target in fsa and target not in seen:
                seen.add(target)
                frontier.append(target)
    return seen


@dataclass(frozen=True)
class Episode:
    """What one run of an FSA did: its final outcome, its steps, its own trace (the states it
    went through and their outcomes; the inner steps of an ``fsa:`` state are not in it) and
    the blackboard. ``fsa_evolve.runtime`` runs FSAs."""

    outcome: Outcome
    steps: int
    trace: tuple[tuple[str, Outcome], ...]
    blackboard: Blackboard
