"""Hypothesis strategies for Moore automata (shared by the swarm tests)."""

from __future__ import annotations

from hypothesis import strategies as st

from fsa_evolve.swarm.automaton import FALSE, TRUE, Compare, Logic, MooreAutomaton, Op, Sensor, State, Transition

operands = st.one_of(st.integers(1, 255), st.builds(Sensor, st.integers(1, 6)))
leaves = st.one_of(st.just(TRUE), st.just(FALSE), st.builds(Compare, st.sampled_from(list(Op)), operands, operands))
conditions = st.recursive(leaves, lambda inner: st.builds(Logic, st.booleans(), inner, inner), max_leaves=6)


@st.composite
def automata(draw, max_states: int = 5, max_transitions: int = 4) -> MooreAutomaton:
    ids = draw(st.lists(st.integers(1, 255), min_size=1, max_size=max_states, unique=True))
    states = []
    for n in ids:
        transitions = draw(st.lists(st.builds(Transition, conditions, st.sampled_from(ids)),
                                    max_size=max_transitions))
        states.append(State(n, draw(st.integers(1, 7)), draw(st.integers(1, 255)), tuple(transitions)))
    return MooreAutomaton(tuple(states))
