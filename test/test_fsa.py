"""The FSA model and its interpreter: outcomes, the step budget, the blackboard, the trace."""

from __future__ import annotations

import numpy as np
import pytest

from fsa_evolve.errors import SkillError
from fsa_evolve.fsa import FsaError, SkillFsa, State, validate_fsa
from fsa_evolve.runtime import run_fsa
from fsa_evolve.skills import ParamSpec, Skill, SkillLibrary, SkillSpec


def counter(values, world, bb, rng):
    bb["count"] = bb.get("count", 0) + 1
    return "done" if bb["count"] >= values[0] else "again"


def liar(values, world, bb, rng):
    return "surprise"


COUNT = SkillSpec("count", ("again", "done"), (ParamSpec("limit", 0, 10),))
LIBRARY = SkillLibrary.of([Skill(COUNT, counter), Skill(SkillSpec("liar", ("ok",)), liar)])


def loop_fsa(limit: float) -> SkillFsa:
    return SkillFsa("c", (State("c", "count", (limit,), (("again", "c"), ("done", "succeeded"))),))


def test_the_machine_ends_with_the_outcome_its_transition_names() -> None:
    episode = run_fsa(loop_fsa(0.3), LIBRARY, None, rng=np.random.default_rng(0), budget=10)
    assert episode.outcome == "succeeded"
    assert episode.steps == 3
    assert episode.trace == (("c", "again"), ("c", "again"), ("c", "done"))
    assert episode.blackboard == {"count": 3}


def test_running_out_of_steps_ends_in_timeout() -> None:
    episode = run_fsa(loop_fsa(1.0), LIBRARY, None, rng=np.random.default_rng(0), budget=4)
    assert (episode.outcome, episode.steps) == ("timeout", 4)


def test_the_blackboard_is_shared_and_can_be_given() -> None:
    board = {"count": 2}
    episode = run_fsa(loop_fsa(0.3), LIBRARY, None, rng=np.random.default_rng(0), budget=10,
                      blackboard=board)
    assert episode.steps == 1 and board["count"] == 3


def test_an_undeclared_outcome_is_a_clear_error() -> None:
    fsa = SkillFsa("l", (State("l", "liar", (), (("ok", "succeeded"),)),))
    with pytest.raises(SkillError, match="returned 'surprise'.*declared: ok"):
        run_fsa(fsa, LIBRARY, None, rng=np.random.default_rng(0), budget=3)


@pytest.mark.parametrize("fsa, where, what", [
    (SkillFsa("x", ()), "states", "no states"),
    (SkillFsa("x", (State("c", "count", (0.1,), (("again", "c"), ("done", "failed"))),)), "start", "not a state"),
    (SkillFsa("c", (State("c", "cuont", (0.1,), ()),)), "states.c.skill", "unknown skill 'cuont'; known skills: count, liar"),
    (SkillFsa("c", (State("c", "count", (), (("again", "c"), ("done", "failed"))),)), "states.c.params", "takes 1 parameters, not 0"),
    (SkillFsa("c", (State("c", "count", (1.5,), (("again", "c"), ("done", "failed"))),)), "states.c.params[0]", "not a number in [0, 1]"),
    (SkillFsa("c", (State("c", "count", (0.1,), (("again", "c"),)),)), "states.c.transitions", "outcome 'done' of skill 'count' is not bound"),
    (SkillFsa("c", (State("c", "count", (0.1,), (("again", "c"), ("done", "nowhere"))),)), "states.c.transitions.done", "neither a state nor a machine outcome"),
    (SkillFsa("c", (State("c", "count", (0.1,), (("again", "c"), ("done", "failed"), ("oops", "c"))),)), "states.c.transitions.oops", "has no outcome 'oops'"),
    (SkillFsa("c", (State("c", "count", (0.1,), (("again", "c"), ("done", "failed"))),
                    State("d", "count", (0.1,), (("again", "d"), ("done", "failed"))))), "states.d", "cannot be reached"),
    (SkillFsa("failed", (State("failed", "count", (0.1,), (("again", "failed"), ("done", "failed"))),)), "states.failed", "named like a machine outcome"),
])
def test_validation_names_the_place_and_the_problem(fsa, where, what) -> None:
    with pytest.raises(FsaError) as info:
        validate_fsa(fsa, LIBRARY.specs)
    assert info.value.where == where
    assert what in info.value.what


def test_a_replacement_skill_must_declare_the_same_interface() -> None:
    better = Skill(COUNT, lambda v, w, bb, rng: "done", backend="other")
    swapped = LIBRARY.replace(better)
    assert swapped["count"].backend == "other"
    episode = run_fsa(loop_fsa(1.0), swapped, None, rng=np.random.default_rng(0), budget=5)
    assert episode.outcome == "succeeded" and episode.steps == 1
    with pytest.raises(SkillError, match="declares outcomes"):
        LIBRARY.replace(Skill(SkillSpec("count", ("done",), COUNT.params), counter))
