"""Random streams: one enumeration, distinct numbers, and no stream number outside it."""

from __future__ import annotations

import ast
import re

import numpy as np

from conftest import ROOT
from fsa_evolve.reachability import MODES, TOP_DOWN_HEIGHTS
from fsa_evolve.streams import Fixed, MapStream, Stream, fixed_rng, make_rng, seed_sequence


def test_every_stream_has_its_own_number() -> None:
    for enum in (Stream, MapStream, Fixed):
        values = [member.value for member in enum]
        assert len(values) == len(set(values)), enum
    assert [MapStream[mode.upper()] for mode in MODES] == [0, 1, 2]
    assert MapStream.LAYERS + len(TOP_DOWN_HEIGHTS) <= MapStream.CHECK  # the layers' streams end before CHECK


def test_make_rng_is_the_generator_of_the_seed_sequence() -> None:
    a = make_rng(7, Stream.VALIDATE, 3, 1).random(4)
    b = np.random.default_rng(np.random.SeedSequence(7, spawn_key=(6, 3, 1))).random(4)
    assert a.tolist() == b.tolist()
    # a spawned sequence, a seed's root stream and a fixed stream are numpy's own generators
    child = seed_sequence(7, Stream.SWARM, 0).spawn(2)[1]
    assert make_rng(child).random(3).tolist() == np.random.default_rng(child).random(3).tolist()
    assert make_rng(5).random(3).tolist() == np.random.default_rng(5).random(3).tolist()
    assert fixed_rng(Fixed.CORNER_RESTARTS).random(3).tolist() == np.random.default_rng(1).random(3).tolist()


def test_no_module_but_streams_numbers_a_stream() -> None:
    literal = re.compile(r"spawn_key=\(\d|make_rng\([^,()]+,\s*\d|_STREAM\s*=\s*\d")  # the first key a literal
    offenders = []
    for path in sorted((ROOT / "src" / "fsa_evolve").rglob("*.py")):
        if path.name == "streams.py":
            continue
        for n, line in enumerate(path.read_text().splitlines(), 1):
            if literal.search(line):
                offenders.append(f"{path.relative_to(ROOT)}:{n}: {line.strip()}")
    assert offenders == []


SEEDERS = {"default_rng", "SeedSequence", "RandomState", "Generator", "PCG64", "seed", "Random"}


def _seeding_calls(source: str) -> list[int]:
    """Lines that build or seed a random generator: a call of numpy.random's or random's."""
    lines = []
    for node in ast.walk(ast.parse(source)):
        if not isinstance(node, ast.Call):
            continue
        f = node.func
        if isinstance(f, ast.Attribute) and f.attr in SEEDERS and isinstance(f.value, ast.Attribute | ast.Name):
            base = f.value.attr if isinstance(f.value, ast.Attribute) else f.value.id
            if base == "random":  # np.random.x(...), numpy.random.x(...), random.x(...)
                lines.append(node.lineno)
        elif isinstance(f, ast.Name) and f.id in SEEDERS - {"seed", "Random", "Generator"}:
            lines.append(node.lineno)  # from numpy.random import default_rng
    return lines


def test_no_module_but_streams_builds_a_generator() -> None:
    """Every Generator of the package, the bench and the scripts comes from ``streams``
    (``make_rng``, ``fixed_rng``): no stream can be seeded beside the table."""
    offenders = []
    paths = [*(ROOT / "src" / "fsa_evolve").rglob("*.py"), *(ROOT / "bench").glob("*.py"),
             *(ROOT / "scripts").glob("*.py"), *(ROOT / "nodes").glob("*.py")]
    for path in sorted(paths):
        if path.name == "streams.py":
            continue
        source = path.read_text()
        offenders += [f"{path.relative_to(ROOT)}:{n}: {source.splitlines()[n - 1].strip()}"
                      for n in _seeding_calls(source)]
    assert offenders == []


def test_the_check_finds_each_way_of_seeding() -> None:
    caught = ("np.random.default_rng(0)", "numpy.random.SeedSequence(3)", "random.seed(1)",
              "np.random.RandomState(2)", "default_rng(0)", "np.random.Generator(np.random.PCG64(1))")
    for line in caught:
        assert _seeding_calls(line), line
    assert _seeding_calls("make_rng(0, Stream.EVOLVE)\nfixed_rng(Fixed.PATH_RESTARTS)\nrng.random(3)") == []
