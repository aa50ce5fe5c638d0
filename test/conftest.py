"""Shared fixtures: the command line as a real subprocess, small FSAs and genomes."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

os.environ["DRAKE_ALLOW_NETWORK"] = "none"  # every Drake test runs with networking denied
ROOT = Path(__file__).resolve().parents[1]


def cli(*args: str, cwd: Path | None = None, timeout: float = 300, check: bool = False,
        env: dict | None = None) -> subprocess.CompletedProcess:
    """Run ``fsa-evolve ARGS`` in a fresh interpreter; return the finished process."""
    done = subprocess.run([sys.executable, "-m", "fsa_evolve", *args], cwd=cwd, capture_output=True,
                          text=True, timeout=timeout, env={**os.environ, **(env or {})})
    if check and done.returncode != 0:
        raise AssertionError(f"fsa-evolve {' '.join(args)} exited {done.returncode}:\n{done.stderr}")
    return done


def assert_one_line_error(done: subprocess.CompletedProcess, *fragments: str) -> None:
    assert done.returncode == 2, (done.returncode, done.stdout, done.stderr)
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1, done.stderr
    assert "Traceback" not in done.stderr
    for fragment in fragments:
        assert fragment in lines[0], (fragment, lines[0])


GRASP_SOLUTION = """\
format: fsa_evolve/skill_fsa
version: 1
task: grasp
start: detect_1
outcomes: [succeeded, failed]
states:
  detect_1:
    skill: detect
    params: []
    transitions: {succeeded: move_gripper_1, failed: detect_1}
  move_gripper_1:
    skill: move_gripper
    params: [0.8]
    transitions: {succeeded: check_aligned_1, failed: move_gripper_1}
  check_aligned_1:
    skill: check_aligned
    params: [0.15]
    transitions: {aligned: grasp_1, misaligned: move_gripper_1}
  grasp_1:
    skill: grasp
    params: [0.6]
    transitions: {succeeded: check_grasp_1, failed: detect_1}
  check_grasp_1:
    skill: check_grasp
    params: []
    transitions: {holding: succeeded, empty: detect_1}
"""


@pytest.fixture
def solution_file(tmp_path: Path) -> Path:
    path = tmp_path / "solution.yaml"
    path.write_text(GRASP_SOLUTION)
    return path
