"""The phenome string, version 1: one byte format for robots, files, the simulator and the bridge.

    phenome    := state+                  q0 first; at most 255 states and 512 bytes in all
    state      := N I P K transition*K    N, I, P in 1..255; K in 0..255, in priority order
    transition := condition F             F: the id of a state of the phenome
    condition  := 0x01 (true) | 0x02 (false) | OP operand operand | 0x20 c c (AND) | 0x21 c c (OR)
    operand    := 0x00 k (sensor h_k, 1 <= k <= n) | v (constant 1..255)

``decode`` rejects bad input with the byte offset and the reason. The YAML form (``load_yaml``,
``dump_yaml``) writes conditions as text, e.g. ``(h1 > 100 or h6 ~ 200)``.
"""

from __future__ import annotations

import re
from functools import lru_cache
from typing import Any, Iterable

import yaml

from fsa_evolve.errors import InputError
from fsa_evolve.inputs import parse_yaml, read_bytes, read_text
from fsa_evolve.swarm.automaton import FALSE, MAX_DEPTH, MAX_STATES, N_SENSORS, OP_TEXT, TEXT_OP, TRUE, \
    CompiledAutomaton, Compare, Condition, Const, Instruction, Logic, MooreAutomaton, Op, Operand, Sensor, State, \
    Transition, compile_automaton

MAX_BYTES = 512
OP_TRUE, OP_FALSE, OP_AND, OP_OR, OP_SENSOR = 0x01, 0x02, 0x20, 0x21, 0x00
YAML_FORMAT = "fsa_evolve/moore"


class PhenomeError(InputError):
    """A phenome that cannot be decoded: ``offset`` is the byte where it went wrong."""

    def __init__(self, source: str, offset: int, what: str) -> None:
        self.offset = offset
        super().__init__(source, what, where=f"byte {offset}")


# --- encoding ------------------------------------------------------------------------------------


def _encode_operand(z: Operand, out: bytearray) -> None:
    if isinstance(z, Sensor):
        out += bytes((OP_SENSOR, z.index))
    else:
        out.append(z)


def _encode_condition(c: Condition, out: bytearray) -> None:
    if isinstance(c, Const):
        out.append(OP_TRUE if c.value else OP_FALSE)
    elif isinstance(c, Logic):
        out.append(OP_AND if c.conjunction else OP_OR)
        _encode_condition(c.left, out)
        _encode_condition(c.right, out)
    else:
        out.append(int(c.op))
        _encode_operand(c.left, out)
        _encode_operand(c.right, out)


def encode(automaton: MooreAutomaton) -> bytes:
    """The phenome string of an automaton (not checked against the limits: see ``check``)."""
    out = bytearray()
    for s in automaton.states:
        out += bytes((s.id, s.instruction, s.param, len(s.transitions)))
        for t in s.transitions:
            _encode_condition(t.condition, out)
            out.append(t.target)
    return bytes(out)


def size(automaton: MooreAutomaton) -> int:
    return len(encode(automaton))


def check(automaton: MooreAutomaton, source: str = "automaton") -> MooreAutomaton:
    """Raise PhenomeError if the automaton has no valid phenome; else return it."""
    decode(encode(automaton), source=source, n_sensors=automaton.n_sensors)
    return automaton


# --- decoding ------------------------------------------------------------------------------------


class _Reader:
    def __init__(self, data: bytes, source: str, n_sensors: int) -> None:
        self.data, self.source, self.n = data, source, n_sensors
        self.pos = 0

    def fail(self, what: str, offset: int | None = None) -> PhenomeError:
        return PhenomeError(self.source, self.pos if offset is None else offset, what)

    def byte(self, meaning: str) -> int:
        if self.pos >= len(self.data):
            raise self.fail(f"truncated: expected {meaning}, found the end of the phenome")
        value = self.data[self.pos]
        self.pos += 1
        return value

    def positive(self, meaning: str) -> int:
        value = self.byte(meaning)
        if value == 0:
            raise self.fail(f"{meaning} is 0; it must be 1..255", self.pos - 1)
        return value

    def operand(self) -> Operand:
        value = self.byte("an operand")
        if value != OP_SENSOR:
            return value
        k = self.byte("a sensor index")
        if not 1 <= k <= self.n:
            raise self.fail(f"sensor index {k} is not in 1..{self.n}", self.pos - 1)
        return Sensor(k)

    def condition(self, level: int) -> Condition:
        at = self.pos
        code = self.byte("a condition")
        if code == OP_TRUE:
            return TRUE
        if code == OP_FALSE:
            return FALSE
        if code in (OP_AND, OP_OR):
            if level >= MAX_DEPTH:
                raise self.fail(f"conditions nest deeper than {MAX_DEPTH}", at)
            left = self.condition(level + 1)
            return Logic(code == OP_AND, left, self.condition(level + 1))
        try:
            op = Op(code)
        except ValueError:
            raise self.fail(f"unknown condition opcode 0x{code:02x} (expected 0x01, 0x02, 0x10..0x17, "
                            "0x20 or 0x21)", at) from None
        left = self.operand()
        return Compare(op, left, self.operand())


@lru_cache(maxsize=8192)
def decode_cached(data: bytes, n_sensors: int = N_SENSORS) -> MooreAutomaton:
    """``decode`` of a phenome already known to be valid (the swarm's own), memoised."""
    return decode(data, n_sensors=n_sensors)


def decode(data: bytes, source: str = "phenome", n_sensors: int = N_SENSORS) -> MooreAutomaton:
    if not data:
        raise PhenomeError(source, 0, "empty phenome: at least one state (4 bytes) is needed")
    if len(data) > MAX_BYTES:
        raise PhenomeError(source, MAX_BYTES, f"the phenome has {len(data)} bytes; at most {MAX_BYTES} are allowed")
    r = _Reader(bytes(data), source, n_sensors)
    states: list[State] = []
    seen: dict[int, int] = {}
    targets: list[tuple[int, int]] = []  # (offset of F, F)
    while r.pos < len(r.data):
        left = len(r.data) - r.pos
        if len(states) == MAX_STATES or (states and left < 4):
            raise r.fail(f"{left} trailing byte(s) after the last complete state "
                         f"(a state needs 4 bytes or more; at most {MAX_STATES} states)")
        at = r.pos
        n = r.positive("state id N")
        if n in seen:
            raise r.fail(f"state id {n} is used twice (first at byte {seen[n]})", at)
        seen[n] = at
        i = r.positive("instruction I")
        p = r.positive("parameter P")
        k = r.byte("transition count K")
        transitions = []
        for _ in range(k):
            c = r.condition(0)
            target = r.positive("target state F")
            targets.append((r.pos - 1, target))
            transitions.append(Transition(c, target))
        states.append(State(n, i, p, tuple(transitions)))
    for offset, target in targets:
        if target not in seen:
            raise PhenomeError(source, offset, f"transition to state {target}, which the phenome does not have "
                               f"(states: {', '.join(map(str, seen))})")
    return MooreAutomaton(tuple(states), n_sensors)


# --- text conditions ---------------------------------------------------------------------------

_TOKEN = re.compile(r"\s*(<=|>=|!=|!~|[<>=~()]|true|false|and|or|h\d+|\d+)")


def parse_condition(text: str, source: str, where: str, n_sensors: int = N_SENSORS) -> Condition:
    """``true``, ``false``, ``a OP b`` (OP one of < > <= >= = != ~ !~; a, b are h1..hn or 1..255)
    or ``(c and c)``, ``(c or c)``."""
    tokens: list[str] = []
    pos = 0
    text = str(text)
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        if not m:
            if text[pos:].strip() == "":
                break
            raise InputError(source, f"cannot read condition {text!r} at character {pos + 1}", where)
        tokens.append(m.group(1))
        pos = m.end()
    k = [0]

    def fail(what: str) -> InputError:
        return InputError(source, f"condition {text!r}: {what}", where)

    def peek() -> str | None:
        return tokens[k[0]] if k[0] < len(tokens) else None

    def take() -> str:
        if k[0] >= len(tokens):
            raise fail("ends too early")
        k[0] += 1
        return tokens[k[0] - 1]

    def operand() -> Operand:
        tok = take()
        if tok.startswith("h"):
            index = int(tok[1:])
            if not 1 <= index <= n_sensors:
                raise fail(f"sensor {tok} is not one of h1..h{n_sensors}")
            return Sensor(index)
        if tok.isdigit() and 1 <= int(tok) <= 255:
            return int(tok)
        raise fail(f"{tok!r} is not an operand (h1..h{n_sensors} or a constant 1..255)")

    def cond(level: int) -> Condition:
        tok = peek()
        if tok == "true":
            take()
            return TRUE
        if tok == "false":
            take()
            return FALSE
        if tok == "(":
            if level >= MAX_DEPTH:
                raise fail(f"nests deeper than {MAX_DEPTH}")
            take()
            left = cond(level + 1)
            word = take()
            if word not in ("and", "or"):
                raise fail(f"expected 'and' or 'or', found {word!r}")
            right = cond(level + 1)
            if take() != ")":
                raise fail("expected ')'; write each 'and'/'or' as (a and b)")
            return Logic(word == "and", left, right)
        left = operand()
        word = take()
        if word not in TEXT_OP:
            raise fail(f"expected a comparison ({' '.join(OP_TEXT.values())}), found {word!r}")
        return Compare(TEXT_OP[word], left, operand())

    result = cond(0)
    if peek() is not None:
        raise fail(f"unexpected {peek()!r} after a whole condition; write each 'and'/'or' as (a and b)")
    return result


# --- YAML ----------------------------------------------------------------------------------------


def to_data(automaton: MooreAutomaton, provenance: dict[str, Any] | None = None) -> dict[str, Any]:
    data: dict[str, Any] = {"format": YAML_FORMAT, "version": 1, "sensors": automaton.n_sensors, "states": [
        {"id": s.id, "instruction": s.action, "param": s.param,
         "transitions": [{"if": str(t.condition), "to": t.target} for t in s.transitions]}
        for s in automaton.states]}
    if provenance:
        data["provenance"] = provenance
    return data


def dump_yaml(automaton: MooreAutomaton, provenance: dict[str, Any] | None = None) -> str:
    return yaml.safe_dump(to_data(automaton, provenance), sort_keys=False, width=100)


def _byte(value: Any, source: str, where: str, meaning: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or not 1 <= value <= 255:
        raise InputError(source, f"{meaning} must be a whole number 1..255, not {value!r}", where)
    return value


def _keys(d: Any, allowed: Iterable[str], required: Iterable[str], source: str, where: str) -> dict:
    if not isinstance(d, dict):
        raise InputError(source, f"expected a mapping, found {type(d).__name__}", where)
    unknown = sorted(set(d) - set(allowed), key=repr)  # keys need not be strings: YAML reads `on:` as True
    if unknown:
        hint = " (YAML reads unquoted on/off/yes/no as true/false)" if isinstance(unknown[0], bool) else ""
        raise InputError(source, f"unknown key {unknown[0]!r}{hint} (allowed: {', '.join(allowed)})", where)
    missing = [k for k in required if k not in d]
    if missing:
        raise InputError(source, f"missing key {missing[0]!r}", where)
    return d


def from_data(data: Any, source: str) -> MooreAutomaton:
    """An automaton from its YAML mapping; every error names the file and the place."""
    d = _keys(data, ("format", "version", "sensors", "states", "provenance"), ("states",), source, "top level")
    if d.get("format", YAML_FORMAT) != YAML_FORMAT:
        raise InputError(source, f"format is {d['format']!r}, expected {YAML_FORMAT!r}", "format")
    if d.get("version", 1) != 1:
        raise InputError(source, f"version {d['version']!r} is not supported (only 1)", "version")
    n = d.get("sensors", N_SENSORS)
    if isinstance(n, bool) or not isinstance(n, int) or not 1 <= n <= 255:
        raise InputError(source, f"sensors must be 1..255, not {n!r}", "sensors")
    if not isinstance(d["states"], list) or not d["states"]:
        raise InputError(source, "states must be a non-empty list (the first is q0)", "states")
    states = []
    for k, sd in enumerate(d["states"]):
        where = f"states[{k}]"
        sd = _keys(sd, ("id", "instruction", "param", "transitions"), ("id", "instruction", "param"), source, where)
        instruction = sd["instruction"]
        if isinstance(instruction, str):
            names = [i.name for i in Instruction]
            if instruction.upper() not in names:
                raise InputError(source, f"instruction {instruction!r} is not one of {', '.join(names)} "
                                 "(or a number 1..255)", f"{where}.instruction")
            instruction = int(Instruction[instruction.upper()])
        transitions = []
        if not isinstance(sd.get("transitions") or [], list) or len(sd.get("transitions") or []) > 255:
            raise InputError(source, "transitions must be a list of at most 255", f"{where}.transitions")
        for j, td in enumerate(sd.get("transitions") or []):
            tw = f"{where}.transitions[{j}]"
            td = _keys(td, ("if", "to"), ("if", "to"), source, tw)
            cond = parse_condition(td["if"] if not isinstance(td["if"], bool) else str(td["if"]).lower(),
                                   source, f"{tw}.if", n)
            transitions.append(Transition(cond, _byte(td["to"], source, f"{tw}.to", "to")))
        states.append(State(_byte(sd["id"], source, f"{where}.id", "id"),
                            _byte(instruction, source, f"{where}.instruction", "instruction"),
                            _byte(sd["param"], source, f"{where}.param", "param"), tuple(transitions)))
    automaton = MooreAutomaton(tuple(states), n)
    ids = [s.id for s in states]
    for k, s in enumerate(states):
        if s.id in ids[:k]:
            raise InputError(source, f"state id {s.id} is used twice", f"states[{k}].id")
        for j, t in enumerate(s.transitions):
            if t.target not in ids:
                raise InputError(source, f"transition to state {t.target}, which is not a state "
                                 f"(states: {', '.join(map(str, ids))})", f"states[{k}].transitions[{j}].to")
    data_bytes = encode(automaton)
    if len(data_bytes) > MAX_BYTES:
        raise InputError(source, f"the phenome would have {len(data_bytes)} bytes; at most {MAX_BYTES}", "states")
    if len(states) > MAX_STATES:
        raise InputError(source, f"{len(states)} states; at most {MAX_STATES}", "states")
    return automaton


def load_yaml(text: str, source: str) -> MooreAutomaton:
    return from_data(parse_yaml(text, source), source)


def read_phenome(path: str, n_sensors: int = N_SENSORS) -> MooreAutomaton:
    """A phenome from a file: the YAML form if its name ends in .yaml or .yml (at most
    ``MAX_TEXT``), else raw bytes (at most ``MAX_BYTES``: 513 are read, and refused)."""
    path = str(path)
    if path.endswith((".yaml", ".yml")):
        return load_yaml(read_text(path, what="automaton file"), path)
    return decode(read_bytes(path, limit=MAX_BYTES, what="phenome"), source=path, n_sensors=n_sensors)


def parse_hex(text: str, source: str) -> bytes:
    cleaned = re.sub(r"\s+", "", text)
    if cleaned.startswith(("0x", "0X")):
        cleaned = cleaned[2:]
    try:
        return bytes.fromhex(cleaned)
    except ValueError as exc:
        raise InputError(source, f"not hexadecimal text ({exc})") from None


@lru_cache(maxsize=4096)
def compiled_phenome(data: bytes, n_sensors: int = N_SENSORS) -> CompiledAutomaton:
    """The compiled automaton of a phenome string (cached: a swarm shares few phenomes)."""
    return compile_automaton(decode(data, n_sensors=n_sensors))
