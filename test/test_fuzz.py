"""Property-based fuzzing of every parser: whatever the bytes, each one answers with its
result or with one of fsa_evolve's own errors (a line naming the place), never another exception or a
hang. Example counts are fixed (``FUZZ``) so the README can say how many inputs each tried.
The last test runs each coverage-guided target of bench/fuzz.py (atheris) briefly."""

from __future__ import annotations

import copy
import functools
import json
import os
import re
import subprocess
import sys
import tempfile
from functools import lru_cache

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from conftest import GRASP_SOLUTION, ROOT
from fsa_evolve.errors import FsaEvolveError, InputError
from fsa_evolve.swarm.cli import DEFAULT_START
from fsa_evolve.swarm.phenome import MAX_BYTES, PhenomeError, decode, encode, from_data, parse_condition, \
    read_phenome
from fsa_evolve.swarm.wire import FrameParser, encode_frame

FUZZ = 2000
FAST = settings(max_examples=FUZZ, deadline=None, suppress_health_check=[HealthCheck.too_slow])
HAND = encode(read_phenome(str(DEFAULT_START)))

# any YAML-ish value, to drop into documents
values = st.recursive(st.none() | st.booleans() | st.integers(-300, 300) | st.floats(allow_nan=True)
                      | st.text(max_size=12),
                      lambda inner: st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=8), inner,
                                                                                   max_size=3),
                      max_leaves=6)


def _paths(node, path=()):
    yield path
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _paths(v, path + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _paths(v, path + (i,))


def _mutate(doc, data):
    """The document with one node (chosen by hypothesis) replaced by an arbitrary value."""
    doc = copy.deepcopy(doc)
    paths = list(_paths(doc))[1:]
    path = data.draw(st.sampled_from(paths))
    node = doc
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = data.draw(values)
    return doc


@FAST
@given(st.binary(max_size=600))
def test_fuzz_phenome_bytes(data):
    try:
        a = decode(data)
    except PhenomeError as exc:
        assert 0 <= exc.offset <= max(len(data), MAX_BYTES)
        return
    assert encode(a) == data  # what decodes is canonical


@FAST
@given(st.integers(0, len(HAND) - 1), st.integers(1, 255), st.integers(0, 8))
def test_fuzz_phenome_near_valid(k, flip, cut):
    data = bytearray(HAND)
    data[k] ^= flip
    data = bytes(data[:len(data) - cut])
    try:
        decode(data)
    except PhenomeError:
        pass


@FAST
@given(st.text(max_size=60))
def test_fuzz_condition_text(text):
    try:
        parse_condition(text, "f.yaml", "states[0].transitions[0].if")
    except InputError as exc:
        assert str(exc).startswith("f.yaml: states[0].transitions[0].if: ")


@FAST
@given(st.data())
def test_fuzz_automaton_yaml(data):
    doc = _mutate(yaml.safe_load(DEFAULT_START.read_text()), data)
    try:
        from_data(doc, "f.yaml")
    except InputError as exc:
        assert str(exc).startswith("f.yaml: ")


def test_keys_yaml_reads_as_booleans_are_a_one_line_error(tmp_path):
    """Found by atheris: `on:` is the key True in YAML, and sorting it beside strings raised TypeError."""
    from fsa_evolve.swarm.phenome import read_phenome

    path = tmp_path / "a.yaml"
    for text, message in (("version: 1\non: 2\n", "unknown key True (YAML reads unquoted on/off/yes/no"),
                          ("on: 2\nsensors:: 0\n", "unknown key 'sensors:'")):
        path.write_text(text)
        with pytest.raises(InputError, match=re.escape(message)):
            read_phenome(str(path))


@FAST
@given(st.binary(max_size=400))
def test_fuzz_bridge_frames(stream):
    """Only frames that were literally on the wire (start, stuffing and CRC intact) come out."""
    parser = FrameParser()
    frames = parser.feed(stream)
    for frame in frames:
        assert encode_frame(frame.robot, frame.type, frame.payload) in stream
    assert parser.good == len(frames)


@FAST
@given(st.binary(max_size=200), st.integers(0, 10_000), st.integers(1, 255))
def test_fuzz_bridge_frames_with_one_corrupted_byte_never_decode_wrong(payload, where, flip):
    wire = bytearray(encode_frame(9, 1, payload))
    wire[1 + where % (len(wire) - 1)] ^= flip
    parser = FrameParser()
    frames = parser.feed(bytes(wire) + encode_frame(9, 2, b"ok"))
    assert frames[-1].payload == b"ok"  # the next frame survives
    assert all(f.type != 1 for f in frames)  # the damaged one never comes out, in any form
    assert parser.dropped + parser.noise >= 1


@FAST
@given(st.data())
def test_fuzz_fsa_files(data):
    from fsa_evolve.fsa_io import check_fsa_document, parse_fsa
    from fsa_evolve.tasks import get_task

    doc = _mutate(yaml.safe_load(GRASP_SOLUTION), data)
    specs = get_task("grasp").library.specs
    try:
        parse_fsa(check_fsa_document(doc, "f.yaml"), specs, source="f.yaml")
    except InputError as exc:
        assert str(exc).startswith("f.yaml: ")


@FAST
@given(st.dictionaries(st.sampled_from(["population", "generations", "trials", "elitism", "tournament_size",
                                        "selection", "p_crossover", "sigma", "budget", "target_fitness",
                                        "stall_generations", "max_states", "oops"]), values, max_size=4))
def test_fuzz_configs(overrides):
    from fsa_evolve.config import make_config

    try:
        make_config(overrides, source="c.yaml")
    except InputError as exc:
        assert str(exc).startswith("c.yaml: ")


@lru_cache(maxsize=1)
def _checkpoint() -> tuple[bytes, dict, dict]:
    """A real checkpoint: two generations of the grasp GA."""
    from fsa_evolve.checkpoint import save_checkpoint
    from fsa_evolve.config import make_config
    from fsa_evolve.engine import Engine
    from fsa_evolve.executors import SerialExecutor
    from fsa_evolve.tasks import get_task

    task = get_task("grasp")
    engine = Engine(task, make_config({"population": 10, "generations": 2, "trials": 2}, source="fuzz"), seed=1,
                    executor=SerialExecutor())
    state = engine._generation(engine.initial_state())
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "checkpoint.json")
        save_checkpoint(path, engine.identity, state)
        return open(path, "rb").read(), engine.identity, engine.specs


def _load(raw: bytes) -> None:
    from fsa_evolve.checkpoint import load_checkpoint

    _, run, specs = _checkpoint()
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "checkpoint.json")
        with open(path, "wb") as handle:
            handle.write(raw)
        try:
            load_checkpoint(path, run=run, specs=specs)
        except FsaEvolveError as exc:
            assert str(exc).startswith(path), str(exc)


@settings(max_examples=500, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 10**6), st.integers(1, 255), st.integers(0, 50))
def test_fuzz_checkpoint_bytes(where, flip, cut):
    raw = bytearray(_checkpoint()[0])
    raw[where % len(raw)] ^= flip
    _load(bytes(raw[:len(raw) - cut]))


@settings(max_examples=500, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.data())
def test_fuzz_checkpoint_structure_with_a_valid_digest(data):
    """Edited inside and re-signed: the digest passes, so the contents themselves must be checked."""
    from fsa_evolve.checkpoint import _digest

    document = json.loads(_checkpoint()[0])
    document["payload"] = _mutate(document["payload"], data)
    document["sha256"] = _digest(document["payload"])
    _load(json.dumps(document).encode())


def test_an_infinite_number_where_a_checkpoint_holds_a_whole_one_is_a_one_line_error():
    """Found by the fuzzer above: int(inf) raises OverflowError, not ValueError."""
    from fsa_evolve.checkpoint import _digest

    for place in (("population", 1, "start"), ("population", 0, "states", 2, 0)):
        document = json.loads(_checkpoint()[0])
        target = document["payload"]
        for key in place[:-1]:
            target = target[key]
        target[place[-1]] = float("inf")
        document["sha256"] = _digest(document["payload"])
        _load(json.dumps(document).encode())


@functools.lru_cache(maxsize=1)
def _parser():
    """The command line's parser, built once (parsing leaves it as it was)."""
    from fsa_evolve.cli import build_parser

    return build_parser()


@FAST
@given(st.lists(st.sampled_from(["evolve", "swarm", "phenome", "decode", "run", "--task", "reach", "--seed", "-1",
                                 "x", "--workers", "local:0", "0", "--minutes", "nan", "--runs", "3", "--json",
                                 "--hooks", "2", "--population", "--reduction", "plausibility", "--halving",
                                 "--help-me", "--out"]), max_size=6))
def test_fuzz_command_line_arguments(argv):
    try:
        _parser().parse_args(argv)
    except SystemExit as exc:
        assert exc.code in (0, 2)


def test_a_phenome_at_the_512_byte_limit_runs_in_a_swarm():
    from fsa_evolve.swarm.automaton import FALSE, MooreAutomaton, State, Transition
    from fsa_evolve.swarm.onboard import SwarmConfig, run_swarm

    big = MooreAutomaton((State(1, 2, 200, tuple(Transition(FALSE, 1) for _ in range(254))),))
    data = encode(big)
    assert len(data) == 512
    run = run_swarm(data, SwarmConfig(robots=5, minutes=1.0), seed=1)
    assert run.size.max() <= 512 and run.peak_ram.max() <= 700



@pytest.mark.parametrize("target", ["phenome", "automaton", "fsa", "config", "checkpoint", "frames", "upload",
                                    "sensors"])
def test_coverage_guided_fuzzing_finds_no_crash(target, tmp_path):
    """A short atheris run per parser (the long ones: bench/fuzz.py all): no exception but ours."""
    runs = 2000
    done = subprocess.run([sys.executable, str(ROOT / "bench" / "fuzz.py"), target, f"-runs={runs}", "-seed=1"],
                          capture_output=True, text=True, cwd=tmp_path, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    assert f"Done {runs} runs" in done.stderr and not list(tmp_path.glob("crash-*"))


@FAST
@given(st.lists(st.sampled_from(["[", "]", "{", "}", "a: ", "a: 1\n", "- ", ", ", "\n", "b", "&x ", "*x", "<<: "]),
                max_size=400))
def test_fuzz_yaml_nesting_and_keys(pieces):
    """Any nesting and any repeated key: a document, or an InputError naming the file."""
    from fsa_evolve.inputs import parse_yaml

    try:
        parse_yaml("".join(pieces), "f.yaml")
    except InputError as exc:
        assert str(exc).startswith("f.yaml: ")


@FAST
@given(st.text(alphabet="[]{}\"\\a1,: ", max_size=300))
def test_fuzz_json_depth(text):
    from fsa_evolve.inputs import MAX_DEPTH, json_depth, parse_json

    try:
        parse_json(text, "c.json")
    except InputError as exc:
        assert str(exc).startswith("c.json: ")
    else:
        assert json_depth(text) <= MAX_DEPTH
