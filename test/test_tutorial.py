"""The README's tutorial, run as written: the door task package of ``examples/door`` evolved,
evaluated, drawn, its skills served and its FSA run on the executive; and its Python script."""

from __future__ import annotations

import os
import re
import shutil
import signal
import subprocess
import sys
import uuid
from pathlib import Path

import psutil
import pytest
import yaml

from conftest import ROOT
from fsa_evolve.ros.processes import roscore

README = ROOT / "README.md"


def tutorial_commands() -> list[str]:
    """The shell lines of the tutorial's code blocks, in order (one shell runs them all)."""
    text = README.read_text()
    section = text[text.index("## Your own task"):]
    section = section[:section.index("\n## ", 1)]
    blocks = re.findall(r"```sh\n(.*?)```", section, re.S)
    assert len(blocks) == 2, "the tutorial has two shell blocks: the door, and its reuse"
    return [line for block in blocks for line in block.splitlines() if line.strip()]


def kill_marked(mark: str) -> None:
    """Every process the tutorial started, however detached (roslaunch's nodes run in sessions
    of their own): they carry the test's mark in their environment."""
    marked = []
    for proc in psutil.process_iter():
        try:
            if proc.environ().get("FSA_EVOLVE_TUTORIAL") == mark:
                marked.append(proc)
        except psutil.Error:
            pass
    for sig in (signal.SIGINT, signal.SIGKILL):
        for proc in marked:
            try:
                proc.send_signal(sig)
            except psutil.Error:
                pass
        _, marked = psutil.wait_procs(marked, timeout=10)


@pytest.mark.ros
def test_the_tutorial_runs_as_written(tmp_path: Path) -> None:
    shutil.copytree(ROOT / "examples", tmp_path / "examples", ignore=shutil.ignore_patterns("runs", "__pycache__"))
    commands = tutorial_commands()
    assert commands[0] == "cd examples/door"
    mark = uuid.uuid4().hex
    with roscore(tmp_path / "ros") as env:
        env = {**env, "FSA_EVOLVE_TUTORIAL": mark}
        log = tmp_path / "tutorial.log"
        try:
            with log.open("w") as handle:  # a file: the background commands keep writing to it
                shell = subprocess.Popen(["bash", "-c", "set -e\n" + "\n".join(commands)], cwd=tmp_path, env=env,
                                         stdout=handle, stderr=subprocess.STDOUT, start_new_session=True)
                code = shell.wait(timeout=400)
        finally:
            kill_marked(mark)
    out = log.read_text()
    assert code == 0, out[-4000:]
    run = tmp_path / "examples" / "door" / "runs" / "door"
    # What the README says of these commands.
    assert "19 generations (stopped: target)" in out, out
    assert "confirmed on 100 fresh scenarios: 100% success" in out and ", 5 states" in out, out
    assert "success rate  100.0% (500/500)" in out
    assert (run / "door.png").stat().st_size > 0
    assert re.search(r"^run_fsa: best\.yaml: succeeded after \d+ step\(s\)$", out, re.M), out
    assert "  trace: " in out and "  step 1: " in out
    document = yaml.safe_load((run / "best.yaml").read_text())
    assert document["task"] == "door_task:make_task" and len(document["states"]) == 5
    # The reuse: the passage with the door FSA as a skill, and without it.
    passage = yaml.safe_load((run.parent / "passage" / "best.yaml").read_text())
    assert "fsa:door.yaml" in {s["skill"] for s in passage["states"].values()}
    assert ("evolved an FSA for task 'door_task.passage:make_task': 5 generations (stopped: target)" in out
            and "confirmed on 100 fresh scenarios: 100% success (95 % CI 96% to 100%), 3 states" in out), out
    assert "evolved an FSA for task 'door_task.passage:make_flat_task': 98 generations (stopped: target)" in out, out
    assert "confirmed on 100 fresh scenarios: 100% success (95 % CI 96% to 100%), 6 states" in out, out
    assert "fsa_door_1  [fsa:door.yaml]" in out, out


def test_the_tutorials_python_script_evolves_the_same_fsa_on_two_workers(tmp_path: Path) -> None:
    door = tmp_path / "door"
    shutil.copytree(ROOT / "examples" / "door", door, ignore=shutil.ignore_patterns("runs", "__pycache__"))
    done = subprocess.run([sys.executable, "evolve_door.py"], cwd=door, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]
    assert done.stdout.splitlines() == ["5 states after 19 generations (target)", "success on 500 fresh doors: 100.0%"]
    cli = subprocess.run([shutil.which("fsa-evolve"), "evolve", "--task", "door_task:make_task", "--seed", "1",
                          "--out", "runs/door"], cwd=door, capture_output=True, text=True, timeout=300)
    assert cli.returncode == 0, cli.stderr[-3000:]
    by_api, by_cli = (yaml.safe_load((door / "runs" / d / "best.yaml").read_text()) for d in ("door-api", "door"))
    assert by_api["states"] == by_cli["states"] and by_api["start"] == by_cli["start"]


def test_the_example_is_written_against_the_public_api_only() -> None:
    """The example imports fsa_evolve.api and fsa_evolve.ros and nothing else of the package."""
    imported = set()
    for path in (ROOT / "examples" / "door").rglob("*.py"):
        imported |= set(re.findall(r"^(?:from|import) (fsa_evolve[\w.]*)", path.read_text(), re.M))
    assert imported == {"fsa_evolve.api", "fsa_evolve.ros"}, imported
