"""Every reader is bounded: huge, endless, deep, duplicated or not-a-file inputs get a one-line
error naming the file and exit status 2 from the real command line, quickly and without
reading more than the limit."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from conftest import GRASP_SOLUTION, assert_one_line_error, cli
from fsa_evolve.errors import InputError
from fsa_evolve.inputs import MAX_DEPTH, MAX_LINE, MAX_TEXT, json_depth, parse_json, parse_yaml, read_bytes
from fsa_evolve.swarm.cli import DEFAULT_START, MAX_ROBOTS
from fsa_evolve.swarm.phenome import MAX_BYTES, encode, read_phenome

HAND = encode(read_phenome(str(DEFAULT_START)))


def _write(path: Path, data: bytes | str) -> Path:
    path.write_bytes(data.encode() if isinstance(data, str) else data)
    return path


@pytest.mark.parametrize("args", [["show"], ["evaluate"], ["phenome", "decode"], ["phenome", "decode", "--hex"]])
@pytest.mark.parametrize("special", ["/dev/zero", "directory", "fifo"])
def test_what_is_not_a_regular_file_is_refused_before_it_is_read(args, special, tmp_path):
    if special == "directory":
        target = str(tmp_path)
        kind = "a directory"
    elif special == "fifo":
        target = str(tmp_path / "pipe")
        os.mkfifo(target)  # nobody writes to it: a reader that opened it blocking would hang
        kind = "a FIFO"
    else:
        target, kind = special, "a device"
    done = cli(*args, target, timeout=60)
    assert_one_line_error(done, target, f"it is {kind}, not a regular file")


def test_files_over_their_limit_are_refused_without_being_read_whole(tmp_path):
    big = tmp_path / "big.yaml"
    with open(big, "wb") as handle:  # 200 MB, sparse: costs no disk
        handle.truncate(200 * 10**6)
    assert_one_line_error(cli("show", str(big), timeout=60), str(big), "the FSA file has more than 1 MiB")
    phenome = _write(tmp_path / "p.bin", HAND + bytes(MAX_BYTES + 1 - len(HAND)))
    assert_one_line_error(cli("phenome", "decode", str(phenome)), str(phenome),
                          f"the phenome has more than {MAX_BYTES} bytes")
    exactly = _write(tmp_path / "exact.yaml", "#" * (MAX_TEXT - 1) + "\n")  # at the limit: read, then judged
    done = cli("show", str(exactly))
    assert done.returncode == 2 and "more than" not in done.stderr and "exact.yaml" in done.stderr


def test_nesting_deeper_than_the_limit_is_refused(tmp_path):
    deep = _write(tmp_path / "deep.yaml", "[" * 5000)
    assert_one_line_error(cli("show", str(deep)), str(deep), f"nested deeper than {MAX_DEPTH} levels")
    automaton = _write(tmp_path / "deep_automaton.yaml", "states: " + "[" * 5000)
    assert_one_line_error(cli("phenome", "decode", str(automaton)), str(automaton), "nested deeper")
    config = _write(tmp_path / "deep_config.yaml", "population: " + "{a: " * 500 + "1" + "}" * 500)
    assert_one_line_error(cli("evolve", "--config", str(config), "--out", str(tmp_path / "run")), str(config),
                          "nested deeper")
    # at the limit a document parses
    assert parse_yaml("[" * MAX_DEPTH + "]" * MAX_DEPTH, "ok.yaml") is not None
    with pytest.raises(InputError, match="nested deeper"):
        parse_yaml("[" * (MAX_DEPTH + 1) + "]" * (MAX_DEPTH + 1), "no.yaml")
    assert json_depth('{"a": "[[[[", "b": [[1]]}') == 3
    with pytest.raises(InputError, match="nested deeper"):
        parse_json("[" * 100_000, "c.json")


def test_a_key_given_twice_is_refused(tmp_path):
    two_starts = GRASP_SOLUTION.replace("start: detect_1\n", "start: detect_1\nstart: grasp_1\n")
    path = _write(tmp_path / "two.yaml", two_starts)
    assert_one_line_error(cli("show", str(path)), str(path), "line 5", "the key 'start' appears twice (first on line 4)")
    twice = GRASP_SOLUTION + "  grasp_1:\n    skill: grasp\n    params: [0.5]\n    transitions: {}\n"
    path = _write(tmp_path / "state_twice.yaml", twice)
    assert_one_line_error(cli("show", str(path)), str(path), "the key 'grasp_1' appears twice")
    config = _write(tmp_path / "c.yaml", "population: 10\npopulation: 20\n")
    assert_one_line_error(cli("evolve", "--config", str(config), "--out", str(tmp_path / "r")), str(config),
                          "the key 'population' appears twice")
    assert parse_yaml("a: &x {b: 1}\nc:\n  <<: *x\n  b: 2\n", "merge.yaml") == {"a": {"b": 1}, "c": {"b": 2}}


def test_sensor_files_are_streamed_with_bounded_lines(tmp_path):
    phenome = _write(tmp_path / "p.bin", HAND)
    rows = _write(tmp_path / "rows.csv", "1,2,3,4,5,6\n" * 3 + "7" * (MAX_LINE + 10) + "\n")
    done = cli("phenome", "run", str(phenome), "--sensors", str(rows))
    assert_one_line_error(done, str(rows), "line 4", f"a line longer than {MAX_LINE} characters")
    assert len(done.stdout.splitlines()) == 3  # the rows before it were run and printed as they came
    endless = _write(tmp_path / "endless.csv", "")
    with open(endless, "wb") as handle:
        handle.truncate(50 * 10**6)  # 50 MB of NUL bytes and no newline
    assert_one_line_error(cli("phenome", "run", str(phenome), "--sensors", str(endless), timeout=60), str(endless),
                          "line 1", "a line longer than")
    assert_one_line_error(cli("phenome", "run", str(phenome), "--sensors", "/dev/zero"), "/dev/zero", "a device")


def test_impossible_settings_are_refused_before_any_work(tmp_path):
    for args, flag in ((["swarm", "--robots", "100000"], "--robots"), (["swarm", "--robots", "0"], "--robots"),
                       (["swarm-offline", "--robots", str(MAX_ROBOTS + 1), "--out", str(tmp_path)], "--robots")):
        done = cli(*args, timeout=60)
        assert_one_line_error(done, flag, f"1 to {MAX_ROBOTS}")
    assert not list(tmp_path.iterdir())


def test_read_bytes_reads_at_most_one_byte_past_its_limit(tmp_path):
    path = _write(tmp_path / "x", b"abc")
    assert read_bytes(path, limit=3) == b"abc"
    with pytest.raises(InputError, match="more than 2 bytes"):
        read_bytes(path, limit=2)
