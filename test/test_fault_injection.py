"""Fault injection on ROS: each process of a running FSA (the skill server, the executive, the
roscore) is killed by SIGKILL at a random moment of the run, and the survivor says so within a
bounded time, in one line, or carries on (a roscore comes back). The same for an evolution's
processes (the command itself, a pool worker) is in test_evolve: every kill there resumes or
continues to the uninterrupted run's files."""

from __future__ import annotations

import os
import queue
import signal
import subprocess
import threading
import time
from pathlib import Path

import numpy as np
import psutil
import pytest

from fsa_evolve.ros.processes import roscore, stop_group

ROOT = Path(__file__).resolve().parents[1]
REACH = ROOT / "config" / "fsa" / "reach.yaml"
pytestmark = pytest.mark.ros

VICTIMS = ["skill_server", "executive", "roscore"]
# What run_fsa.py ends with when the victim dies mid-run: its status and a fragment of its one line.
EXPECTED = {
    "skill_server": (2, "stderr", ": its server died during the run (its node is gone)"),
    "executive": (2, "stderr", "the executive at /executive stopped answering during the run"),
    "roscore": (0, "stdout", "run_fsa: reach.yaml: succeeded after"),
}


def _start(env: dict, log: Path, *args: str) -> subprocess.Popen:
    with open(log, "w") as out:
        return subprocess.Popen(["rosrun", "fsa_evolve", *args], env=env, stdout=out, stderr=subprocess.STDOUT,
                                start_new_session=True)


@pytest.mark.parametrize("victim", VICTIMS)
def test_a_process_of_a_running_fsa_killed_at_a_random_moment_is_reported_in_one_line(tmp_path, victim) -> None:
    rng = np.random.default_rng(VICTIMS.index(victim))
    step, pause = int(rng.integers(1, 3)), float(rng.uniform(0.0, 0.6))  # the moment: into step 1 or 2
    cores: list = []
    with roscore(tmp_path / "ros", handle=cores) as env:
        server = _start(env, tmp_path / "skills.log", "skill_server.py", "_task:=reach", "_seed:=2", "_delay:=0.8")
        executive = _start(env, tmp_path / "executive.log", "executive.py", "_skill_timeout:=60")
        client = subprocess.Popen(["rosrun", "fsa_evolve", "run_fsa.py", str(REACH), "--wait", "5"], env=env,
                                  stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
        nodes = [server, executive, client]
        try:
            lines: queue.Queue = queue.Queue()
            out: list[str] = []
            reader = threading.Thread(target=lambda: [lines.put(x) for x in client.stdout], daemon=True)
            reader.start()
            deadline = time.monotonic() + 60
            while not any(line.startswith(f"step {step}: ") for line in out):
                assert time.monotonic() < deadline, f"no step {step} within 60 s: {out}"
                try:
                    out.append(lines.get(timeout=1).strip())
                except queue.Empty:
                    pass
            time.sleep(pause)
            if victim == "roscore":
                cores[0].kill()
                cores[0].start()
            else:
                os.killpg({"skill_server": server, "executive": executive}[victim].pid, signal.SIGKILL)
            status = client.wait(timeout=90)  # bounded: the survivor does not wait for what cannot come
            err = client.stderr.read()
            reader.join(timeout=30)  # its stdout closed with it: the last lines are in
            while not lines.empty():
                out.append(lines.get_nowait().strip())
        finally:
            for proc in nodes:
                stop_group(proc)
    leftovers = [p for p in psutil.process_iter(["cmdline"])  # the nodes log under tmp_path
                 if any(str(tmp_path) in part for part in (p.info["cmdline"] or []))]
    code, stream, fragment = EXPECTED[victim]
    said = err if stream == "stderr" else "\n".join(out)
    assert status == code and fragment in said, (status, out, err)
    if stream == "stderr":
        assert err.count("\n") == 1 and "Traceback" not in err, err
    assert not leftovers, leftovers
