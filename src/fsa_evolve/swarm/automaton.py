"""Moore automata of robot behaviour, after the swarm paper ("Stability of On-Line and
On-Board Evolving of Adaptive Collective Behavior"): states with an instruction and a parameter,
transitions guarded by conditions over byte-valued sensor variables h1..hn.

On each control tick the current state's output (I, P) is performed; then the sensors are
read and the first transition, in stored order, whose condition holds is taken; if none holds
the automaton returns to q0 (the first state). ``compile_automaton`` turns an automaton into
plain Python functions (one per state) so a swarm of them steps in about a microsecond each.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum
from functools import lru_cache
from typing import Callable, Sequence, Union

N_SENSORS = 6  # the Jasmine's six IR proximity sensors
APPROX_RANGE = 5  # a ≈ b means |a - b| <= 5
MAX_STATES = 255
MAX_DEPTH = 32  # deepest nesting of AND/OR a phenome may hold


# The search-space reductions of on-board evolution: none (the paper's runs) or the
# plausibility check of a mutant before it replaces the running automaton (its proposal).
REDUCTIONS = ("none", "plausibility")


class Instruction(IntEnum):
    IDLE = 1
    MOVE = 2
    BACKWARD = 3
    TURN_LEFT = 4
    TURN_RIGHT = 5


INSTRUCTIONS = tuple(int(i) for i in Instruction)


class Op(IntEnum):
    """Comparison opcodes, as in the phenome."""

    LT = 0x10
    GT = 0x11
    LE = 0x12
    GE = 0x13
    EQ = 0x14
    NE = 0x15
    APPROX = 0x16
    NAPPROX = 0x17


OP_TEXT = {Op.LT: "<", Op.GT: ">", Op.LE: "<=", Op.GE: ">=", Op.EQ: "=", Op.NE: "!=",
           Op.APPROX: "~", Op.NAPPROX: "!~"}
TEXT_OP = {text: op for op, text in OP_TEXT.items()}


@dataclass(frozen=True)
class Sensor:
    """The sensor variable h_index (1-based, as in the paper)."""

    index: int

    def __str__(self) -> str:
        return f"h{self.index}"


Operand = Union[int, Sensor]  # an int operand is a constant 1..255


@dataclass(frozen=True)
class Const:
    value: bool

    def __str__(self) -> str:
        return "true" if self.value else "false"


TRUE = Const(True)
FALSE = Const(False)


@dataclass(frozen=True)
class Compare:
    op: Op
    left: Operand
    right: Operand

    def __str__(self) -> str:
        return f"{self.left} {OP_TEXT[self.op]} {self.right}"


@dataclass(frozen=True)
class Logic:
    conjunction: bool  # True: AND, False: OR
    left: "Condition"
    right: "Condition"

    def __str__(self) -> str:
        return f"({self.left} {'and' if self.conjunction else 'or'} {self.right})"


Condition = Union[Const, Compare, Logic]


@dataclass(frozen=True)
class Transition:
    condition: Condition
    target: int  # the id N of the next state

    def __str__(self) -> str:
        return f"if {self.condition} -> {self.target}"


@dataclass(frozen=True)
class State:
    id: int
    instruction: int
    param: int
    transitions: tuple[Transition, ...] = ()

    @property
    def action(self) -> str:
        try:
            return Instruction(self.instruction).name
        except ValueError:
            return f"I{self.instruction}"


@dataclass(frozen=True)
class MooreAutomaton:
    """States in stored order; the first is q0. Validity is the codec's business
    (``phenome.check``); mutations only ever build valid automata."""

    states: tuple[State, ...]
    n_sensors: int = N_SENSORS

    @property
    def start(self) -> State:
        return self.states[0]

    def state(self, state_id: int) -> State:
        for s in self.states:
            if s.id == state_id:
                return s
        raise KeyError(state_id)

    def index(self, state_id: int) -> int:
        for i, s in enumerate(self.states):
            if s.id == state_id:
                return i
        raise KeyError(state_id)

    @property
    def ids(self) -> tuple[int, ...]:
        return tuple(s.id for s in self.states)

    def replace_state(self, index: int, state: State) -> "MooreAutomaton":
        states = list(self.states)
        states[index] = state
        return MooreAutomaton(tuple(states), self.n_sensors)

    def describe(self) -> str:
        lines = []
        for k, s in enumerate(self.states):
            head = f"state {s.id}{' (q0)' if k == 0 else ''}: {s.action} {s.param}"
            lines.append(head)
            lines.extend(f"  {t}" for t in s.transitions)
        return "\n".join(lines)


def operands(condition: Condition) -> list[Operand]:
    if isinstance(condition, Compare):
        return [condition.left, condition.right]
    if isinstance(condition, Logic):
        return operands(condition.left) + operands(condition.right)
    return []


def depth(condition: Condition) -> int:
    """AND/OR nesting: 0 for a leaf."""
    if isinstance(condition, Logic):
        return 1 + max(depth(condition.left), depth(condition.right))
    return 0


def evaluate(condition: Condition, h: Sequence[int]) -> bool:
    """The condition's value with sensor variable h_k = h[k-1] (the slow, obvious way)."""
    if isinstance(condition, Const):
        return condition.value
    if isinstance(condition, Logic):
        if condition.conjunction:
            return evaluate(condition.left, h) and evaluate(condition.right, h)
        return evaluate(condition.left, h) or evaluate(condition.right, h)
    a = h[condition.left.index - 1] if isinstance(condition.left, Sensor) else condition.left
    b = h[condition.right.index - 1] if isinstance(condition.right, Sensor) else condition.right
    op = condition.op
    if op is Op.LT:
        return a < b
    if op is Op.GT:
        return a > b
    if op is Op.LE:
        return a <= b
    if op is Op.GE:
        return a >= b
    if op is Op.EQ:
        return a == b
    if op is Op.NE:
        return a != b
    if op is Op.APPROX:
        return abs(a - b) <= APPROX_RANGE
    return abs(a - b) > APPROX_RANGE


def next_index(automaton: MooreAutomaton, index: int, h: Sequence[int]) -> int:
    """Index of the state after ``index`` with sensors ``h``: first true transition, else q0."""
    for t in automaton.states[index].transitions:
        if evaluate(t.condition, h):
            return automaton.index(t.target)
    return 0


# --- compiled form ------------------------------------------------------------------------------

_PY_OP = {Op.LT: "<", Op.GT: ">", Op.LE: "<=", Op.GE: ">=", Op.EQ: "==", Op.NE: "!="}


def _py_operand(z: Operand) -> str:
    return f"h[{z.index - 1}]" if isinstance(z, Sensor) else str(int(z))


def _py_condition(c: Condition) -> str:
    if isinstance(c, Const):
        return "True" if c.value else "False"
    if isinstance(c, Logic):
        return f"({_py_condition(c.left)} {'and' if c.conjunction else 'or'} {_py_condition(c.right)})"
    a, b = _py_operand(c.left), _py_operand(c.right)
    if c.op is Op.APPROX:
        return f"(abs({a} - {b}) <= {APPROX_RANGE})"
    if c.op is Op.NAPPROX:
        return f"(abs({a} - {b}) > {APPROX_RANGE})"
    return f"({a} {_PY_OP[c.op]} {b})"


@dataclass(frozen=True)
class CompiledAutomaton:
    """Per state: the output (instruction, parameter) and ``step[i](h) -> next index``."""

    instructions: tuple[int, ...]
    params: tuple[int, ...]
    step: tuple[Callable[[Sequence[int]], int], ...]


def compile_automaton(automaton: MooreAutomaton) -> CompiledAutomaton:
    """One small generated Python function per state (cached per state: a mutation changes
    one state, so its mutant recompiles only that one)."""
    index = {s.id: i for i, s in enumerate(automaton.states)}
    steps = tuple(_compile_state(s.transitions, tuple(index[t.target] for t in s.transitions))
                  for s in automaton.states)
    return CompiledAutomaton(tuple(s.instruction for s in automaton.states),
                             tuple(s.param for s in automaton.states), steps)


@lru_cache(maxsize=16384)
def _compile_state(transitions: tuple[Transition, ...], targets: tuple[int, ...]) -> Callable[[Sequence[int]], int]:
    """The source is built from ints and fixed operators only, never from user text."""
    lines = ["def step(h):"]
    for t, target in zip(transitions, targets):
        if t.condition != FALSE:
            lines.append(f"    if {_py_condition(t.condition)}: return {target}")
    lines.append("    return 0")
    namespace: dict = {}
    exec("\n".join(lines), {"abs": abs}, namespace)  # noqa: S102
    return namespace["step"]
