"""Shared fixtures: the command line as a real subprocess, small FSAs and genomes; and a
check that no process a test started outlives the test run."""

from __future__ import annotations

import os
import subprocess
import sys
import time
import uuid
from pathlib import Path

import psutil
import pytest
from hypothesis import HealthCheck, settings

# No property test is held to a time (hypothesis's default deadline is 200 ms per example, and
# a health check fails slow data generation): on a shared, loaded machine slow is not wrong.
settings.register_profile("fsa_evolve", deadline=None, suppress_health_check=[HealthCheck.too_slow])
settings.load_profile("fsa_evolve")

os.environ["DRAKE_ALLOW_NETWORK"] = "none"  # every Drake test runs with networking denied
ROOT = Path(__file__).resolve().parents[1]

# Every process the tests start inherits this variable (a child's environment is its parent's
# unless a test replaces it whole), so one still alive at the end is found by it, wherever it
# was reparented to. Under pytest-xdist each worker marks its processes "<the run's mark>/<worker>":
# a worker names what its tests leave behind, the controller waits for all of them at the end.
MARK = "FSA_EVOLVE_TEST_RUN"
_INHERITED = os.environ.get(MARK)
os.environ[MARK] = f"{os.getpid()}-{uuid.uuid4().hex}"
LINGER = float(os.environ.get("FSA_EVOLVE_TEST_LINGER", 20.0))  # seconds a process may take to exit


def pytest_configure(config):
    worker = getattr(config, "workerinput", None)
    if worker is not None and _INHERITED:
        os.environ[MARK] = f"{_INHERITED}/{worker['workerid']}"


def _is_worker(config) -> bool:
    return hasattr(config, "workerinput")


def _is_controller(config) -> bool:
    return not _is_worker(config) and config.pluginmanager.hasplugin("dsession")


# multiprocessing's own helpers of this process: they end when it does
_HELPERS = ("from multiprocessing.resource_tracker import", "from multiprocessing.forkserver import")


def _marked(*, workers: bool = False) -> dict[int, str]:
    """pid -> command line of every live process (not this one, nor its multiprocessing
    helpers) carrying this process's mark; with ``workers``, the marks of its xdist workers too."""
    found, token = {}, f"{MARK}={os.environ[MARK]}".encode()
    # psutil caches a Process per pid between calls, and skips (for that call) one whose pid
    # has since been reused: with many short processes the pids wrap around, and a process
    # started since the last call could go unseen. Fresh objects every time.
    psutil.process_iter.cache_clear()
    for proc in psutil.process_iter(["pid", "ppid", "cmdline"]):
        if proc.pid == os.getpid():
            continue
        cmd = " ".join(proc.info["cmdline"] or [])
        if proc.info["ppid"] == os.getpid() and any(helper in cmd for helper in _HELPERS):
            continue
        try:
            if proc.status() == psutil.STATUS_ZOMBIE:
                continue
            with open(f"/proc/{proc.pid}/environ", "rb") as handle:
                entries = handle.read().split(b"\0")
        except (OSError, psutil.Error):
            continue
        if token in entries or (workers and any(e.startswith(token + b"/") for e in entries)):
            found[proc.pid] = (cmd or proc.name())[:160]
    return found


_first_seen: dict[int, str] = {}  # pid -> the test after which it was first seen alive
_leaked: dict[int, str] = {}


@pytest.fixture(autouse=True)
def _note_lingering_processes(request):
    yield
    for pid in _marked():
        _first_seen.setdefault(pid, request.node.nodeid)


def _reap(workers: bool) -> None:
    """Wait up to ``LINGER`` s for the marked processes to end; kill and note those that do not."""
    deadline = time.monotonic() + LINGER
    while (alive := _marked(workers=workers)) and time.monotonic() < deadline:
        time.sleep(0.2)
    for pid, cmd in alive.items():
        _leaked[pid] = cmd
        try:
            psutil.Process(pid).kill()  # named below, and not left to the next run
        except psutil.Error:
            pass


@pytest.hookimpl(trylast=True)  # under xdist, after the controller has shut its workers down
def pytest_sessionfinish(session, exitstatus):
    config = session.config
    _reap(workers=_is_controller(config))
    if _is_worker(config):  # the controller reports them, and fails the run
        config.workeroutput["fsa_evolve_leaked"] = {
            str(pid): [cmd, _first_seen.get(pid, "the end of the run")] for pid, cmd in _leaked.items()}
    elif _leaked:
        session.exitstatus = pytest.ExitCode.TESTS_FAILED


def pytest_testnodedown(node, error):
    """An xdist worker is done: take over what its tests left alive."""
    for pid, (cmd, after) in getattr(node, "workeroutput", {}).get("fsa_evolve_leaked", {}).items():
        _leaked[int(pid)] = cmd
        _first_seen[int(pid)] = after


def pytest_terminal_summary(terminalreporter):
    if _leaked:
        terminalreporter.section("processes left alive by the tests", red=True)
        for pid, cmd in sorted(_leaked.items()):
            after = _first_seen.get(pid, "the end of the run")
            terminalreporter.line(f"pid {pid} alive {LINGER:g} s after the last test (first seen after {after}): {cmd}")


def cli(*args: str, cwd: Path | None = None, timeout: float = 300, check: bool = False,
        env: dict | None = None) -> subprocess.CompletedProcess:
    """Run ``fsa-evolve ARGS`` in a fresh interpreter; return the finished process. With
    ``check``, raise unless it ``completed``."""
    done = subprocess.run([sys.executable, "-m", "fsa_evolve", *args], cwd=cwd, capture_output=True,
                          text=True, timeout=timeout, env={**os.environ, **(env or {})})
    if check and not completed(done):
        raise AssertionError(f"fsa-evolve {' '.join(args)} exited {done.returncode}:\n{done.stderr}")
    return done


def completed(done: subprocess.CompletedProcess) -> bool:
    """Whether a command ran to its end: status 0, or 1 for an evolution that did and says on
    its last line of stderr that its best FSA was confirmed on none of its fresh scenarios
    (what a run of a few generations often finds)."""
    last = done.stderr.strip().splitlines()[-1:] if done.stderr.strip() else []
    return done.returncode == 0 or (done.returncode == 1 and bool(last)
                                    and last[0].startswith("not confirmed: the best FSA"))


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
