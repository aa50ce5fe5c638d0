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
from pathlib import Path

import psutil


def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def master_is_up(uri: str) -> bool:
    proxy = xmlrpc.client.ServerProxy(uri)
    old = socket.getdefaulttimeout()
    socket.setdefaulttimeout(1.0)
    try:
        code, _, _ = proxy.getSystemState("/fsa_evolve")
        return code == 1
    except (OSError, xmlrpc.client.Error):
        return False
    finally:
        socket.setdefaulttimeout(old)


class MasterFailed(RuntimeError):
    """roscore exited, or its master did not answer in time."""


def wait_for_master(uri: str, timeout: float, proc: subprocess.Popen, log: Path) -> None:
    """Wait until the master at ``uri`` answers; ``MasterFailed`` if ``proc`` (its roscore) exits first."""
    deadline = time.monotonic() + timeout
    while not master_is_up(uri):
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
