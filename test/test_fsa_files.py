"""FSA parameter files: round trips, every kind of bad file, drawing, and the show command."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from conftest import GRASP_SOLUTION, assert_one_line_error, cli
from fsa_evolve.errors import InputError
from fsa_evolve.fsa_io import dump_fsa, load_fsa
from fsa_evolve.tasks import get_task

SPECS = get_task("grasp").library.specs


def test_a_saved_fsa_loads_back_equal(solution_file: Path, tmp_path: Path) -> None:
    fsa = load_fsa(solution_file, SPECS)
    again = tmp_path / "again.yaml"
    again.write_text(dump_fsa(fsa, task="grasp", provenance={"seed": 4}))
    assert load_fsa(again, SPECS) == fsa
    document = yaml.safe_load(again.read_text())
    assert document["provenance"]["seed"] == 4
    assert document["provenance"]["package_version"]


def _edit(text: str, old: str, new: str) -> str:
    assert old in text, old
    return text.replace(old, new, 1)


BAD_FILES = [
    ("unknown skill", _edit(GRASP_SOLUTION, "skill: grasp", "skill: grsp"),
     "states.grasp_1.skill", "unknown skill 'grsp'; known skills: check_aligned, check_grasp, detect"),
    ("too many parameters", _edit(GRASP_SOLUTION, "params: [0.6]", "params: [0.6, 0.1]"),
     "states.grasp_1.params", "takes 1 parameters, not 2"),
    ("parameter above 1", _edit(GRASP_SOLUTION, "params: [0.6]", "params: [1.6]"),
     "states.grasp_1.params[0]", "1.6 is not a number in [0, 1]"),
    ("parameter not a number", _edit(GRASP_SOLUTION, "params: [0.6]", "params: [wide]"),
     "states.grasp_1.params[0]", "'wide' is not a number in [0, 1]"),
    ("parameter not finite", _edit(GRASP_SOLUTION, "params: [0.6]", "params: [.nan]"),
     "states.grasp_1.params[0]", "nan is not a number"),
    ("unbound outcome", _edit(GRASP_SOLUTION, "{holding: succeeded, empty: detect_1}", "{holding: succeeded}"),
     "states.check_grasp_1.transitions", "outcome 'empty' of skill 'check_grasp' is not bound"),
    ("transition to a missing state", _edit(GRASP_SOLUTION, "failed: detect_1}\n  check_grasp", "failed: detekt_1}\n  check_grasp"),
     "states.grasp_1.transitions.failed", "'detekt_1' is neither a state nor a machine outcome"),
    ("unreachable state", GRASP_SOLUTION + "  extra_1:\n    skill: detect\n    params: []\n    transitions: {succeeded: succeeded, failed: failed}\n",
     "states.extra_1", "cannot be reached from the start 'detect_1'"),
    ("missing start", _edit(GRASP_SOLUTION, "start: detect_1\n", ""), "start", "missing"),
    ("start not a state", _edit(GRASP_SOLUTION, "start: detect_1", "start: look_1"), "start", "'look_1' is not a state"),
    ("unknown version", _edit(GRASP_SOLUTION, "version: 1", "version: 7"), "version", "version 7 is unknown"),
    ("wrong format", _edit(GRASP_SOLUTION, "format: fsa_evolve/skill_fsa", "format: smach"), "format", "'smach' is not"),
    ("not YAML", "states: {a: [1, 2\n", "line 2, column 1", "not valid YAML"),
    ("not a mapping", "- just\n- a list\n", "", "an FSA file is a YAML mapping"),
    ("unknown top-level key", GRASP_SOLUTION + "colour: blue\n", "colour", "unknown key"),
    ("unknown state key", _edit(GRASP_SOLUTION, "    skill: detect\n", "    skill: detect\n    timeout: 3\n"),
     "states.detect_1.timeout", "unknown key"),
    ("state not a mapping", _edit(GRASP_SOLUTION, "states:\n", "states:\n  odd_1: 3\n"), "states.odd_1", "a state is a mapping"),
    ("transitions not a mapping", _edit(GRASP_SOLUTION, "transitions: {holding: succeeded, empty: detect_1}", "transitions: [holding]"),
     "states.check_grasp_1.transitions", "a mapping of outcomes"),
    ("binary garbage", None, "", "cannot read the FSA file: it is not UTF-8 text"),
]


@pytest.mark.parametrize("label, text, where, what", BAD_FILES, ids=[b[0] for b in BAD_FILES])
def test_a_bad_file_is_refused_with_its_name_place_and_problem(tmp_path, label, text, where, what) -> None:
    path = tmp_path / "bad.yaml"
    if text is None:
        path.write_bytes(b"\xff\xfe\x00\x81garbage")
    else:
        path.write_text(text)
    with pytest.raises(InputError) as info:
        load_fsa(path, SPECS)
    assert info.value.source == str(path)
    assert info.value.where == where
    assert what in info.value.what


@pytest.mark.parametrize("label, text, where, what", BAD_FILES[::3], ids=[b[0] for b in BAD_FILES[::3]])
def test_the_command_line_reports_a_bad_file_in_one_line(tmp_path, label, text, where, what) -> None:
    path = tmp_path / "bad.yaml"
    path.write_bytes(b"\xff\xfe\x00\x81" if text is None else text.encode())
    for command in (["show"], ["evaluate", "--trials", "3"]):
        done = cli(*command, str(path), "--task", "grasp")
        assert_one_line_error(done, str(path), what)


def test_a_missing_file_is_one_line(tmp_path) -> None:
    assert_one_line_error(cli("show", str(tmp_path / "nope.yaml")), "nope.yaml", "cannot read the FSA file")


def test_show_prints_states_with_mapped_parameters(solution_file) -> None:
    done = cli("show", str(solution_file), check=True)
    assert "start detect_1" in done.stdout
    assert "grasp_1  [grasp: aperture = 0.092 m]" in done.stdout
    assert "holding -> succeeded" in done.stdout


def test_show_draws_dot_png_and_svg(solution_file, tmp_path) -> None:
    dot = cli("show", str(solution_file), "--dot", check=True).stdout
    assert dot.startswith("digraph fsa {")
    assert '"check_grasp_1" -> "@succeeded" [label="holding"]' in dot
    png = tmp_path / "fsa.png"
    cli("show", str(solution_file), "--png", str(png), check=True)
    assert png.read_bytes().startswith(b"\x89PNG")
    svg = tmp_path / "fsa.svg"
    cli("show", str(solution_file), "--svg", str(svg), check=True)
    assert "<svg" in svg.read_text()
    assert_one_line_error(cli("show", str(solution_file), "--png", str(tmp_path / "fsa.gif")),
                          "fsa.gif", ".png or .svg")


def test_rosparam_can_read_an_fsa_file(solution_file) -> None:
    rosparam = pytest.importorskip("rosparam")
    [(params, namespace)] = rosparam.load_file(str(solution_file), default_namespace="/fsa")
    assert namespace == "/fsa"
    assert params["start"] == "detect_1"
    assert params["states"]["grasp_1"]["params"] == [0.6]


from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from fsa_evolve.genome import genome_to_fsa, random_genome  # noqa: E402


@given(seed=st.integers(0, 2**32 - 1), n=st.integers(1, 15))
@settings(max_examples=60, suppress_health_check=[HealthCheck.function_scoped_fixture])
def test_any_evolved_fsa_round_trips_through_its_file(tmp_path, seed, n) -> None:
    import numpy as np

    fsa = genome_to_fsa(random_genome(SPECS, rng=np.random.default_rng(seed), n_states=n))
    path = tmp_path / f"fsa-{seed}-{n}.yaml"
    path.write_text(dump_fsa(fsa, task="grasp"))
    assert load_fsa(path, SPECS) == fsa


@given(data=st.data())
@settings(max_examples=200, suppress_health_check=[HealthCheck.function_scoped_fixture])
def test_a_corrupted_file_is_refused_with_an_input_error_or_still_valid(tmp_path, data) -> None:
    raw = bytearray(GRASP_SOLUTION.encode())
    for _ in range(data.draw(st.integers(1, 4))):
        where = data.draw(st.integers(0, len(raw) - 1))
        action = data.draw(st.sampled_from(["flip", "drop", "insert"]))
        if action == "flip":
            raw[where] = data.draw(st.integers(0, 255))
        elif action == "drop":
            del raw[where]
        else:
            raw.insert(where, data.draw(st.sampled_from(list(b":{}[],-#'\"\n 0.5x"))))
    path = tmp_path / "corrupt.yaml"
    path.write_bytes(bytes(raw))
    try:
        fsa = load_fsa(path, SPECS)
    except InputError as exc:
        assert str(exc).startswith(str(path)) and "\n" not in str(exc)
    else:
        assert fsa.states  # a corruption that still parses must still be a valid FSA


def test_pathological_fsa_files_are_bounded(tmp_path: Path) -> None:
    """Thousands of states: refused with the limit; an endless loop: stops at the step budget."""
    states = "\n".join(f"  s{k}:\n    skill: detect\n    params: []\n    transitions: {{succeeded: s{k + 1}, "
                       f"failed: failed}}" for k in range(1500))
    huge = tmp_path / "huge.yaml"
    huge.write_text("format: fsa_evolve/skill_fsa\nversion: 1\ntask: grasp\nstart: s0\n"
                    f"outcomes: [succeeded, failed]\nstates:\n{states}\n")
    assert_one_line_error(cli("evaluate", str(huge), "--trials", "2"), str(huge), "1500 states", "at most 1000")
    loop = tmp_path / "loop.yaml"
    loop.write_text("format: fsa_evolve/skill_fsa\nversion: 1\ntask: grasp\nstart: a\noutcomes: [succeeded, failed]\n"
                    "states:\n  a:\n    skill: detect\n    params: []\n    transitions: {succeeded: a, failed: a}\n")
    done = cli("evaluate", str(loop), "--trials", "3", "--budget", "25", "--json", check=True)
    import json

    report = json.loads(done.stdout)
    assert report["outcomes"] == {"timeout": 3} and report["mean_steps"] == 25

