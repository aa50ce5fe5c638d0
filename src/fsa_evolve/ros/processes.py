"""Starting and ending ROS processes from Python: free ports, a master's health, process groups.

roslaunch starts every node, rosmaster and rosout with setsid, so ending a roslaunch's
process group does not reach them: ``stop_group`` ends its descendants too, and
``stop_logged_under`` whatever still logs under a ROS_LOG_DIR (a roscore that failed at start
can leave its rosout behind with no parent to find it by).
"""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import time
import xmlrpc.client
from contextlib import contextmanager
from pathlib import Path
from typing import Iterator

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
