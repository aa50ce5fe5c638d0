"""The swarm paper's Moore automaton, its phenome string and the ten atomic mutations."""

from __future__ import annotations

import heapq
import itertools

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fsa_evolve.swarm.automaton import FALSE, TRUE, Compare, Instruction, Logic, MooreAutomaton, Op, Sensor, State, \
    Transition, compile_automaton, evaluate, next_index
from fsa_evolve.swarm.cli import DEFAULT_START
from fsa_evolve.swarm.mutation import ATOMIC, CHAIN, MutationConfig, apply_atomic, distance, mutate, outcomes, \
    successors
from fsa_evolve.swarm.phenome import MAX_BYTES, PhenomeError, decode, encode, load_yaml, read_phenome
from swarm_strategies import automata

HAND = read_phenome(str(DEFAULT_START))


def test_hand_written_automaton_round_trips_through_its_53_bytes():
    data = encode(HAND)
    assert len(data) == 53 and data[:4] == bytes((1, 2, 200, 3))
    assert decode(data) == HAND
    assert load_yaml(open(DEFAULT_START).read(), "x") == HAND


@given(automata())
def test_every_automaton_round_trips(a):
    data = encode(a)
    if len(data) <= MAX_BYTES:
        assert decode(data) == a


@given(automata(), st.lists(st.lists(st.integers(0, 255), min_size=6, max_size=6), min_size=1, max_size=20))
def test_compiled_automaton_steps_as_the_definition_says(a, rows):
    c = compile_automaton(a)
    q_slow = q_fast = 0
    for h in rows:
        assert c.instructions[q_fast] == a.states[q_slow].instruction
        q_slow, q_fast = next_index(a, q_slow, h), c.step[q_fast](h)
        assert q_slow == q_fast


def test_approximately_equal_means_within_five():
    h = [100, 105, 106, 0, 0, 0]
    assert evaluate(Compare(Op.APPROX, Sensor(1), Sensor(2)), h)
    assert not evaluate(Compare(Op.APPROX, Sensor(1), Sensor(3)), h)
    assert evaluate(Compare(Op.NAPPROX, Sensor(1), Sensor(3)), h)
    assert not evaluate(Compare(Op.NAPPROX, Sensor(2), 100), h)


def test_no_true_transition_returns_to_q0_and_the_first_true_one_wins():
    a = MooreAutomaton((State(1, 2, 9, (Transition(TRUE, 2),)),
                        State(2, 4, 9, (Transition(Compare(Op.GT, Sensor(1), 50), 3), Transition(TRUE, 2))),
                        State(3, 5, 9, (Transition(FALSE, 3),))))
    assert next_index(a, 1, [60, 0, 0, 0, 0, 0]) == 2  # both hold: the first, to state 3
    assert next_index(a, 1, [10, 0, 0, 0, 0, 0]) == 1
    assert next_index(a, 2, [60, 0, 0, 0, 0, 0]) == 0  # nothing holds: q0


def _deep(levels: int) -> bytes:
    return bytes((1, 1, 1, 1)) + bytes([0x20, 0x01] * levels) + bytes((0x01, 1))


@pytest.mark.parametrize("data, offset, reason", [
    (b"", 0, "empty"),
    (bytes((1, 2, 3)), 3, "truncated"),
    (bytes((1, 2, 3, 1, 0x10, 0, 1)), 7, "truncated"),
    (bytes((1, 2, 3, 1, 0x30, 1)), 4, "unknown condition opcode 0x30"),
    (bytes((0, 2, 3, 0)), 0, "state id N is 0"),
    (bytes((1, 0, 3, 0)), 1, "instruction I is 0"),
    (bytes((1, 2, 0, 0)), 2, "parameter P is 0"),
    (bytes((1, 2, 3, 1, 0x01, 0)), 5, "target state F is 0"),
    (bytes((1, 2, 3, 1, 0x10, 0, 0, 5, 1)), 6, "sensor index 0"),
    (bytes((1, 2, 3, 1, 0x10, 0, 7, 5, 1)), 6, "sensor index 7"),
    (bytes((1, 2, 3, 0, 1, 4, 4, 0)), 4, "state id 1 is used twice"),
    (bytes((1, 2, 3, 1, 0x01, 9)), 5, "state 9"),
    (bytes((1, 2, 3, 0)) * 129, 512, "516 bytes"),
    (bytes((1, 2, 3, 0, 7, 7)), 4, "2 trailing byte(s)"),
    (_deep(33), 4 + 64, "deeper than 32"),
])
def test_decoding_rejects_bad_phenomes_with_offset_and_reason(data, offset, reason):
    with pytest.raises(PhenomeError) as err:
        decode(data, source="robot.bin")
    assert err.value.offset == offset
    assert reason in str(err.value) and str(err.value).startswith(f"robot.bin: byte {offset}: ")


def test_nesting_of_exactly_32_is_accepted():
    assert len(decode(_deep(32)).states) == 1


# --- mutation ------------------------------------------------------------------------------------

CFG = MutationConfig()
KINDS = tuple(ATOMIC)


def _valid(a: MooreAutomaton) -> bool:
    data = encode(a)
    return len(data) <= MAX_BYTES and decode(data) == a and len(a.states) <= 255


@settings(max_examples=150, suppress_health_check=[HealthCheck.too_slow])
@given(automata(), st.sampled_from(KINDS), st.integers(0, 2**32 - 1))
def test_every_atomic_mutation_keeps_the_phenome_valid_and_q0(a, kind, seed):
    if len(encode(a)) > MAX_BYTES:
        return
    from fsa_evolve.swarm.mutation import RandomChooser

    mutant = apply_atomic(kind, a, RandomChooser(np.random.default_rng(seed)), CFG)
    if mutant is None:
        return
    assert _valid(mutant)
    assert mutant.states[0].id == a.states[0].id


EXACTLY_ONE = {"1a", "1b", "2a", "2b", "3", "4a", "4b", "4c", "4d"}


@settings(max_examples=150, suppress_health_check=[HealthCheck.too_slow])
@given(automata(), st.sampled_from(KINDS), st.integers(0, 2**32 - 1))
def test_every_atomic_mutation_is_a_small_step(a, kind, seed):
    """Smooth: one part changes (a state, a transition, a condition), or a state's I and P."""
    from fsa_evolve.swarm.mutation import RandomChooser

    mutant = apply_atomic(kind, a, RandomChooser(np.random.default_rng(seed)), CFG)
    if mutant is None or mutant == a:
        return
    d = distance(a, mutant)
    assert d == distance(mutant, a)
    if kind in EXACTLY_ONE:
        assert d <= 1
    else:
        assert d <= 2


def _changed_leaf(a: MooreAutomaton, b: MooreAutomaton):
    """The one (before, after) pair of differing condition nodes of the one changed transition."""
    from fsa_evolve.swarm.mutation import nodes

    pairs = []
    for sa, sb in zip(a.states, b.states):
        for ta, tb in zip(sa.transitions, sb.transitions):
            if ta != tb:
                na, nb = list(nodes(ta.condition)), list(nodes(tb.condition))
                pairs += [(x, y) for (_, x), (_, y) in zip(na, nb) if x != y and not isinstance(x, Logic)]
    return pairs


@settings(max_examples=100)
@given(automata(), st.integers(0, 2**32 - 1))
def test_condition_mutations_move_one_step(a, seed):
    """4a: one comparison one step along the chain; 4c: a constant by at most k; 4d: one sensor."""
    from fsa_evolve.swarm.mutation import RandomChooser, _chain_position

    rng = np.random.default_rng(seed)
    m = apply_atomic("4a", a, RandomChooser(rng), CFG)
    if m is not None:
        [(before, after)] = _changed_leaf(a, m)
        assert abs(_chain_position(before) - _chain_position(after)) == 1
    m = apply_atomic("4c", a, RandomChooser(rng), CFG)
    if m is not None and m != a:
        [(before, after)] = _changed_leaf(a, m)
        changes = [(x, y) for x, y in ((before.left, after.left), (before.right, after.right)) if x != y]
        [(x, y)] = changes
        assert isinstance(x, int) and isinstance(y, int) and abs(x - y) <= CFG.k_number
    m = apply_atomic("4d", a, RandomChooser(rng), CFG)
    if m is not None and m != a:
        [(before, after)] = _changed_leaf(a, m)
        assert before.op == after.op
        assert sum(x != y for x, y in ((before.left, after.left), (before.right, after.right))) == 1


def test_q0_is_never_removed():
    a = MooreAutomaton((State(7, Instruction.IDLE, 1, (Transition(FALSE, 7),)),))
    assert apply_atomic("2a", a, None, CFG) is None  # type: ignore[arg-type]
    assert apply_atomic("2b", a, None, CFG) is None  # type: ignore[arg-type]


def test_a_mutation_that_would_exceed_512_bytes_is_not_applied():
    big = MooreAutomaton((State(1, 2, 1, tuple(Transition(Compare(Op.LT, 1, 2), 1) for _ in range(127))),))
    assert len(encode(big)) == 512
    rng = np.random.default_rng(0)
    for _ in range(200):
        result, kind, applied = mutate(big, rng=rng, config=CFG)
        assert len(encode(result)) <= MAX_BYTES
        if kind in ("1b", "3", "4b"):  # each would add bytes
            assert not applied and result is big


def test_idle_dead_end_removal_sends_its_incoming_transitions_to_q0():
    a = MooreAutomaton((State(1, 2, 9, (Transition(TRUE, 4),)), State(4, 1, 9, (Transition(FALSE, 1),))))
    [b] = set(outcomes("2b", a, CFG))
    assert b == MooreAutomaton((State(1, 2, 9, (Transition(TRUE, 1),)),))
    assert distance(a, b) == 1


SMALL = MutationConfig(n_sensors=1, k_new_param=1, k_number=1, k_param=1, instructions=(1, 2, 4), constants=(3, 3))


@pytest.mark.parametrize("forward, backward", [("1b", "1a"), ("3", "2a"), ("4a", "4a"), ("4c", "4c"), ("4d", "4d")])
@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_inverse_pairs_undo_each_other(forward, backward, seed):
    from fsa_evolve.swarm.mutation import RandomChooser

    a = MooreAutomaton((State(1, 2, 5, (Transition(Compare(Op.LT, Sensor(1), 3), 2),)),
                        State(2, 4, 5, (Transition(Logic(True, Compare(Op.EQ, 3, Sensor(1)), TRUE), 1),))), 1)
    mutant = apply_atomic(forward, a, RandomChooser(np.random.default_rng(seed)), SMALL)
    if mutant is None or mutant == a:
        return
    assert a in set(outcomes(backward, mutant, SMALL))


def test_logic_rewrites_undo_each_other():
    leaf = Compare(Op.GT, Sensor(1), 3)
    a = MooreAutomaton((State(1, 2, 5, (Transition(leaf, 1),)),), 1)
    wrapped = set(outcomes("4b", a, SMALL))
    conditions = {m.states[0].transitions[0].condition for m in wrapped}
    assert conditions == {Logic(True, leaf, TRUE), Logic(True, TRUE, leaf), Logic(False, leaf, FALSE),
                          Logic(False, FALSE, leaf)}
    for m in wrapped:
        assert a in set(outcomes("4b", m, SMALL))
    collapse = MooreAutomaton((State(1, 2, 5, (Transition(Logic(False, leaf, TRUE), 1),)),), 1)
    assert MooreAutomaton((State(1, 2, 5, (Transition(TRUE, 1),)),), 1) in set(outcomes("4b", collapse, SMALL))


def _heuristic(a: MooreAutomaton, target: MooreAutomaton) -> int:
    """Mutations still needed, roughly: a missing transition is added as ``false`` and walked
    along the chain; a comparison with the wrong operands walks back to ``false`` first."""
    from fsa_evolve.swarm.mutation import _chain_position

    def walk(x, y) -> int:
        if x == y:
            return 0
        if isinstance(x, Logic) or isinstance(y, Logic):
            return 12  # the target has no AND/OR: unwrapping is a detour
        px, py = _chain_position(x), _chain_position(y)
        if isinstance(x, Compare) and isinstance(y, Compare) and (x.left, x.right) != (y.left, y.right):
            return px + py
        return abs(px - py)

    have = {s.id: s for s in a.states}
    h = 0
    for st_ in target.states:
        s_ = have.get(st_.id)
        if s_ is None:
            h += 1 + sum(1 + walk(FALSE, t.condition) for t in st_.transitions)
            continue
        h += (s_.instruction != st_.instruction) + (s_.param != st_.param)
        for j, tt in enumerate(st_.transitions):
            if j < len(s_.transitions):
                ta = s_.transitions[j]
                h += walk(ta.condition, tt.condition) + (ta.target != tt.target) * 2
            else:
                h += 1 + walk(FALSE, tt.condition)
        h += sum(1 + walk(t.condition, FALSE) for t in s_.transitions[len(st_.transitions):])
    return h + sum(1 for s_ in a.states if s_.id not in {t.id for t in target.states})


def test_the_operator_is_complete_on_a_small_case():
    """Best-first search over every single-mutation successor reaches a two-state collision
    avoider from the one-state IDLE automaton (operands h1 and 3, k = 1)."""
    minimal = MooreAutomaton((State(1, Instruction.IDLE, 1),), 1)
    target = MooreAutomaton((
        State(1, Instruction.MOVE, 2, (Transition(Compare(Op.GT, Sensor(1), 3), 2),)),
        State(2, Instruction.TURN_LEFT, 1, (Transition(Compare(Op.NE, Sensor(1), 3), 2), Transition(TRUE, 1))),
    ), 1)
    tie = itertools.count()
    frontier = [(_heuristic(minimal, target), next(tie), 0, minimal)]
    seen = {minimal}
    found = None
    for _ in range(5_000):
        if not frontier:
            break
        _, _, g, a = heapq.heappop(frontier)
        if a == target:
            found = g
            break
        for b in successors(a, SMALL):
            if b not in seen and len(b.states) <= 3:
                seen.add(b)
                heapq.heappush(frontier, (g + 1 + 3 * _heuristic(b, target), next(tie), g + 1, b))
    assert found is not None, f"not reached after {len(seen)} automata"
    assert found >= _heuristic(minimal, target) // 2


def test_every_successor_is_one_atomic_mutation_away():
    a = MooreAutomaton((State(1, 2, 5, (Transition(FALSE, 1),)),), 1)
    s = successors(a, SMALL)
    assert MooreAutomaton((State(1, 2, 5),), 1) in s  # 1a
    assert MooreAutomaton((State(1, 2, 5, (Transition(Compare(Op.EQ, Sensor(1), 3), 1),)),), 1) in s  # 4a
    assert all(distance(a, b) <= 2 for b in s)


def test_chain_has_the_papers_ends():
    assert CHAIN[0] == FALSE and CHAIN[-1] == TRUE and CHAIN[1] is Op.EQ and CHAIN[2] is Op.APPROX
    assert CHAIN[-2] is Op.NE and set(CHAIN[1:-1]) == set(Op)
