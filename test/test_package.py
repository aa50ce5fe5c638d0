"""The package as users meet it: versions agree, the core stays free of ROS and Drake, and
rosrun, roslaunch and the generated messages work against a real roscore."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import psutil
import pytest

from fsa_evolve import __version__
from conftest import completed
from fsa_evolve.ros.processes import roscore, stop_group

ROOT = Path(__file__).resolve().parents[1]
CORE = ["fsa_evolve", "fsa_evolve.cli", "fsa_evolve.engine", "fsa_evolve.operators", "fsa_evolve.genome",
        "fsa_evolve.fsa_io", "fsa_evolve.reporters", "fsa_evolve.tasks.grasp", "fsa_evolve.draw",
        "fsa_evolve.plots", "fsa_evolve.executors", "fsa_evolve.checkpoint", "fsa_evolve.swarm.cli",
        "fsa_evolve.swarm.experiment", "fsa_evolve.swarm.offline", "fsa_evolve.swarm.station", "fsa_evolve.swarm.wire"]


def test_package_xml_and_python_agree_on_the_version() -> None:
    xml = (ROOT / "package.xml").read_text()
    assert re.search(r"<version>([^<]+)</version>", xml).group(1) == __version__


def test_the_core_imports_neither_rospy_nor_pydrake() -> None:
    code = ("import sys, importlib\n"
            f"for m in {CORE!r}: importlib.import_module(m)\n"
            "bad = sorted(m for m in sys.modules if m.split('.')[0] in ('rospy', 'pydrake', 'rosgraph'))\n"
            "print(bad)\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.strip() == "[]"


@pytest.mark.parametrize("library, home", [("pydrake", "drake"), ("rospy", "ros"), ("rosgraph", "ros")])
def test_each_middleware_is_imported_only_by_its_own_layer(library, home) -> None:
    pattern = re.compile(rf"^\s*(import|from)\s+{library}\b", re.MULTILINE)
    for source in (ROOT / "src" / "fsa_evolve").rglob("*.py"):
        if pattern.search(source.read_text()):
            assert source.parent.name == home, f"{source} imports {library}"


def test_scripts_are_thin_shims() -> None:
    for script in (ROOT / "scripts").glob("*.py"):
        lines = [ln for ln in script.read_text().splitlines() if ln.strip() and not ln.startswith("#")]
        assert len(lines) == 2, script


def test_the_console_entry_point_is_installed() -> None:
    exe = shutil.which("fsa-evolve")
    assert exe is not None, "fsa-evolve is not on PATH: source env.sh (make test does)"
    done = subprocess.run([exe, "--version"], capture_output=True, text=True, check=True)
    assert done.stdout.strip() == f"fsa-evolve {__version__}"


def test_generated_messages_import_beside_the_package() -> None:
    from fsa_evolve.msg import EvolutionStatus

    msg = EvolutionStatus(task="grasp", generation=3, best_fitness=0.5)
    assert (msg.task, msg.generation, msg.best_fitness) == ("grasp", 3, 0.5)
    import fsa_evolve.cli

    assert Path(fsa_evolve.cli.__file__).parent == ROOT / "src" / "fsa_evolve"


@pytest.mark.ros
def test_rosrun_evolve_runs_the_evolve_command(tmp_path) -> None:
    out = tmp_path / "run"
    done = subprocess.run(["rosrun", "fsa_evolve", "evolve.py", "--generations", "3", "--population", "10",
                           "--trials", "2", "--out", str(out)], capture_output=True, text=True, timeout=120)
    assert completed(done), done.stderr
    assert "evolved an FSA for task 'reach'" in done.stdout
    assert (out / "best.yaml").exists()


@pytest.mark.ros
def test_roslaunch_evolve_runs_a_node_against_a_real_master(tmp_path) -> None:
    out = tmp_path / "run"
    with roscore(tmp_path / "ros") as env:
        proc = subprocess.Popen(["roslaunch", "fsa_evolve", "evolve.launch", f"out:={out}",
                                 "args:=--generations 3 --population 10 --trials 2"],
                                env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                                start_new_session=True)
        try:
            log, _ = proc.communicate(timeout=120)
        finally:
            stop_group(proc)
    assert "evolved an FSA for task 'reach'" in log, log
    assert (out / "best.yaml").exists() and (out / "checkpoint.json").exists()


@pytest.mark.ros
def test_rostest_sees_the_evolve_node_publish_its_progress(tmp_path) -> None:
    with roscore(tmp_path / "ros") as env:
        proc = subprocess.Popen(["rostest", "--reuse-master", "--text", "fsa_evolve", "evolve_status.test",
                                 f"out:={tmp_path / 'run'}"], env=env, stdout=subprocess.PIPE,
                                stderr=subprocess.STDOUT, text=True, start_new_session=True)
        try:
            log, _ = proc.communicate(timeout=180)
        finally:
            stop_group(proc)
    assert proc.returncode == 0, log
    assert "SUCCESS" in log and "* TESTS: 1" in log, log


@pytest.mark.ros
def test_ros_flag_without_a_master_is_a_one_line_error(tmp_path) -> None:
    from conftest import assert_one_line_error, cli
    from fsa_evolve.ros.processes import free_port

    done = cli("evolve", "--ros", "--generations", "2", "--population", "10", "--out", str(tmp_path / "r"),
               env={"ROS_MASTER_URI": f"http://127.0.0.1:{free_port()}"}, timeout=60)
    assert_one_line_error(done, "--ros: no ROS master answers")


def test_a_two_line_script_can_start_worker_processes(tmp_path) -> None:
    """Pool workers must not re-run the unguarded shim (they would run the command again)."""
    import subprocess
    import sys

    out = tmp_path / "run"
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "evolve.py"), "--task", "reach", "--generations",
                           "2", "--population", "10", "--workers", "2", "--out", str(out)],
                          capture_output=True, text=True, timeout=300)
    assert completed(done), done.stderr
    assert (out / "best.yaml").is_file()


def test_wait_for_gives_the_first_true_value_or_says_what_it_waited_for() -> None:
    from fsa_evolve.browser import wait_for

    values = iter([0, "", "yes"])
    assert wait_for(lambda: next(values), 5, "a value") == "yes"
    with pytest.raises(AssertionError, match=r"^timed out after 0.1 s waiting for nothing$"):
        wait_for(lambda: False, 0.1, "nothing")


@pytest.mark.ros
def test_param_when_set_names_the_node_that_exited_before_setting_its_parameter(tmp_path) -> None:
    from fsa_evolve.ros.processes import param_when_set, rosrun

    log = tmp_path / "viewer.log"
    with roscore(tmp_path / "ros") as env:
        with rosrun(env, log, "viewer.py", "_port:=99999") as viewer:
            with pytest.raises(RuntimeError, match=r"^viewer\.py exited with status 2 before setting /viewer/url: "
                                                   r".*99999 is not a port"):
                param_when_set(env, "/viewer/url", viewer, log)
        with rosrun(env, log, "viewer.py", "_port:=0") as viewer:
            assert param_when_set(env, "/viewer/url", viewer, log).startswith("http://127.0.0.1:")
        assert viewer.poll() is not None  # ended with the block


@pytest.mark.ros
def test_the_test_roscore_moves_to_another_port_when_its_first_is_taken(tmp_path, monkeypatch) -> None:
    """``roscore`` (fsa_evolve.ros.processes) survives a port taken between choosing and binding it."""
    import socket

    from fsa_evolve.ros import processes as rosutil
    from fsa_evolve.ros.processes import master_is_up

    with socket.socket() as squatter:
        squatter.bind(("127.0.0.1", 0))
        squatter.listen(1)
        taken = squatter.getsockname()[1]
        ports, real, tried = iter([taken]), rosutil.free_port, []
        monkeypatch.setattr(rosutil, "free_port", lambda: tried.append(next(ports, None) or real()) or tried[-1])
        with roscore(tmp_path / "ros", timeout=5) as env:
            assert master_is_up(env["ROS_MASTER_URI"])
    # two tries: the taken port, then the one the master runs on (what roscore printed in the 5 s
    # of its first try depends on the machine's load; the ports tried do not)
    assert len(tried) == 2 and tried[0] == taken and env["ROS_MASTER_URI"] == f"http://127.0.0.1:{tried[1]}"


@pytest.mark.ros
def test_a_roscore_given_the_port_of_another_masters_does_not_take_that_master_for_its_own(tmp_path,
                                                                                         monkeypatch) -> None:
    """Two roscores at once (two test workers, two validation workers): the second, handed the
    port the first's master holds, sees a master answer there, finds it is not its own and
    moves to another port, rather than running its tests against the other's master."""
    from fsa_evolve.ros import processes as rosutil

    with roscore(tmp_path / "first") as first:
        taken = int(first["ROS_MASTER_URI"].rsplit(":", 1)[1])
        ports, real = iter([taken]), rosutil.free_port
        monkeypatch.setattr(rosutil, "free_port", lambda: next(ports, None) or real())
        with roscore(tmp_path / "second", timeout=10) as second:
            assert second["ROS_MASTER_URI"] != first["ROS_MASTER_URI"]


@pytest.mark.parametrize("workers", [[], ["-n", "2", "--dist", "loadfile"]], ids=["serial", "two-workers"])
def test_a_process_a_test_leaves_alive_fails_the_run_and_is_named(tmp_path, workers) -> None:
    """The check at the end of every test run, on a run whose one test leaks a `sleep` (on two
    xdist workers, as make test runs, the worker names it and the controller fails the run)."""
    (tmp_path / "test_leaky.py").write_text(
        "import subprocess\n\n"
        "def test_leaks():\n"
        "    subprocess.Popen(['sleep', '600'], start_new_session=True)\n")
    (tmp_path / "test_clean.py").write_text("def test_clean():\n    pass\n")
    done = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-p", "conftest", *workers,
                           str(tmp_path / "test_leaky.py"), str(tmp_path / "test_clean.py")], cwd=tmp_path,
                          capture_output=True, text=True, timeout=120,
                          env={**os.environ, "PYTHONPATH": str(ROOT / "test"), "FSA_EVOLVE_TEST_LINGER": "1"})
    assert done.returncode == 1, done.stdout
    assert "2 passed" in done.stdout
    [line] = [x for x in done.stdout.splitlines() if x.startswith("pid ")]
    assert "first seen after test_leaky.py::test_leaks): sleep 600" in line, line
    pid = int(line.split()[1])
    assert not psutil.pid_exists(pid) or psutil.Process(pid).status() == psutil.STATUS_ZOMBIE


NS_LAST_PID = Path("/proc/sys/kernel/ns_last_pid")


@pytest.mark.skipif(not os.access(NS_LAST_PID, os.W_OK), reason="choosing the next pid needs root")
def test_a_process_started_under_a_reused_pid_is_still_seen_by_the_leak_check() -> None:
    """pids wrap around on a busy machine: a process that gets the pid of one the check saw
    before (forced here through ns_last_pid) must not hide behind the old one's record."""
    from conftest import _marked

    found = 0
    for _ in range(10):
        old = subprocess.Popen(["sleep", "600"])
        assert old.pid in _marked()
        old.kill()
        old.wait()
        new = None
        for _ in range(50):  # another process may take the pid first: try again
            NS_LAST_PID.write_text(str(old.pid - 1))
            new = subprocess.Popen(["sleep", "600"])
            if new.pid == old.pid:
                break
            new.kill()
            new.wait()
            new = None
        if new is None:
            continue
        try:
            assert new.pid in _marked()
            found += 1
        finally:
            new.kill()
            new.wait()
    assert found >= 5  # the pid was reused, and the check saw the new process, most of the time or more


def test_one_default_task_everywhere() -> None:
    from fsa_evolve.tasks import DEFAULT_TASK

    assert re.search(r"^TASK \?= (\w+)$", (ROOT / "Makefile").read_text(), re.MULTILINE).group(1) == DEFAULT_TASK
    for launch in ("evolve.launch", "executive.launch"):
        text = (ROOT / "launch" / launch).read_text()
        assert re.search(r'<arg name="task" default="(\w+)"/>', text).group(1) == DEFAULT_TASK, launch
