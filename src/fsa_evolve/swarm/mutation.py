"""The paper's complete and smooth mutation operator: ten atomic mutations, one chosen at random.

1a remove a transition whose condition is ``false``;  1b add one (at a random place in a
random state's list, to a random state);  2a remove a state without incoming transitions
(from other states);  2b remove an IDLE state whose outgoing conditions are all ``false``
(transitions into it are sent to q0, where the automaton would have gone one tick later);
3 add a state without transitions, any instruction, parameter <= K_NEW_PARAM (it takes the
smallest free id);  4a move one comparison one step along ``CHAIN`` (false <-> a = b <-> ...
<-> a != b <-> true; new operands are random);  4b (A AND true) <-> A <-> (true AND A),
(A OR false) <-> A <-> (false OR A), (A OR true) -> true, (A AND false) -> false;  4c a
constant i -> clamp(i + rand[-k, k], 1, 255);  4d a sensor h_i -> h_rand[1..n];  5 a state
(N, I, P) -> (N, J, (P + m) mod 255 + 1) with m = rand[-k, k] and J random only if P + m <= 1.

The paper's chain for 4a is not legible in full: its ends are kept (false <-> a = b <->
a ≈ b ... a != b <-> true) and the middle is ordered so neighbours' truth sets overlap. 5's
``mod`` is Python's (never negative), so P' is always 1..255. q0 is never removed; a
mutation that would exceed 512 bytes, 255 states, 255 transitions or a nesting of 32 is not
applied. Every mutation is written once against a chooser, so the same code draws one
mutant from a Generator or lists all of them (``successors``) for the completeness search.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Iterator, Protocol

import numpy as np

from fsa_evolve.swarm.automaton import FALSE, INSTRUCTIONS, MAX_DEPTH, MAX_STATES, TRUE, Compare, Condition, \
    Const, Instruction, Logic, MooreAutomaton, Op, Operand, Sensor, State, Transition, depth
from fsa_evolve.swarm.phenome import MAX_BYTES, size

CHAIN: tuple[Condition | Op, ...] = (FALSE, Op.EQ, Op.APPROX, Op.LE, Op.LT, Op.NAPPROX, Op.GT, Op.GE, Op.NE, TRUE)


@dataclass(frozen=True)
class MutationConfig:
    """The constants k of the atomic mutations, and the alphabet they draw from."""

    n_sensors: int = 6
    k_new_param: int = 100  # 3: a new state's parameter is 1..k
    k_number: int = 20  # 4c: a constant moves by at most k
    k_param: int = 20  # 5: m = rand[-k, k]
    instructions: tuple[int, ...] = INSTRUCTIONS
    constants: tuple[int, int] = (1, 255)  # 4a: range of a new constant operand
    kinds: tuple[str, ...] = ("1a", "1b", "2a", "2b", "3", "4a", "4b", "4c", "4d", "5")


class Chooser(Protocol):
    def index(self, n: int) -> int: ...


class RandomChooser:
    def __init__(self, rng: np.random.Generator) -> None:
        self.rng = rng

    def index(self, n: int) -> int:
        return int(self.rng.integers(n))


# --- condition sites ------------------------------------------------------------------------------

Path = tuple[int, ...]  # 0 = left, 1 = right, from a transition's condition root


def nodes(c: Condition, path: Path = ()) -> Iterator[tuple[Path, Condition]]:
    yield path, c
    if isinstance(c, Logic):
        yield from nodes(c.left, path + (0,))
        yield from nodes(c.right, path + (1,))


def replace_at(c: Condition, path: Path, new: Condition) -> Condition:
    if not path:
        return new
    assert isinstance(c, Logic)
    if path[0] == 0:
        return Logic(c.conjunction, replace_at(c.left, path[1:], new), c.right)
    return Logic(c.conjunction, c.left, replace_at(c.right, path[1:], new))


def _sites(a: MooreAutomaton, keep: Callable[[Condition], bool]) -> list[tuple[int, int, Path, Condition]]:
    return [(i, j, path, node) for i, s in enumerate(a.states) for j, t in enumerate(s.transitions)
            for path, node in nodes(t.condition) if keep(node)]


def _with_condition(a: MooreAutomaton, i: int, j: int, path: Path, new: Condition) -> MooreAutomaton:
    s = a.states[i]
    t = s.transitions[j]
    ts = list(s.transitions)
    ts[j] = Transition(replace_at(t.condition, path, new), t.target)
    return a.replace_state(i, State(s.id, s.instruction, s.param, tuple(ts)))


def _operand(pick: Chooser, cfg: MutationConfig) -> Operand:
    lo, hi = cfg.constants
    k = pick.index(cfg.n_sensors + hi - lo + 1)
    return Sensor(k + 1) if k < cfg.n_sensors else lo + k - cfg.n_sensors


def _chain_position(c: Condition) -> int:
    return CHAIN.index(c.op) if isinstance(c, Compare) else CHAIN.index(c)


# --- the ten atomic mutations --------------------------------------------------------------------
# Each takes (automaton, chooser, config) and returns the mutant, or None where it does not apply.


def mutate_remove_false_transition(a: MooreAutomaton, pick: Chooser, cfg: MutationConfig):  # 1a
    sites = [(i, j) for i, s in enumerate(a.states) for j, t in enumerate(s.transitions) if t.condition == FALSE]
    if not sites:
        return None
    i, j = sites[pick.index(len(sites))]
    s = a.states[i]
    return a.replace_state(i, State(s.id, s.instruction, s.param, s.transitions[:j] + s.transitions[j + 1:]))


def mutate_add_false_transition(a: MooreAutomaton, pick: Chooser, cfg: MutationConfig):  # 1b
    i = pick.index(len(a.states))
    s = a.states[i]
    if len(s.transitions) >= 255:
        return None
    j = pick.index(len(s.transitions) + 1)
    target = a.states[pick.index(len(a.states))].id
    ts = s.transitions[:j] + (Transition(FALSE, target),) + s.transitions[j:]
    return a.replace_state(i, State(s.id, s.instruction, s.param, ts))


def _incoming(a: MooreAutomaton, state_id: int) -> bool:
    return any(t.target == state_id for s in a.states if s.id != state_id for t in s.transitions)


def mutate_remove_unreached_state(a: MooreAutomaton, pick: Chooser, cfg: MutationConfig):  # 2a
    sites = [k for k in range(1, len(a.states)) if not _incoming(a, a.states[k].id)]
    if not sites:
        return None
    k = sites[pick.index(len(sites))]
    return MooreAutomaton(a.states[:k] + a.states[k + 1:], a.n_sensors)


def is_idle_dead_end(s: State) -> bool:
    return s.instruction == Instruction.IDLE and all(t.condition == FALSE for t in s.transitions)


def mutate_remove_idle_state(a: MooreAutomaton, pick: Chooser, cfg: MutationConfig):  # 2b
    sites = [k for k in range(1, len(a.states)) if is_idle_dead_end(a.states[k])]
    if not sites:
        return None
    k = sites[pick.index(len(sites))]
    gone, q0 = a.states[k].id, a.states[0].id
    states = []
    for s in a.states[:k] + a.states[k + 1:]:
        ts = tuple(Transition(t.condition, q0 if t.target == gone else t.target) for t in s.transitions)
        states.append(State(s.id, s.instruction, s.param, ts))
    return MooreAutomaton(tuple(states), a.n_sensors)


def mutate_add_state(a: MooreAutomaton, pick: Chooser, cfg: MutationConfig):  # 3
    if len(a.states) >= MAX_STATES:
        return None
    used = set(a.ids)
    new_id = next(n for n in range(1, 256) if n not in used)
    instruction = cfg.instructions[pick.index(len(cfg.instructions))]
    param = 1 + pick.index(cfg.k_new_param)
    return MooreAutomaton(a.states + (State(new_id, instruction, param),), a.n_sensors)


def mutate_condition_chain(a: MooreAutomaton, pick: Chooser, cfg: MutationConfig):  # 4a
    sites = _sites(a, lambda c: not isinstance(c, Logic))
    if not sites:
        return None
    i, j, path, node = sites[pick.index(len(sites))]
    k = _chain_position(node)
    moves = [m for m in (k - 1, k + 1) if 0 <= m < len(CHAIN)]
    to = moves[pick.index(len(moves))]
    step = CHAIN[to]
    if isinstance(step, Const):
        new: Condition = step
    elif isinstance(node, Compare):
        new = Compare(step, node.left, node.right)
    else:  # from false or true: a comparison with fresh operands
        left = _operand(pick, cfg)
        new = Compare(step, left, _operand(pick, cfg))
    return _with_condition(a, i, j, path, new)


def _rewrites(c: Condition) -> list[Condition]:
    out = [Logic(True, c, TRUE), Logic(True, TRUE, c), Logic(False, c, FALSE), Logic(False, FALSE, c)]
    if isinstance(c, Logic):
        if c.conjunction:
            if c.right == TRUE:
                out.append(c.left)
            if c.left == TRUE:
                out.append(c.right)
            if FALSE in (c.left, c.right):
                out.append(FALSE)
        else:
            if c.right == FALSE:
                out.append(c.left)
            if c.left == FALSE:
                out.append(c.right)
            if TRUE in (c.left, c.right):
                out.append(TRUE)
    return out


def mutate_condition_logic(a: MooreAutomaton, pick: Chooser, cfg: MutationConfig):  # 4b
    sites = _sites(a, lambda c: True)
    if not sites:
        return None
    i, j, path, node = sites[pick.index(len(sites))]
    options = _rewrites(node)
    new = options[pick.index(len(options))]
    root = replace_at(a.states[i].transitions[j].condition, path, new)
    if depth(root) > MAX_DEPTH:
        return None
    return _with_condition(a, i, j, path, new)


def _operand_sites(a: MooreAutomaton, want_sensor: bool) -> list[tuple[int, int, Path, Compare, int]]:
    out = []
    for i, j, path, node in _sites(a, lambda c: isinstance(c, Compare)):
        for side, z in enumerate((node.left, node.right)):
            if isinstance(z, Sensor) == want_sensor:
                out.append((i, j, path, node, side))
    return out


def _with_operand(a: MooreAutomaton, site: tuple, z: Operand) -> MooreAutomaton:
    i, j, path, node, side = site
    new = Compare(node.op, z, node.right) if side == 0 else Compare(node.op, node.left, z)
    return _with_condition(a, i, j, path, new)


def mutate_constant(a: MooreAutomaton, pick: Chooser, cfg: MutationConfig):  # 4c
    sites = _operand_sites(a, want_sensor=False)
    if not sites:
        return None
    site = sites[pick.index(len(sites))]
    value = (site[3].left, site[3].right)[site[4]]
    shifted = value + pick.index(2 * cfg.k_number + 1) - cfg.k_number
    return _with_operand(a, site, min(255, max(1, shifted)))


def mutate_sensor(a: MooreAutomaton, pick: Chooser, cfg: MutationConfig):  # 4d
    sites = _operand_sites(a, want_sensor=True)
    if not sites:
        return None
    site = sites[pick.index(len(sites))]
    return _with_operand(a, site, Sensor(1 + pick.index(cfg.n_sensors)))


def mutate_state(a: MooreAutomaton, pick: Chooser, cfg: MutationConfig):  # 5
    k = pick.index(len(a.states))
    s = a.states[k]
    m = pick.index(2 * cfg.k_param + 1) - cfg.k_param
    instruction = s.instruction if s.param + m > 1 else cfg.instructions[pick.index(len(cfg.instructions))]
    return a.replace_state(k, State(s.id, instruction, (s.param + m) % 255 + 1, s.transitions))


ATOMIC: dict[str, Callable[[MooreAutomaton, Chooser, MutationConfig], MooreAutomaton | None]] = {
    "1a": mutate_remove_false_transition, "1b": mutate_add_false_transition,
    "2a": mutate_remove_unreached_state, "2b": mutate_remove_idle_state, "3": mutate_add_state,
    "4a": mutate_condition_chain, "4b": mutate_condition_logic, "4c": mutate_constant, "4d": mutate_sensor,
    "5": mutate_state,
}


def _within_limits(a: MooreAutomaton | None) -> bool:
    return a is not None and len(a.states) <= MAX_STATES and size(a) <= MAX_BYTES


def apply_atomic(kind: str, a: MooreAutomaton, pick: Chooser, cfg: MutationConfig) -> MooreAutomaton | None:
    """The mutant of one atomic mutation, or None if it does not apply or would break a limit."""
    mutant = ATOMIC[kind](a, pick, cfg)
    return mutant if _within_limits(mutant) else None


def mutate(a: MooreAutomaton, *, rng: np.random.Generator, config: MutationConfig) -> tuple[MooreAutomaton, str, bool]:
    """One atomic mutation chosen uniformly from ``config.kinds``: (result, kind, applied)."""
    kind = config.kinds[int(rng.integers(len(config.kinds)))]
    mutant = apply_atomic(kind, a, RandomChooser(rng), config)
    return (a, kind, False) if mutant is None else (mutant, kind, True)


# --- enumeration (for the completeness search and the inverse-pair tests) -------------------------


class _Replay:
    def __init__(self, prefix: list[int]) -> None:
        self.prefix, self.sizes = prefix, []

    def index(self, n: int) -> int:
        k = len(self.sizes)
        self.sizes.append(n)
        return self.prefix[k] if k < len(self.prefix) else 0


def outcomes(kind: str, a: MooreAutomaton, cfg: MutationConfig) -> Iterator[MooreAutomaton]:
    """Every mutant that atomic mutation ``kind`` can make of ``a`` (with repeats)."""
    prefix: list[int] = []
    while True:
        replay = _Replay(prefix)
        mutant = apply_atomic(kind, a, replay, cfg)
        if mutant is not None:
            yield mutant
        choices = [replay.prefix[k] if k < len(replay.prefix) else 0 for k in range(len(replay.sizes))]
        j = len(choices) - 1
        while j >= 0 and choices[j] + 1 >= replay.sizes[j]:
            j -= 1
        if j < 0:
            return
        prefix = choices[:j] + [choices[j] + 1]


def successors(a: MooreAutomaton, cfg: MutationConfig) -> set[MooreAutomaton]:
    return {m for kind in cfg.kinds for m in outcomes(kind, a, cfg)}


# --- distance -----------------------------------------------------------------------------------


def _canonical_target(a: MooreAutomaton, target: int) -> int:
    """An IDLE state without live exits only idles one tick before q0: count it as q0."""
    s = a.state(target)
    return a.states[0].id if s.id != a.states[0].id and is_idle_dead_end(s) else target


def distance(a: MooreAutomaton, b: MooreAutomaton) -> int:
    """How many parts differ: a state present in one automaton only (as a unit), an
    instruction, a parameter, a transition inserted, deleted or changed (its condition or its
    target), transitions aligned in priority order (edit distance). Symmetric; 0 iff equal up
    to where IDLE dead ends lead; no atomic mutation moves it by more than 2."""
    ids_a = {s.id: s for s in a.states}
    ids_b = {s.id: s for s in b.states}
    d = len(ids_a.keys() ^ ids_b.keys())
    for n in ids_a.keys() & ids_b.keys():
        sa, sb = ids_a[n], ids_b[n]
        d += (sa.instruction != sb.instruction) + (sa.param != sb.param)
        ta = [(t.condition, _canonical_target(a, t.target)) for t in sa.transitions]
        tb = [(t.condition, _canonical_target(b, t.target)) for t in sb.transitions]
        d += _edit_distance(ta, tb)
    return d + (a.states[0].id != b.states[0].id)


def _edit_distance(x: list, y: list) -> int:
    prev = list(range(len(y) + 1))
    for i, xi in enumerate(x, 1):
        cur = [i]
        for j, yj in enumerate(y, 1):
            cur.append(min(prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (xi != yj)))
        prev = cur
    return prev[-1]
