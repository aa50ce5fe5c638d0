"""The Jasmine bridge node against a real roscore and a simulated base station on a
pseudo-terminal: topics, uploads, corrupted frames, the line going down and coming back."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from fsa_evolve.swarm.cli import DEFAULT_START
from fsa_evolve.swarm.phenome import encode, read_phenome
from fsa_evolve.swarm.station import SimulatedStation
from fsa_evolve.ros.processes import roscore, stop_group

ROOT = Path(__file__).resolve().parents[1]
CHECK = ROOT / "test" / "rostest" / "jasmine_bridge_check.py"
HAND = encode(read_phenome(str(DEFAULT_START)))
OTHER = bytes((1, 2, 100, 0))
PATTERN = bytes((1, 2, 3, 4, 5, 6))


def _check(phase: str, env: dict) -> None:
    done = subprocess.run([sys.executable, str(CHECK), phase, PATTERN.hex(), OTHER.hex()], env=env,
                          capture_output=True, text=True, timeout=90, start_new_session=True)
    assert done.stdout.strip().endswith("OK"), (phase, done.stdout, done.stderr[-2000:])


@pytest.mark.ros
def test_the_bridge_relays_robots_uploads_and_survives_a_dropped_line(tmp_path: Path) -> None:
    tty = tmp_path / "station"
    record = tmp_path / "record"
    with roscore(tmp_path / "ros") as env, \
            SimulatedStation(tty, {1: HAND, 2: HAND}, seed=3, period=0.05, corrupt=0.1,
                             fixed={2: list(PATTERN)}) as station:
        bridge = subprocess.Popen(["rosrun", "fsa_evolve", "jasmine_bridge.py", f"_port:={tty}",
                                   "_reconnect_period:=0.2", f"_record_dir:={record}", f"_shadow:={DEFAULT_START}"],
                                  env=env,
                                  stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, start_new_session=True)
        try:
            _check("connected", env)
            assert station.firmware[1].phenome == OTHER
            _check("shadow", env)
            station.disconnect()
            _check("down", env)
            station.reconnect()
            _check("back", env)
            assert bridge.poll() is None, "the bridge died"
        finally:
            stop_group(bridge)
    rows = (record / "robot-2.csv").read_text().splitlines()
    assert len(rows) >= 5 and set(rows) == {"1,2,3,4,5,6"}


@pytest.mark.ros
def test_the_bridge_without_a_port_is_a_one_line_error(tmp_path: Path) -> None:
    with roscore(tmp_path / "ros") as env:
        proc = subprocess.Popen(["rosrun", "fsa_evolve", "jasmine_bridge.py"], env=env, stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True, start_new_session=True)
        try:
            _, err = proc.communicate(timeout=60)
        finally:
            stop_group(proc)
    assert proc.returncode == 2
    assert "~port" in err and "Traceback" not in err
