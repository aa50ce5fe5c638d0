"""Starting and ending ROS processes from Python: free ports, a master's health, process groups.

roslaunch starts every node, rosmaster and rosout with setsid, so ending a roslaunch's
process group does not reach them: ``stop_group`` ends its descendants too, and
``stop_logged_under`` whatever still logs under a ROS_LOG_DIR (a roscore that failed at start
can leave its rosout behind with no parent to find it by).

For tests, benches and scripts that need a ROS graph of their own: ``roscore(home)`` starts a
master on a free port and yields the environment that points nodes at it (``Roscore`` can
kill it and start it again on its port), ``rosrun(env, log, ...)`` runs a node in a process
group of its own, ended on exit, and ``param_when_set`` waits for a node's parameter.
"""

from __future__ import annotations

import os
import shutil
import signal
import socket
import subprocess
import time
import xmlrpc.client
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Iterator

import psutil


def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


@contextmanager
def _answer_within(seconds: float) -> Iterator[None]:
    """XML-RPC calls in the block give up after ``seconds`` (a master that hangs cannot)."""
    old = socket.getdefaulttimeout()
    socket.setdefaulttimeout(seconds)
    try:
        yield
    finally:
        socket.setdefaulttimeout(old)


def master_is_up(uri: str) -> bool:
    try:
        with _answer_within(1.0):
            code, _, _ = xmlrpc.client.ServerProxy(uri).getSystemState("/fsa_evolve")
        return code == 1
    except (OSError, xmlrpc.client.Error):
        return False


class MasterFailed(RuntimeError):
    """roscore exited, or its master did not answer in time."""


def _own_master(uri: str, proc: subprocess.Popen) -> bool:
    """Whether the master answering at ``uri`` runs under ``proc`` (its roscore); ``MasterFailed``
    if another process's master answers there (a port found free, then taken by another roscore)."""
    try:
        with _answer_within(1.0):
            pid = int(xmlrpc.client.ServerProxy(uri).getPid("/fsa_evolve")[2])
        ours = {proc.pid, *(child.pid for child in psutil.Process(proc.pid).children(recursive=True))}
    except (OSError, xmlrpc.client.Error, psutil.Error, ValueError):
        return False
    if pid not in ours:
        raise MasterFailed(f"another master (pid {pid}) answers at {uri}, not the one roscore {proc.pid} started")
    return True


def wait_for_master(uri: str, timeout: float, proc: subprocess.Popen, log: Path) -> None:
    """Wait until the master at ``uri`` answers and is the one ``proc`` (its roscore) started;
    ``MasterFailed`` if ``proc`` exits first or another master holds the port."""
    deadline = time.monotonic() + timeout
    while not (master_is_up(uri) and _own_master(uri, proc)):
        if proc.poll() is not None:
            lines = log.read_text(errors="replace").strip().splitlines() if log.exists() else []
            raise MasterFailed(f"roscore for {uri} exited with status {proc.returncode}: "
                               f"{lines[-1] if lines else 'no output'} (see {log})")
        if time.monotonic() > deadline:
            raise MasterFailed(f"roscore did not answer at {uri} within {timeout} s (see {log})")
        time.sleep(0.1)


def stop_group(proc: subprocess.Popen, timeout: float = 10) -> None:
    """SIGINT the process group (ROS shuts down cleanly on it), then SIGKILL what is left,
    including descendants in sessions of their own."""
    try:
        descendants = psutil.Process(proc.pid).children(recursive=True)
    except psutil.Error:
        descendants = []
    if proc.poll() is None:
        for sig, wait in ((signal.SIGINT, timeout), (signal.SIGKILL, timeout)):
            try:
                os.killpg(proc.pid, sig)
            except ProcessLookupError:
                break
            try:
                proc.wait(timeout=wait)
                break
            except subprocess.TimeoutExpired:
                continue
    try:
        os.killpg(proc.pid, signal.SIGKILL)  # children that outlived their leader
    except ProcessLookupError:
        pass
    for child in descendants:  # the same processes (psutil checks their start times), if still there
        try:
            child.kill()
        except psutil.Error:
            pass
    psutil.wait_procs(descendants, timeout=timeout)


def stop_logged_under(log_dir: str | Path, timeout: float = 10) -> None:
    """SIGKILL every process whose ``__log:=`` argument lies under ``log_dir``."""
    marker = f"__log:={log_dir}/"
    left = []
    for proc in psutil.process_iter(["cmdline"]):
        try:
            if any(arg.startswith(marker) for arg in proc.info["cmdline"] or ()):
                left.append(proc)
        except psutil.Error:
            continue
    for proc in left:
        try:
            proc.kill()
        except psutil.Error:
            pass
    psutil.wait_procs(left, timeout=timeout)


class RoscoreFailed(RuntimeError):
    """roscore exited, or its master did not answer in time. Once in CI roscore exited with
    status 1 at start: most likely roslaunch's "could not contact master", when its master cannot
    come up on the port within 10 s (a port taken since it was found free is one way; a test
    takes one). roscore.out in ROS_HOME keeps what it said."""


class Roscore:
    """A roscore on a port of its own that can be killed and started again there (nodes keep their URI)."""

    def __init__(self, home: Path, timeout: float = 30) -> None:
        if shutil.which("roscore") is None:
            raise RuntimeError("roscore is not installed: 'make deps' installs it")
        self.port = free_port()
        self.timeout = timeout
        self.env = {**os.environ, "ROS_MASTER_URI": f"http://127.0.0.1:{self.port}", "ROS_IP": "127.0.0.1",
                    "ROS_HOME": str(home), "ROS_LOG_DIR": str(home / "log")}
        self.env.pop("ROS_HOSTNAME", None)
        self.proc: subprocess.Popen | None = None

    def start(self) -> None:
        home = Path(self.env["ROS_HOME"])
        home.mkdir(parents=True, exist_ok=True)
        log = home / "roscore.out"
        with open(log, "ab") as out:
            self.proc = subprocess.Popen(["roscore", "-p", str(self.port)], env=self.env, stdout=out,
                                         stderr=subprocess.STDOUT, start_new_session=True)
        try:
            wait_for_master(self.env["ROS_MASTER_URI"], self.timeout, self.proc, log)
        except MasterFailed as exc:
            raise RoscoreFailed(str(exc)) from None

    def kill(self) -> None:
        """SIGKILL the roscore, its master and its rosout (roslaunch puts each in a session of
        its own): nothing is unregistered, as when the master's machine dies."""
        if self.proc is None:
            return
        code, _, master_pid = xmlrpc.client.ServerProxy(self.env["ROS_MASTER_URI"]).getPid("/fsa_evolve")
        try:
            children = psutil.Process(self.proc.pid).children(recursive=True)
        except psutil.Error:
            children = []
        for group in {self.proc.pid, os.getpgid(master_pid)}:
            try:
                os.killpg(group, signal.SIGKILL)
            except ProcessLookupError:
                pass
        for child in children:
            try:
                child.kill()
            except psutil.Error:
                pass
        psutil.wait_procs(children, timeout=10)
        self.proc.wait(timeout=10)
        self.proc = None
        deadline = time.monotonic() + self.timeout
        while master_is_up(self.env["ROS_MASTER_URI"]):
            if time.monotonic() > deadline:
                raise RuntimeError(f"the master on port {self.port} outlived SIGKILL by {self.timeout} s")
            time.sleep(0.1)

    def stop(self, timeout: float = 10) -> None:
        if self.proc is not None:
            stop_group(self.proc, timeout)
            self.proc = None
        # A roscore that failed at start may already be gone, leaving the rosout it launched in a
        # session of its own: end what logs under this roscore's log folder.
        stop_logged_under(self.env["ROS_LOG_DIR"], timeout)


@contextmanager
def roscore(home: Path, timeout: float = 30, *, handle: list | None = None) -> Iterator[dict[str, str]]:
    """Start ``roscore`` on a free port; yield the environment that points nodes at it
    (``handle``, if given, receives the ``Roscore``, to kill and start again)."""
    core = Roscore(home, timeout)
    try:
        for attempt in range(3):  # a port found free may be taken before roscore binds it: take another
            try:
                core.start()
                break
            except RoscoreFailed:
                core.stop(timeout=2)  # a roscore whose master failed may not heed SIGINT
                if attempt == 2:
                    raise
                core = Roscore(home, timeout)
        if handle is not None:
            handle.append(core)
        yield core.env
    finally:
        core.stop()

@contextmanager
def rosrun(env: dict[str, str], log: Path, *args: str) -> Iterator[subprocess.Popen]:
    """``rosrun fsa_evolve ARGS`` in a process group of its own, its output in ``log``; ended
    (``stop_group``) when the block ends."""
    with open(log, "w") as out:
        proc = subprocess.Popen(["rosrun", "fsa_evolve", *args], env=env, stdout=out, stderr=subprocess.STDOUT,
                                start_new_session=True)
    try:
        yield proc
    finally:
        stop_group(proc)


def param_when_set(env: dict[str, str], name: str, proc: subprocess.Popen, log: Path, timeout: float = 60) -> Any:
    """The value of the parameter ``name`` once set on the master of ``env``; ``RuntimeError``
    (with ``log``'s last lines) if ``proc`` exits first or ``timeout`` seconds pass."""
    master = xmlrpc.client.ServerProxy(env["ROS_MASTER_URI"])
    deadline = time.monotonic() + timeout
    while True:
        if proc.poll() is not None:
            said = log.read_text(errors="replace").strip().splitlines()[-5:] if log.exists() else []
            raise RuntimeError(f"{proc.args[2] if len(proc.args) > 2 else proc.args[0]} exited with status "
                               f"{proc.returncode} before setting {name}: " + " | ".join(said))
        code, _, value = master.getParam("/fsa_evolve", name)
        if code == 1:
            return value
        if time.monotonic() > deadline:
            raise RuntimeError(f"timed out after {timeout:g} s waiting for {name}")
        time.sleep(0.05)
