"""Random streams: one enumeration, distinct numbers, and no stream number outside it."""

from __future__ import annotations

import re

import numpy as np

from conftest import ROOT
from fsa_evolve.reachability import MODES, TOP_DOWN_HEIGHTS
from fsa_evolve.streams import MapStream, Stream, make_rng


def test_every_stream_has_its_own_number() -> None:
    for enum in (Stream, MapStream):
        values = [member.value for member in enum]
        assert len(values) == len(set(values)), enum
    assert [MapStream[mode.upper()] for mode in MODES] == [0, 1, 2]
    assert MapStream.LAYERS + len(TOP_DOWN_HEIGHTS) <= MapStream.CHECK  # the layers' streams end before CHECK


def test_make_rng_is_the_generator_of_the_seed_sequence() -> None:
    a = make_rng(7, Stream.VALIDATE, 3, 1).random(4)
    b = np.random.default_rng(np.random.SeedSequence(7, spawn_key=(6, 3, 1))).random(4)
    assert a.tolist() == b.tolist()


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
