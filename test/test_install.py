"""The ROS way: the package in a fresh catkin workspace, built, tested and installed with
catkin_make, and its nodes and commands run from the install space alone (a shell with only
``install/setup.bash`` sourced: no checkout on any path), finding their data through the package."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import time
import xmlrpc.client
from pathlib import Path

import pytest

from conftest import ROOT, completed
from fsa_evolve.swarm.cli import DEFAULT_START
from fsa_evolve.swarm.phenome import encode, read_phenome
from fsa_evolve.swarm.station import SimulatedStation
from fsa_evolve.ros.processes import roscore, stop_group

pytestmark = [pytest.mark.ros, pytest.mark.slow]
VENV_PYTHON = Path(sys.executable)


def clean_env(extra: dict | None = None) -> dict:
    """What a new shell has: no checkout, venv or workspace on any path."""
    keep = {k: os.environ[k] for k in ("HOME", "LANG", "DRAKE_ALLOW_NETWORK") if k in os.environ}
    return {**keep, "PATH": "/usr/bin:/bin", **(extra or {})}


def sh(ws: Path, command: str, env: dict, timeout: float = 300) -> subprocess.CompletedProcess:
    done = subprocess.run(["bash", "-c", command], cwd=ws, env=env, capture_output=True, text=True, timeout=timeout,
                          start_new_session=True)
    assert completed(done), (command, done.stdout[-3000:], done.stderr[-3000:])
    return done


@pytest.fixture(scope="module")
def workspace(tmp_path_factory) -> Path:
    """A catkin workspace holding a copy of the package's committed files, built and installed."""
    ws = tmp_path_factory.mktemp("ws")
    files = subprocess.run(["git", "ls-files", "-co", "--exclude-standard"], cwd=ROOT, capture_output=True, text=True,
                           check=True).stdout.split()
    for name in files:
        if name.startswith("bench/results/") or not (ROOT / name).is_file():
            continue
        target = ws / "src" / "fsa_evolve" / name
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(ROOT / name, target)
    flags = f"-DPYTHON_EXECUTABLE={VENV_PYTHON} -DCATKIN_ENABLE_TESTING=ON"
    sh(ws, f"catkin_make {flags} && catkin_make install {flags}", clean_env(), timeout=600)
    return ws


def installed(ws: Path, command: str, env: dict | None = None, timeout: float = 300) -> subprocess.CompletedProcess:
    return sh(ws, f"source install/setup.bash && {command}", clean_env(env), timeout)


def test_catkin_make_run_tests_passes(workspace: Path) -> None:
    # The rostest's checker node is a source script (#!/usr/bin/env python3): in the venv, as a user works.
    env = {"ROS_HOME": str(workspace / "ros_home"), "PATH": f"{VENV_PYTHON.parent}:/usr/bin:/bin"}
    done = sh(workspace, "source devel/setup.bash && catkin_make run_tests -j1 && catkin_test_results build/test_results",
              clean_env(env), timeout=600)
    summary = re.search(r"Summary: (\d+) tests?, 0 errors, 0 failures", done.stdout)
    assert summary and int(summary.group(1)) >= 1, done.stdout[-2000:]  # the rostest ran, and passed


def test_the_install_space_holds_the_package_with_its_data_and_interpreter(workspace: Path) -> None:
    prefix = workspace / "install"
    for name in ("evolve.py", "validate.py", "report.py", "skill_server.py", "executive.py", "jasmine_bridge.py",
                 "run_fsa.py", "drake_robot.py", "viewer.py"):
        assert (prefix / "lib" / "fsa_evolve" / name).read_text().startswith(f"#!{VENV_PYTHON}\n"), name
    where = installed(workspace, f"{VENV_PYTHON} -c 'import fsa_evolve, fsa_evolve.paths as p, fsa_evolve.swarm, "
                                 "fsa_evolve.reachability as r, fsa_evolve.live as v, fsa_evolve.scaffold as s; "
                                 "print(fsa_evolve.__file__); print(p.package_dir()); print(r.SHIPPED); "
                                 "print((v.WEB / \"index.html\").is_file()); print(len(s.templates())); "
                                 "print(p.pr2_model().is_file())'"
                      ).stdout.split()
    assert where == [str(prefix / "lib/python3/dist-packages/fsa_evolve/__init__.py"),
                     str(prefix / "share/fsa_evolve"),
                     str(prefix / "lib/python3/dist-packages/fsa_evolve/data/pr2_reachability.npz"), "True",
                     "11", "True"]  # every template of new-task; the PR2 model in share/fsa_evolve/urdf
    assert (prefix / "share" / "fsa_evolve" / "rviz" / "fsa_evolve.rviz").is_file()


def test_evolve_report_and_validate_run_from_the_install_space(workspace: Path, tmp_path: Path) -> None:
    run, report = tmp_path / "run", tmp_path / "report"
    installed(workspace, f"rosrun fsa_evolve evolve.py --task grasp --generations 2 --population 6 --trials 2 "
                         f"--out {run}")
    assert (run / "best.yaml").is_file() and (run / "fitness.png").is_file()
    installed(workspace, f"rosrun fsa_evolve report.py {run} --out {report} --trials 5")
    assert (report / "summary.md").is_file()
    shipped = workspace / "install" / "share" / "fsa_evolve" / "config" / "fsa" / "reach.yaml"
    done = installed(workspace, f"rosrun fsa_evolve validate.py {shipped} --trials 1 --json")
    assert '"trials": 1' in done.stdout


def _param(uri: str, name: str):
    code, _, value = xmlrpc.client.ServerProxy(uri).getParam("/fsa_evolve_test", name)
    return value if code == 1 else None


def test_the_stack_skill_server_and_the_bridge_run_from_the_install_space(workspace: Path, tmp_path: Path) -> None:
    """The stack task's server reads the shipped move_to_grasp FSA from share/; the bridge relays a
    simulated base station's robots."""
    tty = tmp_path / "station"
    with roscore(tmp_path / "ros") as env, SimulatedStation(tty, {1: encode(read_phenome(str(DEFAULT_START)))},
                                                           seed=1, period=0.05):
        ros = {k: env[k] for k in ("ROS_MASTER_URI", "ROS_IP", "ROS_HOME", "ROS_LOG_DIR")}
        script = "source install/setup.bash && exec rosrun fsa_evolve "
        nodes = [subprocess.Popen(["bash", "-c", script + "skill_server.py _task:=stack"], cwd=workspace,
                                  env=clean_env(ros), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                                  start_new_session=True),
                 subprocess.Popen(["bash", "-c", script + f"jasmine_bridge.py _port:={tty}"], cwd=workspace,
                                  env=clean_env(ros), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                                  start_new_session=True)]
        try:
            deadline = time.monotonic() + 120
            while not (_param(ros["ROS_MASTER_URI"], "/skills") or {}).get("place"):
                assert all(n.poll() is None for n in nodes), [n.stdout.read()[-2000:] for n in nodes if n.poll()]
                assert time.monotonic() < deadline, "the stack skill server did not come up"
                time.sleep(0.2)
            done = installed(workspace, "rostopic echo -n 1 /jasmine/1/sensors", ros, timeout=90)
            assert "robot: 1" in done.stdout and "values:" in done.stdout, done.stdout
        finally:
            for proc in nodes:
                stop_group(proc)
