"""Evolved FSAs as skills of new FSAs: the skill ``fsa:<file>`` (hierarchical reuse).

The skill runs the FSA in ``<file>`` to its end, on the same world and blackboard, and
returns how it ended: one of its machine outcomes, or ``timeout`` when it used up its own
step budget. It counts as one step of the FSA that calls it. Its skills are those of the
file's own task, looked up in the library it is built with, so the file runs with the
same physics (symbolic or Drake) as the FSA that calls it. A bare file name is looked for
in the package's ``config/fsa/``; any other path is taken as it is.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from fsa_evolve.errors import InputError
from fsa_evolve.fsa import TIMEOUT, CompiledFsa
from fsa_evolve.fsa_io import parse_fsa, read_fsa_document
from fsa_evolve.skills import Blackboard, Skill, SkillLibrary, SkillSpec

PREFIX = "fsa:"
# Beside the package's source tree (see reachability.SHIPPED on why not importlib.resources).
SHIPPED_FSAS = Path(__file__).resolve().parents[2] / "config" / "fsa"
SUB_BUDGET = 30  # steps the inner FSA may take per call


def resolve(name: str) -> Path:
    path = Path(name[len(PREFIX):])
    if len(path.parts) == 1 and not path.exists():
        return SHIPPED_FSAS / path
    return path


def fsa_skill(name: str, library: SkillLibrary, *, budget: int = SUB_BUDGET) -> Skill:
    """The skill ``name`` (``fsa:<file>``): the file's FSA, running the skills of ``library``."""
    if not name.startswith(PREFIX):
        raise ValueError(f"{name!r} is not an FSA skill name (they start with '{PREFIX}')")
    path = resolve(name)
    document = read_fsa_document(path)
    inner = parse_fsa(document, library.specs, source=str(path))
    if any(state.skill.startswith(PREFIX) for state in inner.states):
        raise InputError(str(path), "an FSA used as a skill may not itself call FSA skills", "states")
    spec = SkillSpec(name, (*inner.outcomes, TIMEOUT),
                     doc=f"run the evolved FSA {path.name} ({len(inner)} states, task "
                         f"'{document.get('task')}') to its end")
    return Skill(spec, FsaRun(CompiledFsa(inner, library), library, budget))


class FsaRun:
    """The run function of an ``fsa:`` skill; ``library`` holds the skills its FSA calls (a
    skill server serves those too)."""

    def __init__(self, compiled: CompiledFsa, library: SkillLibrary, budget: int) -> None:
        self.compiled, self.library, self.budget = compiled, library, budget

    def __call__(self, values: tuple[float, ...], world: object, bb: Blackboard, rng: np.random.Generator) -> str:
        return self.compiled.run(world, rng=rng, budget=self.budget, blackboard=bb, record=False).outcome
