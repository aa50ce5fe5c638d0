"""Skills: declared capabilities (name, outcomes, parameters) and swappable implementations.

A ``SkillSpec`` is what an FSA file may name; a ``Skill`` is one implementation of it
(symbolic, Drake, ROS). An FSA file names only specs, so any implementation that
declares the same spec runs it: the paper's component replacement.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Callable, Iterable, Mapping

from fsa_evolve.errors import SkillError

if TYPE_CHECKING:
    import numpy as np

Outcome = str
#: What the states of one episode share: a dict a skill reads and changes in place (JSON
#: values, so that it crosses ROS as text).
Blackboard = dict[str, Any]


def _is_name(text: Any) -> bool:
    """A skill's or an outcome's name: a non-empty printable string without spaces."""
    return isinstance(text, str) and text.isprintable() and bool(text) and not any(c.isspace() for c in text)


@dataclass(frozen=True)
class ParamSpec:
    """One real parameter: the genome holds p in [0, 1]; the skill sees lo + (hi - lo) * p."""

    name: str
    lo: float
    hi: float
    unit: str = ""
    doc: str = ""
    init: float = 1.0  # a new state draws p uniformly from the middle ``init`` share of [0, 1]

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name.isidentifier():
            raise ValueError(f"parameter name {self.name!r} is not an identifier")
        for bound in ("lo", "hi", "init"):
            value = getattr(self, bound)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                raise ValueError(f"parameter '{self.name}': {bound} {value!r} is not a finite number")
        if not self.lo < self.hi:
            raise ValueError(f"parameter '{self.name}': lo {self.lo} is not below hi {self.hi}")
        if not 0.0 < self.init <= 1.0:
            raise ValueError(f"parameter '{self.name}': init {self.init} is not in (0, 1]")

    def value(self, p: float) -> float:
        """The value in the parameter's units of a genome's ``p``."""
        return self.lo + (self.hi - self.lo) * p


@dataclass(frozen=True)
class SkillSpec:
    """A skill as FSA files and the GA see it: its outcomes and its parameters."""

    name: str
    outcomes: tuple[Outcome, ...]
    params: tuple[ParamSpec, ...] = ()
    doc: str = ""

    def __post_init__(self) -> None:
        if not _is_name(self.name):
            raise ValueError(f"skill name {self.name!r} is not a name (printable, no spaces)")
        if not all(_is_name(o) for o in self.outcomes):
            raise ValueError(f"skill {self.name!r}: outcomes {self.outcomes!r} are not all names (printable, no spaces)")
        names = [p.name for p in self.params]
        if len(set(names)) != len(names):
            raise ValueError(f"skill {self.name!r} declares a parameter twice: {names}")
        if not self.outcomes:
            raise ValueError(f"skill {self.name!r} declares no outcomes")
        if len(set(self.outcomes)) != len(self.outcomes):
            raise ValueError(f"skill {self.name!r} declares an outcome twice: {self.outcomes}")

    @property
    def n_params(self) -> int:
        """How many parameters a state of this skill holds."""
        return len(self.params)

    def values(self, params: Iterable[float]) -> tuple[float, ...]:
        """Map genome parameters in [0, 1] to the skill's own ranges."""
        return tuple(spec.value(p) for spec, p in zip(self.params, params))


# run(values, world, blackboard, rng) -> outcome
#: A skill's code: ``run(values, world, blackboard, rng) -> outcome``, ``values`` the state's
#: parameters in the skill's units, ``world`` what ``Task.make_world(rng)`` made, ``rng`` the
#: episode's numpy Generator; it returns one of its spec's outcomes.
SkillFunction = Callable[[tuple[float, ...], Any, Blackboard, "np.random.Generator"], Outcome]


@dataclass(frozen=True)
class Skill:
    """One implementation of a spec; ``run`` returns one of the spec's outcomes."""

    spec: SkillSpec
    run: SkillFunction
    backend: str = "symbolic"

    @property
    def name(self) -> str:
        """The spec's name."""
        return self.spec.name


@dataclass(frozen=True)
class SkillLibrary:
    """The skills a task offers, by name, all of one backend."""

    skills: Mapping[str, Skill] = field(default_factory=dict)

    @classmethod
    def of(cls, skills: Iterable[Skill]) -> "SkillLibrary":
        """A library of ``skills``, by their names (a name twice is a ValueError)."""
        table: dict[str, Skill] = {}
        for skill in skills:
            if skill.name in table:
                raise ValueError(f"skill {skill.name!r} is registered twice")
            table[skill.name] = skill
        return cls(table)

    @property
    def names(self) -> tuple[str, ...]:
        """The skills' names, in the order given."""
        return tuple(self.skills)

    @property
    def specs(self) -> dict[str, SkillSpec]:
        """Each skill's spec, by name: what FSA files are checked against."""
        return {name: skill.spec for name, skill in self.skills.items()}

    def __getitem__(self, name: str) -> Skill:
        return self.skills[name]

    def __contains__(self, name: object) -> bool:
        return name in self.skills

    def replace(self, skill: Skill) -> "SkillLibrary":
        """Swap one implementation for another of the same spec (component replacement)."""
        old = self.skills.get(skill.name)
        if old is None:
            raise SkillError(f"no skill {skill.name!r} to replace; skills: {', '.join(self.names)}")
        if old.spec.outcomes != skill.spec.outcomes or old.spec.n_params != skill.spec.n_params:
            raise SkillError(
                f"replacement for {skill.name!r} declares outcomes {skill.spec.outcomes} and "
                f"{skill.spec.n_params} parameters; the FSA files expect {old.spec.outcomes} "
                f"and {old.spec.n_params}"
            )
        return SkillLibrary({**self.skills, skill.name: skill})
