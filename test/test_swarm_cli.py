"""``fsa-evolve phenome``, ``swarm`` and ``swarm-offline`` as real subprocesses on real files."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from fsa_evolve.browser import chromium, wait_for
from conftest import assert_one_line_error, cli
from fsa_evolve.swarm.cli import DEFAULT_START
from fsa_evolve.swarm.phenome import decode, encode, read_phenome


def test_encode_then_decode_prints_the_automaton(tmp_path: Path):
    out = tmp_path / "ca.bin"
    done = cli("phenome", "encode", str(DEFAULT_START), "-o", str(out), check=True)
    assert "53 bytes" in done.stdout
    assert decode(out.read_bytes()) == read_phenome(str(DEFAULT_START))
    shown = cli("phenome", "decode", str(out), check=True).stdout
    assert "state 1 (q0): MOVE 200" in shown and "if (h1 > 60 or h2 > 60) -> 3" in shown
    hex_file = tmp_path / "ca.hex"
    hex_file.write_text(out.read_bytes().hex(" ") + "\n")
    assert cli("phenome", "decode", "--hex", str(hex_file), check=True).stdout.splitlines()[1:] == \
        shown.splitlines()[1:]


def test_run_prints_the_state_current_when_each_row_was_read(tmp_path: Path):
    phenome = tmp_path / "ca.bin"
    phenome.write_bytes(encode(read_phenome(str(DEFAULT_START))))
    rows = tmp_path / "sensors.csv"
    rows.write_text("0,0,0,0,0,0\n70,0,0,0,0,0\n70,0,0,0,0,0\n10,10,0,0,0,0\n0,0,0,0,0,90\n0,0,0,0,0,0\n")
    done = cli("phenome", "run", str(phenome), "--sensors", str(rows), check=True)
    assert done.stdout.split("\n")[:6] == ["1 2 200", "1 2 200", "3 5 120", "3 5 120", "1 2 200", "2 4 120"]


@pytest.mark.parametrize("content, fragments", [
    (b"", ("byte 0", "empty")),
    (bytes((1, 2, 200, 1, 0x10, 0, 9, 5, 1)), ("byte 6", "sensor index 9")),
    (bytes((1, 2, 200, 1, 0x01, 4)), ("byte 5", "state 4")),
])
def test_a_bad_phenome_is_a_one_line_error_with_its_offset(tmp_path: Path, content: bytes, fragments):
    bad = tmp_path / "bad.bin"
    bad.write_bytes(content)
    assert_one_line_error(cli("phenome", "decode", str(bad)), str(bad), *fragments)


@pytest.mark.parametrize("rows, fragments", [
    ("1,2,3\n", ("line 1", "3 values")),
    ("0,0,0,0,0,0\n0,0,x,0,0,0\n", ("line 2", "h3 = 'x'")),
    ("0,0,0,0,0,256\n", ("line 1", "h6 = 256")),
])
def test_bad_sensor_rows_are_one_line_errors(tmp_path: Path, rows: str, fragments):
    csv = tmp_path / "s.csv"
    csv.write_text(rows)
    assert_one_line_error(cli("phenome", "run", str(DEFAULT_START), "--sensors", str(csv)), str(csv), *fragments)


@pytest.mark.parametrize("edit, fragments", [
    (("instruction: MOVE", "instruction: FLY"), ("states[0].instruction", "FLY")),
    (('"h6 > 60"', '"h7 > 60"'), ("states[0].transitions[1].if", "h7")),
    (('"h6 > 60"', '"h6 > 60 and h1 < 3"'), ("states[0].transitions[1].if", "(a and b)")),
    (("to: 2}", "to: 9}"), ("states[0].transitions[1].to", "state 9")),
    (("param: 200", "param: 0"), ("states[0].param", "1..255")),
])
def test_a_bad_automaton_file_is_a_one_line_error_naming_the_place(tmp_path: Path, edit, fragments):
    text = DEFAULT_START.read_text()
    assert edit[0] in text
    bad = tmp_path / "bad.yaml"
    bad.write_text(text.replace(edit[0], edit[1], 1))
    assert_one_line_error(cli("phenome", "encode", str(bad), "-o", str(tmp_path / "x.bin")), str(bad), *fragments)
    assert not (tmp_path / "x.bin").exists()


def test_swarm_prints_the_papers_measures_and_draws_its_figures(tmp_path: Path):
    out = tmp_path / "swarm"
    done = cli("swarm", "--runs", "2", "--minutes", "1.5", "--seed", "3", "--out", str(out), "--json", check=True)
    summary = json.loads(done.stdout)
    for key in ("runs", "robots", "unclustered_positive_fitness", "collision_avoidance", "clustered"):
        assert key in summary
    assert summary["runs"] == 2 and summary["robots"] == 20
    assert 0.0 <= summary["clustered"] <= 1.0
    for name in ("fitness.png", "arena-000.0min.png", "arena-000.8min.png", "arena-001.5min.png", "series.npz",
                 "swarm.json", "final/automaton-1.bin"):
        assert (out / name).is_file(), name
    assert (out / "fitness.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    doc = json.loads((out / "swarm.json").read_text())
    assert len(doc["runs"]) == 2 and doc["summary"] == summary
    decode((out / "final" / "automaton-1.bin").read_bytes())


def test_swarm_rejects_a_bad_start_and_bad_numbers(tmp_path: Path):
    bad = tmp_path / "start.bin"
    bad.write_bytes(bytes((1, 2, 3)))
    assert_one_line_error(cli("swarm", "--runs", "1", "--start", str(bad)), str(bad), "truncated")
    done = cli("swarm", "--minutes", "-1")
    assert done.returncode == 2 and "minutes" in done.stderr


def test_swarm_offline_writes_an_automaton_the_swarm_can_start_from(tmp_path: Path):
    out = tmp_path / "offline"
    done = cli("swarm-offline", "--population", "4", "--generations", "2", "--minutes", "0.8", "--robots", "6",
               "--out", str(out), "--json", check=True)
    summary = json.loads(done.stdout)
    assert summary["generations"] == 2 and (out / "fitness.png").is_file()
    best = out / "best.bin"
    assert best.read_bytes().hex() == summary["best_hex"]
    assert read_phenome(str(out / "best.yaml")) == decode(best.read_bytes())
    again = cli("swarm", "--runs", "1", "--minutes", "0.5", "--start", str(best), "--json", check=True)
    assert json.loads(again.stdout)["runs"] == 1


def test_animate_writes_a_gif_of_run_0_at_the_chosen_speed(tmp_path: Path):
    from PIL import Image

    out = tmp_path / "swarm"
    done = cli("swarm", "--runs", "2", "--minutes", "2", "--seed", "4", "--animate", "--speed", "24",
               "--colour-by", "automaton", "--out", str(out), check=True)
    assert "run0.gif" in done.stdout
    series = dict(__import__("numpy").load(out / "series.npz"))
    with Image.open(out / "run0.gif") as gif:
        # 121 samples (one a second over 2 minutes) at 24 s per second and 10 frames per second:
        # every 2.4 -> 2nd sample, so samples 0, 2, ..., 120
        assert gif.n_frames == 61 and gif.info["duration"] == 100
        size = gif.size
        gif.seek(0)
        first = gif.convert("RGB").tobytes()
        gif.seek(60)
        assert gif.convert("RGB").tobytes() != first  # the robots moved
    assert series["run0_x"].shape == (121, 20)
    with chromium() as page:  # it plays in a browser
        page.get((out / "run0.gif").as_uri())
        shown = wait_for(lambda: page.execute_script(
            "const i = document.images[0]; return i && i.complete && [i.naturalWidth, i.naturalHeight]"), 30,
            "the animation in the browser")
        assert shown == list(size)


@pytest.mark.parametrize("args, fragments", [
    (("--animate",), ("--animate", "--out DIR")),
    (("--speed", "30", "--out", "X"), ("--speed", "only with --animate")),
    (("--colour-by", "automaton", "--out", "X"), ("--colour-by", "only with --animate")),
    (("--animate", "--speed", "0.5", "--out", "X"), ("--speed", "0.5", "not in [1, 36000]")),
])
def test_animation_flags_out_of_place_are_one_line_errors(tmp_path: Path, args, fragments):
    assert_one_line_error(cli("swarm", "--runs", "1", "--minutes", "1", *args, cwd=tmp_path), *fragments)
