"""A real roscore for tests: on a free port, in its own process group, always killed."""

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
from typing import Iterator

import psutil

from fsa_evolve.ros.processes import (MasterFailed, free_port, master_is_up, stop_group,  # noqa: F401
                                      stop_logged_under, wait_for_master)


class RoscoreFailed(RuntimeError):
    """roscore exited, or its master did not answer in time. Once in CI roscore exited with
    status 1 at start: most likely roslaunch's "could not contact master", when its master cannot
    come up on the port within 10 s (a port taken since it was found free is one way; a test
    takes one). roscore.out in ROS_HOME keeps what it said."""


class Roscore:
    """A roscore on a fixed port that a test can kill and start again (nodes keep their URI)."""

    def __init__(self, home: Path, timeout: float = 30) -> None:
        if shutil.which("roscore") is None:
            raise RuntimeError("roscore is not installed: run the tests through 'make test'")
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
        code, _, master_pid = xmlrpc.client.ServerProxy(self.env["ROS_MASTER_URI"]).getPid("/fsa_evolve_test")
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
    (``handle``, if given, receives the ``Roscore`` so a test can restart it)."""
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
